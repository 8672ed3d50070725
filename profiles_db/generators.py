"""Analytic profile generators: standard wheels and rails, and exact test shapes.

The standards define their profiles in millimetres; each generator evaluates the
definition in mm and returns a :class:`~profiles_db.profile.Profile` in metres, in the
profile frame (``docs/conventions.md``). Sources of every coefficient:
``shared/reference/wheel-profiles.md`` (S1002 after Netter/DLR, EN 13715:2020,
EN 15302:2021 Annex I wheels) and ``shared/reference/rail-profiles.md`` (EN 13674-1
tangent-arc chains, EN 15302:2021 Rail A).
"""

from __future__ import annotations

import numpy as np

from .profile import Profile, check_inclination

__all__ = [
    "s1002_height",
    "s1002",
    "en13715",
    "en15302_wheel",
    "en15302_wheel_height",
    "en15302_rail_a",
    "rail_a_height",
    "rail_60e1",
    "rail_54e1",
    "rail_60e2",
    "incline",
    "cone",
    "circular_wheel",
    "circular_rail",
    "EN15302_WHEELS",
]

_MM = 1e-3
_STEP_MM = 0.1

# ----------------------------------------------------------------------------------------
# S1002 (wheel-profiles.md section 1): sections A-H, S in mm, flange at negative S.
_S1002_BREAKS = (-70.0, -62.764705882, -49.662510381, -39.764473993, -38.426669071, -35.0, -26.0, 32.15796, 60.0)
_B = (
    0.0,
    -3.358537058e-02,
    1.565681624e-03,
    -2.810427944e-05,
    5.844240864e-08,
    -1.562379023e-08,
    5.309217349e-15,
    -5.957839843e-12,
    2.646656573e-13,
)
_C = (
    -4.320221063e03,
    -1.038384026e03,
    -1.065501873e02,
    -6.051367875,
    -2.054332446e-01,
    -4.169739389e-03,
    -4.687195829e-05,
    -2.252755540e-07,
)


def _s1002_mm(S: np.ndarray) -> np.ndarray:
    S = np.asarray(S, dtype=np.float64)
    sections = [
        lambda x: 9.519259302 + np.sqrt(np.maximum(20.5**2 - (x + 49.5) ** 2, 0.0)),  # H
        lambda x: 16.0 + np.sqrt(np.maximum(12.0**2 - (x + 55.0) ** 2, 0.0)),  # G
        lambda x: 8.834924130 + np.sqrt(np.maximum(20.0**2 - (x + 58.558326413) ** 2, 0.0)),  # F
        lambda x: -93.576667419 - 2.747477419 * x,  # E
        lambda x: 16.446 - np.sqrt(np.maximum(13.0**2 - (x + 26.210665) ** 2, 0.0)),  # D
        lambda x: np.polynomial.polynomial.polyval(x, _C),  # C
        lambda x: np.polynomial.polynomial.polyval(x, _B),  # B
        lambda x: 1.364323640 - 0.066666667 * x,  # A
    ]
    index = np.clip(np.searchsorted(_S1002_BREAKS, S, side="right") - 1, 0, len(sections) - 1)
    out = np.empty_like(S)
    for k, section in enumerate(sections):
        mask = index == k
        out[mask] = section(S[mask])
    return out


def s1002_height(s: np.ndarray) -> np.ndarray:
    """Radius increase of the S1002 wheel profile.

    Parameters
    ----------
    s : float or ndarray
        Lateral coordinate in the profile frame, -0.070 to 0.060. [m]

    Returns
    -------
    ndarray
        Radius increase over the tape circle. [m]

    Notes
    -----
    Sections A-H of the S1002 definition after H. Netter (DLR), as tabulated in
    ``reference/wheel-profiles.md`` section 1.

    Examples
    --------
    >>> round(float(s1002_height(-0.055)) * 1e3, 6)  # flange height [mm]
    28.0
    """
    return _s1002_mm(np.asarray(s, dtype=np.float64) / _MM) * _MM


def _grid_mm(breaks: tuple[float, ...] | list[float], step: float = _STEP_MM) -> np.ndarray:
    """A grid of about ``step`` spacing that contains every break point exactly."""
    pieces = [np.array([breaks[0]])]
    for start, stop in zip(breaks[:-1], breaks[1:], strict=True):
        count = max(1, int(np.ceil((stop - start) / step - 1e-9)))
        pieces.append(np.linspace(start, stop, count + 1)[1:])
    return np.concatenate(pieces)


