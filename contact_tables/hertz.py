"""Hertz contact ellipses and Kalker's linear creep coefficients (NumPy / SciPy).

Source of every formula and number: ``shared/reference/kalker-hertz.md``.

Hertz (identical elastic materials, Young's modulus E, Poisson's ratio nu):
``A + B`` is the sum of half the principal relative curvatures, ``cos(theta) = |B - A| /
(A + B)``; with ``e`` the ellipse eccentricity and ``K(e)``, ``E(e)`` the complete elliptic
integrals, ``cos(theta) = ((a/b)^2 + 1) E - 2K) / (((a/b)^2 - 1) E)``, the semi-axes are
``m c0`` and ``n c0`` with ``m = (2E / (pi (1 - e^2)))^(1/3)``, ``n = m sqrt(1 - e^2)``,
``c0 = (3 N (1 - nu^2) / (2 E (A + B)))^(1/3)``; the major axis lies along the smaller of
A and B; the approach is ``r (3N / (4 E*))^(2/3) (A + B)^(1/3)``, ``r = 2K / (pi m)``,
``E* = E / (2 (1 - nu^2))``, so ``N = K_H * approach^(3/2)`` with
``K_H = 4 E* / (3 r^(3/2) sqrt(A + B))``.

Kalker: C11, C22, C23 from Kalker's table E.3 as in CONTACT's ``linrol`` (linear in
``g = min(a/b, b/a)`` between rows, quadratic Lagrange interpolation of 1/C in nu through
0, 0.25, 0.5, asymptotic forms below g = 0.1); C33 from the commonly reproduced table,
**unverified** (the fact sheet says so), held at its g = 0.1 row below it.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipe, ellipk

__all__ = ["hertz_coefficients", "hertz_ellipse", "kalker_coefficients"]


def _series_coefficients(terms: int = 56) -> tuple[np.ndarray, np.ndarray]:
    """Series of K and E in the parameter m = e^2, divided by pi/2 (56 terms: below m = 0.5 as 80 to the last bit)."""
    n = np.arange(terms)
    log_binomial = np.cumsum(np.concatenate([[0.0], np.log((2 * n[1:] - 1) / (2 * n[1:]))]))
    k = np.exp(2 * log_binomial)
    e = -k / (2 * n - 1)
    return k, e


def _cos_theta_series() -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of cos(theta)'s numerator (in powers m^(n-1), n >= 1) and denominator (m^n) below m = 0.5."""
    k, e = _series_coefficients()
    c = 2 * e - np.concatenate([[0.0], e[:-1]]) - 2 * k + 2 * np.concatenate([[0.0], k[:-1]])
    return c[1:], e


_NUMERATOR, _DENOMINATOR = _cos_theta_series()


def _cos_theta(m: np.ndarray) -> np.ndarray:
    """cos(theta) of a Hertz ellipse of parameter m = e^2, without cancellation for small m."""
    m = np.asarray(m, dtype=np.float64)
    out = np.empty_like(m)
    small = m < 0.5
    ms = m[small]
    numerator = np.zeros_like(ms)  # by Horner's rule
    for coefficient in _NUMERATOR[::-1]:
        numerator = numerator * ms + coefficient
    denominator = np.zeros_like(ms)
    for coefficient in _DENOMINATOR[::-1]:
        denominator = denominator * ms + coefficient
    out[small] = numerator / denominator
    mb = m[~small]
    big_e, big_k = ellipe(mb), ellipk(mb)
    out[~small] = ((2 - mb) * big_e - 2 * (1 - mb) * big_k) / (mb * big_e)
    return out


def _build_table() -> tuple[np.ndarray, ...]:
    m = np.unique(np.concatenate([np.logspace(-14, np.log10(0.5), 6000), 1 - np.logspace(np.log10(0.5), -15, 6000)]))
    cos_theta = _cos_theta(m)
    log_cos, log_m = np.log(cos_theta), np.log(m)
    return log_cos, log_m, np.gradient(log_cos, log_m)


_LOG_COS, _LOG_M, _SLOPE = _build_table()


