"""A test-only oracle: Kalker's exact 3D steady rolling contact for a Hertzian ellipse, validated against closed forms.

The oracle re-implements, in plain numpy and independently of ``dynamics.creep``, Kalker's exact
theory as discretised by the CONTACT method (shared/reference/rolling-contact.md, "1. Problem
statement", "2. Discretisation"), for two elastically quasi-identical half-spaces. It is meant as
the reference the project's approximate creep laws (``dynamics/_kernels/creep_laws.py``) are checked
against later, in particular the sign and size of the spin moment ``Mz``.

Conventions (those of ``dynamics.creep.kalker_linear``, kalker-hertz.md "2. Linear creep forces"):

* x is the rolling direction, y lateral, the contact normal z points into body 1 (the wheel); a
  and b are the semi-axes along x and y; the frame moves with the contact, material enters at the
  leading edge x = +a and moves through the contact at -V.
* The rigid slip of body 1 relative to body 2 over V is ``w = (xi_x - spin y, xi_y + spin x)``
  (spin centre at the ellipse centre); the tractions ``p`` act on body 1.
* Steady state: the slip is ``s = w - du/dx`` (u = u1 - u2), the adhesion condition ``s = 0`` with
  ``|p| <= mu p_n``, the slip condition ``p = -mu p_n s / |s|`` (rolling-contact.md section 1,
  "Tangential problem").
* Returned: ``Fx, Fy`` (the total tangential force on body 1) and ``Mz``, the moment of the
  tangential tractions about the contact normal through the ellipse centre. At small creepage
  ``Fx = -G c^2 C11 xi_x``, ``Fy = -G c^2 (C22 xi_y + c C23 spin)``, ``Mz = G c^3 C23 xi_y -
  G c^4 C33 spin`` with ``c^2 = a b``.

Discretisation (rolling-contact.md section 2): ``mx x my`` rectangular elements exactly covering
the bounding box of the ellipse (so the box lies on element edges); elements whose centre lies
inside the ellipse carry a uniform traction, the others none. The normal problem decouples
(quasi-identity, rolling-contact.md section 1, "Materials"): the normal pressure is Hertz's,
``p_n ~ sqrt(1 - x^2/a^2 - y^2/b^2)`` at the element centres, scaled so that the discrete total
``dx dy sum p_n`` is exactly N (as CONTACT, which prescribes F_n). Influence coefficients are those
of uniform traction on a rectangle (the A_xx, A_yy, A_xy rows of the table in section 2, with the
stable asinh forms). The steady-state slip uses the shifted coefficients with ``delta_q = dx``
(section 2, "Steady-state slip: the shifted coefficients"): ``S_I = dx w_I + sum_J [A(x_I - x_J) -
A(x_I - x_J + dx)] p_J``, with w evaluated at the element centres by default.

Accuracy (measured; see the tests): the scheme is first order in the element size. On the default
28 x 28 grid C11, C22, C23 are within 3 % of Kalker's for a/b = 0.5 .. 2, but the spin-spin
coefficient C33 is high by about ``C23 dx / (2 c)`` (+4 % for a circle, +16 % at a/b = 2, x4 at
a/b = 10, where C23 >> C33). The keyword ``spin_lever`` adds ``spin_lever * dx`` to the spin's lever
arm in ``w_y`` (the spin centre moves to x = -spin_lever dx; Mz stays about the ellipse centre):
1/6 is CONTACT's ``kin%facphi`` (rolling-contact.md section 1, "Kinematics"), which brings C23 to
Kalker's; 1/2 is the rigid slip integrated exactly over the step ``dx`` a particle travels, which
brings C33 to Kalker's (recalled) values but makes C23 5-9 % high. The default 0 keeps the
frictional-power identity and the sheet's grid study exactly.

Solver: the complementarity conditions are written as the projection equation ``p_I =
Proj_{|q| <= g_I}(p_I - r S_I)`` (any r > 0; here ``r = 1 / B_II``) and solved by semi-smooth
Newton with a backtracking line search on the residual norm. The Newton step is computed exactly
but in reduced form: for a slipping element the radial component of the step is explicit, so only
its tangential component is an unknown (the size is ``2 n_stick + n_slip``, as in Kalker's TANG
with angle variables, section 3). Dense LAPACK solves; the steady operator and its LU factors are
cached per (a/b, mx, my, nu) in normalised units (lengths over c, tractions over G). A failure to
converge raises :class:`ConvergenceError`.

The tests below check the oracle against Kalker's C11, C22, C23 (and the recalled C33), the full
slip limits (rolling-contact.md section 4), signs, symmetries and the frictional power (sections 1,
5, 6), and against 2D Carter applied strip-wise to a narrow ellipse.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pytest
import scipy.linalg
import scipy.special

#: Elements across each axis of the ellipse by default. With 28 x 28 the elements whose centres lie inside
#: the ellipse cover 1.0004 pi a b (e.g. 24 gives 0.990, 40 gives 1.006); since the no-slip forces scale
#: like the area (C11 like c^2, C23 like c^3, C33 like c^4), this keeps the staircase error out of the Cij.
DEFAULT_ELEMENTS = 28

#: Relative residual of the projection equation at which the Newton iteration stops.
TOLERANCE = 1e-10
#: Most Newton iterations (the cases tried need at most about 12).
MAX_ITERATIONS = 100


#: (get, set) symbol pairs of OpenBLAS builds: plain, scipy-openblas (scipy's) and its ILP64 variant (numpy's).
_OPENBLAS_SYMBOLS = (("openblas_get_num_threads", "openblas_set_num_threads"),
                     ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
                     ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
                     ("openblas_get_num_threads64_", "openblas_set_num_threads64_"))  # fmt: skip


@functools.cache
def _openblas_thread_controls():
    """(get, set) functions of the OpenBLAS libraries loaded in this process (none if not found, e.g. not Linux)."""
    try:
        with open("/proc/self/maps") as maps:
            paths = sorted({line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line})
    except OSError:
        return ()
    controls = []
    for path in paths:
        try:
            library = ctypes.CDLL(path)  # already loaded: the same handle
        except OSError:
            continue
        for get_name, set_name in _OPENBLAS_SYMBOLS:
            getter, setter = getattr(library, get_name, None), getattr(library, set_name, None)
            if getter is not None and setter is not None:
                getter.restype, setter.argtypes = ctypes.c_int, [ctypes.c_int]
                controls.append((getter, setter))
                break
    return tuple(controls)


@contextlib.contextmanager
def _one_blas_thread():
    """Run OpenBLAS on one thread meanwhile: its threads slow the ~1000-unknown LU solves down 3-4x on a shared,
    busy 2-core machine (measured median 0.40 s against 0.12 s per case)."""
    controls = _openblas_thread_controls()
    previous = [getter() for getter, _ in controls]
    for _, setter in controls:
        setter(1)
    try:
        yield
    finally:
        for (_, setter), threads in zip(controls, previous, strict=True):
            setter(threads)


class ConvergenceError(RuntimeError):
    """The rolling-contact solver did not converge."""


class _Operator(NamedTuple):
    """The discretised steady rolling operator in normalised units (lengths / c, tractions / G)."""

    x: np.ndarray  # element centres inside the ellipse [c]
    y: np.ndarray
    dx: float  # element size [c]
    dy: float
    shape: np.ndarray  # Hertz pressure shape at the centres, scaled so that dx dy sum(shape) = 1
    steady: np.ndarray  # B (2n, 2n): S = dx w + B p, interleaved (px, py) per element
    lu: tuple  # LU factors of B: the no-slip solution
    relax: float  # r = 1 / B_00 of the projection equation


def _asinh_form(big_x, big_y):
    """``Y ln(X + r)`` in the stable form ``Y asinh(X / |Y|)`` (0 at Y = 0; rolling-contact.md section 2)."""
    safe = np.where(big_y == 0.0, 1.0, np.abs(big_y))
    return np.where(big_y == 0.0, 0.0, big_y * np.arcsinh(big_x / safe))


def _corners(primitive, big_x, big_y, half_x, half_y):
    """The corner operator [[f]] = f(X-, Y-) - f(X+, Y-) - f(X-, Y+) + f(X+, Y+) (rolling-contact.md section 2)."""
    return (primitive(big_x - half_x, big_y - half_y) - primitive(big_x + half_x, big_y - half_y)
            - primitive(big_x - half_x, big_y + half_y) + primitive(big_x + half_x, big_y + half_y))  # fmt: skip


def influence_kernels(dx, dy, kx, ky, poisson):
    """A_xx, A_yy, A_xy times G for uniform traction on a dx x dy element at offsets (kx dx, ky dy).

    rolling-contact.md section 2, "Influence coefficients": ``A_xx = [[j1 + (1-nu) j2]] / (pi G)``,
    ``A_yy = [[j2 + (1-nu) j1]] / (pi G)``, ``A_xy = -nu [[r]] / (pi G)`` with ``j1 = Y ln(X + r)``,
    ``j2 = X ln(Y + r)`` (both bodies included).
    """
    big_x = np.asarray(kx, dtype=float)[:, None] * dx
    big_y = np.asarray(ky, dtype=float)[None, :] * dy
    j1 = _corners(_asinh_form, big_x, big_y, dx / 2, dy / 2)
    j2 = _corners(lambda u, v: _asinh_form(v, u), big_x, big_y, dx / 2, dy / 2)
    jr = _corners(np.hypot, big_x, big_y, dx / 2, dy / 2)
    return (j1 + (1.0 - poisson) * j2) / math.pi, (j2 + (1.0 - poisson) * j1) / math.pi, -poisson * jr / math.pi


@functools.lru_cache(maxsize=12)
def _steady_operator(ratio, mx, my, poisson):
    """The steady operator for a/b = ``ratio`` on an mx x my grid over the ellipse's bounding box (c = G = 1)."""
    a = math.sqrt(ratio)
    b = 1.0 / a
    dx, dy = 2.0 * a / mx, 2.0 * b / my
    ix, iy = np.meshgrid(np.arange(mx), np.arange(my), indexing="ij")
    x = -a + (ix + 0.5) * dx
    y = -b + (iy + 0.5) * dy
    rho = 1.0 - (x / a) ** 2 - (y / b) ** 2
    inside = rho > 0.0
    ix, iy, x, y, rho = ix[inside], iy[inside], x[inside], y[inside], rho[inside]
    # Offsets -mx..mx along x (the shift adds one), -(my-1)..my-1 along y.
    kxx, kyy, kxy = influence_kernels(dx, dy, np.arange(-mx, mx + 1), np.arange(-(my - 1), my), poisson)
    di = ix[:, None] - ix[None, :] + mx
    dj = iy[:, None] - iy[None, :] + (my - 1)
    n = ix.size
    steady = np.empty((n, 2, n, 2))
    for kernel, row, col in ((kxx, 0, 0), (kxy, 0, 1), (kxy, 1, 0), (kyy, 1, 1)):
        # A(x_I - x_J) - A(x_I - x_J + dx): the displacement now minus one step earlier (delta_q = dx).
        steady[:, row, :, col] = kernel[di, dj] - kernel[di + 1, dj]
    steady = steady.reshape(2 * n, 2 * n)
    shape = np.sqrt(rho)
    shape /= shape.sum() * dx * dy
    return _Operator(x, y, dx, dy, shape, steady, scipy.linalg.lu_factor(steady), 1.0 / steady[0, 0])


