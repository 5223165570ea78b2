# The checks .ci/run runs, run locally before each commit: `pip install -e ".[dev]"`, then
# `pre-commit install`. Local hooks use the tools pinned in the dev extra, so pre-commit needs
# no download of its own.
repos:
  - repo: local
    hooks:
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types: [python]
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
      - id: mypy
        name: mypy (gyrodemo/, app/)
        entry: mypy
        language: system
        pass_filenames: false
        types: [python]
