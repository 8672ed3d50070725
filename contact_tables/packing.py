"""Turn an :class:`~contact_tables.assembly.Assembly` into the arrays the search kernels take.

Two representations of each profile (DESIGN.md section 4): the geometry, an interpolating
cubic spline in arc length split at the kinks (so the flange root and other corners are
kept), and a transverse curvature smoothed over ``curvature_wavelength`` (comparable to the
contact-patch width) for Hertz. Layouts: :mod:`contact_tables._kernels.search`.
"""

from __future__ import annotations

import numpy as np

from profiles_db import Profile
from profiles_db.curation import curvature, sample_points, smooth_curve

from ._kernels import search
from ._kernels.search import PackedAssembly
from .assembly import SIDES, Assembly
from .errors import AssemblyError

__all__ = ["pack", "STATION_SPACING", "RAIL_STEP", "CURVATURE_WAVELENGTH", "PROMINENCE"]

#: Defaults of the sampling (also those of :class:`contact_tables.ScanSpec`). [m]
STATION_SPACING = 1e-4
RAIL_STEP = 2.5e-5
CURVATURE_WAVELENGTH = 5e-3
#: Default prominence of a contact candidate. [m]
PROMINENCE = 5e-6


def _wheel_rows(
    profile: Profile, offset: float, radius: float, spacing: float, wavelength: float, noise_wavelength: float
) -> np.ndarray:
    curve = smooth_curve(profile, noise_wavelength)
    t = sample_points(curve, spacing)
    s, z = curve.evaluate(t)
    tangents = []
    for side in ("right", "left"):
        ds, dz = curve.evaluate(t, 1, side=side)
        norm = np.hypot(ds, dz)
        tangents += [ds / norm, dz / norm]
    smoothed = smooth_curve(profile, wavelength)
    kappa = -smoothed.curvature(np.clip(t, 0.0, smoothed.length))  # convex (towards the rail) positive
    return np.vstack([t, offset + s, radius + z, *tangents, kappa])


def _rail_rows(placed: Profile, step: float, wavelength: float, noise_wavelength: float) -> tuple[float, np.ndarray]:
    """Upper envelope of a placed rail on a uniform track-y grid: h, h', curvature, flag.

    Returns the grid start [m] and the rows. Where the profile runs backwards (an undercut
    gauge face) or more than one part of it lies over a grid point, the point is flagged
    ill-conditioned (1); where no rail lies under it, 2.
    """
    curve = smooth_curve(placed, noise_wavelength)
    u = sample_points(curve, min(step / 4, 5e-6))
    s, _ = curve.evaluate(u)
    ds, _ = curve.evaluate(u, 1)
    start = np.floor(s.min() / step) * step
    grid = start + step * np.arange(int(np.ceil((s.max() - start) / step)) + 1)
    height = np.full(grid.size, -np.inf)
    slope = np.zeros(grid.size)
    cover = np.zeros(grid.size, dtype=int)
    rising = ds > 1e-4
    for piece in np.split(np.arange(u.size), np.flatnonzero(np.diff(rising.astype(int)) != 0) + 1):
        if not rising[piece[0]] or piece.size < 2:
            backwards = piece[ds[piece] < -1e-4]
            if backwards.size:
                cover[(grid >= s[backwards].min()) & (grid <= s[backwards].max())] += 1
            continue
        inside = (grid >= s[piece[0]]) & (grid <= s[piece[-1]])
        uu = np.interp(grid[inside], s[piece], u[piece])
        for _ in range(3):  # Newton on s(u) = y, on the spline itself
            su, _ = curve.evaluate(uu)
            dsu, _ = curve.evaluate(uu, 1)
            uu = np.clip(uu - (su - grid[inside]) / dsu, u[piece[0]], u[piece[-1]])
        hz = curve.evaluate(uu)[1]
        dsu, dzu = curve.evaluate(uu, 1)
        higher = hz > height[inside]
        index = np.flatnonzero(inside)[higher]
        height[index] = hz[higher]
        slope[index] = (dzu / dsu)[higher]
        cover[inside] += 1
    flag = np.zeros(grid.size)
    flag[(cover > 1) | (np.abs(slope) > search.STEEP_SLOPE)] = 1.0
    flag[~np.isfinite(height)] = 2.0
    height[~np.isfinite(height)] = -search.BIG
    s_smooth, _, kappa_smooth = curvature(placed, wavelength, step)
    order = np.argsort(s_smooth)
    kappa = np.interp(grid, s_smooth[order], kappa_smooth[order])
    return float(start), np.vstack([height, slope, kappa, flag])