def _grid(elements):
    mx, my = (elements, elements) if np.ndim(elements) == 0 else elements
    if int(mx) < 2 or int(my) < 2:
        raise ValueError(f"need at least 2 x 2 elements, got {elements!r}")
    return int(mx), int(my)


def _solve(op, bound, w, tol=TOLERANCE, maxiter=MAX_ITERATIONS):
    """Tractions (n, 2) with ``S = dx w + B p``: S = 0, |p| <= g (stick) or p = -g S/|S| (slip); g = ``bound``."""
    n = bound.size
    rhs = op.dx * w
    steady, r = op.steady, op.relax

    def evaluate(p):
        s = rhs + (steady @ p.ravel()).reshape(n, 2)
        z = p - r * s
        size = np.hypot(z[:, 0], z[:, 1])
        slip = size > bound
        scale = np.where(slip, bound / np.where(slip, size, 1.0), 1.0)
        return p - z * scale[:, None], z, size, slip, scale

    # Start from the better of the clipped no-slip solution and the full-slip tractions.
    no_slip = -scipy.linalg.lu_solve(op.lu, rhs.ravel()).reshape(n, 2)
    size = np.hypot(no_slip[:, 0], no_slip[:, 1])
    clipped = no_slip * np.minimum(1.0, bound / np.maximum(size, 1e-300))[:, None]
    size = np.hypot(w[:, 0], w[:, 1])
    sliding = -bound[:, None] * w / np.where(size > 0.0, size, 1.0)[:, None]
    starts = [evaluate(start) for start in (clipped, sliding)]
    k = int(np.argmin([np.linalg.norm(start[0]) for start in starts]))
    p = (clipped, sliding)[k]
    residual, z, size, slip, scale = starts[k]
    norm = np.linalg.norm(residual)
    for iteration in range(maxiter + 1):
        if np.abs(residual).max() <= tol * np.abs(p).max():
            return p, slip, iteration
        if iteration == maxiter:
            break
        # Semi-smooth Newton step J d = -F with J = blockdiag(I - M) + M r B, M = I (stick) or the projection's
        # derivative (g/|z|)(I - zz^T/|z|^2) (slip). In slip, d . z_hat = -F . z_hat exactly; the remaining
        # unknowns are d (stick) and d . t_hat (slip, t_hat = z_hat turned by +90 degrees).
        stick_e, slip_e = np.flatnonzero(~slip), np.flatnonzero(slip)
        z_hat = z[slip_e] / size[slip_e, None]
        t_hat = np.stack([-z_hat[:, 1], z_hat[:, 0]], axis=1)
        step = np.zeros((n, 2))
        step[slip_e] = -np.sum(residual[slip_e] * z_hat, axis=1)[:, None] * z_hat
        known = (steady @ step.ravel()).reshape(n, 2)
        stick_dofs = np.stack([2 * stick_e, 2 * stick_e + 1], axis=1).ravel()
        columns = np.concatenate(
            [steady[:, stick_dofs], steady[:, 2 * slip_e] * t_hat[:, 0] + steady[:, 2 * slip_e + 1] * t_hat[:, 1]],
            axis=1,
        )
        s_r = scale[slip_e] * r
        tangential = (columns[2 * slip_e] * t_hat[:, :1] + columns[2 * slip_e + 1] * t_hat[:, 1:]) * s_r[:, None]
        jacobian = np.concatenate([columns[stick_dofs], tangential], axis=0)
        m = stick_dofs.size
        jacobian[m + np.arange(slip_e.size), m + np.arange(slip_e.size)] += 1.0 - scale[slip_e]
        right = np.concatenate([
            -residual[stick_e].ravel() / r - known[stick_e].ravel(),
            -np.sum(residual[slip_e] * t_hat, axis=1) - s_r * np.sum(known[slip_e] * t_hat, axis=1),
        ])  # fmt: skip
        try:
            v = scipy.linalg.solve(jacobian, right, check_finite=False)
        except (scipy.linalg.LinAlgError, ValueError) as error:
            raise ConvergenceError(f"singular Newton matrix at iteration {iteration}") from error
        step[stick_e] = v[:m].reshape(-1, 2)
        step[slip_e] += v[m:, None] * t_hat
        # Backtracking (Armijo) on |F|.
        t = 1.0
        while True:
            trial = evaluate(p + t * step)
            trial_norm = np.linalg.norm(trial[0])
            if trial_norm <= (1.0 - 1e-4 * t) * norm:
                break
            t *= 0.5
            if t < 1e-8:
                raise ConvergenceError(f"line search failed at iteration {iteration}: |F| = {norm:.3e}")
        p = p + t * step
        residual, z, size, slip, scale = trial
        norm = trial_norm
    raise ConvergenceError(f"no convergence in {maxiter} Newton iterations: |F| = {norm:.3e} (|p| = {np.abs(p).max()})")


