"""Run the project's validation checks and benchmarks and write their figures as docs/validation.md.

Every figure in the report is measured by this script in the run that writes it:

1. contact tables against references: Hertz and Kalker coefficients against the tables of
   reference/kalker-hertz.md (the values of tests/contact_tables/test_hertz_kalker.py), the
   equivalent conicity against closed forms, the S1002 / 60E1 1:40 jumps against the
   Manchester benchmark's window, and the table lookup against a direct contact search of
   the same poses (``tools/table_accuracy.py``'s comparison);
2. creep laws: the creep curves at the centred S1002 / 60E1 contact, each saturating law's
   lateral force and spin moment against Kalker's exact theory (the oracle of
   tests/dynamics/test_rolling_contact_oracle.py) over that test's grid, and the exact solver
   ``contact_tables.rolling``: Kalker's coefficients against its grid, every law against it
   over random cases (``tools/creep_law_accuracy.py``);
3. dynamics: the linear critical speed and hunting frequency against the textbook linear model
   of tests/dynamics/test_linear_reference.py, the linear critical speed against the table's y
   spacing and the linearisation step, the free wheelset's kinematic wavelength against the
   pure-rolling formula, the integrators' evaluations and errors against RK4 at 0.25 ms, and
   the examples' headline results (``make demo``'s runs);
4. benchmarks: the ``tools/bench_*.py`` scripts run as subprocesses with small repeat counts
   (``--json``), their medians.

The header gives the date, the machine, the versions and the git commit. ``--quick`` (about 4
minutes on 2 cores) leaves out the slow parts (the exact theory, the integrators, the finer
table spacings, the tram and fleet benchmarks) and the report says which; the full run takes
about 7 minutes (the header gives each run's time). The report is written atomically (a
temporary file renamed).

Usage: ``python tools/validation_report.py [--out docs/validation.md] [--json FILE] [--quick]``
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numba  # noqa: E402
import numpy as np  # noqa: E402
import table_accuracy  # noqa: E402  (tools/, beside this script)
from scipy.special import ellipe, ellipk  # noqa: E402

# The project's modules, all here: their paths may change when dynamics/ is reorganised.
import contact_tables as ct  # noqa: E402
import dynamics  # noqa: E402
from contact_tables.conicity import DeltaR  # noqa: E402
from contact_tables.hertz import hertz_coefficients, hertz_ellipse, kalker_coefficients  # noqa: E402
from dynamics.analyses.compare import compare_bogies, linkage_sweep, summarise  # noqa: E402
from dynamics.config import critical_speed_options, load_config, simulate_options  # noqa: E402
from dynamics.creep import CREEP_LAWS  # noqa: E402
from dynamics.vehicles.vehicle import load_preset  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TESTS = ROOT / "tests"
S1002 = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
PSI = np.round(np.arange(-3, 4) * 2.5e-3, 12)  # the default psi spacing, a narrower range


@dataclasses.dataclass
class Section:
    """A part of the report: its Markdown lines and its figures (for ``--json``)."""

    lines: list[str] = dataclasses.field(default_factory=list)
    figures: dict = dataclasses.field(default_factory=dict)

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def table(self, header: list[str], rows: list[list[str]]) -> None:
        self.lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        self.lines += ["| " + " | ".join(row) + " |" for row in rows]
        self.lines.append("")


def _test_module(relative: str):
    """A test file of the project loaded as a module (its oracles and cited values, used as they are)."""
    path = TESTS / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # the module's dataclasses look themselves up there
    spec.loader.exec_module(module)
    return module


def _table(step: float, span: float, psi=PSI, assembly=S1002) -> dynamics.ContactTable:
    n = int(round(span / step))
    y = np.round(np.arange(-n, n + 1) * step, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(assembly, y=y, psi=psi, progress=False))


def _perimeter(a: float, b: float) -> float:
    big, small = max(a, b), min(a, b)
    return 4 * big * float(ellipe(1 - (small / big) ** 2))


# 1. Contact tables against references ---------------------------------------------------------


def hertz_kalker() -> Section:
    """Hertz's m, n, r and Kalker's C11, C22, C23 against the cited tables; the worked example."""
    cited = _test_module("contact_tables/test_hertz_kalker.py")
    out = Section()
    out.add("### Hertz and Kalker coefficients", "",
            "Against `reference/kalker-hertz.md` (the values `tests/contact_tables/test_hertz_kalker.py` cites): "
            "largest absolute difference over each table's rows.", "")  # fmt: skip
    hertz = np.array([[abs(got - want) for got, want in zip(hertz_coefficients(np.cos(np.deg2rad(theta))),
                                                            (m, n, r), strict=True)]
                      for theta, m, n, r in cited.HERTZ_TABLE])  # fmt: skip
    kalker = []
    for kind, g, *want in cited.KALKER_028:
        a, b = (np.array([g]), np.array([1.0])) if kind == "a/b" else (np.array([1.0]), np.array([g]))
        c = kalker_coefficients(a, b, 0.28)
        kalker.append([abs(float(c[k][0]) - w) for k, w in zip(("c11", "c22", "c23"), want, strict=True)])
    kalker = np.array(kalker)
    a, b, stiffness = hertz_ellipse(np.array([0.5 / 0.46]), np.array([0.5 / 0.3]), 50e3, 2.1e11, 0.3)
    c = kalker_coefficients(a, b, 0.3)
    approach = (50e3 / stiffness[0]) ** (2 / 3)
    example = [a[0] * 1e3, b[0] * 1e3, approach * 1e6] + [float(c[k][0]) for k in ("c11", "c22", "c23")]
    out.table(["quantity", "cited values", "largest difference"], [
        ["Hertz m, n, r (theta 1 to 85 deg)", f"{len(cited.HERTZ_TABLE)} rows, 3-4 decimals",
         f"{hertz[:, 0].max():.1e} / {hertz[:, 1].max():.1e} / {hertz[:, 2].max():.1e}"],
        ["Kalker C11, C22, C23 at nu 0.28 (a/b 0.1 to b/a 0.1)", f"{len(cited.KALKER_028)} rows, 3 decimals",
         f"{kalker[:, 0].max():.1e} / {kalker[:, 1].max():.1e} / {kalker[:, 2].max():.1e}"],
    ])  # fmt: skip
    out.add("Worked example (kalker-hertz.md 3a: r 0.46 m cone on an R300 crown, 50 kN): a, b [mm], approach [um], "
            "C11, C22, C23: " + ", ".join(f"{v:.4g}" for v in example) + " (the cited values, which "
            "`test_worked_example` asserts to their decimals, are in that section).", "")  # fmt: skip
    out.figures = {"hertz_mnr_max_difference": hertz.max(axis=0).tolist(),
                   "kalker_c11_c22_c23_max_difference": kalker.max(axis=0).tolist(),
                   "worked_example_a_b_mm_approach_um_c11_c22_c23": example}  # fmt: skip
    return out


def conicity_and_jumps(dataset) -> Section:
    """Equivalent conicity against closed forms; the S1002 / 60E1 jumps and headline numbers."""
    out = Section()
    out.add("### Equivalent conicity and jumps", "")
    y = np.linspace(-0.01, 0.01, 401)
    cone = ct.equivalent_conicity(DeltaR(y, 2 * 0.05 * y), np.array([1e-3, 3e-3, 7e-3]))
    lam, b = 0.15, 4000.0
    y = np.linspace(-0.012, 0.012, 24001)
    duffing = []
    for amplitude in (0.001, 0.002, 0.005, 0.007):
        m = b * amplitude**2 / (2 * (2 * lam + b * amplitude**2))
        period = 4 * ellipk(m) / np.sqrt(2 * lam + b * amplitude**2)
        expected = 2 * np.pi**2 / period**2
        duffing.append(abs(float(ct.equivalent_conicity(DeltaR(y, 2 * lam * y + b * y**3), amplitude)) / expected - 1))
    attrs = dataset.attrs
    jumps = [float(v) for v in json.loads(attrs["jump_y_left"])]
    flange = [v for v in jumps if 4.5e-3 < v < 6.5e-3]
    out.add(f"- EN 15302 method A on a cone (delta r = 2 tan(gamma) y, tan(gamma) 0.05; closed form: tan(gamma) at "
            f"every amplitude): largest relative error {np.abs(cone / 0.05 - 1).max():.1e} at 1, 3, 7 mm.",
            f"- On delta r = 2 l y + b y^3 (a Duffing oscillator, closed form from its elliptic period, delta r "
            f"sampled every 1 um): largest relative error {max(duffing):.1e} at 1, 2, 5, 7 mm.",
            f"- S1002 / 60E1 1:40, default table: the left wheel's jumps at psi = 0 at "
            f"{', '.join(f'{v * 1e3:.3f}' for v in jumps)} mm; {len(flange)} of them between 4.5 and 6.5 mm, the "
            "Manchester contact benchmark's window for the jumps to flange contact (reference/rail-profiles.md "
            "section 4).",
            "- Its equivalent conicity (method A, roll solved) at 2 / 3 / 4 mm: "
            + " / ".join(f"{float(attrs[f'equivalent_conicity_{n}mm']):.4f}" for n in (2, 3, 4))
            + f"; flangeway clearance {float(attrs['flangeway_clearance']) * 1e3:.2f} mm.",
            "- The EN 15302 reference results (the standard's delta r and conicity tables) are not held in "
            "`reference/` (only the method and the tolerance rule), so no figure here compares with them.",
            "")  # fmt: skip
    out.figures = {"cone_conicity_max_relative_error": float(np.abs(cone / 0.05 - 1).max()),
                   "duffing_conicity_max_relative_error": max(duffing), "s1002_jump_y_left_m": jumps,
                   "s1002_conicity_2_3_4mm": [float(attrs[f"equivalent_conicity_{n}mm"])
                                              for n in (2, 3, 4)]}  # fmt: skip
    return out


def _other_wheel_errors(table, contacts, within: float, away: float) -> dict[str, float]:
    """Largest errors of a wheel's fields within ``within`` [m] of the other wheel's jumps, ``away`` from its own."""
    largest = {"rolling_radius": 0.0, "s_wheel": 0.0}
    for psi, rows in contacts.items():
        looked_up = table.touching_many(table_accuracy.VALIDATION_Y, np.full(table_accuracy.VALIDATION_Y.size, psi))
        column = min(int(np.searchsorted(table.psi, psi, side="right")) - 1, table.psi.size - 2)
        for side in (0, 1):
            distance = []
            for wheel in (side, 1 - side):
                columns = (column, column + 1)
                jumps = np.concatenate([table.jumps[c, wheel, : table.njumps[c, wheel], 0] for c in columns])
                distance.append(np.min(np.abs(table_accuracy.VALIDATION_Y[:, None] - jumps[None, :]), axis=1,
                                       initial=np.inf))  # fmt: skip
            for q in np.flatnonzero((distance[0] >= away) & (distance[1] < within) & (looked_up["status"] == 0)):
                for name in largest:
                    error = abs(looked_up[name][q, side] - rows[q][side][name])
                    largest[name] = max(largest[name], float(error))
    return largest


def lookup_accuracy(default_dataset, quick: bool) -> Section:
    """``tools/table_accuracy.py``'s comparison: the lookup against the direct search, per branch and spacing."""
    spacings = (0.1e-3,) if quick else (0.2e-3, 0.1e-3, 0.05e-3, 0.025e-3)
    contacts = table_accuracy.direct_contacts(ct.pack(S1002))
    tables = {}
    for spacing in spacings:
        if math.isclose(spacing, 0.1e-3):
            tables[spacing] = dynamics.ContactTable.from_dataset(default_dataset)
        else:
            tables[spacing] = _table(spacing, 12e-3, psi=ct.DEFAULT_PSI)
    poses = table_accuracy.VALIDATION_Y.size * len(table_accuracy.VALIDATION_PSI)
    out = Section()
    out.add("### Lookup against the direct search", "",
            f"The touching contact a table returns (`ContactTable.touching_many`) against the exact search of the same "
            f"pose (`contact_tables.search_pose`), as `tools/table_accuracy.py` compares them: {poses} poses of "
            "S1002 / 60E1 1:40 (y every 7 um across +-11.9 mm, off the nodes; yaw 0, 1.25 and 11.25 mrad), both "
            "wheels, tables at each y spacing with psi every 2.5 mrad, per branch between a wheel's jumps (tread, "
            "outer tread, flange root, flange). Largest rolling-radius error [um] at poses at least 1 mm and "
            "0.25 mm from every jump of either wheel:", "")  # fmt: skip
    errors = {(away, spacing): table_accuracy.errors_for(table, away, contacts)
              for away in (1e-3, 0.25e-3) for spacing, table in tables.items()}  # fmt: skip
    rows = []
    for away in (1e-3, 0.25e-3):
        for branch in table_accuracy.BRANCHES:
            cells = [errors[away, s].get(branch, {}).get("rolling_radius") for s in spacings]
            if any(c is not None for c in cells):
                rows.append([f"{branch}, {away * 1e3:g} mm away"] + ["-" if c is None else f"{c:.3g}" for c in cells])
    out.table(["branch"] + [f"{s * 1e3:g} mm" + (" (default)" if math.isclose(s, 1e-4) else "") for s in spacings],
              rows)  # fmt: skip
    default = errors[1e-3, 0.1e-3]
    angle = max(entry["contact_angle"] for entry in default.values())
    position = max(entry["s_wheel"] for entry in default.values())
    other = _other_wheel_errors(tables[0.1e-3], contacts, within=0.1e-3, away=0.25e-3)
    out.add(f"At 0.1 mm and 1 mm from the jumps the contact angle is within {angle:.3g} mrad and the contact position "
            f"on the wheel within {position:.3g} um. A wheel within 0.1 mm of the *other* wheel's jump (its own at "
            f"least 0.25 mm away), where the roll steps and the lookup interpolates across the step: contact "
            f"position on the wheel off by up to {other['s_wheel'] * 1e3:.3g} mm, rolling radius by up to "
            f"{other['rolling_radius'] * 1e6:.3g} um (0.1 mm table).", "")  # fmt: skip
    out.figures = {f"lookup_away_{away * 1e3:g}mm_h_{s * 1e3:g}mm": value for (away, s), value in errors.items()}
    out.figures["lookup_other_wheel_jump_m"] = other
    return out


