"""Creep-force tables from the exact theory: Kalker's forces over normalised creepages, for fast online use.

Kalker's own idea (USETAB, ``shared/reference/rolling-contact.md`` section 5), built with
:mod:`contact_tables.rolling`::

    from contact_tables import creep_table
    table = creep_table.build_creep_table(elements=20)      # xarray.Dataset, on dask
    creep_table.write_creep_table(table, "creep.nc")        # atomic
    creep_table.open_creep_table("creep.nc")

A build can keep each ratio's forces as it finishes (``parts=FOLDER``, the default of
``wheelrail creep-table``): an interrupted build started again with the same settings and
folder solves only the ratios it lacks.

Similarity: for a quasi-identical Hertzian contact with constant friction, ``F / (mu N)`` and
``M_z / (mu N c)`` depend only on ``a/b``, ``nu`` and the normalised creepages ``xi^ = -G c^2
C11 xi / (3 mu N)``, ``eta^ = -G c^2 C22 eta / (3 mu N)`` and ``psi^ = -G c^3 C23 phi / (mu N)``
(``c^2 = a b``; Kalker's C of :func:`contact_tables.hertz.kalker_coefficients`), so that
``F_x / (mu N) = 3 xi^`` at small creepage. A table holds them over ``a/b`` (log-spaced) and
the normalised creepage in spherical coordinates: its size ``m = |(xi^, eta^, psi^)|``
compactified as ``t = m`` up to 1 and ``2 - 1/m`` beyond (full slip at ``t = 2``, solved at
``m = 1e6``), the creepage's direction ``theta = atan2(eta^, xi^)`` over [0, pi/2] and the
spin's share ``chi = asin(psi^ / m)`` over [-pi/2, pi/2]. So full slip keeps its direction,
which alone sets the forces there, and near rest the forces are ``t`` times a function of the
angles. The symmetries give the other signs (F_x is odd in xi, F_y and M_z even; ``(eta, phi)
-> -(eta, phi)`` flips F_y and M_z). The force is stored along and across the direction it
takes at full slip without spin, ``beta = atan2(eta^ / C22, xi^ / C11)``, where it is (1, 0):
interpolated between directions it keeps its size. Each case is solved on Hertz's pressure
prescribed over ``elements`` across the ellipse (the same discretisation for every entry, so
its error is smooth, not staircase noise).
"""

from __future__ import annotations

import hashlib
import json
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr

from profiles_db.io import atomic_output

from . import rolling
from .build import builder_fingerprint, progress_bar, software_version
from .errors import TableSchemaError
from .hertz import kalker_coefficients
from .io import load_netcdf, write_netcdf

__all__ = [
    "DEFAULT_RATIOS",
    "DEFAULT_T",
    "DEFAULT_ANGLES",
    "DEFAULT_SPIN_ANGLES",
    "FULL_SLIP",
    "build_creep_table",
    "normalised_from_t",
    "t_from_normalised",
    "write_creep_table",
    "open_creep_table",
]

#: Ellipse ratios a/b of the default table, log-spaced over 0.1 .. 10 (a contact table's ratios
#: lie within; beyond, the table's nearest ratio is used).
DEFAULT_RATIOS = np.round(np.exp(np.linspace(np.log(0.1), np.log(10.0), 17)), 6)
#: Nodes of the compactified size of the normalised creepage.
DEFAULT_T = np.round(np.linspace(0.0, 2.0, 17), 12)
#: Nodes of the creepage's direction theta and of the spin's share chi, every 10 degrees. [rad]
DEFAULT_ANGLES = np.deg2rad(np.arange(0, 91, 10))
DEFAULT_SPIN_ANGLES = np.deg2rad(np.arange(-90, 91, 10))
#: The normalised creepage standing for full slip at t = 2.
FULL_SLIP = 1e6
TABLE_KIND = "creep_forces"
#: The material and load a table is solved at: any, since the results are normalised. [Pa], [N], [m]
_G, _LOAD, _C = 8e10, 1e5, 5e-3
_FRICTION = 0.3
VARIABLES = {
    "force_along": "F / (mu N) along the full-slip direction beta = atan2(eta^ / C22, xi^ / C11)",
    "force_across": "F / (mu N) across it (beta + pi/2)",
    "moment_z": "M_z / (mu N c)",
}
DIMS = ("ratio", "t_size", "angle", "spin_angle")
#: Kalker's coefficients of each ratio, stored over ``ratio`` (float64): the normalisation's, and
#: the linear theory the creep law ``exact_table`` adds near rest.
COEFFICIENTS = ("c11", "c22", "c23", "c33")


