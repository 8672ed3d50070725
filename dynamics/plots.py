"""Plots of simulation results and stability analyses (matplotlib), for notebooks and the CLI.

Each ``plot_*`` function draws on the ``Axes`` it is given; :func:`simulation_figure` and
:func:`critical_speed_figure` lay out the CLI's figures. Lengths in mm, angles in mrad,
speeds in m/s, forces in kN on the axes.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = [
    "plot_lateral_displacement",
    "plot_y_over_q",
    "plot_rolling_radius",
    "plot_events",
    "plot_bifurcation",
    "plot_root_locus",
    "simulation_figure",
    "critical_speed_figure",
    "comparison_figures",
    "sweep_figure",
    "quasi_static_figure",
    "creep_curves_figure",
]


def plot_lateral_displacement(ax, result: xr.Dataset) -> None:
    """Lateral displacement of every wheelset against distance."""
    for w in result["wheelset"].values:
        ax.plot(result["distance"], result["lateral_displacement"].sel(wheelset=w) * 1e3, label=f"wheelset {w}")
    ax.set_xlabel("distance [m]")
    ax.set_ylabel("lateral displacement [mm]")
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(alpha=0.3)


def plot_y_over_q(ax, result: xr.Dataset) -> None:
    """Y/Q of every wheel, its 2 m mean and Nadal's limit while the wheel flanges."""
    for w in result["wheelset"].values:
        for side in ("left", "right"):
            line = ax.plot(result["distance"], result["y_over_q_2m"].sel(wheelset=w, side=side),
                           label=f"wheelset {w} {side} (2 m mean)")[0]  # fmt: skip
            limit = result["nadal_limit"].sel(wheelset=w, side=side)
            if np.isfinite(limit).any():
                ax.plot(result["distance"], limit, "--", color=line.get_color(), label=f"Nadal limit {w} {side}")
    ax.set_xlabel("distance [m]")
    ax.set_ylabel("Y/Q [1]")
    ax.legend(loc="upper right", fontsize="x-small", ncol=2)
    ax.grid(alpha=0.3)


#: Line colour of each kind of event in the plots.
_EVENT_COLOURS = {"wheel_unloading": "tab:purple", "flange_climb": "tab:red", "left_table": "k", "diverged": "k"}


def plot_events(ax, result: xr.Dataset) -> None:
    """A dotted vertical line where each event of a run occurred, one legend entry per kind."""
    if "events_kind" not in result:
        return
    labelled = set()
    for kind, distance in zip(result["events_kind"].values, result["events_distance"].values, strict=True):
        label = None if kind in labelled else kind.replace("_", " ")
        labelled.add(kind)
        ax.axvline(distance, color=_EVENT_COLOURS.get(str(kind), "k"), linestyle=":", linewidth=1.2, label=label)


def plot_rolling_radius(ax, result: xr.Dataset, wheelset: int = 0) -> None:
    """Rolling radius of each wheel's most loaded contact (flange contact shows as excursions, no load as a gap)."""
    loads = result["normal_force"].sel(wheelset=wheelset)
    main = loads.argmax("candidate")
    radius = result["rolling_radius"].sel(wheelset=wheelset).isel(candidate=main)
    for side in ("left", "right"):
        ax.plot(result["distance"], radius.sel(side=side) * 1e3, label=f"{side} wheel")
    ax.set_xlabel("distance [m]")
    ax.set_ylabel(f"rolling radius, wheelset {wheelset} [mm]")
    ax.legend(loc="upper right", fontsize="small")
    ax.grid(alpha=0.3)