# 2. Creep laws --------------------------------------------------------------------------------


def creep_curves() -> Section:
    """The creep laws at the centred contact of the S1002 / 60E1 table: ``wheelrail creep-curves``' figures."""
    config = load_config(EXAMPLES / "bogie_curve.toml", progress=False)
    load = config.vehicle.kernel_parameters(config.friction).wheel_load
    curves = dynamics.creep_curves(config.vehicle.table, load, friction=config.friction)
    mu_n = config.friction * load
    bound = 3 * mu_n * _perimeter(curves.attrs["semi_axis_a"], curves.attrs["semi_axis_b"]) / 32
    out = Section()
    out.add("### Creep curves", "",
            f"`wheelrail creep-curves examples/bogie_curve.toml`: at the centred contact of the S1002 / 60E1 table "
            f"({load / 1e3:.1f} kN, mu {config.friction:g}), -F / (mu N) at 1 / 3 saturation creepages, and under pure "
            "spin the spin moment over its full-slip bound 3 mu N P / 32 (P the ellipse's perimeter):", "")  # fmt: skip
    rows = []
    for law in curves["law"].values:
        cells = []
        for direction, name in (("longitudinal", "creep_force_x"), ("lateral", "creep_force_y"),
                                ("spin", "creep_force_y")):  # fmt: skip
            at = curves[name].sel(law=law, direction=direction).interp(saturation=[1.0, 3.0]).values / mu_n
            cells.append(f"{-at[0]:.3f} / {-at[1]:.3f}")
        moment = curves["spin_moment"].sel(law=law, direction="spin").interp(saturation=[1.0, 3.0]).values / bound
        cells.append(f"{-moment[0]:.3f} / {-moment[1]:.3f}")
        out.figures[f"creep_curves_{law}"] = cells
        rows.append([str(law)] + cells)
    out.table(["law", "longitudinal", "lateral", "lateral from spin", "spin moment"], rows)
    return out


