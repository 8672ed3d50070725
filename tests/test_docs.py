"""The documentation site builds without a warning, with the API pages of the main functions.

To stay quick this build leaves the notebooks unexecuted (``nb_execution_mode=off``):
``make docs`` runs them into the site, and tests/test_notebooks.py runs every one of them.
The API stubs are generated into docs/generated, as ``make docs`` does (gitignored).
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Public functions (as their packages export them) and the page each is documented on.
API_PAGES = {
    "dynamics.simulate": "generated/dynamics.simulation.run.simulate.html",
    "contact_tables.build_table": "generated/contact_tables.build.build_table.html",
    "profiles_db.load": "generated/profiles_db.registry.load.html",
    "dynamics.creep.polach": "generated/dynamics.creep.polach.html",  # a numba kernel: its docstring via __doc__
}


def test_docs_build_without_warnings(tmp_path):
    html, warnings = tmp_path / "html", tmp_path / "warnings.txt"
    command = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html"]
    command += ["-D", "nb_execution_mode=off", "-w", str(warnings), "-d", str(tmp_path / "doctrees")]
    run = subprocess.run([*command, str(ROOT / "docs"), str(html)], capture_output=True, text=True, cwd=ROOT)
    found = warnings.read_text() if warnings.exists() else ""
    assert run.returncode == 0 and not found, f"warnings:\n{found}\nstderr:\n{run.stderr}"

    for name, page in API_PAGES.items():
        text = (html / page).read_text()
        assert f'id="{page.removeprefix("generated/").removesuffix(".html")}"' in text, name
    assert "Polach" in (html / API_PAGES["dynamics.creep.polach"]).read_text()
    for page in ("index.html", "simulation.html", "notebooks/contact_jumps.html"):
        assert (html / page).is_file(), page