@dataclass(frozen=True)
class RollingSolution:
    """Element tractions of a steady rolling solution (SI units; on body 1)."""

    x: np.ndarray  # element centres [m]
    y: np.ndarray
    dx: float  # element size [m]
    dy: float
    px: np.ndarray  # tangential tractions [Pa]
    py: np.ndarray
    bound: np.ndarray  # traction bound mu p_n [Pa]
    slip: np.ndarray  # True where the element slips
    sx: np.ndarray  # slip S_I / dx (= s / V) [1]
    sy: np.ndarray
    iterations: int  # Newton iterations

    @property
    def forces(self):
        """(Fx, Fy, Mz) [N, N, N m]: totals, Mz about the ellipse centre (rolling-contact.md section 1, "Totals")."""
        area = self.dx * self.dy
        return (float(area * self.px.sum()), float(area * self.py.sum()),
                float(area * np.sum(self.x * self.py - self.y * self.px)))  # fmt: skip


def exact_traction(a, b, shear_modulus, poisson, friction, normal, xi_x, xi_y, spin, elements=DEFAULT_ELEMENTS, *,
                   spin_lever=0.0):  # fmt: skip
    """Kalker's exact steady rolling solution for a Hertzian ellipse, see the module docstring for the conventions.

    ``elements``: an int (elements across each axis) or ``(mx, my)``. ``spin_lever``: fraction of dx added to the
    spin's lever arm in ``w_y`` (module docstring, "Accuracy").
    """
    mx, my = _grid(elements)
    if not (a > 0.0 and b > 0.0 and shear_modulus > 0.0):
        raise ValueError("need positive semi-axes and shear modulus")
    c = math.sqrt(a * b)
    with _one_blas_thread():
        op = _steady_operator(float(a / b), mx, my, float(poisson))
        bound = (friction * normal / (shear_modulus * c * c)) * op.shape
        w = np.stack([xi_x - spin * c * op.y, xi_y + spin * c * (op.x + spin_lever * op.dx)], axis=1)
        if not np.any(bound > 0.0) or not np.any(w):
            p, slip, iterations = np.zeros_like(w), np.zeros(w.shape[0], dtype=bool), 0
        else:
            p, slip, iterations = _solve(op, bound, w)
        s = w + (op.steady @ p.ravel()).reshape(-1, 2) / op.dx
    g = shear_modulus
    return RollingSolution(c * op.x, c * op.y, c * op.dx, c * op.dy, g * p[:, 0], g * p[:, 1], g * bound, slip,
                           s[:, 0], s[:, 1], iterations)  # fmt: skip


def exact_creep(a, b, shear_modulus, poisson, friction, normal, xi_x, xi_y, spin, elements=DEFAULT_ELEMENTS, *,
                spin_lever=0.0):  # fmt: skip
    """(Fx, Fy, Mz) on body 1 [N, N, N m] by Kalker's exact theory (module docstring: conventions, discretisation).

    a, b: semi-axes along x (rolling) and y [m]; shear_modulus G [Pa]; poisson nu; friction mu; normal N [N];
    xi_x, xi_y: creepages [1]; spin [1/m]; ``elements``: int or (mx, my) across the ellipse's bounding box;
    ``spin_lever``: see the module docstring, "Accuracy".
    """
    solution = exact_traction(a, b, shear_modulus, poisson, friction, normal, xi_x, xi_y, spin, elements,
                              spin_lever=spin_lever)  # fmt: skip
    return solution.forces


def full_slip(a, b, friction, normal, xi_x, xi_y, spin, n=256):
    """The full-slip limit by quadrature: ``F = -mu int p w/|w| dA``, ``Mz = -mu int p (x w_y - y w_x)/|w| dA``.

    rolling-contact.md section 4, "Full slip". Hertz pressure ``p = 3N/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2)``;
    elliptic polar coordinates ``x = a sin(t) cos(u)``, ``y = b sin(t) sin(u)``: Gauss-Legendre in t on
    [0, pi/2] (smooth in t: p dA ~ cos(t)^2 sin(t) dt du), trapezoid (spectral, periodic) in u with 2n points.
    Exact up to rounding when w has no zero in the contact (then w/|w| is smooth); with a spin pole inside it
    converges more slowly, except for a pole at the centre (pure spin), where the integrand is smooth in (t, u).
    """
    nodes, weights = np.polynomial.legendre.leggauss(n)
    t = (nodes + 1.0) * math.pi / 4.0
    wt = weights * math.pi / 4.0
    u = (np.arange(2 * n) + 0.5) * (2.0 * math.pi / (2 * n))
    x = a * np.sin(t)[:, None] * np.cos(u)[None, :]
    y = b * np.sin(t)[:, None] * np.sin(u)[None, :]
    # int f p dA = (3 N / (2 pi)) int int f cos^2 t sin t dt du
    weight = (3.0 * normal / (2.0 * math.pi)) * (wt * np.cos(t) ** 2 * np.sin(t))[:, None] * (2.0 * math.pi / (2 * n))
    wx, wy = xi_x - spin * y, xi_y + spin * x
    size = np.hypot(wx, wy)
    safe = np.where(size > 0.0, size, 1.0)
    fx = -friction * np.sum(weight * wx / safe)
    fy = -friction * np.sum(weight * wy / safe)
    mz = -friction * np.sum(weight * (x * wy - y * wx) / safe)
    return float(fx), float(fy), float(mz)


def ellipse_perimeter(a, b):
    """P = 4 a_max E(e), e^2 = 1 - (a_min/a_max)^2 (rolling-contact.md section 4). [m]"""
    big, small = max(a, b), min(a, b)
    return 4.0 * big * float(scipy.special.ellipe(1.0 - (small / big) ** 2))


# ------------------------------------------------------------------------------------------------------------------
# Tests
# ------------------------------------------------------------------------------------------------------------------

#: A wheel/rail-like contact: G, nu, mu, N and c = sqrt(ab) = 5 mm (kalker-hertz.md section 3a is of this size).
G, NU, MU, N = 8.0e10, 0.25, 0.3, 80.0e3
C = 5.0e-3