def plot_bifurcation(ax, result: xr.Dataset) -> None:
    """Limit-cycle amplitude against speed for each ramp rate, the threshold and the critical speed."""
    for rate in result["ramp"].values:
        ramp = result.sel(ramp=rate)
        ax.plot(ramp["speed"], ramp["amplitude"] * 1e3, ".", markersize=3, label=f"ramp {rate:g} m/s2")
    ax.axhline(result.attrs["threshold"] * 1e3, color="grey", linestyle=":", label="amplitude threshold")
    critical = result.attrs["nonlinear_critical_speed"]
    if np.isfinite(critical):
        ax.axvline(critical, color="k", linestyle="--", label=f"nonlinear critical {critical:.1f} m/s")
    linear = result.attrs.get("linear_critical_speed", np.nan)
    if np.isfinite(linear):
        ax.axvline(linear, color="tab:red", linestyle="--", label=f"linear critical {linear:.1f} m/s")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("limit-cycle amplitude, leading wheelset [mm]")
    ax.legend(loc="upper left", fontsize="small")
    ax.grid(alpha=0.3)


def plot_root_locus(ax, stability: xr.Dataset, modes: int = 6) -> None:
    """Eigenvalues of the least damped ``modes`` in the complex plane, coloured by speed."""
    speeds = stability["speed"].values
    real = stability["eigenvalue_real"].values[:, :modes]
    imag = stability["eigenvalue_imag"].values[:, :modes]
    points = ax.scatter(real.ravel(), imag.ravel() / (2 * np.pi), c=np.repeat(speeds, real.shape[1]), s=8,
                        cmap="viridis")  # fmt: skip
    ax.axvline(0.0, color="k", linewidth=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part / 2 pi [Hz]")
    ax.figure.colorbar(points, ax=ax, label="speed [m/s]")
    ax.grid(alpha=0.3)


def simulation_figure(result: xr.Dataset):
    """A figure of a run: lateral displacements, Y/Q with Nadal's limit and the events, rolling radii."""
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    plot_lateral_displacement(axes[0], result)
    plot_events(axes[1], result)
    plot_y_over_q(axes[1], result)
    plot_rolling_radius(axes[2], result)
    for ax in axes[:-1]:
        ax.set_xlabel("")
    figure.suptitle(f"{result.attrs['vehicle']} {result.attrs['model']}, {result.attrs['creep_law']} creep, "
                    f"mu = {result.attrs['friction']:g}; {_events_summary(result)}")  # fmt: skip
    figure.tight_layout()
    return figure


def _events_summary(result: xr.Dataset) -> str:
    """The title's account of the events: "events: 2 wheel unloading; ended by left table" or "events: none"."""
    kinds = [str(kind) for kind in result["events_kind"].values] if "events_kind" in result else []
    counts = {kind: kinds.count(kind) for kind in dict.fromkeys(kinds)}
    summary = ", ".join(f"{n} {kind.replace('_', ' ')}" for kind, n in counts.items()) or "none"
    ended = result.attrs["event"]
    return f"events: {summary}" + (f"; ended by {ended.replace('_', ' ')}" if ended != "none" else "")


def critical_speed_figure(result: xr.Dataset, stability: xr.Dataset | None = None):
    """The bifurcation diagram (and the root locus, given the linear analysis)."""
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2 if stability is not None else 1, figsize=(12 if stability is not None else 7, 5))
    axes = np.atleast_1d(axes)
    plot_bifurcation(axes[0], result)
    if stability is not None:
        plot_root_locus(axes[1], stability)
        axes[1].set_title(f"linear critical speed {stability.attrs['linear_critical_speed']:.1f} m/s")
    axes[0].set_title(f"{result.attrs['vehicle']} {result.attrs['model']}: bifurcation diagram")
    figure.tight_layout()
    return figure


def _main_radius(result: xr.Dataset, wheelset: int) -> xr.DataArray:
    """Rolling radius of each wheel's most loaded contact."""
    loads = result["normal_force"].sel(wheelset=wheelset)
    return result["rolling_radius"].sel(wheelset=wheelset).isel(candidate=loads.argmax("candidate"))