def s1002(step: float = 1e-4) -> Profile:
    """The S1002 wheel profile, flange back (s = -70 mm) to the outer slope end (+60 mm).

    Parameters
    ----------
    step : float
        Approximate spacing of the points in ``s``; every section end is a point. [m]
    """
    S = _grid_mm(_S1002_BREAKS, step / _MM)
    return Profile(
        name="S1002",
        kind="wheel",
        s=S * _MM,
        z=_s1002_mm(S) * _MM,
        metadata={
            "source": "generator: S1002 after H. Netter (DLR), reference/wheel-profiles.md section 1",
            "transforms": ["generated analytically"],
        },
    )


# ----------------------------------------------------------------------------------------
# EN 13715:2020 S1002 family (wheel-profiles.md section 2): flange points and tables.
_TABLE_C1 = np.array(
    """6.867 6.432 6.038 5.681 5.357 5.062 4.793 4.547 4.321 4.114 3.922 3.743 3.576
3.419 3.270 3.129 2.994 2.865 2.741 2.623 2.509 2.401 2.297 2.197 2.101 2.008 1.920 1.834 1.752
1.673 1.597 1.523 1.452 1.384 1.318 1.254 1.193 1.134 1.076 1.021 0.967 0.916 0.866 0.818 0.771
0.726 0.682 0.640 0.600 0.561 0.523 0.486 0.451 0.417 0.384 0.352 0.322 0.292 0.264 0.237 0.211
0.185 0.161 0.138 0.116 0.094 0.074 0.054 0.035 0.017""".split(),
    dtype=float,
)
_TABLE_C2 = np.array(
    """0.0 -0.016 -0.032 -0.047 -0.061 -0.075 -0.087 -0.100 -0.111 -0.122 -0.132
-0.142 -0.151 -0.160 -0.168 -0.176 -0.183 -0.190 -0.196 -0.203 -0.208 -0.214 -0.219 -0.224 -0.229
-0.234 -0.238 -0.242 -0.247 -0.251 -0.256 -0.260 -0.265 -0.269 -0.274 -0.280 -0.285 -0.291 -0.298
-0.304 -0.312 -0.320 -0.328 -0.338 -0.348 -0.358 -0.370 -0.382 -0.396 -0.410 -0.426 -0.443 -0.460
-0.479 -0.499 -0.521 -0.543 -0.567 -0.592 -0.619 -0.646 -0.675 -0.705 -0.737 -0.769""".split(),
    dtype=float,
)
# Points tabulated at h = 28, 30, 32 mm (linear in h between them), before the -de shift.
_G1 = {28: (-49.663, 26.748), 30: (-47.758, 27.568), 32: (-46.153, 28.108)}
_FM = {28: (-58.558, 8.835), 30: (-60.733, 10.425), 32: (-63.110, 12.558)}
_F1 = {28: (-39.765, 15.675), 30: (-40.530, 17.779), 32: (-41.497, 20.434)}


def _in_h(table: dict, h: float) -> np.ndarray:
    heights = np.array(sorted(table))
    values = np.array([table[k] for k in heights])
    return np.array([np.interp(h, heights, values[:, 0]), np.interp(h, heights, values[:, 1])])


def _flange_top_drop(e: float) -> float:
    """Depression delta(e) of the flange top point S below h. [mm]"""
    if e > 31.5:
        return 0.01 * (32.5 - e)
    if e > 30.5:
        return 0.01 + 0.032 * (31.5 - e)
    if e > 29.5:
        return 0.042 + 0.052 * (30.5 - e)
    return 0.094 + 0.074 * (29.5 - e)


def _arc_z(y: np.ndarray, centre: np.ndarray, radius: float, above: bool) -> np.ndarray:
    root = np.sqrt(np.maximum(radius**2 - (y - centre[0]) ** 2, 0.0))
    return centre[1] + root if above else centre[1] - root