def exact_theory() -> Section:
    """The saturating laws' lateral force and spin moment against the exact theory over the oracle test's grid."""
    oracle = _test_module("dynamics/test_rolling_contact_oracle.py")
    errors = {name: ([], []) for name in oracle.SATURATING_LAWS}
    cases = 0
    for ratio in oracle.LAW_RATIOS:
        (a, b, *coefficients), results = oracle._law_cases(ratio)
        bound = 3 * oracle.MU * oracle.N * oracle.ellipse_perimeter(a, b) / 32
        mu_n = oracle.MU * oracle.N
        for creepage, (_, exact_fy, exact_mz) in results:
            cases += 1
            for name, (force, moment) in errors.items():
                _, fy, mz = CREEP_LAWS[name].function(a, b, *coefficients, oracle.G, oracle.MU, oracle.N, *creepage)
                force.append((fy - exact_fy) / mu_n)
                moment.append((mz - exact_mz) / bound)
    out = Section()
    out.add("### Against Kalker's exact theory", "",
            f"Over the {cases} cases of `tests/dynamics/test_rolling_contact_oracle.py` (a/b 0.1 to 10, creepages from "
            "the linear range to full slip, lateral creepage with and against the spin): the lateral force's error "
            "over mu N and the spin moment's over its full-slip bound, rms / largest:", "")  # fmt: skip
    rows = []
    for name, (force, moment) in errors.items():
        force, moment = np.abs(force), np.abs(moment)
        cells = [f"{np.sqrt(np.mean(force**2)):.3f} / {force.max():.3f}",
                 f"{np.sqrt(np.mean(moment**2)):.3f} / {moment.max():.3f}"]  # fmt: skip
        out.figures[f"exact_theory_{name}"] = cells
        rows.append([name] + cells)
    out.table(["law", "lateral force", "spin moment"], rows)
    return out


