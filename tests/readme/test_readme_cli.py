"""README.md's set-up, profile and table commands run as written (tests/readme/conftest.py)."""

from __future__ import annotations

import pytest

README_PART = "cli"


def test_every_block_is_run_or_only_shown(readme):
    known = readme.run_languages | readme.shown_languages
    unknown = [(block.start - 1, block.language) for block in readme.parts["all"] if block.language not in known]
    assert not unknown, f"README.md blocks (opening line, language) the tests neither run nor know as text: {unknown}"


@pytest.mark.parametrize("part", ["cli", "dynamics", "python"])
def test_each_part_has_lines(readme, part):
    assert readme.parts[part], f"no README.md lines in the {part!r} part: see tests/readme/conftest.py, _parts"


def test_command(readme_command, run_readme_command):
    run_readme_command(readme_command)
