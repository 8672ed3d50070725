"""The profile registry: standard profiles by name, bundled files with their hashes.

Names resolve to a generator (``S1002``, ``60E1`` ...) or to a bundled file listed in
``data/manifest.toml`` with its sha256, source and licence. Look-ups ignore case; an
unknown name raises :class:`~profiles_db.errors.UnknownProfileError` listing close matches.
"""

from __future__ import annotations

import difflib
import hashlib
import inspect
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from . import generators
from .errors import ProfileError, ProfileFormatError, UnknownProfileError
from .io import read_raw
from .profile import Profile

__all__ = [
    "RegistryEntry",
    "load",
    "load_file",
    "resolve",
    "split_spec",
    "parse_option_value",
    "list_profiles",
    "describe",
    "READER_OPTIONS",
]

#: The options :func:`load_file` takes (and the flags of the ``wheelrail profiles`` commands).
READER_OPTIONS = ("name", "kind", "units", "z_direction", "side", "lateral_origin", "inclination", "tape_offset")
#: File suffixes of the readers: a name with one of them is a path, never a registry name.
PROFILE_SUFFIXES = (".prr", ".prw", ".whl", ".ban", ".csv", ".txt", ".dat")


@dataclass(frozen=True)
class RegistryEntry:
    """One registry name.

    Attributes
    ----------
    name : str
        The registry name.
    kind : {"wheel", "rail"}
    description : str
    source : str
        Where the definition or the file comes from.
    licence : str
        Licence of a bundled file (empty for generated profiles).
    file : str
        Bundled file path inside ``profiles_db/data`` (empty for generated profiles).
    sha256 : str
        Hash of the bundled file (empty for generated profiles).
    options : dict
        Reader options for a file; accepted keyword arguments for a generator.
    """

    name: str
    kind: str
    description: str
    source: str
    licence: str = ""
    file: str = ""
    sha256: str = ""
    options: dict[str, Any] = field(default_factory=dict)
    generator: Callable[..., Profile] | None = None


def _generated(name, kind, function, description, **fixed) -> RegistryEntry:
    accepted = [p for p in inspect.signature(function).parameters if p not in fixed]
    return RegistryEntry(
        name=name,
        kind=kind,
        description=description,
        source=(function.__doc__ or "").strip().splitlines()[0],
        options={"accepted": accepted, **fixed},
        generator=function,
    )


_GENERATED = [
    _generated("S1002", "wheel", generators.s1002, "S1002 wheel (EN 13715), analytic sections A-H"),
    _generated("EN13715", "wheel", generators.en13715, "EN 13715 S1002 family, options h, e [mm], slope"),
    _generated("60E1", "rail", generators.rail_60e1, "60E1 (UIC 60) rail head, option inclination"),
    _generated("54E1", "rail", generators.rail_54e1, "54E1 (UIC 54) rail head, option inclination"),
    _generated("60E2", "rail", generators.rail_60e2, "60E2 rail head, option inclination"),
    *[
        _generated(
            f"EN15302-{letter}",
            "wheel",
            generators.en15302_wheel,
            f"EN 15302:2021 reference wheel {letter}",
            letter=letter,
        )
        for letter in generators.EN15302_WHEELS
    ],
    _generated(
        "EN15302-RailA",
        "rail",
        generators.en15302_rail_a,
        "EN 15302:2021 Rail A (60E1 already inclined 1:20, own origin kept)",
    ),
    _generated("cone", "wheel", generators.cone, "conical wheel, option tan_gamma (required)"),
    _generated("circular-wheel", "wheel", generators.circular_wheel, "circular wheel, option radius [m] (required)"),
    _generated("circular-rail", "rail", generators.circular_rail, "circular rail head, option radius [m] (required)"),
]


@cache
def _entries() -> dict[str, RegistryEntry]:
    manifest = tomllib.loads(resources.files(__package__).joinpath("data/manifest.toml").read_text())
    entries = {entry.name.lower(): entry for entry in _GENERATED}
    for item in manifest["profile"]:
        entries[item["name"].lower()] = RegistryEntry(
            name=item["name"],
            kind=item["kind"],
            description=item["description"],
            source=item["source"],
            licence=item["licence"],
            file=item["file"],
            sha256=item["sha256"],
            options=dict(item.get("options", {})),
        )
    return entries


def list_profiles(kind: str | None = None) -> list[str]:
    """Registry names, optionally only ``"wheel"`` or ``"rail"`` ones.

    Examples
    --------
    >>> "S1002" in list_profiles("wheel") and "60E1" in list_profiles("rail")
    True
    """
    return sorted(e.name for e in _entries().values() if kind is None or e.kind == kind)


def describe(name: str) -> RegistryEntry:
    """The :class:`RegistryEntry` of ``name``.

    Raises
    ------
    UnknownProfileError
        Unknown name; the message lists close matches and how to list all names.
    """
    entries = _entries()
    try:
        return entries[name.lower()]
    except KeyError:
        close = difflib.get_close_matches(name.lower(), list(entries), n=5, cutoff=0.4)
        hint = ", ".join(entries[c].name for c in close) or "none"
        raise UnknownProfileError(
            f"unknown profile {name!r}; close matches: {hint}. "
            "See profiles_db.list_profiles() or 'wheelrail profiles list' for all names, "
            "or use profiles_db.load_file(path) for a file"
        ) from None