def exact_rolling(quick: bool) -> Section:
    """``contact_tables.rolling``: Kalker's coefficients against the grid, and the creep laws against the solver."""
    out = Section()
    out.add(
        "### Exact rolling contact",
        "",
        "`contact_tables.rolling` in the no-slip limit (Hertz's pressure prescribed, nu 0.28, CONTACT's dx/6 spin "
        "lever) against Kalker's table (`contact_tables.hertz.kalker_coefficients`, the cited table 1a/1b; C33 "
        "the recalled one): each coefficient's relative difference at n elements across the ellipse.",
        "",
    )
    sizes = (15, 30) if quick else (15, 30, 60)
    rows, figures = [], {}
    c, load, g, nu = 5e-3, 1e5, 8e10, 0.28
    for ratio in (0.5, 1.0, 2.0):
        a, b = c * math.sqrt(ratio), c / math.sqrt(ratio)
        table = {k: float(v[0]) for k, v in kalker_coefficients(np.array([a]), np.array([b]), nu).items()}
        for elements in sizes:
            grid = ct.rolling.hertz_grid(a, b, elements=elements)
            normal = ct.rolling.hertz_pressure(grid, a, b, load, g, nu)
            small = 1e-6
            longitudinal = ct.rolling.solve_rolling(normal, (small, 0.0), 0.0, np.inf, tolerance=1e-7)
            lateral = ct.rolling.solve_rolling(normal, (0.0, small), 0.0, np.inf, tolerance=1e-7)
            spin = ct.rolling.solve_rolling(normal, (0.0, 0.0), small / c, np.inf, tolerance=1e-7)
            got = {
                "c11": -longitudinal.force_x / (g * c * c * small),
                "c22": -lateral.force_y / (g * c * c * small),
                "c23": -spin.force_y / (g * c * c * small),
                "c33": -spin.moment_z / (g * c**3 * small),
            }
            differences = [got[k] / table[k] - 1 for k in ("c11", "c22", "c23", "c33")]
            figures[f"a/b {ratio} n {elements}"] = differences
            rows.append(
                [f"{ratio:g}", str(elements)]
                + [f"{got[k]:.3f} ({d:+.1%})" for k, d in zip(("c11", "c22", "c23", "c33"), differences, strict=True)]
            )
    out.table(["a/b", "n", "C11", "C22", "C23", "C33"], rows)
    cases, elements = (60, 20) if quick else (300, 40)
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "laws.json"
        subprocess.run([sys.executable, str(ROOT / "tools" / "creep_law_accuracy.py"), "--cases", str(cases),
                        "--elements", str(elements), "--json", str(path)], cwd=ROOT, check=True,
                       stdout=subprocess.DEVNULL)  # fmt: skip
        laws = json.loads(path.read_text())
    out.add(
        f"The creep laws against the solver (`tools/creep_law_accuracy.py`, {cases} random cases, {elements} "
        "elements across: a/b 0.2 to 5, normalised creepages up to 1.5 and spins up to 2, past saturation): "
        "median / p95 / largest of the force error |F_law - F_exact| / (mu N) and of the spin moment's / (mu N c); "
        "the solver's own discretisation error is about 1 % of the linear forces at 40 elements.",
        "",
    )
    rows = []
    for name in CREEP_LAWS:
        cells = [laws[f"{name} |dF|/(mu N)"], laws[f"{name} |dF|/(mu N), |psi^| >= 0.5"],
                 laws[f"{name} |dMz|/(mu N c)"]]  # fmt: skip
        rows.append([name] + [f"{v['median']:.3f} / {v['p95']:.3f} / {v['max']:.3f}" for v in cells])
    out.table(["law", "force", "force, spin >= 0.5", "spin moment"], rows)
    out.figures = {"exact_rolling_coefficients": figures, "exact_rolling_laws": laws}
    if quick:
        out.add("Left out by `--quick`: the bogie in a curve with each law (`tools/curve_creep_laws.py`).", "")
        return out
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "curve.json"
        subprocess.run([sys.executable, str(ROOT / "tools" / "curve_creep_laws.py"), "--json", str(path)], cwd=ROOT,
                       check=True, stdout=subprocess.DEVNULL)  # fmt: skip
        curve = json.loads(path.read_text())
    out.add("The Manchester bogie through `examples/bogie_curve.toml`'s 300 m curve (`tools/curve_creep_laws.py`), "
            "means over the full curve summed over each wheelset's wheels (leading / trailing), and the "
            "difference from `exact_table`:", "")  # fmt: skip
    rows = []
    for law in ("exact_table", "fastsim", "polach"):
        cells = []
        for name in ("creep force kN", "wear number N", "dissipated power kW"):
            value = curve[f"{law} {name} per wheelset"]
            cell = " / ".join(f"{v:.3g}" for v in value.values())
            if law != "exact_table":
                cell += " (" + " / ".join(f"{v:+.1f} %" for v in curve[f"{law} {name} vs exact_table %"].values()) + ")"
            cells.append(cell)
        rows.append([law] + cells)
    out.table(["law", "creep force [kN]", "wear number [N]", "dissipated power [kW]"], rows)
    out.figures["curve_creep_laws"] = curve
    return out


# 3. Dynamics --------------------------------------------------------------------------------------


