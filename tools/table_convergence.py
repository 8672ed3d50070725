"""How the table's y spacing changes the contact forces and a bogie's small-amplitude motion.

Builds S1002 / 60E1 1:40 tables at several y spacings (default psi grid) and, for each and
for the contact searched online at every call with the pose's slopes (the same model without
a table: the reference), computes:

- the quasi-static lateral contact force on the Manchester wheelset at 50 m/s (Polach, mu
  0.3) over |y| <= 0.5 mm at yaw 0 and 1 mrad: the mean deviation from the online force.
  In this band the tread's shallow second gap minimum takes or gives up its load, from
  zero, with its sharing weight (``contact_tables._kernels.search.sharing_weights``); a
  table interpolates the weight with the other fields, and fades the branch in from where
  it begins inside its y-cell (``branch_end_y``; ``dynamics._kernels.contact.interp.lookup``,
  ``out_valid``);
- the same force across the flange jump (6.0 to 6.6 mm, yaw 0): the online force steps
  there, where the touching flange-root minimum vanishes (a nearly conformal region,
  docs/simulation.md); a table carries the vanishing branch on, faded out towards the next
  node, so its force reaches the online one only there. Reported: the online step and
  where each table comes within 5 % of that step of the online force;
- the Manchester bogie on straight track at 50 m/s from a 3 mm offset for ``--duration`` s
  (RK23, as the critical-speed ramps): the largest lateral displacement of the leading
  wheelset over the last 2 s (0: the motion decays; a few tenths of a mm: a small limit
  cycle), and the right-hand side's evaluations per simulated second;
- the bogie's nonlinear critical speed from one speed ramp, 70 to 35 m/s at ``--ramp`` m/s2
  (``dynamics.critical_speed``, 0.5 mm threshold).

The online runs take most of the time (about 10 min in all on this project's 2-core machine).

Usage: ``python tools/table_convergence.py [--spacings 0.2,0.1,0.05] [--duration 10]
[--ramp 1.0] [--json FILE] [--plot FILE.png]``
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

import contact_tables as ct  # noqa: E402
import dynamics  # noqa: E402
from dynamics.simulation.run import lateral_contact_force  # noqa: E402

SPEED = 50.0  # [m s-1]
SWEEP_Y = np.arange(-0.5e-3, 0.5e-3 + 1e-9, 2e-6)  # [m]
SWEEP_YAWS = (0.0, 1e-3)  # [rad]
FLANGE_Y = np.arange(6.0e-3, 6.6e-3 + 1e-9, 1e-6)  # across the flange jump at 6.26 mm (yaw 0) [m]


def bogie_motion(bogie: dynamics.Vehicle, duration: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Time [s], leading wheelset's lateral displacement [m] and evaluations per simulated second."""
    result = dynamics.simulate(bogie, speed=SPEED, duration=duration, initial={"lateral_displacement": 3e-3},
                               integrator="rk23", progress=False)  # fmt: skip
    return result["time"].values, result["lateral_displacement"].values[:, 0], result.attrs["evaluations"] / duration


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spacings", default="0.2,0.1,0.05", help="y spacings of the tables [mm], comma-separated")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds of each bogie run")
    parser.add_argument("--ramp", type=float, default=1.0, help="deceleration of the critical-speed ramp [m s-2]")
    parser.add_argument("--json", help="write the figures to this JSON file")
    parser.add_argument("--plot", help="write the force sweeps and the bogie's motion to this PNG")
    args = parser.parse_args()
    spacings = [float(text) * 1e-3 for text in args.spacings.split(",")]

    assembly = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
    cases = {}
    for spacing in spacings:
        count = int(round(2 * 12e-3 / spacing)) + 1
        y = np.round(np.linspace(-12e-3, 12e-3, count), 12)
        table = dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, progress=False))
        cases[f"table {spacing * 1e3:g} mm"] = (
            dynamics.presets.wheelset("manchester-1", table),
            dynamics.presets.bogie("manchester-1", table),
        )
    first_wheelset, first_bogie = next(iter(cases.values()))
    cases["online search"] = (
        dataclasses.replace(first_wheelset, online=assembly, online_pose_slopes=True),
        dataclasses.replace(first_bogie, online=assembly, online_pose_slopes=True),
    )

    forces, flange, motions, criticals = {}, {}, {}, {}
    for name, (wheelset, bogie) in cases.items():
        forces[name] = [lateral_contact_force(wheelset, SWEEP_Y, yaw, SPEED) for yaw in SWEEP_YAWS]
        flange[name] = lateral_contact_force(wheelset, FLANGE_Y, 0.0, SPEED)
        motions[name] = bogie_motion(bogie, args.duration)
        ramp = dynamics.critical_speed(bogie, start_speed=70.0, end_speed=35.0, deceleration=args.ramp,
                                       check_ramp=False, progress=False)  # fmt: skip
        criticals[name] = float(ramp.attrs["nonlinear_critical_speed"])
    online_flange = flange["online search"]
    step = int(np.argmax(np.abs(np.diff(online_flange))))
    figures = {
        "online_flange_step_at_m": float(FLANGE_Y[step]),
        "online_flange_step_N": float(online_flange[step + 1] - online_flange[step]),
    }
    for name, (time, lateral, evaluations) in motions.items():
        key = name.replace(" ", "_").replace(".", "p")
        if name != "online search":
            # The mean, not the largest: near a step of the online force the largest is about the step's height.
            pairs = zip(forces[name], forces["online search"], strict=True)
            figures[f"{key}_force_deviation_mean_N"] = float(np.concatenate([np.abs(f - r) for f, r in pairs]).mean())
            off = np.abs(flange[name] - online_flange)[step + 1 :] > 0.05 * abs(figures["online_flange_step_N"])
            apart = np.flatnonzero(off)
            reached = step + 2 + apart[-1] if apart.size else step + 1  # the first sample past the last one off
            figures[f"{key}_flange_force_reaches_online_at_m"] = float(FLANGE_Y[min(reached, FLANGE_Y.size - 1)])
        figures[f"{key}_bogie_last_2s_max_y_m"] = float(np.abs(lateral[time >= time[-1] - 2.0]).max())
        figures[f"{key}_bogie_evaluations_per_s"] = float(evaluations)
        figures[f"{key}_nonlinear_critical_speed_m_s"] = criticals[name]
    report(figures, args.json, width=44)
    if args.plot:
        _plot(forces, flange, motions, args.plot)
    return 0


