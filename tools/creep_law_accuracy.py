"""The creep laws against the exact theory: force and spin-moment errors over random Hertzian cases.

Random cases (seeded): a/b log-uniform over 0.2 .. 5, creepages in Kalker's normalised units
(CONTACT's table generator, ``shared/reference/rolling-contact.md`` section 5): xi^ = G c^2 C11
xi / (3 mu N) and eta^ = G c^2 C22 eta / (3 mu N) uniform over -1.5 .. 1.5, psi^ = G c^3 C23 phi
/ (mu N) over -2 .. 2 (c^2 = a b; at 1 the linear force reaches 3 mu N, past saturation). Each
case solved by ``contact_tables.rolling`` on ``--elements`` across the ellipse (Hertz's pressure
prescribed, nu = 0.28, mu = 0.3) and by every built-in law with the table's Kalker
coefficients. Printed per law: the force error |F_law - F_exact| / (mu N) and the spin moment's
|M_law - M_exact| / (mu N c), median, p95 and largest; also over the cases with |psi^| >= 0.5.

Usage: ``python tools/creep_law_accuracy.py [--cases 300] [--elements 40] [--json FILE]``
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _report import report  # noqa: E402

from contact_tables import hertz, rolling  # noqa: E402
from dynamics.creep import CREEP_LAWS  # noqa: E402

G, NU, MU, LOAD = 8.0e10, 0.28, 0.3, 8e4
C = 6e-3  # sqrt(a b) [m]


def _statistics(errors: np.ndarray) -> dict[str, float]:
    return {"median": float(np.median(errors)), "p95": float(np.percentile(errors, 95)), "max": float(errors.max())}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=300)
    parser.add_argument("--elements", type=int, default=40)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    ratios = np.exp(rng.uniform(np.log(0.2), np.log(5.0), args.cases))
    normalised = np.column_stack([rng.uniform(-1.5, 1.5, (args.cases, 2)), rng.uniform(-2.0, 2.0, args.cases)])
    names = list(CREEP_LAWS)
    force_errors = {name: [] for name in names}
    moment_errors = {name: [] for name in names}
    started = time.perf_counter()
    for ratio, (xi_hat, eta_hat, psi_hat) in zip(ratios, normalised, strict=True):
        a, b = C * np.sqrt(ratio), C / np.sqrt(ratio)
        coefficients = {k: float(v[0]) for k, v in hertz.kalker_coefficients(np.array([a]), np.array([b]), NU).items()}
        xi = 3 * MU * LOAD * xi_hat / (G * C * C * coefficients["c11"])
        eta = 3 * MU * LOAD * eta_hat / (G * C * C * coefficients["c22"])
        spin = MU * LOAD * psi_hat / (G * C**3 * coefficients["c23"])
        grid = rolling.hertz_grid(a, b, elements=args.elements)
        exact = rolling.solve_rolling(rolling.hertz_pressure(grid, a, b, LOAD, G, NU), (xi, eta), spin, MU,
                                      tolerance=1e-6)  # fmt: skip
        for name in names:
            fx, fy, mz = CREEP_LAWS[name].function(a, b, *coefficients.values(), G, MU, LOAD, xi, eta, spin)
            force_errors[name].append(np.hypot(fx - exact.force_x, fy - exact.force_y) / (MU * LOAD))
            moment_errors[name].append(abs(mz - exact.moment_z) / (MU * LOAD * C))
    spinning = np.abs(normalised[:, 2]) >= 0.5
    figures: dict[str, object] = {"cases": args.cases, "elements": args.elements,
                                  "solver seconds": time.perf_counter() - started}  # fmt: skip
    for name in names:
        forces, moments = np.array(force_errors[name]), np.array(moment_errors[name])
        figures[f"{name} |dF|/(mu N)"] = _statistics(forces)
        figures[f"{name} |dF|/(mu N), |psi^| >= 0.5"] = _statistics(forces[spinning])
        figures[f"{name} |dMz|/(mu N c)"] = _statistics(moments)
    report(figures, args.json, width=48)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