#: Kalker's coefficients at nu = 0.25 (kalker-hertz.md section 1: table E.3 for C11, C22, C23; C33 from section 1c,
#: "recalled, unverified"), keyed by a/b (a/b = 10 is the row b/a = 0.1 of table 1b).
KALKER_025 = {1.0: (4.12, 3.67, 1.47, 1.19), 0.5: (3.62, 3.01, 0.929, 1.93), 2.0: (5.10, 4.90, 2.62, 0.819),
              10.0: (11.7, 12.8, 14.6, 0.526)}  # fmt: skip


def semi_axes(ratio, c=C):
    """(a, b) with a/b = ratio and ab = c^2. [m]"""
    return c * math.sqrt(ratio), c / math.sqrt(ratio)


def no_slip_coefficients(ratio, elements=DEFAULT_ELEMENTS, poisson=NU, spin_lever=0.0):
    """(C11, C22, C23 from Fy(spin), C23 from Mz(xi_y), C33) of the oracle with friction so high nothing slips."""
    a, b = semi_axes(ratio)
    huge = 1e6  # mu: the traction bound is never reached, so the linear (no-slip) solution results
    xi = 1e-4
    spin = xi / C
    fx, _, _ = exact_creep(a, b, G, poisson, huge, N, xi, 0.0, 0.0, elements)
    _, fy_eta, mz_eta = exact_creep(a, b, G, poisson, huge, N, 0.0, xi, 0.0, elements)
    _, fy_spin, mz_spin = exact_creep(a, b, G, poisson, huge, N, 0.0, 0.0, spin, elements, spin_lever=spin_lever)
    c = math.sqrt(a * b)
    return (-fx / (G * c**2 * xi), -fy_eta / (G * c**2 * xi), -fy_spin / (G * c**3 * spin),
            mz_eta / (G * c**3 * xi), -mz_spin / (G * c**4 * spin))  # fmt: skip


#: mu N / (G c^2): the creepage scale of saturation (xi_hat = C11 xi / (3 SCALE), rolling-contact.md section 5);
#: spins are given as multiples of SCALE / c.
SCALE = MU * N / (G * C * C)


def test_influence_self_term_and_point_kernel():
    # rolling-contact.md section 2: the asinh forms must give the same self-term as the printed A_nn check
    # (A_nn(0) = (1-nu)/(pi G) 2 [dx asinh(dy/dx) + dy asinh(dx/dy)]: j3 = j1 + j2, so A_xx(0) + A_yy(0) is
    # (2 - nu) [[j3]](0) / pi), and far from the element the point kernels [(1-nu)/r + nu X^2/r^3]/(pi G) etc.
    dx, dy = 0.3, 0.7
    kxx, kyy, kxy = influence_kernels(dx, dy, [0], [0], NU)
    j3_self = 2.0 * (dx * math.asinh(dy / dx) + dy * math.asinh(dx / dy))
    # rounding only (a few asinh and sums of O(1) numbers)
    np.testing.assert_allclose(kxx[0, 0] + kyy[0, 0], (2.0 - NU) * j3_self / math.pi, rtol=1e-13)
    assert kxy[0, 0] == pytest.approx(0.0, abs=1e-15)
    # Far field at offset (40 dx, 25 dy): the element's kernel equals area x point kernel up to the quadrupole
    # correction, of relative order (element size / distance)^2 ~ (0.7 / 21)^2 ~ 1e-3; 2e-3 allows a factor 2.
    kx, ky = 40, 25
    kxx, kyy, kxy = influence_kernels(dx, dy, [kx], [ky], NU)
    big_x, big_y = kx * dx, ky * dy
    r = math.hypot(big_x, big_y)
    area = dx * dy
    np.testing.assert_allclose(kxx[0, 0], area * ((1 - NU) / r + NU * big_x**2 / r**3) / math.pi, rtol=2e-3)
    np.testing.assert_allclose(kyy[0, 0], area * ((1 - NU) / r + NU * big_y**2 / r**3) / math.pi, rtol=2e-3)
    np.testing.assert_allclose(kxy[0, 0], area * NU * big_x * big_y / r**3 / math.pi, rtol=2e-3)


def test_no_slip_reproduces_the_reference_sheets_grid_study():
    # rolling-contact.md "Accuracy versus grid", no-slip circle at nu = 0.25, computed there by an independent
    # numpy implementation of the same discretisation: n = 10 gives C11..C33 = 4.32, 3.87, 1.41, 1.43 and
    # n = 40 gives 4.17, 3.72, 1.46, 1.25. Same discretisation, so the same numbers up to the sheet's rounding
    # to 3 significant digits (half a unit in the last place: 0.005).
    for elements, printed in ((10, (4.32, 3.87, 1.41, 1.43)), (40, (4.17, 3.72, 1.46, 1.25))):
        c11, c22, c23, c32, c33 = no_slip_coefficients(1.0, elements)
        print(f"no-slip circle n = {elements}: C11 {c11:.4f} C22 {c22:.4f} C23 {c23:.4f} (Mz/eta: {c32:.4f}) "
              f"C33 {c33:.4f}")  # fmt: skip
        np.testing.assert_allclose((c11, c22, c23, c33), printed, atol=0.005 + 1e-9)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0])
def test_no_slip_limit_gives_kalkers_coefficients(ratio):
    c11, c22, c23, c32, c33 = no_slip_coefficients(ratio)
    k11, k22, k23, k33 = KALKER_025[ratio]
    print(f"no-slip a/b = {ratio}, n = {DEFAULT_ELEMENTS}: C11 {c11:.4f} ({k11}), C22 {c22:.4f} ({k22}), "
          f"C23 {c23:.4f} / {c32:.4f} ({k23}), C33 {c33:.4f} ({k33})")  # fmt: skip
    if ratio == 1.0:
        # rolling-contact.md "Accuracy versus grid": on this discretisation the circle's C11, C22 are 4.9 % / 5.4 %
        # high at n = 10 and 1.2 % / 1.4 % at n = 40, C23 4 % low at n = 10 and 0.7 % at n = 40, C33 (against the
        # recalled 1.19) 20 % and 5 % high. The convergence is first order (same section, 2D Carter), so at
        # n = 28 about 40/28 times the n = 40 error: C11, C22 within 2 %; C23 is the least regular
        # (1.41, 1.46, 1.45 at n = 10, 40, 70), bound it by its n = 10 error, 4 %; C33 by 5 % x 40/28 = 7 %.
        # Measured: +0.7 %, +1.1 %, -2.5 %, +3.6 %.
        np.testing.assert_allclose(c11, k11, rtol=0.02)
        np.testing.assert_allclose(c22, k22, rtol=0.02)
        np.testing.assert_allclose(c23, k23, rtol=0.04)
        assert k33 < c33 <= k33 * 1.07
    else:
        # rolling-contact.md "Accuracy versus grid": at a/b = 0.5 and 2 C11, C22, C23 are within about 1 % at
        # n = 80; first-order convergence gives about 80/28 ~ 3 % at n = 28 (the brief: "within a few percent").
        # Measured: +0.8, +0.9, -2.6 % (a/b = 0.5) and +1.2, +1.8, -1.6 % (a/b = 2).
        np.testing.assert_allclose((c11, c22, c23), (k11, k22, k23), rtol=0.03)
        # C33 is 2 % (a/b = 0.5) and 6 % (a/b = 2) high at n = 80 there, "still falling": first order in the
        # rolling-direction step gives 80/28 times those, 6 % and 17 %. Measured +1.7 % and +15.9 %.
        assert k33 < c33 <= k33 * (1.0 + (0.02 if ratio < 1.0 else 0.06) * 80 / DEFAULT_ELEMENTS)
    # Reciprocity C32 = -C23 (kalker-hertz.md section 1; rolling-contact.md section 6 item 1): Mz(xi_y) / (G c^3)
    # equals -Fy(spin) / (G c^3). Measured equal to rounding (2e-16) although the discrete steady operator is not
    # symmetric; allow 1e-9 (rounding in solves of ~1e3 unknowns, well below the 1e-10 solver tolerance).
    np.testing.assert_allclose(c32, c23, rtol=1e-9)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0, 10.0])