def en13715(
    h: float = 28.0, e: float = 32.5, slope: float = 0.067, width: float = 0.135, step: float = 1e-4
) -> Profile:
    """EN 13715:2020 S1002-family wheel ``S1002 / h / e / slope``.

    Parameters
    ----------
    h : float
        Flange height, 28 to 32. [mm, as the standard's designation]
    e : float
        Flange thickness, 28.5 to 32.5. [mm, as the standard's designation]
    slope : float
        Outer-slope gradient, 0.067 to 0.15. [1]
    width : float
        Wheel width (135 or 140 mm). [m]
    step : float
        Approximate spacing of the points in ``s``. [m]

    Raises
    ------
    ValueError
        A parameter outside the standard's range.

    Notes
    -----
    Flange built from the Annex A points as tangent arcs and a straight flank; running
    surface from Tables C.1/C.2 (0.5 mm steps, cubic interpolation), the D1-T1 zone shifted
    by the flange-thickness reduction, T1-D0 straight (``reference/wheel-profiles.md`` 2).
    """
    from scipy.interpolate import CubicSpline

    for label, value, low, high in (("h", h, 28.0, 32.0), ("e", e, 28.5, 32.5), ("slope", slope, 0.067, 0.15)):
        if not low - 1e-9 <= value <= high + 1e-9:
            raise ValueError(f"EN 13715 {label}={value} is outside the standard's range {low}-{high}")
    de, dh, w = 32.5 - e, h - 28.0, width / _MM
    hm, rim = np.array([-49.5, 9.519 + dh]), np.array([-55.0, 16.0 + dh])
    h1, h2 = np.array([-62.765, 25.149 + dh]), np.array([-70.0, 9.519 + dh])
    top = np.array([-55.0 - de / 2.0, h - _flange_top_drop(e)])
    rem = np.array([-55.0 - de, 16.0 + dh])
    shift = np.array([de, 0.0])
    g1, fm, f1 = _in_h(_G1, h) - shift, _in_h(_FM, h) - shift, _in_h(_F1, h) - shift
    e1, dm, d1 = np.array([-38.427 - de, 12.0]), np.array([-26.211 - de, 16.446]), np.array([-35.0 - de, 6.867])
    t1 = np.array([-0.5 - de, _TABLE_C1[-1]])
    b1 = np.array([32.158, -0.780])
    a1 = np.array([w - 75.0, b1[1] - slope * (w - 75.0 - b1[0])])
    corner = np.array([a1[0] + 5.0, a1[1] - 5.0])
    table_c1 = CubicSpline(d1[0] + 0.5 * np.arange(_TABLE_C1.size), _TABLE_C1)
    table_c2 = CubicSpline(0.5 * np.arange(_TABLE_C2.size + 1).clip(max=64.316), np.append(_TABLE_C2, b1[1]))
    zones = [
        (h2[0], h1[0], lambda y: _arc_z(y, hm, 20.5, True)),
        (h1[0], top[0], lambda y: _arc_z(y, rim, 12.0, True)),
        (top[0], g1[0], lambda y: _arc_z(y, rem, 12.0, True)),
        (g1[0], f1[0], lambda y: _arc_z(y, fm, 20.0 + 0.75 * dh, True)),
        (f1[0], e1[0], lambda y: f1[1] + (y - f1[0]) * (e1[1] - f1[1]) / (e1[0] - f1[0])),
        (e1[0], d1[0], lambda y: _arc_z(y, dm, 13.0, False)),
        (d1[0], t1[0], table_c1),
        (t1[0], 0.0, lambda y: t1[1] * y / t1[0]),
        (0.0, b1[0], table_c2),
        (b1[0], a1[0], lambda y: b1[1] - slope * (y - b1[0])),
        (a1[0], corner[0], lambda y: a1[1] - (y - a1[0])),
    ]
    S = _grid_mm([zone[0] for zone in zones] + [zones[-1][1]], step / _MM)
    z = np.empty_like(S)
    for start, stop, function in zones:
        mask = (S >= start) & (S <= stop)
        z[mask] = function(S[mask])
    name = f"EN13715-S1002-h{h:g}-e{e:g}-{slope * 100:.3g}%"
    return Profile(
        name=name,
        kind="wheel",
        s=S * _MM,
        z=z * _MM,
        metadata={
            "source": "generator: EN 13715:2020 Annex A and Tables C.1/C.2, reference/wheel-profiles.md section 2",
            "transforms": ["generated analytically"],
            "parameters": {"h_mm": h, "e_mm": e, "slope": slope, "width_m": width},
        },
    )


