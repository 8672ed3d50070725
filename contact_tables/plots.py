"""Plots and listings of a contact table (matplotlib), for notebooks and the CLI.

Every function takes a contact table (an ``xarray.Dataset``, docs/contact_tables.md) and draws on the
matplotlib ``Axes`` it is given; lengths are shown in mm, angles in rad.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .assembly import SIDES
from .schema import touching

__all__ = [
    "jump_list",
    "touching",
    "plot_contact_points",
    "plot_delta_r",
    "plot_contact_angle",
    "plot_semi_axes",
    "plot_contact_positions",
    "table_figure",
    "conicity_histogram",
]


def jump_list(table: xr.Dataset, psi: float | None = None) -> list[dict[str, float | str]]:
    """The contact jumps, one dict each (SI units), optionally at one yaw angle [rad]."""
    rows = []
    for k_psi, value in enumerate(table["psi"].values):
        if psi is not None and abs(value - psi) > 1e-12:
            continue
        for side in SIDES:
            jumps = table["jump_y"].sel(side=side).values[k_psi]
            for k in np.flatnonzero(np.isfinite(jumps)):
                row: dict[str, float | str] = {"side": side, "psi": float(value)}
                for name in ("jump_y", "jump_s_wheel_before", "jump_s_wheel_after", "jump_s_rail_before",
                             "jump_s_rail_after", "jump_contact_angle_before", "jump_contact_angle_after"):  # fmt: skip
                    row[name] = float(table[name].sel(side=side).values[k_psi, k])
                rows.append(row)
    return rows


def _column(table: xr.Dataset, psi: float) -> xr.Dataset:
    return table.sel(psi=psi, method="nearest")


def _mark_jumps(ax, table: xr.Dataset, psi: float) -> None:
    for row in jump_list(table, float(_column(table, psi)["psi"])):
        colour = "tab:blue" if row["side"] == "left" else "tab:red"
        ax.axvline(row["jump_y"] * 1e3, color=colour, linestyle=":", linewidth=1)


def plot_contact_points(ax, table: xr.Dataset, wheel, rail, side: str = "left", psi: float = 0.0):
    """Wheel and rail profiles (mm) with the touching contact points coloured by y.

    ``wheel`` and ``rail`` are the side's :class:`profiles_db.Profile` objects; the wheel is
    drawn as the surface height of a wheel resting on its tape circle (``-z``), the rail as
    its profile, both in their own profile frames, so a contact shows as a pair of points.
    """
    column = _column(table, psi).sel(side=side)
    y = column["y"].values * 1e3
    s_wheel = touching(_column(table, psi), "s_wheel").sel(side=side).values
    s_rail = touching(_column(table, psi), "s_rail").sel(side=side).values
    ax.plot(wheel.s * 1e3, -wheel.z * 1e3 + 15.0, color="0.3", linewidth=1, label=f"{wheel.name} (wheel, raised 15 mm)")
    ax.plot(rail.s * 1e3, rail.z * 1e3, color="0.6", linewidth=1, label=f"{rail.name} (rail)")
    wheel_height = -np.interp(s_wheel, wheel.s, wheel.z) * 1e3 + 15.0
    order = np.argsort(rail.s)
    rail_height = np.interp(s_rail, rail.s[order], rail.z[order]) * 1e3
    points = ax.scatter(s_wheel * 1e3, wheel_height, c=y, cmap="viridis", s=10, zorder=3)
    ax.scatter(s_rail * 1e3, rail_height, c=y, cmap="viridis", s=10, zorder=3, marker="s")
    ax.set_xlabel("lateral position s [mm]")
    ax.set_ylabel("height [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="lower right", fontsize="small")
    ax.set_title(f"Contact points, {side} side, psi = {float(column['psi']) * 1e3:g} mrad")
    return points


def plot_delta_r(ax, table: xr.Dataset, psi: float = 0.0) -> None:
    """Rolling-radius difference against y, the jumps marked."""
    column = _column(table, psi)
    ax.plot(column["y"] * 1e3, column["delta_r"] * 1e3, color="k")
    _mark_jumps(ax, table, psi)
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel("delta r = r_left - r_right [mm]")
    ax.grid(True, alpha=0.4)


def plot_contact_angle(ax, table: xr.Dataset, psi: float = 0.0) -> None:
    """Contact angle of the touching point of each side against y, the jumps marked."""
    angle = touching(_column(table, psi), "contact_angle")
    for side, colour in zip(SIDES, ("tab:blue", "tab:red"), strict=True):
        ax.plot(angle["y"] * 1e3, angle.sel(side=side), color=colour, label=side)
    _mark_jumps(ax, table, psi)
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel("contact angle [rad]")
    ax.legend()
    ax.grid(True, alpha=0.4)


def plot_semi_axes(ax, table: xr.Dataset, side: str = "left", psi: float = 0.0) -> None:
    """Hertz semi-axes a (rolling) and b (lateral) of the touching point at the reference load."""
    column = _column(table, psi)
    for name, style in (("semi_axis_a", "-"), ("semi_axis_b", "--")):
        values = touching(column, name).sel(side=side)
        ax.plot(values["y"] * 1e3, values * 1e3, style, color="k", label=name.replace("semi_axis_", ""))
    _mark_jumps(ax, table, psi)
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel(f"semi-axis [mm], {side} wheel")
    ax.legend()
    ax.grid(True, alpha=0.4)


def plot_contact_positions(ax, table: xr.Dataset, psi: float = 0.0) -> None:
    """Where the touching point lies on each wheel (solid) and rail (dotted) against y, the jumps marked."""
    column = _column(table, psi)
    for side, colour in zip(SIDES, ("tab:blue", "tab:red"), strict=True):
        for name, style in (("s_wheel", "-"), ("s_rail", ":")):
            values = touching(column, name).sel(side=side)
            ax.plot(values["y"] * 1e3, values * 1e3, style, color=colour, label=f"{side} {name.replace('s_', '')}")
    _mark_jumps(ax, table, psi)
    ax.set_xlabel("lateral displacement y [mm]")
    ax.set_ylabel("contact position s [mm]")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.4)


def table_figure(table: xr.Dataset, psi: float = 0.0):
    """A wheelset table at one yaw angle [rad] in four panels: delta r, contact angles, positions, semi-axes.

    Returns the matplotlib ``Figure``; the jumps are dotted lines (left wheel blue, right red).
    """
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    plot_delta_r(axes[0, 0], table, psi)
    plot_contact_angle(axes[0, 1], table, psi)
    plot_contact_positions(axes[1, 0], table, psi)
    plot_semi_axes(axes[1, 1], table, "left", psi)
    for ax in axes[0]:
        ax.set_xlabel("")
    shown = float(_column(table, psi)["psi"]) * 1e3
    figure.suptitle(f"{table.attrs.get('title', 'contact table')}, psi = {shown:g} mrad")
    figure.tight_layout()
    return figure


def conicity_histogram(summary: xr.Dataset, path, limit: float | None = None) -> None:
    """Histogram of a fleet's equivalent conicity at 2, 3 and 4 mm (``contact_tables.fleet``), saved to ``path``."""
    import matplotlib.pyplot as plt

    from profiles_db.io import atomic_output

    figure, ax = plt.subplots(figsize=(8, 4))
    for millimetres in (2, 3, 4):
        values = summary[f"equivalent_conicity_{millimetres}mm"].values
        ax.hist(values[np.isfinite(values)], bins=40, histtype="step", linewidth=1.2, label=f"{millimetres} mm")
    if limit is not None:
        ax.axvline(limit, color="k", linestyle="--", label=f"limit {limit:g}")
    ax.set_xlabel("equivalent conicity (EN 15302) [1]")
    ax.set_ylabel("tables")
    ax.set_title(f"{summary.sizes['table']} tables")
    ax.legend()
    ax.grid(alpha=0.3)
    figure.tight_layout()
    with atomic_output(path) as temporary:
        figure.savefig(temporary, dpi=120, format="png")
    plt.close(figure)
