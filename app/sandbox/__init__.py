"""Private sandboxes: forks of the class run, each stepped in a worker process of its own.

:class:`~app.sandbox.pool.SandboxPool` runs them; :mod:`app.sandbox.worker` is the worker
side; :mod:`app.sandbox.protocol` is what the two send each other. In the browser,
:mod:`app.sandbox.views` gives each viewer "Try it yourself" and its panel,
:mod:`app.sandbox.shadow` draws the sandbox in place of the class run for its owner, and
:mod:`app.sandbox.owned` is what is kept of each student. A sandbox is forked
from the live run (``live``), drawn with the class's ``scene`` and the panel's sliders and
plots (``gui``), and gated through ``wire``. ``tests/test_layers.py`` holds the line below.

App imports: wire, live, scene, gui
"""