# ----------------------------------------------------------------------------------------
# EN 15302:2021 Annex I reference wheels (wheel-profiles.md section 4). Each zone is
# (start, end, form, parameters): "up"/"down" circles z = zc +/- sqrt(R^2 - (y - yc)^2)
# with parameters (zc, R, yc); "line" z = a + b*(y - y0) with parameters (a, b, y0).
_FLANGE_B = [
    (-70.0, -62.7647, "up", (9.5193, 20.5, -49.5)),
    (-62.7647, -49.6625, "up", (16.0, 12.0, -55.0)),
    (-49.6625, -39.7640, "up", (8.8349, 20.0, -58.5583)),
]
EN15302_WHEELS = {
    "A": [
        (-70.0, -62.7647, "up", (9.51926, 20.5, -49.5)),
        (-62.7647, -49.6625, "up", (16.00065, 12.0, -55.0)),
        (-49.6625, -39.7645, "up", (8.83556, 20.0, -58.5583)),
        (-39.7645, -38.7372, "line", (-93.57685, -2.7475, 0.0)),
        (-38.7372, -29.4591, "down", (17.64215, 14.0, -25.5816)),
        (-29.4591, -10.8749, "down", (97.16493, 96.76055, -2.6594)),
        (-10.8749, 18.4173, "down", (344.50806, 345.0, 18.4173)),
        (18.4173, 30.0, "line", (-0.49194, 0.0, 0.0)),
        (30.0, 60.0, "line", (1.50804, -0.066666, 0.0)),
        (60.0, 65.0, "line", (57.50808, -1.0, 0.0)),
    ],
    "B": _FLANGE_B
    + [
        (-39.7640, -38.7879, "line", (-93.5767, -2.7475, 0.0)),
        (-38.7879, -29.3505, "down", (17.7814, 14.0, -25.6322)),
        (-29.3505, -0.4787, "down", (119.9745, 120.0, 2.5204)),
        (-0.4787, 30.0, "line", (0.0, -0.025, 0.0)),
        (30.0, 60.0, "line", (0.75, -0.05, 0.0)),
        (60.0, 65.0, "line", (57.75, -1.0, 0.0)),
    ],
    "C": [
        (-70.0, -69.4027, "line", (21.39173, 7.11537, -69.40268)),
        (-69.4027, -59.5, "up", (20.00006, 10.0, -59.5)),
        (-59.5, -43.8048, "up", (12.02753, 18.0, -60.4941)),
        (-43.8048, -41.0534, "line", (11.96051, -2.47508685, -41.05339)),
        (-41.0534, -32.3621, "down", (16.830365, 13.0, -29.0)),
        (-32.3621, -17.5870, "down", (100.870534, 100.0, -6.5)),
        (-17.5870, 19.0, "down", (329.45258, 330.0, 19.0)),
        (19.0, 29.0, "line", (-0.54742374, 0.0, 0.0)),
        (29.0, 59.0, "line", (-0.54742374, -0.1, 29.0)),
        (59.0, 65.0, "line", (-3.54742374, -1.0, 59.0)),
    ],
    "H": _FLANGE_B
    + [
        (-39.7640, -38.7220, "line", (-93.5767, -2.7475, 0.0)),
        (-38.7220, -28.3119, "down", (17.6003, 14.0, -25.5663)),
        (-28.3119, -10.2297, "line", (-1.7902, -0.2, 0.0)),
        (-10.2297, 30.0, "line", (0.0, -0.025, 0.0)),
        (30.0, 60.0, "line", (1.251, -0.0667, 0.0)),
        (60.0, 65.0, "line", (57.249, -1.0, 0.0)),
    ],
    "I": [
        (-70.0, -62.7647, "up", (9.51929, 20.5, -49.5)),
        (-62.7647, -49.6625, "up", (16.00054, 12.0, -55.0)),
        (-49.6625, -39.7640, "up", (8.83545, 20.0, -58.5583)),
        (-39.7640, -39.0486, "line", (-93.5767, -2.7475, 0.0)),
        (-39.0486, -29.9231, "down", (18.49733, 14.0, -25.8929)),
        (-29.9231, 5.0, "down", (np.sqrt(14375.0), 120.0, 5.0)),
        (5.0, 30.0, "line", (np.sqrt(14375.0) - 120.0, 0.0, 0.0)),
        (30.0, 60.0, "line", (1.89679, -0.0667, 0.0)),
        (60.0, 65.0, "line", (57.89479, -1.0, 0.0)),
    ],
}