def _shade_curves(ax, spans) -> None:
    for label, start, end in spans:
        if not label.startswith("ST"):
            ax.axvspan(start, end, color="0.92", zorder=0)


def comparison_figures(results: dict, spans) -> dict:
    """Figures of a bogie comparison (:func:`dynamics.analyses.compare.compare_bogies`), by name.

    ``"rolling_radius"``: per bogie and direction, the front and the rear wheelset's wheel
    radii against time (flange contact shows as excursions; the seed paper's figures 9-10).
    ``"lateral"``: the leading wheelset's lateral displacement in the track's frame against
    track distance, go and back overlaid (running back, the vehicle's left is the track's
    right). ``"power"``: the bogie's contact dissipated power against time (the
    paper's figure 11). Curves are shaded on the distance axes.
    """
    import matplotlib.pyplot as plt

    keys = list(results)
    bogies = sorted({key[0] for key in keys}, key=[key[0] for key in keys].index)
    directions = sorted({key[1] for key in keys}, key=[key[1] for key in keys].index)
    size = (6.5 * len(directions), 4.6 * len(bogies))
    radius, axes = plt.subplots(2 * len(bogies), len(directions), figsize=size, sharex="col", sharey=True,
                                squeeze=False)  # fmt: skip
    for key, result in results.items():
        column = directions.index(key[1])
        for half, (wheelset, name) in enumerate(((0, "front"), (1, "rear"))):
            ax = axes[2 * bogies.index(key[0]) + half, column]
            values = _main_radius(result, wheelset) * 1e3
            for side, colour in (("left", "tab:red"), ("right", "tab:green")):
                ax.plot(result["time"], values.sel(side=side), color=colour, linewidth=0.8, label=f"{side} wheel")
            ax.set_title(f"{key[0]} {key[1]}: {name} wheels", fontsize="medium")
            ax.set_ylabel("radius [mm]")
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper left", fontsize="small")
    radius.tight_layout()

    lateral, axes = plt.subplots(len(bogies), 1, figsize=(10, 2.6 * len(bogies)), sharex=True, squeeze=False)
    for ax, bogie in zip(axes[:, 0], bogies, strict=True):
        _shade_curves(ax, spans)
        for key in keys:
            if key[0] == bogie:
                result = results[key]
                to_track = 1.0 if key[1] == "go" else -1.0
                ax.plot(result["track_distance"], to_track * result["lateral_displacement"].sel(wheelset=0) * 1e3,
                        linewidth=0.8, label=key[1])  # fmt: skip
        ax.set_ylabel(f"{bogie}: leading y [mm]")
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("track distance [m] (curves shaded); y in the track's frame, + to its left")
    lateral.tight_layout()

    power, axes = plt.subplots(len(bogies), 1, figsize=(10, 2.6 * len(bogies)), sharex=True, sharey=True,
                               squeeze=False)  # fmt: skip
    for ax, bogie in zip(axes[:, 0], bogies, strict=True):
        for key in keys:
            if key[0] == bogie:
                result = results[key]
                ax.plot(result["time"], result["dissipated_power"].sum(("wheelset", "side")) / 1e3, linewidth=0.8,
                        label=key[1])  # fmt: skip
        ax.set_ylabel(f"{bogie}: power [kW]")
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    power.suptitle("contact dissipated power per bogie (all wheels)")
    power.tight_layout()
    return {"rolling_radius": radius, "lateral": lateral, "power": power}


