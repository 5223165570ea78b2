"""Lessons: one TOML file per scenario beside this module, with its claims and questions.

- :mod:`.lesson`: the lesson files read and typeset (equations, "try this" steps);
- :mod:`.checks`: the machine-checkable claims of the "try this" steps, tested headless;
- :mod:`.questions`: the "predict, then reveal" questions the lesson files give.

It runs claims on the live run's catalog (``live``). ``tests/test_layers.py`` holds the
line below.

App imports: live
"""