def textbook_model() -> Section:
    """Linear critical speed and hunting frequency against the textbook model of test_linear_reference."""
    reference = _test_module("dynamics/test_linear_reference.py")
    parameters = load_preset("cooperrider")
    speeds = np.arange(10.0, 400.0, 10.0)
    out = Section()
    out.add("### Against the textbook linear model", "",
            "The linear critical speed [m/s] and hunting frequency [rad/s] of the Cooperrider wheelset and bogie "
            "(Kalker linear, linearisation step 1e-7) against the textbook linear model written in "
            "`tests/dynamics/test_linear_reference.py` from the table's centred geometry:", "")  # fmt: skip
    rows = []
    datasets = {"cone 1:20 on R300": reference._cone_dataset(), "S1002 / 60E1": reference._s1002_dataset()}
    for profile, dataset in datasets.items():
        table = dynamics.ContactTable.from_dataset(dataset)
        model = reference.TextbookWheelset(dataset, parameters)
        for name, (make, rhs) in reference.CASES.items():
            vehicle = make(parameters, table)

            def textbook(speed, rhs=rhs, model=model):
                return reference._least_damped(reference._reference_eigenvalues(*rhs(model, parameters, speed)))

            def simulator(speed, vehicle=vehicle):
                matrix = dynamics.jacobian(vehicle, speed, creep="kalker_linear", step=1e-7)
                return reference._least_damped(np.linalg.eigvals(matrix))

            expected = reference._critical(lambda v, f=textbook: f(v).real, speeds)
            got = reference._critical(lambda v, f=simulator: f(v).real, speeds)
            frequencies = (textbook(expected).imag, simulator(got).imag)
            rows.append([f"{name}, {profile}", f"{got:.2f} ({expected:.2f})",
                         f"{frequencies[1]:.2f} ({frequencies[0]:.2f})", f"{got / expected - 1:+.1e}"])  # fmt: skip
            out.figures[f"textbook_{name}_{profile}"] = [got, expected, *frequencies]
    out.table(["vehicle, profiles", "critical speed (textbook)", "frequency (textbook)", "relative difference"], rows)
    return out


def spacing(quick: bool) -> Section:
    """Linear critical speeds against the table's y spacing and the linearisation step; the kinematic wavelength."""
    out = Section()
    out.add("### Table spacing and the linearisation step", "",
            "Linear critical speed [m/s], S1002 / 60E1 1:40, Kalker linear, psi every 2.5 mrad, at the linearisation "
            "steps 1e-9 / 1e-7 / 1e-5 (`dynamics.linear_stability(..., step=)`), and the free wheelset's kinematic "
            "wavelength simulated at 5 m/s from 10 um against the pure-rolling formula 2 pi sqrt(r0 b (1 + sigma r0) "
            "/ lambda) from the same table:", "")  # fmt: skip
    free = dataclasses.replace(load_preset("manchester-1"), primary_lateral_stiffness=1.0,
                               primary_lateral_damping=0.0, primary_longitudinal_stiffness=1.0,
                               primary_longitudinal_damping=0.0)  # fmt: skip
    rows = []
    cases = ((1e-4, 12e-3),) if quick else ((1e-4, 12e-3), (5e-5, 4e-3), (2.5e-5, 2e-3))
    for step, span in cases:
        table = _table(step, span)
        cells = []
        for make, speeds in (
            (lambda t: dynamics.presets.wheelset("cooperrider", t), np.arange(60.0, 160.0, 10.0)),
            (lambda t: dynamics.presets.bogie("manchester-1", t), np.arange(50.0, 130.0, 10.0)),
        ):
            values = [dynamics.linear_stability(make(table), speeds, creep="kalker_linear", step=h)
                      .attrs["linear_critical_speed"] for h in (1e-9, 1e-7, 1e-5)]  # fmt: skip
            cells.append(" / ".join(f"{v:.2f}" for v in values))
        wavelength, expected = _kinematic_wavelength(dynamics.presets.wheelset(free, table), table, step)
        cells.append(f"{wavelength:.3f} ({expected:.3f})")
        out.figures[f"spacing_{step * 1e3:g}mm"] = cells
        rows.append([f"{step * 1e3:g} mm"] + cells)
    out.table(["y spacing", "Cooperrider wheelset", "Manchester bogie", "wavelength [m] (pure rolling)"], rows)
    return out


def _kinematic_wavelength(vehicle, table, h) -> tuple[float, float]:
    """The free wheelset's simulated wavelength at 10 um and 5 m/s, and 2 pi sqrt(r0 b (1 + sigma r0) / lambda)."""
    at = table.touching_many(np.array([-h, 0.0, h]), np.zeros(3))
    radius = at["rolling_radius"]
    conicity = ((radius[2, 0] - radius[2, 1]) - (radius[0, 0] - radius[0, 1])) / (4 * h)
    r0, b = radius[1].mean(), 0.5 * (at["contact_y"][1, 0] - at["contact_y"][1, 1])
    sigma = (table.lookup(h, 0.0)["roll_angle"] - table.lookup(-h, 0.0)["roll_angle"]) / (2 * h)
    expected = 2 * math.pi * math.sqrt(r0 * b * (1 + sigma * r0) / conicity)
    run = dynamics.simulate(vehicle, speed=5.0, duration=3.2 * expected / 5.0, initial={"lateral_displacement": 1e-5},
                            creep="kalker_linear", output_step=0.002, progress=False)  # fmt: skip
    y, s = run["lateral_displacement"].values[:, 0], run["distance"].values
    i = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0))
    crossings = s[i] - y[i] * (s[i + 1] - s[i]) / (y[i + 1] - y[i])
    return float(np.diff(crossings).mean()), float(expected)


INTEGRATION_CASES = (
    ("Manchester wheelset, 50 m/s, 10 s", "wheelset", 50.0, 10.0, None),
    ("wheelset, 20 m/s, 10 s", "wheelset", 20.0, 10.0, None),
    ("Manchester bogie, 30 m/s, 10 s", "bogie", 30.0, 10.0, None),
    ("bogie, 50 m/s, 10 s", "bogie", 50.0, 10.0, None),
    ("bogie, 60 m/s, 10 s (hunting)", "bogie", 60.0, 10.0, None),
    ("bogie, 15 m/s into a 300 m curve with 100 mm cant, 6 s", "bogie", 15.0, 6.0, "curve"),
)


