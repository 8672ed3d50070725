"""README.md's simulation commands run as written (tests/readme/conftest.py)."""

from __future__ import annotations

README_PART = "dynamics"


def test_command(readme_command, run_readme_command):
    run_readme_command(readme_command)
