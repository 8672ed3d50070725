"""``wheelrail profiles ...``: list, show, check, convert and plot profiles.

Mounted by :mod:`dynamics.cli`, the one ``wheelrail`` command. A profile argument is a
file path or a registry name with optional generator or reader options after a colon,
e.g. ``60E1:inclination=1/40``, ``EN13715:h=30,e=31`` or ``worn.ban:inclination=1/40,units=mm``
(:func:`profiles_db.resolve`); the reader flags (``--units`` ...) apply to every profile of
the command, and a spec's own options win.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ProfileError, UnknownProfileError

if TYPE_CHECKING:  # the commands import what they use when they run: the CLI starts without scipy
    from . import parameters
    from .profile import Profile

__all__ = ["register"]

#: The reader options the commands take as flags (the others only in a spec, ``FILE:tape_offset=0.07``).
_READER_FLAGS = ("kind", "units", "z_direction", "side", "lateral_origin", "inclination")


def _fraction(text: str) -> float:
    """An ``--inclination`` value: a number or a fraction like 1/40."""
    from .registry import parse_option_value

    value = parse_option_value(text)
    if isinstance(value, str):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number or a fraction like 1/40")
    return value


def _add_reader_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("reader options (when the file alone does not tell)")
    group.add_argument("--kind", choices=("wheel", "rail"))
    group.add_argument("--units", choices=("mm", "m"), help="length unit of the file's numbers")
    group.add_argument("--z-direction", dest="z_direction", choices=("up", "down"))
    group.add_argument(
        "--side",
        choices=("negative", "positive"),
        help="where the flange (wheel) or gauge face (rail) lies in the file",
    )
    group.add_argument("--lateral-origin", dest="lateral_origin", choices=("auto", "tape-circle", "back-face"))
    group.add_argument("--inclination", type=_fraction, help="rail already inclined by this tangent, e.g. 1/40")


def _reader_options(args: argparse.Namespace) -> dict[str, Any]:
    return {key: getattr(args, key, None) for key in _READER_FLAGS}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``profiles`` command group to a ``wheelrail`` argument parser."""
    parser = subparsers.add_parser("profiles", help="list, show, check, convert and plot profiles")
    parser.set_defaults(runner=run)
    commands = parser.add_subparsers(dest="profiles_command", required=True, metavar="COMMAND")

    listing = commands.add_parser("list", help="registry names")
    listing.add_argument("--kind", choices=("wheel", "rail"))
    listing.set_defaults(handler=_list)

    show = commands.add_parser("show", help="points, frame, transforms and wear parameters of a profile")
    show.add_argument("profile", help="file path or registry NAME[:key=value,...]")
    _add_reader_options(show)
    show.set_defaults(handler=_show)

    check = commands.add_parser("check", help="read and curate a file; exit 1 with the reason if it is refused")
    check.add_argument("files", nargs="+", help="profile files, with reader options after a colon if need be")
    _add_reader_options(check)
    check.set_defaults(handler=_check)

    convert = commands.add_parser("convert", help="convert a profile to CSV (.csv) or SIMPACK (.prr/.prw), in mm")
    convert.add_argument("source", help="file path or registry NAME[:key=value,...]")
    convert.add_argument("output", type=Path)
    _add_reader_options(convert)
    convert.set_defaults(handler=_convert)

    plot = commands.add_parser("plot", help="overlay profiles in mm and save a PNG")
    plot.add_argument("profiles", nargs="+", help="file paths or registry NAME[:key=value,...]")
    plot.add_argument("-o", "--output", type=Path, required=True, help="PNG file to write")
    _add_reader_options(plot)
    plot.set_defaults(handler=_plot)


def _list(args: argparse.Namespace) -> int:
    from .registry import describe, list_profiles

    names = list_profiles(args.kind)
    width = max(len(name) for name in names)
    for name in names:
        entry = describe(name)
        print(f"{name:<{width}}  {entry.kind:<5}  {entry.description}")
    return 0


def _summary(profile: Profile) -> list[str]:
    lines = [
        f"name        {profile.name}",
        f"kind        {profile.kind}",
        f"points      {len(profile)}, s from {profile.s.min() * 1e3:.3f} to {profile.s.max() * 1e3:.3f} mm, "
        f"z from {profile.z.min() * 1e3:.3f} to {profile.z.max() * 1e3:.3f} mm",
        f"sha256      {profile.sha256}",
    ]
    if profile.kind == "rail":
        state = "upright" if profile.inclination is None else f"already inclined, tan = {profile.inclination:.6g}"
        lines.append(f"inclination {state}")
    source = profile.metadata.get("source")
    if source:
        lines.append(f"source      {source}")
    lines += [f"transform   {step}" for step in profile.transforms]
    return lines