def bundled_path(entry: RegistryEntry) -> Path:
    """Path of a bundled file, after checking its sha256 against the manifest."""
    path = Path(str(resources.files(__package__).joinpath("data", entry.file)))
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    if digest != entry.sha256:
        raise ProfileFormatError(
            f"{path}: sha256 {digest} does not match the manifest ({entry.sha256}); the bundled "
            "file was changed or damaged: reinstall the package"
        )
    return path


def load(name: str, **options: Any) -> Profile:
    """Load a profile by registry name.

    Parameters
    ----------
    name : str
        A name from :func:`list_profiles` (case ignored).
    **options
        Generator options (``inclination=1/40`` for rails, ``h``/``e`` for ``EN13715``,
        ``tan_gamma`` for ``cone`` ...) or reader options for a bundled file (see
        :func:`load_file`).

    Returns
    -------
    Profile

    Examples
    --------
    >>> load("60E1", inclination=1/40).inclination
    0.025
    """
    entry = describe(name)
    if entry.generator is not None:
        accepted = entry.options["accepted"]
        unknown = sorted(set(options) - set(accepted))
        if unknown:
            raise TypeError(f"profile {entry.name!r} takes the options {accepted}; got {unknown}")
        fixed = {k: v for k, v in entry.options.items() if k != "accepted"}
        try:
            return entry.generator(**fixed, **options)
        except TypeError as error:
            raise TypeError(f"profile {entry.name!r}: {error}; options are {accepted}") from None
    reader_options = {**entry.options, **options}
    return load_file(bundled_path(entry), name=entry.name, **reader_options)


def load_file(path: str | Path, **options: Any) -> Profile:
    """Read any supported profile file into the profile frame.

    Parameters
    ----------
    path : str or Path
        SIMPACK ``.prr``/``.prw``, MiniProf ``.whl``/``.ban``, or text/CSV.
    **options
        ``name``, ``kind``, ``units``, ``z_direction``, ``side``, ``lateral_origin``,
        ``inclination``, ``tape_offset``: see :func:`profiles_db.io.frame.to_profile`.

    Returns
    -------
    Profile
        With ``metadata["transforms"]`` saying what was done to the file's points.

    Raises
    ------
    ProfileError
        A subclass naming the file, the line or point, and the fix.
    """
    from .io.frame import to_profile  # scipy, on first use: listing the registry needs none

    return to_profile(read_raw(path), **options)


def parse_option_value(text: str) -> Any:
    """A spec option's value: a number or fraction (``1/40``) as float, else the text."""
    try:
        return float(Fraction(text))
    except ValueError:
        return text
    except ZeroDivisionError:
        raise ValueError(f"{text!r} divides by zero") from None


def split_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """``"NAME_OR_FILE:key=value,..."`` as the name or file and its options.

    Examples
    --------
    >>> split_spec("60E1:inclination=1/40")
    ('60E1', {'inclination': 0.025})
    >>> split_spec("worn.whl:units=mm,side=positive")
    ('worn.whl', {'units': 'mm', 'side': 'positive'})
    """
    target, sep, option_text = spec.rpartition(":")
    if not sep or "=" not in option_text:  # no options (or a colon that belongs to the path)
        return spec, {}
    options = {}
    for item in filter(None, (part.strip() for part in option_text.split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"option {item!r} in {spec!r} must be key=value")
        options[key.strip()] = parse_option_value(value.strip())
    return target, options


def resolve(spec: str, base: str | Path | None = None, **options: Any) -> Profile:
    """A profile from ``NAME[:key=value,...]`` or ``FILE[:key=value,...]``.

    Parameters
    ----------
    spec : str
        A registry name with generator or reader options after a colon (``60E1:inclination=1/40``),
        or a profile file with reader options (``worn.ban:inclination=1/40,units=mm``).
    base : str or Path, optional
        Folder a relative file path is taken from (a config file's folder); default the
        working directory.
    **options
        Defaults for the options (e.g. from command-line flags); the spec's own win.

    Raises
    ------
    ProfileError
        A missing file, a folder, or a file the reader refuses (naming the option to pass).
    UnknownProfileError
        Neither a file nor a registry name.
    """
    target, spec_options = split_spec(spec)
    options = {**{key: value for key, value in options.items() if value is not None}, **spec_options}
    path = Path(target) if base is None or Path(target).is_absolute() else Path(base) / target
    if path.is_dir():
        raise ProfileFormatError(f"{path}: a folder, not a profile file")
    if path.is_file():
        unknown = sorted(set(options) - set(READER_OPTIONS))
        if unknown:
            raise ValueError(f"{spec!r}: unknown reader option(s) {', '.join(unknown)}; accepted: "
                             f"{', '.join(READER_OPTIONS)}")  # fmt: skip
        return load_file(path, **options)
    if path.suffix.lower() in PROFILE_SUFFIXES or len(Path(target).parts) > 1:  # a path, not a name
        raise ProfileError(f"{path}: no such file (a profile file, or a registry name: 'wheelrail profiles list')")
    try:
        return load(target, **options)
    except TypeError as error:  # wrong generator options: a user error, not a bug
        raise ValueError(str(error)) from None