def normalised_from_t(t: np.ndarray) -> np.ndarray:
    """The normalised size of a compactified ``t``: ``t`` up to 1, ``1 / (2 - t)`` beyond, FULL_SLIP at 2, signed."""
    t = np.asarray(t, dtype=np.float64)
    size = np.abs(t)
    with np.errstate(divide="ignore"):
        value = np.where(size <= 1.0, size, np.minimum(1.0 / (2.0 - size), FULL_SLIP))
    return np.sign(t) * value


def t_from_normalised(value: np.ndarray) -> np.ndarray:
    """The compactified ``t`` of a normalised size (the inverse: ``2 - 1/|value|`` beyond 1, sign kept)."""
    value = np.asarray(value, dtype=np.float64)
    size = np.abs(value)
    with np.errstate(divide="ignore"):
        return np.sign(value) * np.where(size <= 1.0, size, 2.0 - 1.0 / size)


def _full_slip_direction(theta: float, c11: float, c22: float) -> float:
    """The direction beta of the force at full slip without spin, for the creepage direction theta. [rad]

    The physical creepages are ``-(xi^ / C11, eta^ / C22)`` times one factor, and a fully
    slipping contact's force opposes them: along ``(cos theta / C11, sin theta / C22)``.
    """
    return float(np.arctan2(np.sin(theta) / c22, np.cos(theta) / c11))


def _rotated(fx: float, fy: float, beta: float) -> tuple[float, float]:
    """``(fx, fy)`` along and across the direction ``beta``."""
    return fx * np.cos(beta) + fy * np.sin(beta), -fx * np.sin(beta) + fy * np.cos(beta)


def _coefficients(ratios: np.ndarray, poisson_ratio: float) -> np.ndarray:
    """Kalker's C11, C22, C23, C33 of each ellipse ratio (:func:`contact_tables.hertz.kalker_coefficients`): (4, n)."""
    coefficients = kalker_coefficients(_C * np.sqrt(ratios), _C / np.sqrt(ratios), poisson_ratio)
    return np.array([coefficients[k] for k in COEFFICIENTS], dtype=np.float64)


def _ratio_slab(ratio: float, t_nodes: np.ndarray, angles: np.ndarray, spin_angles: np.ndarray,
                poisson_ratio: float, elements: int, tolerance: float) -> np.ndarray:  # fmt: skip
    """The normalised forces (3, t, angle, spin angle) of one ellipse ratio."""
    a, b = _C * np.sqrt(ratio), _C / np.sqrt(ratio)
    c11, c22, c23, _ = _coefficients(np.array([ratio]), poisson_ratio)[:, 0]
    grid = rolling.hertz_grid(a, b, elements=elements)
    normal = rolling.hertz_pressure(grid, a, b, _LOAD, _G, poisson_ratio)
    scale = _FRICTION * _LOAD
    out = np.zeros((3, t_nodes.size, angles.size, spin_angles.size))
    for i, size in enumerate(normalised_from_t(t_nodes)):
        if size == 0.0:
            continue  # at rest: no force
        for j, theta in enumerate(angles):
            for k, chi in enumerate(spin_angles):
                xi_hat, eta_hat = size * np.cos(chi) * np.cos(theta), size * np.cos(chi) * np.sin(theta)
                psi_hat = size * np.sin(chi)
                xi = -3.0 * scale * xi_hat / (_G * _C * _C * c11)
                eta = -3.0 * scale * eta_hat / (_G * _C * _C * c22)
                spin = -scale * psi_hat / (_G * _C**3 * c23)
                result = rolling.solve_rolling(normal, (xi, eta), spin, _FRICTION, tolerance=tolerance)
                along, across = _rotated(result.force_x, result.force_y, _full_slip_direction(theta, c11, c22))
                out[:, i, j, k] = along / scale, across / scale, result.moment_z / (scale * _C)
    return out