def _zone_z(y: np.ndarray, form: str, parameters: tuple[float, float, float]) -> np.ndarray:
    if form == "line":
        a, b, y0 = parameters
        return a + b * (y - y0)
    zc, radius, yc = parameters
    return _arc_z(y, np.array([yc, zc]), radius, form == "up")


def _zoned_z(zones, y: np.ndarray) -> np.ndarray:
    z = np.full_like(y, np.nan)
    for start, stop, form, parameters in zones:
        mask = (y >= start) & (y <= stop)
        z[mask] = _zone_z(y[mask], form, parameters)
    return z


def en15302_wheel_height(letter: str, s: np.ndarray) -> np.ndarray:
    """Radius increase of EN 15302:2021 reference wheel ``letter`` at ``s`` [m] (NaN outside). [m]"""
    key = _wheel_key(letter)
    return _zoned_z(EN15302_WHEELS[key], np.asarray(s, dtype=np.float64) / _MM) * _MM


def _wheel_key(letter: str) -> str:
    key = letter.upper()
    if key not in EN15302_WHEELS:
        raise ValueError(f"EN 15302 wheel {letter!r} does not exist; use one of {sorted(EN15302_WHEELS)}")
    return key


def en15302_wheel(letter: str, step: float = 1e-4) -> Profile:
    """EN 15302:2021 Annex I reference wheel ``A``, ``B``, ``C``, ``H`` or ``I``.

    Parameters
    ----------
    letter : {"A", "B", "C", "H", "I"}
        Which reference wheel.
    step : float
        Approximate spacing of the points in ``s``. [m]
    """
    key = _wheel_key(letter)
    zones = EN15302_WHEELS[key]
    y = _grid_mm([zone[0] for zone in zones] + [zones[-1][1]], step / _MM)
    z = _zoned_z(zones, y)
    return Profile(
        name=f"EN15302-{key}",
        kind="wheel",
        s=y * _MM,
        z=z * _MM,
        metadata={
            "source": f"generator: EN 15302:2021 Annex I wheel {key}, reference/wheel-profiles.md section 4",
            "transforms": ["generated analytically"],
        },
    )


_RAIL_A_ZONES = [  # depth below the origin (z down), zones z = zc - sqrt(R^2 - (y - yc)^2)
    (-32.6340, -23.2401, 13.0, -19.63949, 15.899044),
    (-23.2401, -7.87490, 80.0, -1.08250, 80.277908),
    (-7.87490, 13.09890, 300.0, 17.59660, 299.483490),
    (13.09890, 28.67090, 80.0, 14.29829, 79.508225),
    (28.67090, 39.27050, 13.0, 26.33535, 13.598369),
]


def rail_a_height(s: np.ndarray) -> np.ndarray:
    """Height of EN 15302:2021 Rail A above its origin at ``s`` [m] (NaN outside). [m]"""
    y = np.asarray(s, dtype=np.float64) / _MM
    depth = np.full_like(y, np.nan)
    for start, stop, radius, yc, zc in _RAIL_A_ZONES:
        mask = (y >= start) & (y <= stop)
        depth[mask] = zc - np.sqrt(np.maximum(radius**2 - (y[mask] - yc) ** 2, 0.0))
    return -depth * _MM


def en15302_rail_a(step: float = 1e-4) -> Profile:
    """EN 15302:2021 Rail A: 60E1 already inclined 1:20, with the standard's own origin.

    Notes
    -----
    Zones of ``reference/rail-profiles.md`` section 2.1 (given as depth, z down; turned
    to z up here). The origin is the standard's, 0.49 mm below the top of the head; the
    gauge reference ``"origin"`` of the assembly measures the gauge 14 mm below it.
    """
    breaks = [zone[0] for zone in _RAIL_A_ZONES] + [_RAIL_A_ZONES[-1][1]]
    s = _grid_mm(breaks, step / _MM) * _MM
    return Profile(
        name="EN15302-RailA",
        kind="rail",
        s=s,
        z=rail_a_height(s),
        inclination=1.0 / 20.0,
        metadata={
            "source": "generator: EN 15302:2021 Annex I.7 Rail A, reference/rail-profiles.md section 2.1",
            "transforms": ["generated analytically", "z turned from depth to height"],
            "origin": "EN 15302 Rail A origin (not the head top)",
        },
    )


