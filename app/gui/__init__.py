"""Panels, layouts and plots: the controls and read-outs each browser gets.

- :mod:`.panel`: the presenter's panel (scenario and robot, simulation, gains, display)
  and the readout;
- :mod:`.plots`, :mod:`.plot_export`: the live uPlot charts, and the same window as files;
- :mod:`.views`: each client's own layout (wide, compact, phone) and presentation mode;
- :mod:`.history_panel`, :mod:`.demo_panel`, :mod:`.explore_panel`, :mod:`.replay_view`:
  the presenter's History, Demo & export, Explore gains and Replay folders.

It reads the live run (``live``), draws with ``scene``, gates every control through
``wire``, shows ``lessons``, starts ``jobs`` and holds the class's quiz controls
(``classroom``). ``tests/test_layers.py`` holds the line below.

App imports: wire, live, lessons, scene, jobs, classroom
"""
