"""The gyrodemo browser app: a viser front end over one live simulation session.

Run it with ``gyrodemo serve`` or ``python -m app``; build it in code with
:func:`app.server.serve`.
"""