def hertz_coefficients(cos_theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hertz's m, n and r for ``cos(theta) = |B - A| / (A + B)``.

    Parameters
    ----------
    cos_theta : ndarray
        In [0, 1). [1]

    Returns
    -------
    m, n, r : ndarray
        Semi-axis factors (major ``m``, minor ``n``) and approach factor. [1]

    Examples
    --------
    >>> m, n, r = hertz_coefficients(np.cos(np.deg2rad([30.0, 60.0])))
    >>> [round(float(v), 3) for v in (*m, *n)]
    [2.731, 1.486, 0.493, 0.717]
    """
    log_c = np.log(np.clip(np.asarray(cos_theta, dtype=np.float64), 1e-300, None))
    # The first guess and the slope d log cos(theta) / d log m interpolated in the table's cell
    # (np.interp's values, its search done once), then Newton steps with that slope: the guess is
    # within 1.7e-6 in log m, one step within 1.5e-11, two at the rounding floor (4e-15, as three or five).
    cell = np.clip(np.searchsorted(_LOG_COS, log_c) - 1, 0, _LOG_COS.size - 2)
    fraction = np.clip((log_c - _LOG_COS[cell]) / (_LOG_COS[cell + 1] - _LOG_COS[cell]), 0.0, 1.0)
    log_m = _LOG_M[cell] + fraction * (_LOG_M[cell + 1] - _LOG_M[cell])
    slope = _SLOPE[cell] + fraction * (_SLOPE[cell + 1] - _SLOPE[cell])
    for _ in range(2):
        log_m = log_m - (np.log(_cos_theta(np.exp(log_m))) - log_c) / slope
    m_par = np.exp(log_m)
    big_e, big_k = ellipe(m_par), ellipk(m_par)
    coef_m = (2 * big_e / (np.pi * (1 - m_par))) ** (1 / 3)
    return coef_m, coef_m * np.sqrt(1 - m_par), 2 * big_k / (np.pi * coef_m)


def hertz_ellipse(A, B, load, youngs_modulus, poisson_ratio):
    """Hertz semi-axes, stiffness constant and validity for curvature sums A, B.

    Parameters
    ----------
    A, B : ndarray
        Half relative curvatures in the rolling and the lateral direction; a concave
        profile counts negative. [m-1]
    load : float
        Normal load. [N]
    youngs_modulus, poisson_ratio : float
        Material (identical wheel and rail). [Pa], [1]

    Returns
    -------
    a, b : ndarray
        Semi-axes in the rolling and the lateral direction (NaN where A or B <= 0). [m]
    stiffness : ndarray
        ``K`` in ``N = K * approach^(3/2)``, approach along the normal. [N m-1.5]
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    valid = (A > 0) & (B > 0)
    total = np.where(valid, A + B, np.nan)
    cos_theta = np.abs(B - A) / total
    coef_m, coef_n, coef_r = (np.full(total.shape, np.nan) for _ in range(3))
    coef_m[valid], coef_n[valid], coef_r[valid] = hertz_coefficients(np.minimum(cos_theta[valid], 1 - 1e-15))
    c0 = (3 * load * (1 - poisson_ratio**2) / (2 * youngs_modulus * total)) ** (1 / 3)
    rolling_major = A < B
    a = np.where(rolling_major, coef_m, coef_n) * c0
    b = np.where(rolling_major, coef_n, coef_m) * c0
    e_star = youngs_modulus / (2 * (1 - poisson_ratio**2))
    stiffness = 4 * e_star / (3 * coef_r**1.5 * np.sqrt(total))
    return a, b, stiffness


# Kalker's table E.3 (kalker-hertz.md 1a/1b): rows g = 0.1 .. 1.0, columns nu = 0, 0.25, 0.5.
_G = np.round(np.arange(1, 11) * 0.1, 10)
_A_OVER_B = {  # a/b <= 1, g = a/b
    "c11": [[2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82], [2.88, 3.62, 4.83],
            [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05], [3.29, 4.01, 5.12], [3.40, 4.12, 5.20]],
    "c22": [[2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98], [2.88, 3.01, 3.14],
            [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65], [3.29, 3.54, 3.82], [3.40, 3.67, 3.98]],
    "c23": [[0.334, 0.473, 0.731], [0.483, 0.603, 0.809], [0.607, 0.715, 0.889], [0.720, 0.823, 0.977],
            [0.827, 0.929, 1.07], [0.930, 1.03, 1.18], [1.03, 1.14, 1.29], [1.13, 1.25, 1.40], [1.23, 1.36, 1.51],
            [1.33, 1.47, 1.63]],
    "c33": [[6.42, 8.28, 11.7], [3.46, 4.27, 5.66], [2.49, 2.96, 3.72], [2.02, 2.32, 2.77], [1.74, 1.93, 2.22],
            [1.56, 1.68, 1.86], [1.43, 1.50, 1.60], [1.34, 1.37, 1.42], [1.27, 1.27, 1.27], [1.21, 1.19, 1.16]],
}  # fmt: skip
_B_OVER_A = {  # a/b >= 1, g = b/a (rows 0.1 .. 1.0)
    "c11": [[10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57], [4.37, 5.10, 6.11],
            [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42], [3.51, 4.22, 5.30], [3.40, 4.12, 5.20]],
    "c22": [[10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31], [4.37, 4.90, 5.56],
            [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39], [3.51, 3.81, 4.16], [3.40, 3.67, 3.98]],
    "c23": [[12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70], [2.35, 2.62, 2.96],
            [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94], [1.44, 1.59, 1.77], [1.33, 1.47, 1.63]],
    "c33": [[0.795, 0.526, 0.228], [0.828, 0.601, 0.341], [0.868, 0.674, 0.446], [0.912, 0.747, 0.549],
            [0.958, 0.819, 0.650], [1.01, 0.892, 0.751], [1.05, 0.965, 0.852], [1.10, 1.04, 0.954],
            [1.16, 1.11, 1.06], [1.21, 1.19, 1.16]],
}  # fmt: skip


def _lagrange_inverse(values: np.ndarray, nu: float) -> np.ndarray:
    """Quadratic Lagrange interpolation of 1/C through nu = 0, 0.25, 0.5 (CONTACT linrol)."""
    c0, c1, c2 = values[..., 0], values[..., 1], values[..., 2]
    inverse = 8 * (nu - 0.25) * (nu - 0.5) / c0 - 16 * nu * (nu - 0.5) / c1 + 8 * nu * (nu - 0.25) / c2
    return 1.0 / inverse


def _asymptotic(g: np.ndarray, nu: float, rolling_short: np.ndarray) -> dict[str, np.ndarray]:
    """Kalker's forms for g -> 0 (kalker-hertz.md 1d)."""
    pi = np.pi
    c11_short = np.full_like(g, pi**2 / (4 * (1 - nu)))
    c22_short = np.full_like(g, pi**2 / 4)
    c23_short = pi * np.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (np.log(16 / g) - 5))
    lam = np.log(16 / g**2)
    c11_long = 2 * pi / ((lam - 2 * nu) * g) * (1 + (3 - np.log(4)) / (lam - 2 * nu))
    c22_long = 2 * pi / g * (1 + (1 - nu) * (3 - np.log(4)) / ((1 - nu) * lam + 2 * nu)) / ((1 - nu) * lam + 2 * nu)
    c23_long = 2 * pi / (3 * g**1.5 * ((1 - nu) * lam - 2 + 4 * nu))
    return {
        "c11": np.where(rolling_short, c11_short, c11_long),
        "c22": np.where(rolling_short, c22_short, c22_long),
        "c23": np.where(rolling_short, c23_short, c23_long),
    }