def _measures(profile: Profile) -> list[str]:
    from . import parameters

    lines = []
    try:
        if profile.kind == "wheel":
            p = parameters.wheel_parameters(profile)
            lines.append(
                f"flange      Sh = {p.flange_height * 1e3:.2f} mm, Sd = {p.flange_thickness * 1e3:.2f} mm, "
                f"qR = {p.flange_slope * 1e3:.2f} mm, flange angle = {np.rad2deg(p.flange_angle):.1f} deg"
            )
            lines += _header_comparison(profile, p)
        else:
            top = parameters.head_top(profile)
            lines.append(f"head top    s = {top[0] * 1e3:.3f} mm, z = {top[1] * 1e3:.3f} mm")
            lines.append(f"gauge point s = {parameters.gauge_point(profile) * 1e3:.3f} mm (14 mm below the top)")
            lines.append(f"head width  {parameters.head_width_at(profile, 0.014) * 1e3:.3f} mm at 14 mm below the top")
    except ProfileError as error:
        lines.append(f"measures    not available: {error}")
    return lines


def _header_comparison(profile: Profile, measured: parameters.WheelParameters) -> list[str]:
    header = profile.metadata.get("header", {})
    values = {"Sd": measured.flange_thickness, "Sh": measured.flange_height, "qR": measured.flange_slope}
    if not all(isinstance(header.get(key), float) for key in values):
        return []
    differences = {key: values[key] * 1e3 - header[key] for key in values}
    text = ", ".join(f"{key} {header[key]:.2f} ({differences[key]:+.2f})" for key in values)
    lines = [f"file header {text} mm (measured - header)"]
    if max(abs(d) for d in differences.values()) > 0.1:
        lines.append("warning     the file's Sd/Sh/qR differ from the profile by more than 0.1 mm")
    return lines


def _show(args: argparse.Namespace) -> int:
    from .registry import resolve

    profile = resolve(args.profile, **_reader_options(args))
    print("\n".join(_summary(profile) + _measures(profile)))
    return 0


def _check(args: argparse.Namespace) -> int:
    from .registry import resolve

    failures = 0
    for path in args.files:
        try:
            profile = resolve(path, **_reader_options(args))
        except (ProfileError, UnknownProfileError) as error:
            failures += 1
            print(f"REFUSED {path}: {error}")
            continue
        print(f"OK      {path}")
        notes = [f"note        {v}" for k, v in profile.metadata.get("header", {}).items() if k.startswith("note.")]
        print("\n".join("        " + line for line in _summary(profile)[1:] + _measures(profile) + notes))
    return 1 if failures else 0


def _convert(args: argparse.Namespace) -> int:
    from .io import check_output, write_profile
    from .registry import resolve

    check_output(args.output, "OUTPUT")
    profile = resolve(args.source, **_reader_options(args))
    write_profile(profile, args.output)
    print(f"wrote {args.output} ({profile.kind} {profile.name!r}, {len(profile)} points, mm)")
    return 0


def _plot(args: argparse.Namespace) -> int:
    import matplotlib

    from .io import atomic_output, check_output
    from .registry import resolve

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    check_output(args.output)
    figure, axes = plt.subplots(figsize=(9, 4.8), layout="constrained")
    for spec in args.profiles:
        profile = resolve(spec, **_reader_options(args))
        if profile.kind == "wheel":  # surface height of a wheel resting on its tape circle
            axes.plot(profile.s * 1e3, -profile.z * 1e3, label=f"{profile.name} (wheel, -radius increase)")
        else:
            axes.plot(profile.s * 1e3, profile.z * 1e3, label=f"{profile.name} (rail)")
    axes.set_xlabel("lateral position s [mm]  (flange / gauge side negative)")
    axes.set_ylabel("height z [mm]")
    axes.set_aspect("equal", adjustable="datalim")
    axes.grid(True, alpha=0.4)
    axes.legend(loc="best", fontsize="small")
    axes.set_title("Profiles in the profile frame (docs/conventions.md)")
    with atomic_output(args.output) as temporary:
        figure.savefig(temporary, dpi=130, format="png")
    plt.close(figure)
    print(f"wrote {args.output}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Run a parsed ``profiles`` command; report profile errors as messages, exit code 2."""
    try:
        return args.handler(args)
    except (ProfileError, UnknownProfileError, ValueError) as error:
        print(f"wheelrail profiles: error: {error}", file=sys.stderr)
        return 2
