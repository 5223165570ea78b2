"""Private sandboxes: forks of the class run, each stepped in a worker process of its own.

:class:`~app.sandbox.pool.SandboxPool` runs them; :mod:`app.sandbox.worker` is the worker
side; :mod:`app.sandbox.protocol` is what the two send each other.
"""
