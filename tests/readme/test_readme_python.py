"""README.md's Python blocks run as written, in order, in one namespace (tests/readme/conftest.py)."""

from __future__ import annotations

README_PART = "python"
#: The blocks' shared namespace, as one interactive session would have it.
NAMESPACE: dict = {"__name__": "__main__"}


def test_python_block(readme_block, readme, project_mirror, readme_env, monkeypatch):
    monkeypatch.chdir(project_mirror)
    for name in ("WHEELRAIL_CACHE", "MPLBACKEND"):
        monkeypatch.setenv(name, readme_env[name])
    # Padded so that a traceback names the README's own line numbers.
    code = compile("\n" * (readme_block.start - 1) + readme_block.source, str(readme.path), "exec")
    exec(code, NAMESPACE)
