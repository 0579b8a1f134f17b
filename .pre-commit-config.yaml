# Contributors: `pip install pre-commit && pre-commit install` runs these on every commit.
# The same checks run in CI (.ci/run) from the versions the [test] extra installs.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check (config in pyproject.toml)
        entry: python3 -m ruff check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy (files and options in pyproject.toml)
        entry: python3 -m mypy
        language: system
        types: [python]
        pass_filenames: false
