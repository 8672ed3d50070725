"""Sphinx configuration of the wheelrail site (``make docs`` builds it into ``docs/_build/html``).

The build needs no network: no intersphinx, and the theme's assets are installed with it.
"""

import importlib
import importlib.metadata
import inspect
import os
import pkgutil
from pathlib import Path

DOCS = Path(__file__).resolve().parent
PACKAGES = ("profiles_db", "contact_tables", "dynamics")

project = "wheelrail"
copyright = "the wheelrail authors, Apache-2.0"
release = importlib.metadata.version("wheelrail")
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_nb",
]

exclude_patterns = ["_build", "**/.ipynb_checkpoints"]

html_theme = "pydata_sphinx_theme"
html_title = f"wheelrail {release}"

# Notebooks (docs/notebooks links to ../notebooks, where they are stored without outputs):
# executed at each build in a temporary folder, as tests/test_notebooks.py runs them, with
# the figures kept inline. Tables a notebook builds from a config go to a cache in the build.
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_in_temp = True
nb_execution_raise_on_error = True
nb_output_stderr = "remove"  # progress bars and tqdm's notice that ipywidgets is missing
os.environ.setdefault("WHEELRAIL_CACHE", str(DOCS / "_build" / "tables"))

# API reference: docs/api.md runs autosummary recursively over the three packages; the
# stubs go to docs/generated (gitignored). Each object is documented in the module that
# defines it; private modules (``_kernels``, ``_atomic`` ...) are left out, and what a
# public module's __all__ takes from one is documented in that module instead.
autosummary_generate = True
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
templates_path = ["_templates"]


def _is_private(module_name):
    """Whether a dotted module name has a private part (``dynamics._kernels.creep_laws``)."""
    return any(part.startswith("_") for part in module_name.split("."))


def _public_modules():
    """The public modules of the three packages, imported."""
    for package_name in PACKAGES:
        package = importlib.import_module(package_name)
        yield package
        for info in pkgutil.walk_packages(package.__path__, f"{package_name}."):
            if not _is_private(info.name):
                yield importlib.import_module(info.name)


def _autosummary_context():
    """What the module template (``_templates/autosummary/module.rst``) needs beyond autosummary's own.

    Returns
    -------
    dict
        ``reexports``: ``{module: {"functions" | "classes" | "exceptions": [names]}}``, what
        the module's ``__all__`` takes from a private module (numba's dispatchers count as
        functions; their docstrings are the kernels').
    """
    reexports = {}
    for module in _public_modules():
        name = module.__name__
        for member in getattr(module, "__all__", ()):
            value = getattr(module, member)
            source = getattr(value, "__module__", None)
            if not isinstance(source, str) or source == name or not _is_private(source):
                continue
            if inspect.isclass(value):
                kind = "exceptions" if issubclass(value, BaseException) else "classes"
            elif callable(value):
                kind = "functions"
            else:
                continue
            reexports.setdefault(name, {}).setdefault(kind, []).append(member)
    return {"reexports": reexports}


autosummary_context = _autosummary_context()
