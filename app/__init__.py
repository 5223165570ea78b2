"""The gyrodemo browser app: a viser front end over one live simulation session.

Run it with ``gyrodemo serve``; build it in code with :func:`gyrodemo.app.server.serve`.
In the repository it lives in ``app/``; the package installs it as ``gyrodemo.app``.
The library (the rest of ``gyrodemo``) never imports this package or viser.
"""
