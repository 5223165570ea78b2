"""The class: who may change the run, and what a question asks of every device.

- :mod:`.roles`, :mod:`.login`: presenters (who know the passcode) and viewers, and how a
  browser becomes a presenter without the passcode ever showing on a screen;
- :mod:`.quiz`, :mod:`.quiz_panel`, :mod:`.quiz_viewers`: predict, then reveal — the open
  question, one vote per device, the presenter's controls and each viewer's folder;
- :mod:`.trail_question`, :mod:`.candidate_trails`: "which of these trails?" questions,
  simulated headless (``jobs``) and drawn for everyone (``scene``).

Which GUI each browser gets is :mod:`app.clients`, above this package.
``tests/test_layers.py`` holds the line below.

App imports: wire, live, lessons, scene, jobs
"""
