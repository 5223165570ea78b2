"""Data the package ships: robot URDFs (``robots/``) and preset scenarios (``scenarios/``).

In the repository this is the top-level ``assets/`` folder; the build maps it into the
package as ``gyrodemo.assets``, so an installed wheel finds it through
:mod:`importlib.resources` in any directory. It holds no code.
"""