def integration() -> Section:
    """Each integrator's evaluations per simulated second and largest lateral error against RK4 at 0.25 ms."""
    table = _table(1e-4, 12e-3, psi=np.round(np.arange(-6, 7) * 2.5e-3, 12))
    out = Section()
    out.add("### Integration", "",
            "From a 3 mm offset, Polach, output every 10 ms, against RK4 at 0.25 ms: right-hand-side evaluations per "
            "simulated second (the Jacobians' included) and, in brackets, the largest lateral error of a wheelset:",
            "")  # fmt: skip
    curve = dynamics.Track([dynamics.Straight(30.0), dynamics.Curve(radius=300.0, length=200.0, cant=0.1,
                                                                     transition=30.0)])  # fmt: skip
    rows = []
    for label, model, speed, duration, track in INTEGRATION_CASES:
        vehicle = getattr(dynamics.presets, model)("manchester-1", table)
        run = dict(speed=speed, duration=duration, initial={"lateral_displacement": 3e-3}, progress=False)
        if track == "curve":
            run = dict(run, initial={}, track=curve)
        reference = dynamics.simulate(vehicle, dt=2.5e-4, **run)
        cells = []
        for integrator in ("rk4", "rk23", "rosenbrock", "switching"):
            result = dynamics.simulate(vehicle, integrator=integrator, **run)
            error = float(np.abs(result["lateral_displacement"] - reference["lateral_displacement"]).max())
            cells.append(f"{result.attrs['evaluations'] / duration:,.0f} ({error * 1e6:.3g} um)".replace(",", " "))
        out.figures[f"integration_{label}"] = cells
        rows.append([label] + cells)
    out.table(["case", "RK4, automatic step", "RK23, default", "Rosenbrock, default", "switching, default"], rows)
    return out


def examples(quick: bool) -> Section:
    """The examples' headline figures, as ``make demo`` runs them."""
    out = Section()
    out.add("### The examples (`make demo`)", "")
    config = load_config(EXAMPLES / "critical_speed.toml", progress=False)
    options, speeds = critical_speed_options(config)
    stability = dynamics.linear_stability(config.vehicle, speeds, creep=config.creep, friction=config.friction)
    ramps = dynamics.critical_speed(config.vehicle, progress=False, **options)
    linear = float(stability.attrs["linear_critical_speed"])
    per_ramp = [float(v) for v in ramps.attrs["nonlinear_critical_speed_per_ramp"]]
    rates = ", ".join(f"{v:.2f} m/s at {r:g} m/s2" for v, r in zip(per_ramp, ramps.attrs["ramp_rates"], strict=True))
    out.add(f"- `critical_speed.toml` (Manchester bogie, S1002 / 60E1 1:40, {config.creep}): linear critical speed "
            f"{linear:.2f} m/s; nonlinear {rates}.")  # fmt: skip
    out.figures |= {"linear_critical_speed": linear, "nonlinear_critical_speed_per_ramp": per_ramp}

    config = load_config(EXAMPLES / "bogie_curve.toml", progress=False)
    run = dynamics.simulate(config.vehicle, config.track, progress=False, **simulate_options(config))
    out.figures["curve_max_y_over_q"] = float(np.nanmax(run["y_over_q"]))
    out.figures["curve_max_track_shift_kN"] = float(np.nanmax(np.abs(run["track_shift_force"]))) / 1e3
    out.add(f"- `bogie_curve.toml` (300 m curve): largest Y/Q {out.figures['curve_max_y_over_q']:.3f}, largest "
            f"|sum Y| {out.figures['curve_max_track_shift_kN']:.1f} kN, event {run.attrs['event']}.")  # fmt: skip

    y = np.linspace(config.vehicle.table.y[0], config.vehicle.table.y[-1], 1201)
    held = dynamics.quasi_static(config.vehicle, y, yaw=0.010, speed=float(config.run["speed"]), creep=config.creep,
                                 friction=config.friction)  # fmt: skip
    for side, name in enumerate(("left", "right")):
        ratio = held["y_over_q"].isel(side=side).values
        peak = int(np.nanargmax(ratio))
        nadal = float(held["nadal_limit"].isel(side=side).values[peak])
        out.figures[f"quasi_static_{name}_max_y_over_q"] = float(ratio[peak])
        out.add(f"- `wheelrail quasi-static examples/bogie_curve.toml --yaw 10`, {name} wheel: largest Y/Q "
                f"{ratio[peak]:.3f} at {held['y'].values[peak] * 1e3:.2f} mm (Nadal's limit there "
                f"{nadal:.3f}).")  # fmt: skip
    out.add("")
    if not quick:
        _tram(out)
    return out


