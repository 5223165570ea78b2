"""Work off the session thread: the background scheduler and what it runs.

- :mod:`.background`: the app's one scheduler for background work (worker processes at the
  lowest priority, every one of them ended with the server);
- :mod:`.explore`: a map of one metric over two settings;
- :mod:`.publish`: a run published as a folder of static files that plays in any browser.

Publishing draws the run's scene (``scene``) from its tape (``live``) through viser's own
client (``wire``). ``tests/test_layers.py`` holds the line below.

App imports: live, scene, wire
"""