def kalker_coefficients(a: np.ndarray, b: np.ndarray, poisson_ratio: float) -> dict[str, np.ndarray]:
    """Kalker's C11, C22, C23, C33 for semi-axes ``a`` (rolling) and ``b`` (lateral).

    Parameters
    ----------
    a, b : ndarray
        Semi-axes. [m]
    poisson_ratio : float
        Poisson's ratio, 0 to 0.5. [1]

    Returns
    -------
    dict of ndarray
        ``c11``, ``c22``, ``c23``, ``c33`` [1] (NaN where a or b is NaN).

    Examples
    --------
    >>> c = kalker_coefficients(np.array([1.0]), np.array([1.0]), 0.25)
    >>> [round(float(c[k][0]), 9) for k in ("c11", "c22", "c23")]
    [4.12, 3.67, 1.47]
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ratio = np.where(a <= b, a / b, b / a)
    finite = np.isfinite(ratio)  # computed only there: a table's empty candidate slots are NaN
    g, rolling_short = ratio[finite], (a <= b)[finite]
    slender = g < 0.1
    asymptotic = _asymptotic(np.clip(g[slender], 1e-6, 0.1), poisson_ratio, rolling_short[slender])
    gc = np.clip(g, 0.1, 1.0)
    out = {}
    for name in ("c11", "c22", "c23", "c33"):
        value = np.empty(g.shape)
        for rows, table in ((rolling_short, _A_OVER_B), (~rolling_short, _B_OVER_A)):
            value[rows] = np.interp(gc[rows], _G, _lagrange_inverse(np.array(table[name]), poisson_ratio))
        if name != "c33":
            value[slender] = asymptotic[name]
        out[name] = np.full(ratio.shape, np.nan)
        out[name][finite] = value
    return out