def _same_points(profile: Profile, other: Profile) -> bool:
    """Whether two profiles have the same points (then their packed rows are the same)."""
    return np.array_equal(profile.s, other.s) and np.array_equal(profile.z, other.z)


def pack(
    assembly: Assembly,
    station_spacing: float = STATION_SPACING,
    rail_step: float = RAIL_STEP,
    curvature_wavelength: float = CURVATURE_WAVELENGTH,
    geometry_wavelength: float = 0.0,
) -> PackedAssembly:
    """Pack an assembly for the search kernels.

    Parameters
    ----------
    assembly : Assembly
        The wheelset and track.
    station_spacing : float
        Arc-length spacing of the wheel stations. [m]
    rail_step : float
        Spacing of the rail's track-y grid. [m]
    curvature_wavelength : float
        Smoothing wavelength of the transverse curvatures used for Hertz. [m]
    geometry_wavelength : float
        Noise filter of the geometry itself (0: the profiles as given, kinks always kept);
        1-2 mm removes the measurement noise of MiniProf-type profiles, whose tiny dips
        would otherwise be genuine contact minima and jumps. [m]

    Returns
    -------
    PackedAssembly
    """
    wheel_profiles = [assembly.wheel_profile(side) for side in SIDES]
    radii = [assembly.radius(side) for side in SIDES]
    placed_rails = []
    for side in SIDES:
        placement = assembly.placement(side)
        used = placement.profile
        placed_rails.append(used.replace(s=placement.lateral_offset + used.s, z=placement.vertical_offset + used.z))
    wheels = [_wheel_rows(wheel_profiles[0], assembly.wheel_offset, radii[0], station_spacing, curvature_wavelength,
                          geometry_wavelength)]  # fmt: skip
    rails = [_rail_rows(placed_rails[0], rail_step, curvature_wavelength, geometry_wavelength)]
    # A right side like the left (a symmetric assembly) takes the left's rows.
    if radii[1] == radii[0] and _same_points(wheel_profiles[1], wheel_profiles[0]):
        wheels.append(wheels[0])
    else:
        wheels.append(_wheel_rows(wheel_profiles[1], assembly.wheel_offset, radii[1], station_spacing,
                                  curvature_wavelength, geometry_wavelength))  # fmt: skip
    if _same_points(placed_rails[1], placed_rails[0]):
        rails.append(rails[0])
    else:
        rails.append(_rail_rows(placed_rails[1], rail_step, curvature_wavelength, geometry_wavelength))
    n_max = max(w.shape[1] for w in wheels)
    m_max = max(r[1].shape[1] for r in rails)
    wheel = np.zeros((2, 8, n_max))
    rail = np.zeros((2, 4, m_max))
    rail[:, search.RFLAG, :] = 2.0
    for k, rows in enumerate(wheels):
        wheel[k, :, : rows.shape[1]] = rows
    for k, (_, rows) in enumerate(rails):
        rail[k, :, : rows.shape[1]] = rows
    for k, side in enumerate(SIDES):
        if not np.any(wheels[k][search.ET0] > 0.1):
            raise AssemblyError(f"wheel_{side}: no part of the profile faces the rail")
    return PackedAssembly(
        wheel=np.ascontiguousarray(wheel),
        wheel_count=np.array([w.shape[1] for w in wheels], dtype=np.int64),
        wheel_offset=np.full(2, assembly.wheel_offset),
        rail=np.ascontiguousarray(rail),
        rail_start=np.array([r[0] for r in rails]),
        rail_step=np.full(2, rail_step),
        rail_count=np.array([r[1].shape[1] for r in rails], dtype=np.int64),
    )