def build_creep_table(ratios=DEFAULT_RATIOS, t_nodes=DEFAULT_T, angles=DEFAULT_ANGLES, spin_angles=DEFAULT_SPIN_ANGLES,
                      poisson_ratio: float = 0.28, elements: int = 20, tolerance: float = 1e-6, *,
                      workers: int | None = None, client=None, scheduler: str | None = None,
                      parts: str | Path | None = None, progress: bool = True) -> xr.Dataset:  # fmt: skip
    """The exact theory's normalised creep forces over ``ratios`` (a/b) and the normalised creepages' coordinates.

    Parameters
    ----------
    ratios : array_like
        Ellipse ratios a/b, increasing. [1]
    t_nodes : array_like
        Nodes of the compactified size of the normalised creepage, increasing from 0 to 2
        (module docstring). [1]
    angles, spin_angles : array_like
        Nodes of the creepage's direction theta, increasing over 0 .. pi/2 (both ends), and of
        the spin's share chi over -pi/2 .. pi/2. [rad]
    poisson_ratio : float
        nu of both bodies. [1]
    elements : int
        Elements across each axis of the ellipse. [1]
    tolerance : float
        The solver's stopping rule (:func:`contact_tables.rolling.solve_rolling`). [1]
    workers : int, optional
        0: solve in this process; else one ratio per task on a dask ``LocalCluster`` of that
        many one-thread processes (default one per core), or on ``client`` / ``scheduler``.
    parts : path, optional
        A folder (created if missing) that keeps each ratio's forces as soon as they are solved,
        one ``.npy`` file per ratio named by the sha256 of its settings and the builder's code;
        ratios already there are read instead of solved, so an interrupted build continues.
    progress : bool
        A progress bar of ratios done.

    Returns
    -------
    xarray.Dataset
        ``force_along``, ``force_across``, ``moment_z`` over (ratio, t_size, angle, spin_angle), with provenance.

    Raises
    ------
    ValueError
        If the nodes are not as described.
    """
    ratios = np.asarray(ratios, dtype=np.float64)
    t_nodes = np.asarray(t_nodes, dtype=np.float64)
    if ratios.ndim != 1 or ratios.size < 2 or np.any(np.diff(ratios) <= 0) or ratios[0] <= 0:
        raise ValueError(f"ratios must be two or more increasing positive a/b values (got {ratios})")
    if t_nodes.ndim != 1 or t_nodes.size < 2 or t_nodes[0] != 0 or t_nodes[-1] != 2 or np.any(np.diff(t_nodes) <= 0):
        raise ValueError(f"t_nodes must increase from 0 to 2 (got {t_nodes}); e.g. numpy.linspace(0, 2, 17)")
    angles = _angle_nodes(angles, 0.0, "angles")
    spin_angles = _angle_nodes(spin_angles, -0.5 * np.pi, "spin_angles")
    started = time.perf_counter()
    arguments = (t_nodes, angles, spin_angles, float(poisson_ratio), int(elements), float(tolerance))
    kept = _KeptSlabs(parts, ratios, arguments)
    slabs = kept.read()
    missing = [n for n in range(ratios.size) if n not in slabs]
    bar = progress_bar(ratios.size, progress, unit="ratio", desc="creep table")
    bar.update(len(slabs))
    if workers == 0:
        for n in missing:
            slabs[n] = kept.keep(n, _ratio_slab(float(ratios[n]), *arguments))
            bar.update(1)
    elif missing:
        from dask.distributed import as_completed

        from .batch import close_owned, dask_client

        client, owned = dask_client(client, scheduler, workers)
        try:
            futures = {client.submit(_ratio_slab, float(ratios[n]), *arguments, pure=False): n for n in missing}
            for future in as_completed(futures):
                slabs[futures[future]] = kept.keep(futures[future], future.result())
                bar.update(1)
        finally:
            if owned:
                close_owned(client)
    bar.close()
    values = np.stack([slabs[n] for n in range(ratios.size)], axis=1)  # (3, ratio, t_size, angle, spin_angle)
    coefficients = _coefficients(ratios, float(poisson_ratio))
    table = xr.Dataset(
        {**{name: (DIMS, values[n], {"long_name": meaning, "units": "1"}) for n, (name, meaning) in
            enumerate(VARIABLES.items())},
         **{name: ("ratio", coefficients[n], {"long_name": f"Kalker's {name.upper()} (the normalisation's)",
                                              "units": "1"}) for n, name in enumerate(COEFFICIENTS)}},
        coords={"ratio": ("ratio", ratios, {"long_name": "ellipse ratio a/b", "units": "1"}),
                "t_size": ("t_size", t_nodes, {"long_name": "compactified size of the normalised creepage",
                                               "units": "1"}),
                "angle": ("angle", angles, {"long_name": "direction of the normalised creepage, atan2(eta^, xi^)",
                                            "units": "rad"}),
                "spin_angle": ("spin_angle", spin_angles, {"long_name": "share of the spin, asin(psi^ / m)",
                                                           "units": "rad"})},
    )  # fmt: skip
    table.attrs.update({
        "table_kind": TABLE_KIND,
        "title": "Kalker's exact creep forces over normalised creepages (contact_tables.rolling)",
        "method": "CONTACT's discretisation: Hertz's pressure on elements whose centres lie in the ellipse, steady "
                  "rolling by block Gauss-Seidel, spin lever dx/6; quasi-identical bodies",
        "poisson_ratio": float(poisson_ratio),
        "elements": int(elements),
        "tolerance": float(tolerance),
        "full_slip": FULL_SLIP,
        "normalisation": "xi^ = -G c^2 C11 xi / (3 mu N), eta^ = -G c^2 C22 eta / (3 mu N), psi^ = -G c^3 C23 phi / "
                         "(mu N), c^2 = a b, C of contact_tables.hertz.kalker_coefficients; m = |(xi^, eta^, psi^)|, "
                         "t_size = m up to 1 and 2 - 1/m beyond, angle = atan2(eta^, xi^), spin_angle = asin(psi^/m)",
        "software_version": software_version(),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "build_seconds": round(time.perf_counter() - started, 3),
    })  # fmt: skip
    return table