def sweep_figure(sweep: xr.Dataset):
    """The articulated bogie's straight-track behaviour against the swept linkage parameter."""
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    value = sweep["value"]
    axes[0].plot(value, sweep["least_damping"], "o-")
    axes[0].axhline(0.0, color="k", linewidth=0.8)
    axes[0].set_ylabel("least damping, linearised [1/s] (> 0 grows)")
    axes[1].plot(value, sweep["flange_contacts_per_km"], "o-", label="flange contacts per km")
    axes[1].set_ylabel("flange contacts per km, straight track")
    twin = axes[1].twinx()
    twin.plot(value, sweep["flange_time_fraction"] * 100, "s--", color="tab:red", label="time flanging")
    twin.set_ylabel("time flanging [%]", color="tab:red")
    for ax in axes:
        ax.set_xlabel(sweep.attrs["parameter"])
        ax.grid(alpha=0.3)
    figure.suptitle(f"articulated bogie at {sweep.attrs['speed']:g} m/s: straight-track behaviour")
    figure.tight_layout()
    return figure


def quasi_static_figure(result: xr.Dataset):
    """A figure of :func:`dynamics.quasi_static`: each contact's normal force, and Y/Q with Nadal's limit.

    Against the wheelset's lateral displacement: the upper panel shows how each wheel's load
    passes between its contacts (tread, flange root, flange), the lower one each wheel's Y/Q
    and, while it flanges, Nadal's limit.
    """
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    y = result["y"] * 1e3
    for side, style in (("left", "-"), ("right", "--")):
        one = result.sel(side=side)
        for k in result["candidate"].values:
            normal = one["normal_force"].sel(candidate=k)
            if float(normal.max()) > 0.0:
                axes[0].plot(y, normal / 1e3, style, label=f"{side}, candidate {k}")
        line = axes[1].plot(y, one["y_over_q"], style, label=f"Y/Q {side}")
        axes[1].plot(y, one["nadal_limit"], ":", color=line[0].get_color(), label=f"Nadal's limit {side}")
    axes[0].set_ylabel("normal force [kN]")
    axes[1].set_ylabel("Y/Q [1]")
    axes[1].set_xlabel("lateral displacement of the wheelset [mm]")
    for ax in axes:
        ax.legend(loc="upper left", fontsize="small")
        ax.grid(alpha=0.3)
    attrs = result.attrs
    figure.suptitle(f"{attrs['vehicle']}, {attrs['table']}: yaw {attrs['yaw_angle'] * 1e3:g} mrad, "
                    f"{attrs['speed']:g} m/s, {attrs['creep_law']} creep, mu = {attrs['friction']:g}")  # fmt: skip
    figure.tight_layout()
    return figure


def creep_curves_figure(curves: xr.Dataset):
    """A figure of :func:`dynamics.creep_curves`: each law's force against each creepage.

    Forces over mu N (with the sign that makes them positive: they oppose the creepages)
    against the creepage in saturation creepages, one panel per direction: longitudinal
    force against longitudinal creepage, lateral against lateral, lateral against spin.
    """
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 3, figsize=(13, 4.5), sharey=True)
    mu_n = curves.attrs["friction"] * curves.attrs["normal_load"]
    titles = {"longitudinal": ("longitudinal force", "xi_x"), "lateral": ("lateral force", "xi_y"),
              "spin": ("lateral force from spin", "spin")}  # fmt: skip
    from .analyses.creep_curves import DIRECTIONS

    for ax, (direction, name) in zip(axes, DIRECTIONS.items(), strict=True):
        for law in curves["law"].values:
            ax.plot(curves["saturation"], -curves[name].sel(law=law, direction=direction) / mu_n, label=law)
        title, symbol = titles[direction]
        ax.set_title(title)
        ax.set_xlabel(f"{symbol} / its saturation creepage [1]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("-F / (mu N) [1]")
    axes[0].set_ylim(0.0, 1.3)
    axes[0].legend(loc="lower right", fontsize="small")
    attrs = curves.attrs
    figure.suptitle(f"{attrs['table']}: N = {attrs['normal_load'] / 1e3:.1f} kN, mu = {attrs['friction']:g}, "
                    f"a = {attrs['semi_axis_a'] * 1e3:.2f} mm, b = {attrs['semi_axis_b'] * 1e3:.2f} mm")  # fmt: skip
    figure.tight_layout()
    return figure
