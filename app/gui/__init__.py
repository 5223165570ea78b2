"""Panels, layouts and plots: the controls and read-outs each browser gets.

- :mod:`.panel`: the presenter's panel and how it shows the class's truth (sync);
- :mod:`.panel_folders`: its folders built (class, scenario and robot, simulation, gains,
  display), each control bound to the run;
- :mod:`.setting_controls`: the settings' declared sliders, their labels, exact values;
- :mod:`.readout`: the status line and scenario description every viewer sees;
- :mod:`.plots`, :mod:`.plot_export`: the live uPlot charts, and the same window as files;
- :mod:`.views`: each client's own layout (wide, compact, phone) and presentation mode,
  by the rules of :mod:`.layouts` and the style sheets of :mod:`.styles`;
- :mod:`.history_panel`, :mod:`.demo_panel`, :mod:`.explore_panel`, :mod:`.replay_view`:
  the presenter's History, Demo & export, Explore gains and Replay folders.

It reads the live run (``live``), draws with ``scene``, gates every control through
``wire``, shows ``lessons``, starts ``jobs`` and holds the class's quiz controls
(``classroom``). ``tests/test_layers.py`` holds the line below.

App imports: wire, live, lessons, scene, jobs, classroom
"""