class _KeptSlabs:
    """The ratios' forces kept in a ``parts`` folder (:func:`build_creep_table`), or nothing kept for ``None``."""

    def __init__(self, folder: str | Path | None, ratios: np.ndarray, arguments: tuple) -> None:
        self.folder = None if folder is None else Path(folder)
        if self.folder is None:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        t_nodes, angles, spin_angles, *settings = arguments
        common = {"t": t_nodes.tolist(), "angles": angles.tolist(), "spin_angles": spin_angles.tolist(),
                  "settings": settings, "code": builder_fingerprint()}  # fmt: skip
        self.paths = [self.folder / f"ratio-{_sha256({**common, 'ratio': float(r)})[:20]}.npy" for r in ratios]
        self.shape = (3, t_nodes.size, angles.size, spin_angles.size)

    def read(self) -> dict[int, np.ndarray]:
        """The kept slabs of these settings by ratio index (a file that does not read as one is solved again)."""
        if self.folder is None:
            return {}
        slabs = {}
        for n, path in enumerate(self.paths):
            try:
                slab = np.load(path)
            except (OSError, ValueError):
                continue
            if slab.shape == self.shape and np.all(np.isfinite(slab)):
                slabs[n] = slab
        return slabs

    def keep(self, n: int, slab: np.ndarray) -> np.ndarray:
        """Write ratio ``n``'s ``slab`` atomically (if a folder is kept); returns it."""
        if self.folder is not None:
            with atomic_output(self.paths[n]) as temporary, open(temporary, "wb") as file:
                np.save(file, slab)
        return slab


def _sha256(settings: dict) -> str:
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()


def _angle_nodes(nodes, low: float, name: str) -> np.ndarray:
    """Angle nodes increasing from ``low`` to pi/2 (both ends), else ``ValueError``."""
    nodes = np.asarray(nodes, dtype=np.float64)
    ends = nodes.ndim == 1 and nodes.size >= 2 and np.allclose(nodes[[0, -1]], [low, 0.5 * np.pi], rtol=0, atol=1e-12)
    if not ends or np.any(np.diff(nodes) <= 0):
        raise ValueError(f"{name} must increase from {low:g} to pi/2 rad (got {nodes})")
    return nodes


def _check(table: xr.Dataset, source: str) -> xr.Dataset:
    """The table if it is a creep table (its kind, variables and axes), else :class:`TableSchemaError`."""
    if table.attrs.get("table_kind") != TABLE_KIND:
        kind = table.attrs.get("table_kind")
        raise TableSchemaError(f"{source}: not a creep table (table_kind {kind!r}); build one with "
                               "contact_tables.creep_table.build_creep_table or 'wheelrail creep-table'")  # fmt: skip
    for name in VARIABLES:
        if name not in table or table[name].dims != DIMS:
            raise TableSchemaError(f"{source}: {name} over {DIMS} is missing; rebuild the table")
        if not np.all(np.isfinite(table[name].values)):
            raise TableSchemaError(f"{source}: {name} has non-finite values; rebuild the table")
    for name in COEFFICIENTS:
        if name not in table or table[name].dims != ("ratio",):
            raise TableSchemaError(f"{source}: {name} over ratio is missing (a table of an older version); rebuild it")
    return table


def write_creep_table(table: xr.Dataset, path: str | Path) -> Path:
    """Check ``table`` and write it to ``path`` atomically (an interrupted write leaves the previous file).

    The forces are stored as float32: 7 digits, far finer than the table's interpolation.
    """
    _check(table, str(path))
    return write_netcdf(table, path, {name: {"zlib": True, "dtype": "float32"} for name in VARIABLES})


def open_creep_table(path: str | Path) -> xr.Dataset:
    """Open and check a creep table.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    TableSchemaError
        Not a readable creep table.
    """
    return _check(load_netcdf(path, "creep table"), str(path))