def _plot(forces: dict, flange: dict, motions: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 4, figsize=(20, 4.2))
    for name, sweeps in forces.items():
        online = name == "online search"
        style = {"color": "k", "ls": "--", "lw": 2.2} if online else {"lw": 1.2}
        for axis, yaw, force in zip(axes[:2], SWEEP_YAWS, sweeps, strict=True):
            axis.plot(SWEEP_Y * 1e3, force / 1e3, label=name, **style)
            axis.set_title(f"lateral contact force, yaw {yaw * 1e3:g} mrad")
            axis.set_xlabel("wheelset lateral displacement y [mm]")
            axis.set_ylabel("force on the wheelset [kN]")
        axes[2].plot(FLANGE_Y * 1e3, flange[name] / 1e3, label=name, **style)
        time, lateral, _ = motions[name]
        axes[3].semilogy(time, np.maximum(np.abs(lateral), 1e-9) * 1e3, label=name, **style)
    axes[2].set_title("across the flange jump, yaw 0")
    axes[2].set_xlabel("wheelset lateral displacement y [mm]")
    axes[2].set_ylabel("force on the wheelset [kN]")
    axes[3].set_title(f"bogie at {SPEED:g} m/s: leading wheelset")
    axes[3].set_xlabel("time [s]")
    axes[3].set_ylabel("|y| [mm]")
    axes[0].legend(fontsize=8)
    figure.suptitle("S1002 / 60E1 1:40, Manchester vehicle 1, Polach, mu 0.3: tables at several y spacings")
    figure.tight_layout()
    figure.savefig(path, dpi=90)


if __name__ == "__main__":
    sys.exit(main())