def test_spin_lever_trades_c23_against_c33(ratio):
    # The module docstring, "Accuracy": with w at the element centres C33 is high by about C23 dx / (2c); a spin
    # lever arm of dx/2 (the rigid slip integrated over the step) is an extra lateral creepage spin dx / 2, which
    # lowers C33 by C32 dx / (2c) and raises C23 by C22 dx / (2c); 1/6 (CONTACT's facphi) raises C23 by a third
    # of that. The lever does not touch C11, C22 or C32 (Mz from xi_y).
    a, _ = semi_axes(ratio)
    dx = 2.0 * a / DEFAULT_ELEMENTS
    base = no_slip_coefficients(ratio)
    k11, k22, k23, k33 = KALKER_025[ratio]
    for lever in (1.0 / 6.0, 0.5):
        c11, c22, c23, c32, c33 = no_slip_coefficients(ratio, spin_lever=lever)
        print(f"a/b = {ratio}, spin lever {lever:.3f} dx: C23 {c23:.4f} ({k23}), C33 {c33:.4f} ({k33}); "
              f"centred: C23 {base[2]:.4f}, C33 {base[4]:.4f}")  # fmt: skip
        # Exact (linear) identities up to rounding of the solves.
        np.testing.assert_allclose((c11, c22, c32), np.array(base)[[0, 1, 3]], rtol=1e-9)
        np.testing.assert_allclose(c23, base[2] + lever * base[1] * dx / C, rtol=1e-9)
        np.testing.assert_allclose(c33, base[4] - lever * base[3] * dx / C, rtol=1e-9)
    # Against Kalker: with 1/6, C23 within 3 % (the accuracy of C11, C22 at this grid, previous test; measured +0.1
    # to +2.4 %); with 1/2, C33 within 3 % for a/b = 0.5 .. 2 (measured -0.7 to +0.6 %) and 5 % at a/b = 10
    # (measured +4.3 %: there C33 is 1/28 of C23, so its other first-order errors weigh more), against the
    # recalled, unverified C33 of kalker-hertz.md 1c, which this supports. (Refining along x at a/b = 10,
    # (mx, my) = (56, 14) .. (200, 8), gives C33 - C23 dx/(2c) = 0.506 .. 0.519 with dx -> 0, i.e. 0.526 within
    # 4 %, while C33 itself falls from 1.30 to 0.74.)
    c23_facphi = no_slip_coefficients(ratio, spin_lever=1.0 / 6.0)[2]
    c33_half = no_slip_coefficients(ratio, spin_lever=0.5)[4]
    np.testing.assert_allclose(c23_facphi, k23, rtol=0.03)
    np.testing.assert_allclose(c33_half, k33, rtol=0.05 if ratio == 10.0 else 0.03)


def test_no_slip_signs_match_the_projects_kalker_linear():
    # The oracle must use the sign conventions of dynamics.creep.kalker_linear (the brief; kalker-hertz.md
    # section 2). kalker_linear is only called here, with Kalker's table values, to compare the signs and sizes.
    from dynamics.creep import kalker_linear

    ratio = 1.0
    a, b = semi_axes(ratio)
    k11, k22, k23, k33 = KALKER_025[ratio]
    for creepage in [(2e-6, 0.0, 0.0), (0.0, -2e-6, 0.0), (0.0, 0.0, 1e-3), (1e-6, 1.5e-6, -4e-4)]:
        solution = exact_traction(a, b, G, NU, MU, N, *creepage)
        assert not solution.slip.any()  # small enough for no slip at all
        oracle = np.array(solution.forces)
        linear = np.array(kalker_linear(a, b, k11, k22, k23, k33, G, MU, N, *creepage))
        print(f"small creepage {creepage}: oracle {oracle}, kalker_linear {linear}")
        assert np.all(np.sign(oracle[np.abs(linear) > 0]) == np.sign(linear[np.abs(linear) > 0]))
        # Sizes: each of Fx, Fy, Mz is a sum of Cij terms, each within 7 % at this grid (previous test); the
        # tolerance is 7 % of the sum of the terms' magnitudes.
        c = math.sqrt(a * b)
        xi_x, xi_y, spin = creepage
        scale = np.array([G * c**2 * k11 * abs(xi_x), G * c**2 * (k22 * abs(xi_y) + c * k23 * abs(spin)),
                          G * c**3 * (k23 * abs(xi_y) + c * k33 * abs(spin))])  # fmt: skip
        # plus rounding (1e-9 of the largest term) where a total vanishes by symmetry
        assert np.all(np.abs(oracle - linear) <= 0.07 * scale + 1e-9 * scale.max())


def test_solution_satisfies_the_contact_conditions():
    # rolling-contact.md section 1, "Tangential problem": stick s = 0, |p| <= mu p_n; slip p = -mu p_n s/|s|.
    # Checked on the returned tractions and slips (S recomputed from p), for a partial-slip case with spin.
    a, b = semi_axes(0.6)
    scale = SCALE
    solution = exact_traction(a, b, G, NU, MU, N, 0.1 * scale, -0.15 * scale, 0.3 * scale / C)
    slip, stick = solution.slip, ~solution.slip
    assert 0 < slip.sum() < slip.size
    traction = np.hypot(solution.px, solution.py)
    speed = np.hypot(solution.sx, solution.sy)
    # The Newton iteration stops at a residual 1e-10 x max |p|; allow 1e-9 of the relevant scales.
    assert np.all(traction[stick] <= solution.bound[stick] * (1 + 1e-9))
    assert np.all(speed[stick] <= 1e-9 * np.max(speed))
    np.testing.assert_allclose(traction[slip], solution.bound[slip], rtol=1e-9)
    direction = -(solution.px * solution.sx + solution.py * solution.sy)[slip] / (traction * speed)[slip]
    np.testing.assert_allclose(direction, 1.0, atol=1e-9)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0])