# ----------------------------------------------------------------------------------------
# EN 13674-1 rail heads (rail-profiles.md section 1): tangent-arc chains.
def _arc_chain(
    radii: list[float], ends: list[float], flank_slope: float, depth: float, step_mm: float
) -> tuple[np.ndarray, np.ndarray, list[tuple[float, float, float]]]:
    """Field-side half of a rail head, from the top (0, 0) outwards, in mm.

    ``radii`` are the arc radii from the crown out; ``ends`` the lateral ends of all but
    the last arc, which runs until its tangent has the head-side slope ``flank_slope``
    (lateral run per unit depth, 1/20); then a straight flank down to ``depth``.

    Returns
    -------
    x, z : ndarray
        Points of the half head. [mm]
    arcs : list of (centre_x, centre_z, end_x)
        For checking the chain against published centres.
    """
    xs, zs, arcs = [np.array([0.0])], [np.array([0.0])], []
    angle, centre = 0.0, np.array([0.0, -radii[0]])
    for k, radius in enumerate(radii):
        if k > 0:  # tangent continuation: the new centre lies on the same normal
            point = centre + radii[k - 1] * np.array([np.sin(angle), np.cos(angle)])
            centre = point - radius * np.array([np.sin(angle), np.cos(angle)])
        if k < len(ends):
            end_angle = np.arcsin((ends[k] - centre[0]) / radius)
        else:
            end_angle = np.arctan(1.0 / flank_slope)
        count = max(2, int(np.ceil(radius * (end_angle - angle) / step_mm)))
        theta = np.linspace(angle, end_angle, count + 1)[1:]
        xs.append(centre[0] + radius * np.sin(theta))
        zs.append(centre[1] + radius * np.cos(theta))
        arcs.append((float(centre[0]), float(centre[1]), float(xs[-1][-1])))
        angle = end_angle
    x_end, z_end = xs[-1][-1], zs[-1][-1]
    flank_depth = np.arange(-z_end, depth, step_mm)[1:]
    if flank_depth.size == 0 or flank_depth[-1] < depth:
        flank_depth = np.append(flank_depth, depth)
    xs.append(x_end + (flank_depth + z_end) * flank_slope)
    zs.append(-flank_depth)
    return np.concatenate(xs), np.concatenate(zs), arcs


def _rail_from_chain(name: str, radii, ends, depth: float, step: float, inclination: float | None) -> Profile:
    x, z, arcs = _arc_chain(radii, ends, 1.0 / 20.0, depth / _MM, step / _MM)
    s = np.concatenate([-x[:0:-1], x]) * _MM  # gauge side (negative s) first
    heights = np.concatenate([z[:0:-1], z]) * _MM
    profile = Profile(
        name=name,
        kind="rail",
        s=s,
        z=heights,
        metadata={
            "source": f"generator: EN 13674-1 {name} head, reference/rail-profiles.md section 1",
            "transforms": ["generated analytically"],
            "arcs_mm": [list(arc) for arc in arcs],
            "head_width": 2.0 * arcs[-1][2] * _MM,
        },
    )
    return profile if not inclination else incline(profile, inclination)


def rail_60e1(inclination: float | None = None, depth: float = 0.034, step: float = 1e-4) -> Profile:
    """60E1 (UIC 60) rail head: R300, R80, R13, head side 1:20.

    Parameters
    ----------
    inclination : float, optional
        Tangent of the rail inclination (1/40, 1/20); the head turns towards the gauge side.
    depth : float
        How far below the top the head sides are drawn. [m]
    step : float
        Approximate spacing of the points along the curve. [m]
    """
    return _rail_from_chain("60E1", [300.0, 80.0, 13.0], [10.228, 26.0265], depth, step, inclination)