def _tram(out: Section) -> None:
    previous = os.environ.get("WHEELRAIL_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["WHEELRAIL_CACHE"] = cache  # its tables built afresh
        config = load_config(EXAMPLES / "tram_comparison.toml", progress=False)
        summary = summarise(compare_bogies(config), config.track)
        sweep = linkage_sweep(config, "steering_gain", [-0.5, 0.0])
    if previous is None:
        del os.environ["WHEELRAIL_CACHE"]
    else:
        os.environ["WHEELRAIL_CACHE"] = previous
    sections = [str(s) for s in summary["section"].values]
    curves = [s for s in sections if not s.startswith("ST")]
    straights = [s for s in sections if s.startswith("ST")]
    out.add("`tram_comparison.toml` (8 m/s, 50 m curves, both directions): mean dissipated power in the curves and on "
            "the straights, the time share flanging on the straights, and the linkage sweep:", "")  # fmt: skip
    rows = []
    for bogie in summary["bogie"].values:
        at = summary.sel(bogie=bogie)
        power = at["mean_dissipated_power"].sel(section=curves).values / 1e3
        straight = at["mean_dissipated_power"].sel(section=straights).values
        flanging = at["flange_time_fraction"].sel(section=straights).values
        rows.append([str(bogie), f"{power.min():.2f} to {power.max():.2f}", f"{straight.min():.0f} to "
                     f"{straight.max():.0f}", f"{flanging.min():.3f} to {flanging.max():.3f}"])  # fmt: skip
        out.figures[f"tram_{bogie}_curve_power_kW"] = [float(power.min()), float(power.max())]
    out.table(["bogie", "power in the curves [kW]", "on the straights [W]", "flanging on the straights"], rows)
    for gain, damping, flange in zip(sweep["value"].values, sweep["least_damping"].values,
                                     sweep["flange_contacts_per_km"].values, strict=True):  # fmt: skip
        out.add(f"- steering gain {gain:g}: least damping {damping:.3f} 1/s, flange contacts per km on the "
                f"straights {flange:.1f}")  # fmt: skip
    out.add("")


# 4. Benchmarks ------------------------------------------------------------------------------------

#: Each benchmark's arguments: (quick run, full run); None leaves it out.
BENCHMARKS = {
    "bench_tables.py": (["--repeats", "3"], ["--repeats", "3"]),
    "bench_online.py": (
        ["--queries", "50000", "--searches", "500", "--repeats", "3"],
        ["--queries", "200000", "--repeats", "3"],
    ),  # fmt: skip
    "bench_dynamics.py": (
        ["--duration", "5", "--online-duration", "0.2", "--repeats", "3"],
        ["--duration", "20", "--online-duration", "0.5", "--repeats", "3"],
    ),  # fmt: skip
    "bench_tram.py": (None, ["--repeats", "1"]),
    "bench_fleet.py": (None, ["--tables", "40", "--fleet", "200"]),
    "bench_rolling.py": (
        ["--repeats", "1", "--elements", "10", "20"],
        ["--repeats", "3", "--elements", "10", "20", "40", "--table-ratios", "2"],
    ),  # fmt: skip
}


def _bench_lines(name: str, figures: dict) -> list[str]:
    """The headline lines of one benchmark's figures."""
    f = figures

    def m(value: float) -> str:
        return f"{value / 1e6:.2f} million" if value >= 1e6 else f"{value:,.0f}"

    if name == "bench_tables.py":
        return [f"- `bench_tables.py`: {f['n_poses']} poses built at {f['poses_per_s']:,.0f} poses/s (median "
                f"{f['build_seconds_median']:.2f} s per default table), {f['ratio']:.0f} times the NumPy search of the "
                f"same poses (largest roll difference {f['reference_max_roll_difference_rad']:.1e} rad); first call in "
                f"a new process, kernels cached: {f['first_call_cached_s']:.1f} s; peak memory "
                f"{f['peak_rss_mb']:.0f} MB."]  # fmt: skip
    if name == "bench_online.py":
        creep = ", ".join(f"{law} {m(rate)}" for law, rate in f["creep_evals_per_s"].items())
        return [f"- `bench_online.py` ({f['queries']} queries): full two-wheel lookups {m(f['lookups_per_s'])}/s at "
                f"random poses, {m(f['lookups_per_s_walk'])}/s along a random walk, {m(f['lookups_per_s_one_cell'])}/s "
                f"in one cell; the touching candidate's fields alone {m(f['active_lookups_per_s'])}/s and "
                f"{m(f['active_lookups_per_s_walk'])}/s; an online contact search "
                f"{f['online_search_per_s']:,.0f}/s, {f['ratio']:.0f} times slower than a full lookup; creep-law "
                f"evaluations per second: {creep}."]  # fmt: skip
    if name == "bench_dynamics.py":
        return [f"- `bench_dynamics.py` (50 m/s from 3 mm, Polach, default integrator): the Manchester wheelset "
                f"{f['wheelset_rtf']:.0f} and bogie {f['bogie_rtf']:.0f} times real time "
                f"({f['wheelset_evaluations_per_s']:,.0f} and {f['bogie_evaluations_per_s']:,.0f} evaluations per "
                f"simulated second, {f['wheelset_first_second_share']:.0%} and "
                f"{f['bogie_first_second_share']:.0%} of them in the first second); the default over RK23 "
                f"{f['wheelset_default_vs_rk23']:.2f} and "
                f"{f['bogie_default_vs_rk23']:.2f} times as fast, over the Rosenbrock method "
                f"{f['wheelset_default_vs_rosenbrock']:.2f} and {f['bogie_default_vs_rosenbrock']:.2f}, over RK4 at "
                f"its automatic step "
                f"{f['wheelset_default_vs_rk4']:.2f} and {f['bogie_default_vs_rk4']:.2f}; the bogie on the "
                f"table {f['ratio']:.0f} times as fast as with the contact searched online; RK4 at 2 ms: wheelset "
                f"{f['wheelset_rtf_2ms']:.0f}, bogie {f['bogie_rtf_2ms']:.0f} times real time; the hunting bogie's "
                f"amplitude at 2 ms against 1 ms steps {f['amplitude_2ms_vs_1ms']:+.1e}."]  # fmt: skip
    if name == "bench_tram.py":
        walls = {k[: -len("_wall_s")]: v for k, v in f.items() if k.endswith("_wall_s") and k != "comparison_wall_s"}
        bogies = ", ".join(f"{bogie} {seconds:.1f} s" for bogie, seconds in walls.items())
        return [f"- `bench_tram.py`: one run of `examples/tram_comparison.toml` ({f['simulated_s_per_run']:.1f} s "
                f"simulated) per bogie: {bogies}; the whole comparison (every bogie both ways) "
                f"{f['comparison_wall_s']:.0f} s."]  # fmt: skip
    if name == "bench_fleet.py":
        return [f"- `bench_fleet.py` (small grid): {f['tables_per_min_1_workers_after_startup']:.0f} tables per minute "
                f"on 1 worker and {f['tables_per_min_2_workers_after_startup']:.0f} on 2 (cluster start-up excluded; "
                f"{f['tables_per_min_1_workers']:.0f} and {f['tables_per_min_2_workers']:.0f} with it), speed-up "
                f"{f['speedup_2_vs_1']:.2f}; the fleet summary of {f['fleet_tables']} tables in "
                f"{f['fleet_summary_s']:.2f} s, {f['fleet_summary_peak_MiB']:.2f} MiB of Python memory at its peak; "
                f"a table file {f['table_file_KiB']:.0f} KiB."]  # fmt: skip
    if name == "bench_rolling.py":
        grids = "; ".join(
            f"{size}: normal {row['normal ms']:.1f} ms, no slip {row['no slip ms']:.1f} ms "
            f"({row['no slip sweeps']} sweeps), partial slip {row['partial slip ms']:.1f} ms, near "
            f"saturation {row['near saturation ms']:.1f} ms"
            for size, row in f.items()
            if isinstance(row, dict)  # the grids' rows (the other figures are numbers)
        )
        ratio = f.get("fastsim / solver (40 x 40, partial slip)")
        table = (f" A creep-table build on the bundled table's nodes ({f['creep table elements']} elements, one "
                 f"process): {f['creep table s per ratio']:.1f} s per ellipse ratio, "
                 f"{f['creep table solves/s']:.0f} solves/s." if "creep table solves/s" in f else "")  # fmt: skip
        return [f"- `bench_rolling.py` (the exact solver on kalker-hertz.md 3a's ellipse, 80 kN, per case): {grids}; "
                f"FASTSIM {f['fastsim evaluations/s']:,.0f} evaluations/s"
                + (f", {ratio:.0f} times the solver at 40 x 40." if ratio else ".") + table]  # fmt: skip
    raise KeyError(name)


def benchmarks(quick: bool) -> Section:
    """The benchmark scripts run as subprocesses, each with ``--json``, their headline figures."""
    out = Section()
    runs = {name: arguments[0 if quick else 1] for name, arguments in BENCHMARKS.items()}
    left_out = [name for name, arguments in runs.items() if arguments is None]
    out.add("Medians of a few repeats on one numba thread (each script's arguments below); the machine is shared, so "
            "runs of the same code can differ markedly with its load (the load average at the start is in the "
            "header). Run a script on its own with more repeats to compare two versions.", "")  # fmt: skip
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as scratch:
        for name, arguments in runs.items():
            if arguments is None:
                continue
            path = Path(scratch) / f"{name}.json"
            started = time.perf_counter()
            subprocess.run([sys.executable, str(ROOT / "tools" / name), *arguments, "--json", str(path)], cwd=ROOT,
                           env=env, check=True, stdout=subprocess.DEVNULL)  # fmt: skip
            figures = json.loads(path.read_text())
            out.figures[name] = figures
            out.add(*_bench_lines(name, figures))
            out.add(f"  (`{' '.join(arguments)}`, {time.perf_counter() - started:.0f} s)")
    if left_out:
        out.add("", f"Left out by `--quick`: {', '.join(f'`{n}`' for n in left_out)}.")
    out.add("")
    return out


# The report ---------------------------------------------------------------------------------------


def _git_commit() -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True,
                               text=True, check=True)  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return commit.stdout.strip()[:12] + (" with uncommitted changes" if dirty.stdout.strip() else "")


