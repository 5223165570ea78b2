"""Private sandboxes: forks of the class run, each stepped in a worker process of its own.

:class:`~app.sandbox.pool.SandboxPool` runs them; :mod:`app.sandbox.worker` is the worker
side; :mod:`app.sandbox.protocol` is what the two send each other. It draws with the
class's ``scene`` and the panel modules (still flat in ``app/``) and gates through ``wire``.
``tests/test_layers.py`` holds the line below ("flat": the modules at ``app/``'s top).

App imports: wire, scene, flat
"""