def rail_54e1(inclination: float | None = None, depth: float = 0.034, step: float = 1e-4) -> Profile:
    """54E1 (UIC 54) rail head: R300, R80, R13, head side 1:20 (see :func:`rail_60e1`)."""
    return _rail_from_chain("54E1", [300.0, 80.0, 13.0], [10.012, 24.8635], depth, step, inclination)


def rail_60e2(inclination: float | None = None, depth: float = 0.034, step: float = 1e-4) -> Profile:
    """60E2 rail head: R200, R70, R16, R8, head side 1:20 (see :func:`rail_60e1`)."""
    return _rail_from_chain("60E2", [200.0, 70.0, 16.0, 8.0], [11.889, 24.4565, 35.387], depth, step, inclination)


def incline(rail: Profile, inclination: float) -> Profile:
    """Incline an upright rail: turn it about its origin so the head leans to the gauge side.

    Parameters
    ----------
    rail : Profile
        An upright rail (``inclination is None``).
    inclination : float
        Tangent of the inclination angle, e.g. ``1/40``. [1]

    Returns
    -------
    Profile
        The turned rail, carrying ``inclination`` (so an assembly does not turn it again).

    Notes
    -----
    A counter-clockwise turn by ``atan(inclination)`` in the (s, z) plane: the crown point
    whose normal leaned to the field side by that angle becomes the top, so the top moves
    to the field side (+7.50 mm for 60E1 at 1:40, ``reference/rail-profiles.md`` 2.3).
    """
    if rail.kind != "rail":
        raise ValueError(f"{rail.name!r} is a {rail.kind}; only rails are inclined")
    if rail.inclination is not None:
        raise ValueError(f"{rail.name!r} is already inclined ({rail.inclination:g}); do not incline it twice")
    angle = np.arctan(check_inclination(inclination))
    c, s = np.cos(angle), np.sin(angle)
    turned = rail.with_transform(
        c * rail.s - s * rail.z, s * rail.s + c * rail.z, f"inclined 1:{1 / inclination:g} about the origin"
    )
    return turned.replace(name=f"{rail.name} 1:{1 / inclination:g}", inclination=float(inclination))


# ----------------------------------------------------------------------------------------
# Exact shapes for analytic tests.
def cone(tan_gamma: float, half_width: float = 0.060, step: float = 1e-4) -> Profile:
    """Conical (flangeless) wheel: radius increase ``-tan_gamma * s``.

    Parameters
    ----------
    tan_gamma : float
        Cone slope, the radius growing towards the flange side (negative s). [1]
    half_width : float
        The profile spans ``-half_width`` to ``+half_width``. [m]
    step : float
        Point spacing. [m]

    Examples
    --------
    >>> p = cone(0.05)
    >>> round(float(p.z[0]) * 1e3, 6)  # at s = -60 mm
    3.0
    """
    s = np.linspace(-half_width, half_width, int(round(2 * half_width / step)) + 1)
    return Profile(
        name=f"cone-{tan_gamma:g}",
        kind="wheel",
        s=s,
        z=-tan_gamma * s,
        metadata={"source": "generator: cone", "transforms": ["generated analytically"]},
    )


def _circle_points(radius: float, half_width: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    if half_width >= radius:
        raise ValueError(f"half_width {half_width} m must be below the radius {radius} m")
    s = np.linspace(-half_width, half_width, int(round(2 * half_width / step)) + 1)
    return s, -(radius - np.sqrt(radius**2 - s**2))


def circular_wheel(radius: float, half_width: float = 0.040, step: float = 1e-4) -> Profile:
    """Crowned wheel whose profile is a circle of ``radius`` (convex towards the rail). [m]"""
    s, z = _circle_points(radius, half_width, step)
    return Profile(
        name=f"circular-wheel-R{radius * 1e3:g}",
        kind="wheel",
        s=s,
        z=z,
        metadata={"source": "generator: circle", "transforms": ["generated analytically"]},
    )


def circular_rail(radius: float, half_width: float = 0.030, step: float = 1e-4) -> Profile:
    """Rail head whose profile is a circle of ``radius``, top at the origin. [m]"""
    s, z = _circle_points(radius, half_width, step)
    return Profile(
        name=f"circular-rail-R{radius * 1e3:g}",
        kind="rail",
        s=s,
        z=z,
        metadata={"source": "generator: circle", "transforms": ["generated analytically"]},
    )
