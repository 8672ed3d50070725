"""README.md runs as written: its fenced code blocks, parsed here, parametrize the tests of tests/readme/.

Every ```sh line is one command (a trailing ``# comment`` stripped, quoting kept: ``shlex``, so a
``#`` inside an argument must be quoted) that must exit 0. It runs with this interpreter's venv
first on PATH (``wheelrail`` is the venv's), in a temporary folder that mirrors the project root:
every top-level entry of the root is symlinked into it, so relative paths resolve as from the
root while outputs land in the folder; ``WHEELRAIL_CACHE`` points to a temporary folder too.
``make`` lines are skipped, explicitly: they set up the venv and run the demo or this very suite.
The ```python blocks run in order in one namespace, with the same folder as working directory.
Nothing is shortened or special-cased: the tests run exactly what README.md says.

A test file takes one part of the README (its module's ``README_PART``; see :func:`_parts`), so
that ``pytest -n 2 --dist loadfile`` spreads them over two workers; the parts cover every block.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
#: The venv's bin folder, derived from the interpreter running the tests (not resolved: a venv's
#: python is often a symlink to the system's).
VENV_BIN = Path(sys.executable).parent
#: Fenced-block languages the tests run, and those that only show text (never run).
RUN_LANGUAGES = {"sh", "python"}
SHOWN_LANGUAGES = {"text", "toml", "csv"}
#: Longest a single README command may take before the test calls it hung. [s]
COMMAND_TIMEOUT = 900
#: Options whose value is a file or folder the command writes: it must land in the mirror.
OUTPUT_OPTIONS = {"-o", "--output", "--plot"}

_FENCE = re.compile(r"^```(\S*)\s*$")


@dataclass(frozen=True)
class Block:
    """One fenced code block of README.md."""

    language: str
    start: int  # README line number of the block's first line
    lines: tuple[str, ...]

    @property
    def source(self) -> str:
        return "\n".join(self.lines) + "\n"


@dataclass(frozen=True)
class Command:
    """One command line of a ```sh block."""

    lineno: int
    line: str
    argv: tuple[str, ...]

    @property
    def id(self) -> str:
        return f"L{self.lineno}:{shlex.join(self.argv)}"


def readme_blocks(text: str) -> list[Block]:
    """Every fenced code block of a Markdown text, in order."""
    blocks, language, start, lines = [], None, 0, []
    for number, line in enumerate(text.splitlines(), start=1):
        match = _FENCE.match(line)
        if language is None:
            if match:
                language, start, lines = match.group(1), number + 1, []
        elif line.strip() == "```":
            blocks.append(Block(language, start, tuple(lines)))
            language = None
        else:
            lines.append(line)
    if language is not None:
        raise ValueError(f"README.md: the block opened at line {start - 1} is never closed")
    return blocks


def block_commands(block: Block) -> list[Command]:
    """The commands of a ```sh block: each non-empty line, a trailing ``\\`` joining the next."""
    commands, pending, first = [], "", 0
    for offset, line in enumerate(block.lines):
        if not pending:
            first = block.start + offset
        pending += line
        if pending.endswith("\\"):
            pending = pending[:-1] + " "
            continue
        argv = shlex.split(pending, comments=True)
        if argv:
            commands.append(Command(first, pending.strip(), tuple(argv)))
        pending = ""
    return commands


def _parts() -> dict[str, list]:
    """README.md shared out among the test files.

    ``"cli"``: the ```sh blocks before the first one that runs ``wheelrail simulate`` (set-up,
    profiles, tables); ``"dynamics"``: that block and every ```sh block after it; ``"python"``:
    the ```python blocks. Together they hold every block the tests run.
    """
    blocks = readme_blocks(README.read_text(encoding="utf-8"))
    shell = [block for block in blocks if block.language == "sh"]
    first = next((n for n, block in enumerate(shell) if "wheelrail simulate" in block.source), len(shell))
    return {
        "cli": [command for block in shell[:first] for command in block_commands(block)],
        "dynamics": [command for block in shell[first:] for command in block_commands(block)],
        "python": [block for block in blocks if block.language == "python"],
        "all": blocks,
    }


PARTS = _parts()


def pytest_generate_tests(metafunc):
    """Parametrize ``readme_command`` / ``readme_block`` with the module's ``README_PART``."""
    part = getattr(metafunc.module, "README_PART", None)
    if "readme_command" in metafunc.fixturenames:
        commands = PARTS[part]
        metafunc.parametrize("readme_command", commands, ids=[command.id for command in commands])
    if "readme_block" in metafunc.fixturenames:
        blocks = PARTS[part]
        metafunc.parametrize("readme_block", blocks, ids=[f"L{block.start}" for block in blocks])


@pytest.fixture(scope="session")
def readme() -> SimpleNamespace:
    """README.md's path, its parts (:func:`_parts`) and the fenced-block languages run or only shown."""
    return SimpleNamespace(path=README, parts=PARTS, run_languages=RUN_LANGUAGES, shown_languages=SHOWN_LANGUAGES)


@pytest.fixture(scope="module")
def project_mirror(tmp_path_factory) -> Path:
    """A temporary folder holding a symlink to every top-level entry of the project root."""
    mirror = tmp_path_factory.mktemp("readme_root")
    for entry in sorted(ROOT.iterdir()):
        (mirror / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    return mirror


@pytest.fixture(scope="module")
def readme_env(tmp_path_factory) -> dict[str, str]:
    """The environment of the README's commands: the venv first on PATH, a temporary table cache."""
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(VENV_BIN), env.get("PATH", "")])
    env["WHEELRAIL_CACHE"] = str(tmp_path_factory.mktemp("readme_cache"))
    env["MPLBACKEND"] = "Agg"
    return env


@pytest.fixture
def run_readme_command(project_mirror, readme_env):
    """Run a README command in the module's mirror of the root (:func:`run_command`)."""
    return lambda command: run_command(command, project_mirror, readme_env)


def run_command(command: Command, cwd: Path, env: dict[str, str]) -> None:
    """Run one README command as written in ``cwd``; fail with its output unless it exits 0."""
    if command.argv[0] == "make":
        pytest.skip(
            f"README line {command.lineno}, `{shlex.join(command.argv)}`: make sets up the venv and runs "
            "the demo or this very suite, so it is not run from inside it"
        )
    executable = shutil.which(command.argv[0], path=env["PATH"])
    assert executable, f"README line {command.lineno}: {command.argv[0]!r} is not on PATH ({env['PATH']})"
    if command.argv[0] == "wheelrail":
        assert Path(executable).parent == VENV_BIN, f"wheelrail resolves to {executable}, not the venv's"
    for option, value in zip(command.argv, command.argv[1:], strict=False):
        if option in OUTPUT_OPTIONS:
            target = (cwd / value).resolve()
            assert target.is_relative_to(cwd.resolve()), (
                f"README line {command.lineno}: {option} {value} writes into the project ({target}), "
                "not the folder the command runs in"
            )
    result = subprocess.run([executable, *command.argv[1:]], cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=COMMAND_TIMEOUT)  # fmt: skip
    assert result.returncode == 0, (
        f"README line {command.lineno} exited with {result.returncode}: {command.line}\n"
        f"--- stdout (end)\n{result.stdout[-3000:]}\n--- stderr (end)\n{result.stderr[-3000:]}"
    )
