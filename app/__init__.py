"""The gyrodemo browser app: a viser front end over one live simulation session.

Run it with ``gyrodemo serve``; build it in code with :func:`gyrodemo.app.server.serve`.
In the repository it lives in ``app/``; the package installs it as ``gyrodemo.app``.
The library (the rest of ``gyrodemo``) never imports this package or viser.

Its packages, each importing only those below it (``tests/test_layers.py`` holds the
directions each ``__init__`` declares, and that they have no cycle):

- ``wire``: the gate every client message passes, viser's internals, who may connect;
- ``live``: the live run (commands in, the session thread, snapshots out), no viser;
- ``lessons``: the lesson files, their checkable claims and questions;
- ``scene``: the 3-D scene (camera framing as pure NumPy, arms, gizmos, trails, meshes);
- ``jobs``: background work (the scheduler, gain maps, publishing);
- ``classroom``: roles, login, the quiz and its trail questions;
- ``gui``: panels, layouts and plots;
- ``sandbox``: students' private forks of the class run, in worker processes.

Two modules at the top put them together: :mod:`.server` (the server, the session, the
scene, the plots) and :mod:`.clients` (which GUI each connecting browser gets).
"""