def _cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.partition(":")[2].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def header(quick: bool, seconds: float, load: tuple[float, float, float], parts: dict[str, float]) -> list[str]:
    import scipy
    import xarray

    mode = ("quick run (`--quick`): the slow parts are left out, each named where it would be"
            if quick else "full run")  # fmt: skip
    timing = ", ".join(f"{name} {value:.0f} s" for name, value in parts.items())
    return ["# Validation", "",
            "What the project's checks measure today: tables against references, creep laws against the exact theory, "
            "the simulator against independent models and closed forms, and benchmarks. Written by "
            "`tools/validation_report.py` (`make validation`); every figure is measured in the run that wrote this "
            "page. The methods are described in [contact_tables.md](contact_tables.md) and "
            "[simulation.md](simulation.md).", "",
            f"- Date: {datetime.now(UTC):%Y-%m-%d %H:%M} UTC; {mode}; {seconds / 60:.1f} min ({timing}).",
            f"- Machine: {platform.platform()}, {_cpu_name()}, {os.cpu_count()} CPUs, load average "
            f"{load[0]:.2f} at the start; one numba thread.",
            f"- Python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, scipy "
            f"{scipy.__version__}, xarray {xarray.__version__}.",
            f"- Git commit: {_git_commit()}.", ""]  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "validation.md"), help="the report to write")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    parser.add_argument("--quick", action="store_true", help="a short run: leave out the slow parts")
    args = parser.parse_args()
    started, load = time.perf_counter(), os.getloadavg()
    default = ct.build_table(S1002, progress=False)
    q = args.quick
    parts = {
        "1. Contact tables against references": [
            ("tables", lambda: hertz_kalker()), ("tables", lambda: conicity_and_jumps(default)),
            ("tables", lambda: lookup_accuracy(default, q))],
        "2. Creep laws": [("creep", creep_curves)] + ([] if q else [("creep", exact_theory)])
        + [("creep", lambda: exact_rolling(q))],
        "3. Dynamics against independent models": [
            ("dynamics", textbook_model), ("dynamics", lambda: spacing(q))] + ([] if q else [("dynamics", integration)])
        + [("dynamics", lambda: examples(q))],
        "4. Benchmarks": [("benchmarks", lambda: benchmarks(q))],
    }  # fmt: skip
    left_out = {"2. Creep laws": "the comparison with Kalker's exact theory (\"Against Kalker's exact theory\")",
                "3. Dynamics against independent models": "the integrators (section \"Integration\"), the 0.05 and "
                "0.025 mm table spacings, and the tram comparison",
                "1. Contact tables against references": "the table spacings other than 0.1 mm in the lookup "
                "comparison"}  # fmt: skip
    body, figures, timing = [], {}, {}
    for title, pieces in parts.items():
        body += [f"## {title}", ""]
        if q and title in left_out:
            body += [f"Left out by `--quick`: {left_out[title]}.", ""]
        for key, piece in pieces:
            at = time.perf_counter()
            section = piece()
            timing[key] = timing.get(key, 0.0) + time.perf_counter() - at
            body += section.lines
            figures.update(section.figures)
            print("\n".join(section.lines), flush=True)
    lines = header(q, time.perf_counter() - started, load, timing) + body
    out = Path(args.out)
    with tempfile.NamedTemporaryFile("w", dir=out.parent, prefix=f".{out.name}.", suffix=".part", delete=False) as f:
        f.write("\n".join(lines).rstrip() + "\n")
    os.replace(f.name, out)
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2, default=float))
    print(f"wrote {out} ({time.perf_counter() - started:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