def test_full_slip_limits(ratio):
    # rolling-contact.md section 4, "Full slip": as the creepage grows, s -> w and p -> -mu p_n w/|w|. For pure
    # xi or eta |F| -> mu N; for pure spin about the centre F -> 0 and |Mz| -> mu int p r dA = 3 mu N P / 32.
    a, b = semi_axes(ratio)
    scale = SCALE
    closed_moment = 3.0 * MU * N * ellipse_perimeter(a, b) / 32.0
    # The quadrature reproduces the closed forms to rounding (smooth integrands, 256 x 512 points; measured
    # 1e-15 at a/b = 1, 2e-9 at a/b = 10 where the trapezoid in u converges more slowly).
    np.testing.assert_allclose(full_slip(a, b, MU, N, 1.0, 0.0, 0.0), (-MU * N, 0.0, 0.0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(full_slip(a, b, MU, N, 0.0, -1.0, 0.0), (0.0, MU * N, 0.0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(full_slip(a, b, MU, N, 0.0, 0.0, 1.0), (0.0, 0.0, -closed_moment), rtol=1e-8, atol=1e-9)
    for k in (1e3, 1e5):  # xi_hat = C11 k / 3 ~ 1e3 and 1e5: far into full slip
        fx, fy, mz = exact_creep(a, b, G, NU, MU, N, k * scale, 0.0, 0.0)
        # The discrete pressure sums exactly to N, so the limit is mu N; the approach is ~1/k^2 (measured
        # 1 - |Fx|/(mu N) = 2e-10 at k = 1e3); allow 1e-6. Fy and Mz vanish by the y-mirror symmetry (rounding).
        np.testing.assert_allclose(fx, -MU * N, rtol=1e-6)
        np.testing.assert_allclose((fy, mz / C), 0.0, atol=1e-9 * MU * N)
        fx, fy, mz = exact_creep(a, b, G, NU, MU, N, 0.0, k * scale, 0.0)
        np.testing.assert_allclose(fy, -MU * N, rtol=1e-6)
        # Fx vanishes by symmetry; Mz (the lateral force's lever arm, rolling-contact.md section 6 item 1) decays
        # like 1/k: measured Mz / (mu N c) = 0.004 / k (a/b = 2) to 0.016 / k (a/b = 0.5).
        assert abs(fx) <= 1e-9 * MU * N and abs(mz) <= 0.1 / k * MU * N * C
    previous = 0.0
    for k in (1e2, 1e3, 1e4, 1e5):
        fx, fy, mz = exact_creep(a, b, G, NU, MU, N, 0.0, 0.0, k * scale / C)
        print(f"a/b = {ratio}, pure spin, Gc^3 spin/(mu N) = {k:g}: Mz / (3 mu N P/32) = {-mz / closed_moment:.6f}, "
              f"Fy / (mu N) = {fy / (MU * N):+.2e}")  # fmt: skip
        # The spin's lateral force dies out like 1/k (measured |Fy| / (mu N) = 0.67 / k to 0.85 / k for a/b = 2 to
        # 0.5; bound 2 / k); Fx vanishes by the y-mirror symmetry.
        assert abs(fy) <= 2.0 / k * MU * N and abs(fx) <= 1e-9 * MU * N
        assert mz < 0.0 and -mz > previous  # opposite to the spin, growing towards the limit
        previous = -mz
    # The limit itself is the discrete sum mu sum p_n r dA over the element centres (the oracle's quadrature of
    # mu int p r dA), measured 0.09 % (a/b = 1) and 0.08 % (0.5, 2) above 3 mu N P/32 at 28 x 28; at k = 1e5 the
    # moment is within 1e-5 of it. The tolerance 0.25 % is one element's share of N: p_max dA / N = 3 dA /
    # (2 pi a b) = 6 / (pi 28^2), the size of a midpoint-rule error at the staircase boundary.
    np.testing.assert_allclose(-mz, closed_moment, rtol=6.0 / (math.pi * DEFAULT_ELEMENTS**2))


@pytest.mark.parametrize("ratio", [1.0, 0.5, 2.0])
def test_large_combined_creepage_approaches_the_full_slip_quadrature(ratio):
    # rolling-contact.md section 4: F = -mu int p w/|w| dA, Mz = -mu int p (x w_y - y w_x)/|w| dA, here with the
    # spin pole (w = 0) inside the contact, so that w/|w| is discontinuous there.
    a, b = semi_axes(ratio)
    scale = SCALE
    k = 1e4  # far into full slip: the deviation of the exact solution from the limit decays like 1/k
    for xi, eta, spin in [(0.3, 0.2, 1.0), (0.0, 1.0, -2.0), (0.2, -0.5, 0.7)]:
        oracle = np.array(exact_creep(a, b, G, NU, MU, N, k * xi * scale, k * eta * scale, k * spin * scale / C))
        limit = np.array(full_slip(a, b, MU, N, xi, eta, spin / C))
        # The quadrature itself has converged: n = 256 and 1024 agree to 1e-5 mu N (measured). The oracle's limit
        # is a midpoint sum over 28 x 28 elements, with errors at the boundary staircase and at the pole of about
        # one element's share of N, 0.25 % (previous test); measured <= 0.1 %.
        print(f"a/b = {ratio}, full slip {xi, eta, spin}: oracle {oracle}, quadrature {limit}")
        np.testing.assert_allclose(oracle / [1.0, 1.0, C], limit / [1.0, 1.0, C],
                                   atol=6.0 / (math.pi * DEFAULT_ELEMENTS**2) * MU * N)  # fmt: skip


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_pure_spin_moment_opposes_the_spin_at_every_magnitude(sign):
    # kalker-hertz.md section 2 / dynamics.creep.kalker_linear: Mz = -G c^4 C33 spin at small spin; the full-slip
    # limit -sign(spin) 3 mu N P / 32 (rolling-contact.md section 4). In between, the moment must keep that sign and
    # grow with |spin|; the lateral force has the sign of -C23 spin (rolling-contact.md section 6 item 1).
    ratio = 0.7
    a, b = semi_axes(ratio)
    scale = SCALE
    previous = 0.0
    for k in (1e-4, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1e4):
        spin = sign * k * scale / C
        fx, fy, mz = exact_creep(a, b, G, NU, MU, N, 0.0, 0.0, spin)
        assert np.sign(mz) == -sign and np.sign(fy) == -sign
        assert abs(mz) > previous
        previous = abs(mz)
        assert abs(fx) <= 1e-9 * MU * N  # by the y-mirror symmetry


def test_frictional_power_is_never_positive():
    # rolling-contact.md section 1, "Totals": the frictional power V (xi Fx + eta Fy + spin Mz) <= 0 (Mz about the
    # spin centre, here the ellipse centre). Discretely it is dx dy sum p.w, and sum p.S <= 0 (stick: S = 0,
    # slip: p.S = -g |S|) with p.B p >= 0 (the shift preserves the A-norm) bounds it by -dy p.B p <= 0: no
    # tolerance beyond rounding (1e-12 of mu N |w|).
    rng = np.random.default_rng(20240611)
    for _ in range(8):
        ratio = float(rng.choice([0.5, 1.0, 2.0]))
        a, b = semi_axes(ratio)
        scale = SCALE
        xi, eta, spin_c = rng.normal(size=3) * 10.0 ** rng.uniform(-1.5, 0.5)
        fx, fy, mz = exact_creep(a, b, G, NU, MU, N, xi * scale, eta * scale, spin_c * scale / C)
        power = xi * scale * fx + eta * scale * fy + spin_c * scale / C * mz
        size = MU * N * scale * (abs(xi) + abs(eta) + abs(spin_c))
        print(f"a/b = {ratio}, creepage / scale = ({xi:+.3f}, {eta:+.3f}, {spin_c:+.3f}): power / (mu N |w|) = "
              f"{power / size:+.4f}")  # fmt: skip
        assert power <= 1e-12 * size


def test_symmetries():
    # rolling-contact.md section 5, "Symmetries": (eta, spin) -> -(eta, spin) flips Fy and Mz and keeps Fx; xi -> -xi
    # flips Fx and keeps Fy, Mz. Both hold exactly on the grid (it is symmetric about y = 0); the two solves are
    # independent, so they agree to the solver tolerance (1e-10 of the tractions; allow 1e-8 of mu N).
    ratio = 1.6
    a, b = semi_axes(ratio)
    scale = SCALE
    for xi, eta, spin_c in [(0.05, 0.1, 0.3), (0.4, -0.2, 0.5), (-0.1, 0.3, -1.2)]:
        base = np.array(exact_creep(a, b, G, NU, MU, N, xi * scale, eta * scale, spin_c * scale / C)) / [1, 1, C]
        flipped = np.array(exact_creep(a, b, G, NU, MU, N, xi * scale, -eta * scale, -spin_c * scale / C)) / [1, 1, C]
        mirrored = np.array(exact_creep(a, b, G, NU, MU, N, -xi * scale, eta * scale, spin_c * scale / C)) / [1, 1, C]
        np.testing.assert_allclose(flipped, base * [1, -1, -1], rtol=0, atol=1e-8 * MU * N)
        np.testing.assert_allclose(mirrored, base * [-1, 1, 1], rtol=0, atol=1e-8 * MU * N)


def carter_strips(a, b, poisson, friction, normal, shear_modulus, xi_x, points=20001):
    """|Fx| of 2D Carter applied to each strip y of the ellipse (the a/b -> 0 limit). [N]

    rolling-contact.md section 4, "Carter 2D": per unit width Fx/(mu F_n) = 1 - (1 - t)^2, t = |xi| R/(mu a) <= 1,
    and the 2D Hertz relation p0 = a G / (2 R (1 - nu)) gives t = |xi| G / (2 (1 - nu) mu p0). The strip at y has
    the half-width a s and peak pressure p0 s, s = sqrt(1 - y^2/b^2), so F_n = pi a p0 s^2 / 2.
    """
    p0 = 3.0 * normal / (2.0 * math.pi * a * b)
    y = np.linspace(-1.0, 1.0, points)[1:-1]
    s = np.sqrt(1.0 - y * y)
    t = np.minimum(abs(xi_x) * shear_modulus / (2.0 * (1.0 - poisson) * friction * p0 * s), 1.0)
    return float(np.trapezoid(friction * math.pi * a * p0 * s * s / 2.0 * (1.0 - (1.0 - t) ** 2), b * y))


def test_longitudinal_saturation_is_monotone_and_follows_carter_on_a_narrow_ellipse():
    # Pure longitudinal creepage, a/b = 1: |Fx| grows with |xi| and stays below mu N (Coulomb).
    ratio = 1.0
    a, b = semi_axes(ratio)
    scale = SCALE
    k11 = KALKER_025[ratio][0]
    previous = 0.0
    for k in (0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 2.0, 5.0):
        fx, _, _ = exact_creep(a, b, G, NU, MU, N, k * scale, 0.0, 0.0)
        xi_hat = k11 * k / 3.0  # rolling-contact.md section 5: xi_hat = G c^2 C11 xi / (3 mu N)
        cubic = 1.0 - (1.0 - min(xi_hat, 1.0)) ** 3  # Vermeulen-Johnson, approximate: printed only
        print(f"xi_hat = {xi_hat:.3f}: |Fx| / (mu N) = {-fx / (MU * N):.4f} (Vermeulen-Johnson {cubic:.4f})")
        assert fx < 0.0 and previous < -fx <= MU * N
        previous = -fx
    # a/b = 0.1 is close to the strip limit (C11 = 3.31 there against pi^2/(4(1 - nu)) = 3.29, kalker-hertz.md
    # section 1d), where each strip y behaves like 2D Carter. rolling-contact.md "Accuracy versus grid": on this
    # discretisation 2D Carter's Fx/(mu F_n) is 2 % too high at n = 20 (1 % at n = 40); at n = 28 along x this
    # bounds the excess by 0.02 mu N. Measured: 0 to +0.013 mu N.
    # The stick zone of the central strip is Carter's [a - 2a', a], at the leading edge x = +a (rolling-contact.md
    # section 1, "Kinematics", section 4, "Carter 2D"), a'/a = 1 - t there: its length 2a' is checked to within
    # one element (dx); measured within 0.45 dx.
    ratio = 0.1
    a, b = semi_axes(ratio)
    p0 = 3.0 * N / (2.0 * math.pi * a * b)
    for k in (0.02, 0.1, 0.2, 0.3, 0.5):
        solution = exact_traction(a, b, G, NU, MU, N, k * scale, 0.0, 0.0)
        fx = solution.forces[0]
        strips = carter_strips(a, b, NU, MU, N, G, k * scale)
        central = ~solution.slip & (np.abs(solution.y) < solution.dy)
        stick = solution.x[central]
        length = stick.max() - stick.min() + solution.dx
        carter = 2.0 * a * (1.0 - k * scale * G / (2.0 * (1.0 - NU) * MU * p0))
        print(f"a/b = 0.1, G c^2 xi/(mu N) = {k}: |Fx| / (mu N) = {-fx / (MU * N):.4f}, Carter strips "
              f"{strips / (MU * N):.4f}; central stick length / 2a {length / (2 * a):.3f}, Carter "
              f"{carter / (2 * a):.3f}")  # fmt: skip
        assert 0.0 <= -fx - strips <= 0.02 * MU * N
        assert stick.max() + solution.dx > a and abs(length - carter) <= solution.dx


@pytest.mark.parametrize("ratio", [0.1, 0.3, 1.0, 3.0, 10.0])
def test_converges_from_no_slip_to_full_slip_for_spin_and_lateral_creepage(ratio):
    # The solver must converge over the whole range (the brief), for ellipse ratios 0.1 .. 10 (elongated
    # elements, rolling-contact.md section 6 item 4), with pure spin and spin combined with lateral creepage.
    # Checks: no ConvergenceError, Coulomb's bound |F| <= mu N and |p| <= mu p_n, the power <= 0, for pure spin
    # Mz opposite to the spin, and no slip at the smallest creepage, (nearly) full slip at the largest. (The slip
    # area need not grow monotonically: under pure spin a stick strip along y = 0 behind the centre appears as
    # the leading-edge stick zone vanishes, e.g. 99.0 %, 98.1 %, 99.7 % slip at G c^3 spin/(mu N) = 0.3, 1, 3 for
    # a/b = 3, the same on a 40 x 40 grid.)
    a, b = semi_axes(ratio)
    scale = SCALE
    for eta, spin_c in [(0.0, 1.0), (1.0, -1.0), (0.5, 1.5)]:
        slipping = []
        for k in (1e-3, 0.03, 0.3, 1.0, 3.0, 100.0):
            solution = exact_traction(a, b, G, NU, MU, N, 0.0, k * eta * scale, k * spin_c * scale / C)
            fx, fy, mz = solution.forces
            assert math.hypot(fx, fy) <= MU * N * (1 + 1e-12)
            assert np.all(np.hypot(solution.px, solution.py) <= solution.bound * (1 + 1e-9))
            assert k * eta * scale * fy + k * spin_c * scale / C * mz <= 0.0
            if eta == 0.0:
                assert np.sign(mz) == -np.sign(spin_c)
            slipping.append(solution.slip.mean())
        print(f"a/b = {ratio}, (eta, spin c) ~ {eta, spin_c}: slip fraction {np.round(slipping, 3)}")
        # Measured: at most 0.3 % slip at k = 1e-3 (a/b = 10: the trailing-edge traction peak), 100 % at k = 100.
        assert slipping[0] <= 0.05 and slipping[-1] >= 0.99


def test_non_convergence_raises():
    # The brief: report non-convergence loudly. Two Newton steps are not enough for a partial-slip case.
    op = _steady_operator(1.0, 12, 12, NU)
    w = np.stack([np.full(op.x.size, 0.3), 0.5 * op.x], axis=1)
    with pytest.raises(ConvergenceError):
        _solve(op, op.shape, w, maxiter=1)


# ------------------------------------------------------------------------------------------------------------------
# The creep laws against the oracle
# ------------------------------------------------------------------------------------------------------------------

#: Ellipse ratios a/b and normalised creepages of the laws' check: (xi_hat, eta_hat, spin_hat) with xi_hat = G c^2
#: C11 xi / (3 mu N), eta_hat likewise with C22, spin_hat = G c^3 C23 spin / (mu N) (rolling-contact.md section 5):
#: from well inside the linear range to far into saturation, lateral creepage with and against the spin. (The
#: laws' saturated spin moment was fitted on another grid: ratios 0.1, 0.2 ... 10, hats 0.1, 0.3, 1, 3, 10, nu 0.28.)
LAW_RATIOS = (0.1, 0.25, 0.6, 1.6, 4.0, 10.0)
LAW_CREEPAGES = [(xi, eta, spin) for xi in (0.0, 0.4) for eta in (0.0, 0.25, -0.25, 1.5, -1.5)
                 for spin in (0.25, -0.25, 1.5, -1.5, 5.0, -5.0)]  # fmt: skip
SATURATING_LAWS = ("shen_hedrick_elkins", "polach", "fastsim")


@functools.cache
def _law_cases(ratio):
    """The oracle's (Fx, Fy, Mz) at ``ratio`` over LAW_CREEPAGES, with the contact's Kalker coefficients.

    ``spin_lever = 0.5``: the rigid slip over the step dx a particle travels, which takes the spin's own moment
    (C33) to Kalker's within 5 % up to a/b = 10, where the default overstates it fourfold (module docstring).
    """
    from contact_tables.hertz import kalker_coefficients

    a, b = semi_axes(ratio)
    coefficients = kalker_coefficients(np.array(a), np.array(b), NU)
    c11, c22, c23, c33 = (float(coefficients[name]) for name in ("c11", "c22", "c23", "c33"))
    c, mu_n = math.sqrt(a * b), MU * N
    cases = []
    for xi_hat, eta_hat, spin_hat in LAW_CREEPAGES:
        creepage = (3 * xi_hat * mu_n / (G * c * c * c11), 3 * eta_hat * mu_n / (G * c * c * c22),
                    spin_hat * mu_n / (G * c**3 * c23))  # fmt: skip
        cases.append((creepage, exact_creep(a, b, G, NU, MU, N, *creepage, spin_lever=0.5)))
    return (a, b, c11, c22, c23, c33), cases


@pytest.mark.parametrize("ratio", LAW_RATIOS)
def test_every_saturating_laws_spin_moment_is_bounded_and_has_the_exact_sign(ratio):
    # Two properties of the exact theory that every saturating law must keep: its spin moment never exceeds the
    # full-slip bound mu int p r dA = 3 mu N P / 32 (rolling-contact.md section 4; the oracle reaches it under pure
    # spin, test_full_slip_limits), and it has the exact moment's sign wherever that moment is clearly nonzero:
    # above 10 % of the bound. Nearer zero the exact moment is changing sign between its linear value and its
    # full-slip one, and the closed forms' errors decide: Shen-Hedrick-Elkins' and Polach's saturated spin moment
    # is off by 8 % of the bound rms over this grid (7 % over the grid it was fitted on), and has the wrong sign in
    # 2 of the 320 cases between 5 and 10 % (a/b = 10, xi_hat 0.4, eta_hat = spin_hat = +-0.25: +0.067 against
    # -0.061, the oracle -0.052 on a grid three times finer in x).
    from dynamics.creep import CREEP_LAWS

    (a, b, *coefficients), cases = _law_cases(ratio)
    bound = 3 * MU * N * ellipse_perimeter(a, b) / 32
    signs_checked = 0
    for creepage, (_, _, exact_mz) in cases:
        for name in SATURATING_LAWS:
            fx, fy, mz = CREEP_LAWS[name].function(a, b, *coefficients, G, MU, N, *creepage)
            assert abs(mz) <= bound * (1 + 1e-12), (name, creepage)
            assert math.hypot(fx, fy) <= MU * N * (1 + 1e-12), (name, creepage)
            if abs(exact_mz) > 0.1 * bound:
                assert np.sign(mz) == np.sign(exact_mz), (name, creepage, mz / bound, exact_mz / bound)
                signs_checked += 1
    assert signs_checked > 0.5 * len(cases) * len(SATURATING_LAWS)


def test_the_saturated_spin_moment_vanishes_with_the_adhesion_under_pure_lateral_creepage():
    # Pure lateral creepage: Kalker's linear moment G c^3 C23 eta at small creepage; in full slip the traction -mu p
    # is uniform in direction and has no moment about the centre (rolling-contact.md section 4). Shen-Hedrick-
    # Elkins used to keep (C23 / C22) mu N c there. Checked against the oracle at 1.5 and 30 times the
    # saturation creepage (eta_hat 0.5 and 10), a/b = 1: within 2 % of the bound.
    from contact_tables.hertz import kalker_coefficients
    from dynamics.creep import polach, shen_hedrick_elkins

    a, b = semi_axes(1.0)
    coefficients = kalker_coefficients(np.array(a), np.array(b), NU)
    c11, c22, c23, c33 = (float(coefficients[name]) for name in ("c11", "c22", "c23", "c33"))
    bound = 3 * MU * N * ellipse_perimeter(a, b) / 32
    for eta_hat in (0.5, 10.0):
        eta = 3 * eta_hat * MU * N / (G * a * b * c22)
        exact = exact_creep(a, b, G, NU, MU, N, 0.0, eta, 0.0, spin_lever=0.5)[2]
        for law in (shen_hedrick_elkins, polach):
            assert law(a, b, c11, c22, c23, c33, G, MU, N, 0.0, eta, 0.0)[2] == pytest.approx(exact, abs=0.02 * bound)


def test_the_reported_spin_cases_are_bounded():
    # The cases, measured there against CONTACT: a = 4 mm, b = 20 mm, G = 82 GPa, mu = 0.3, N = 82 kN,
    # pure spin 0.3386 /m: Mz = -0.814 mu N c exact, -2.99 mu N c by Shen-Hedrick-Elkins' scaled moment. The
    # oracle reproduces -0.814 (module docstring); every saturating law now stays below the full-slip bound
    # (1.205 mu N c) with the exact sign, and within 15 % of the exact moment here.
    from contact_tables.hertz import kalker_coefficients
    from dynamics.creep import CREEP_LAWS

    a, b, shear_modulus, friction, normal, spin = 4e-3, 20e-3, 82e9, 0.3, 82e3, 0.3386
    coefficients = kalker_coefficients(np.array(a), np.array(b), 0.28)
    cij = [float(coefficients[name]) for name in ("c11", "c22", "c23", "c33")]
    scale = friction * normal * math.sqrt(a * b)
    exact = exact_creep(a, b, shear_modulus, 0.28, friction, normal, 0.0, 0.0, spin, spin_lever=0.5)[2] / scale
    assert exact == pytest.approx(-0.814, abs=0.01)
    bound = 3 * friction * normal * ellipse_perimeter(a, b) / 32 / scale
    for name in SATURATING_LAWS:
        mz = CREEP_LAWS[name].function(a, b, *cij, shear_modulus, friction, normal, 0.0, 0.0, spin)[2] / scale
        assert -bound <= mz < 0.0
        assert mz == pytest.approx(exact, rel=0.15), name
