"""The live run: what viewers ask of it and how the session thread takes it.

- :mod:`.commands`: the typed commands a viewer's action becomes (move the goal, change
  settings, reset, switch, reload, play a tape, scrub, fork, step);
- :mod:`.intent`: the one queue the callbacks put them in, merged and paced, and the run's
  levels (pause, slow motion, loop, the v̄ field), taken by the session between two ticks.

It holds values and queues only: it imports the library (``gyrodemo``) and NumPy, nothing of
the app, and every other part of the app may import it. ``tests/test_layers.py`` holds the
line below.

App imports: none
"""
