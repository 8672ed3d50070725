"""Exact rolling contact on the elastic half-space: Kalker's complete theory, discretised (CONTACT's method).

::

    from contact_tables import rolling
    grid = rolling.hertz_grid(a=6e-3, b=4e-3)                   # the potential contact area
    normal = rolling.solve_normal(grid, rolling.quadratic_gap(grid, A, B), load=1e5,
                                  shear_modulus=8.1e10, poisson_ratio=0.28)
    result = rolling.solve_rolling(normal, creepage=(1e-3, 0.0), spin=0.0, friction=0.3)
    result.force_x, result.force_y, result.moment_z, result.stick

Method and formulas: ``shared/reference/rolling-contact.md`` (sections 1-3). A rectangular
grid of elements with constant tractions; influence coefficients of uniform tractions on a
rectangle (Love; Boussinesq and Cerruti for both half-spaces, :func:`influence_coefficients`).
For elastically similar (quasi-identical) bodies the normal problem is solved first and the
tangential one with its traction bound ``mu p_n`` ("Johnson's process"); for bodies of
different materials (:func:`combined_materials`, Kalker's difference parameter K != 0) the
pressure's tangential displacements enter the slip and the tractions' normal ones the gap, and
:func:`solve_rolling` solves the two problems in turn (Panagiotopoulos' process).

- Normal: the pressure ``p >= 0``, the deformed gap ``e = h - approach + u_n >= 0`` and ``p e
  = 0``, for a total load, by the constrained conjugate gradients of Polonsky & Keer (1999)
  with the displacements by FFT (an exact linear convolution on a zero-padded grid).
- Tangential, steady rolling at speed ``V`` in +x (the leading edge at +x, particles moving
  through the contact at -V): the slip over one element step ``dx`` is ``S = dx w + u(x) - u(x +
  dx)`` with the rigid slip ``w = (xi - phi y, eta + phi x)``; adhesion ``S = 0`` where ``|p_t|
  <= mu p_n``, slip ``p_t = -mu p_n S / |S|`` elsewhere. A shift (Cattaneo) is the same with ``S
  = shift + u(x)``. Solved by block Gauss-Seidel from the leading to the trailing edge
  (:mod:`contact_tables._kernels.rolling`); on large grids each sweep starts from all slips
  recomputed by FFT and keeps current by direct updates only those of the elements still to
  visit.

Signs (the reference's): tractions act on body 1 (the upper body, z into it), displacements
and velocities are body 1's relative to body 2, so a positive creepage gives ``F_x < 0``
(``F_x = -G ab C11 xi`` in the linear limit). SI units throughout.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import fft

from ._kernels import rolling as kernels

__all__ = [
    "ContactGrid",
    "Influence",
    "NormalSolution",
    "RollingSolution",
    "hertz_grid",
    "hertz_pressure",
    "quadratic_gap",
    "influence_coefficients",
    "solve_normal",
    "solve_rolling",
    "solve_shift",
]


@dataclass(frozen=True)
class ContactGrid:
    """The potential contact area: a uniform grid of rectangular elements (:func:`hertz_grid` builds one)."""

    x: np.ndarray  # (mx,) element centres along the rolling direction [m]
    y: np.ndarray  # (my,) element centres across it [m]
    dx: float  # element length [m]
    dy: float  # element width [m]; a strip's whole width for the 2D problem
    strip: bool = False  # one row of elements standing for the plane (2D) problem

    @property
    def shape(self) -> tuple[int, int]:
        """Elements ``(mx, my)``."""
        return self.x.size, self.y.size

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """Element centres as (mx, my) arrays ``(x, y)``. [m]"""
        return np.meshgrid(self.x, self.y, indexing="ij")


def hertz_grid(a: float, b: float, elements: int = 40, margin: int = 2,
               strip_width: float | None = None) -> ContactGrid:  # fmt: skip
    """Grid around a Hertz ellipse of semi-axes ``a`` (x) and ``b`` (y) [m].

    ``elements`` across each axis of the ellipse, its bounding box on element edges, and
    ``margin`` exterior elements on each side (the reference's recommended 2). With
    ``strip_width`` [m] the grid is one row that wide in y (a 2D problem; the reference uses
    200 a).
    """
    if elements < 2 or margin < 0:
        raise ValueError(f"hertz_grid needs elements >= 2 and margin >= 0 (got {elements}, {margin})")
    dx = 2.0 * a / elements
    x = -a - margin * dx + dx * (np.arange(elements + 2 * margin) + 0.5)
    if strip_width is not None:
        return ContactGrid(x, np.zeros(1), dx, float(strip_width), strip=True)
    dy = 2.0 * b / elements
    y = -b - margin * dy + dy * (np.arange(elements + 2 * margin) + 0.5)
    return ContactGrid(x, y, dx, dy)


def quadratic_gap(grid: ContactGrid, A: float, B: float) -> np.ndarray:
    """Hertz's undeformed gap ``A x^2 + B y^2`` at the element centres [m]; A, B: half the relative curvatures [m-1]."""
    x, y = grid.mesh()
    return A * x * x + B * y * y


def _corners(function, grid: ContactGrid, kx: np.ndarray, ky: np.ndarray) -> np.ndarray:
    """``[[f]]`` of the reference: ``f`` over the corners of the element at offset ``(kx, ky)`` (mesh arrays)."""
    dx, dy = grid.dx, grid.dy
    x, y = kx * dx, ky * dy
    return (
        function(x - dx / 2, y - dy / 2)
        - function(x + dx / 2, y - dy / 2)
        - function(x - dx / 2, y + dy / 2)
        + function(x + dx / 2, y + dy / 2)
    )


def _j1(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``Y ln(X + r)`` less a function of Y alone: ``Y asinh(X / |Y|)``, 0 at Y = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(y == 0.0, 0.0, y * np.arcsinh(x / np.abs(y)))


def _j2(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``X ln(Y + r)`` less a function of X alone."""
    return _j1(y, x)


def _j5(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``Y ln r + X atan(Y / X)``: the integral of ``X / r^2`` over X and Y; its terms 0 at r = 0 and at X = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.hypot(x, y)
        return np.where(r == 0.0, 0.0, y * np.log(r)) + np.where(x == 0.0, 0.0, x * np.arctan(y / x))


def _j6(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``X ln r + Y atan(X / Y)``: the integral of ``Y / r^2``."""
    return _j5(y, x)


@dataclass(frozen=True)
class Materials:
    """Two bodies' elastic constants combined (the reference, section 1): what the solvers take."""

    shear_modulus: float  # G, with 1/G = (1/G1 + 1/G2) / 2 [Pa]
    poisson_ratio: float  # nu, with nu/G = (nu1/G1 + nu2/G2) / 2 [1]
    difference: float  # Kalker's difference parameter K = (G/4) [(1 - 2 nu1)/G1 - (1 - 2 nu2)/G2] [1]


def combined_materials(shear_modulus_1: float, poisson_ratio_1: float, shear_modulus_2: float,
                       poisson_ratio_2: float) -> Materials:  # fmt: skip
    """Body 1's (the wheel's) and body 2's shear moduli [Pa] and Poisson's ratios combined.

    ``K = 0`` for elastically similar bodies (quasi-identity): the normal and tangential
    problems do not interact. Raises ValueError for a modulus that is not positive or a ratio
    outside ``[0, 0.5]``.
    """
    for name, value in (("shear_modulus_1", shear_modulus_1), ("shear_modulus_2", shear_modulus_2)):
        if not value > 0:
            raise ValueError(f"{name} must be positive (got {value} Pa)")
    for name, value in (("poisson_ratio_1", poisson_ratio_1), ("poisson_ratio_2", poisson_ratio_2)):
        if not 0.0 <= value <= 0.5:
            raise ValueError(f"{name} must lie in [0, 0.5] (got {value})")
    g = 2.0 / (1.0 / shear_modulus_1 + 1.0 / shear_modulus_2)
    nu = g * (poisson_ratio_1 / shear_modulus_1 + poisson_ratio_2 / shear_modulus_2) / 2.0
    k = g / 4.0 * ((1.0 - 2.0 * poisson_ratio_1) / shear_modulus_1 - (1.0 - 2.0 * poisson_ratio_2) / shear_modulus_2)
    return Materials(g, nu, k)


@dataclass(frozen=True)
class Influence:
    """Displacement per unit uniform traction on an element, by offset of element indices. [m Pa-1]

    Arrays ``(2 mx + 1, 2 my - 1)`` over offsets ``kx = -mx .. mx`` and ``ky = -(my - 1) .. my - 1``
    (index ``[kx + mx, ky + my - 1]``): the normal ``nn`` and the tangential ``xx``, ``xy`` (=
    ``yx``), ``yy`` of both half-spaces together, and the tangential displacements of a
    pressure ``xn``, ``yn`` (the normal ones of a tangential traction are ``nx = -xn``, ``ny =
    -yn``); those are None for quasi-identical bodies (difference parameter 0), which do not
    couple the normal and the tangential problems.
    """

    nn: np.ndarray
    xx: np.ndarray
    xy: np.ndarray
    yy: np.ndarray
    xn: np.ndarray | None = None
    yn: np.ndarray | None = None


def influence_coefficients(grid: ContactGrid, shear_modulus: float, poisson_ratio: float,
                           difference: float = 0.0) -> Influence:  # fmt: skip
    """Love's and Cerruti's coefficients of uniform tractions on the grid's rectangles (the reference's table).

    ``A_nn = (1 - nu) [[j1 + j2]] / (pi G)``, ``A_xx = [[j1 + (1 - nu) j2]] / (pi G)``, ``A_yy =
    [[j2 + (1 - nu) j1]] / (pi G)``, ``A_xy = -nu [[r]] / (pi G)``, and for a ``difference``
    parameter K != 0 ``A_xn = -K [[j5]] / (pi G)``, ``A_yn = -K [[j6]] / (pi G)``; ``G`` the
    combined shear modulus [Pa], ``nu`` Poisson's ratio (:func:`combined_materials`).
    """
    mx, my = grid.shape
    kx, ky = np.meshgrid(np.arange(-mx, mx + 1), np.arange(-(my - 1), my), indexing="ij")
    nu, scale = poisson_ratio, 1.0 / (np.pi * shear_modulus)
    j1, j2 = _corners(_j1, grid, kx, ky), _corners(_j2, grid, kx, ky)
    coupled = {}
    if difference != 0.0:
        coupled = {"xn": -difference * scale * _corners(_j5, grid, kx, ky),
                   "yn": -difference * scale * _corners(_j6, grid, kx, ky)}  # fmt: skip
    return Influence(
        nn=(1.0 - nu) * scale * (j1 + j2),
        xx=scale * (j1 + (1.0 - nu) * j2),
        xy=-nu * scale * _corners(np.hypot, grid, kx, ky),
        yy=scale * (j2 + (1.0 - nu) * j1),
        **coupled,
    )


class _Convolution:
    """``u = sum_J K(I - J) p_J`` on the grid by FFT (zero padding: a linear convolution, no wrap-around).

    Padded to at least ``2 m - 1`` per axis, to a length of small prime factors (fast FFTs).

    ``kernel``: one of :class:`Influence`'s arrays (offset ``(kx, ky)`` at ``[kx + mx, ky + my - 1]``).
    """

    def __init__(self, kernel: np.ndarray, shape: tuple[int, int]) -> None:
        mx, my = shape
        self.shape = shape
        self.padded = (fft.next_fast_len(2 * mx - 1, real=True), fft.next_fast_len(2 * my - 1, real=True))
        periodic = np.zeros(self.padded)
        kx, ky = np.meshgrid(np.arange(-(mx - 1), mx), np.arange(-(my - 1), my), indexing="ij")
        periodic[kx % self.padded[0], ky % self.padded[1]] = kernel[kx + mx, ky + my - 1]
        self.spectrum = fft.rfft2(periodic)

    def __call__(self, p: np.ndarray) -> np.ndarray:
        mx, my = self.shape
        return fft.irfft2(self.spectrum * fft.rfft2(p, s=self.padded), s=self.padded)[:mx, :my]


class _TangentialConvolution:
    """The tangential displacements ``(A_xx q_x + A_xy q_y, A_xy q_x + A_yy q_y)`` by FFT, on arrays indexed ``[y, x]``.

    Only over ``box`` (``(y0, y1, x0, x1)``, the elements whose ``q`` can be nonzero), with
    the padding a linear convolution needs and FFT lengths of small prime factors; zero
    outside it. ``influence`` is the :class:`Influence` of a grid of ``(mx, my)`` elements.
    """

    def __init__(self, influence: Influence, box: tuple[int, int, int, int]) -> None:
        mx, my = (influence.xx.shape[0] - 1) // 2, (influence.xx.shape[1] + 1) // 2
        y0, y1, x0, x1 = box
        self.box = (slice(y0, y1), slice(x0, x1))
        by, bx = y1 - y0, x1 - x0
        self.padded = (fft.next_fast_len(2 * by - 1, real=True), fft.next_fast_len(2 * bx - 1, real=True))
        ky, kx = np.meshgrid(np.arange(-(by - 1), by), np.arange(-(bx - 1), bx), indexing="ij")
        spectra = []
        for kernel in (influence.xx, influence.xy, influence.yy):
            periodic = np.zeros(self.padded)
            periodic[ky % self.padded[0], kx % self.padded[1]] = kernel[kx + mx, ky + my - 1]
            spectra.append(fft.rfft2(periodic))
        self.xx, self.xy, self.yy = spectra
        self.shape = (my, mx)

    def __call__(self, qx: np.ndarray, qy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        by, bx = self.box[0].stop - self.box[0].start, self.box[1].stop - self.box[1].start
        spectrum_x, spectrum_y = fft.rfft2(qx[self.box], s=self.padded), fft.rfft2(qy[self.box], s=self.padded)
        ux, uy = np.zeros(self.shape), np.zeros(self.shape)
        ux[self.box] = fft.irfft2(self.xx * spectrum_x + self.xy * spectrum_y, s=self.padded)[:by, :bx]
        uy[self.box] = fft.irfft2(self.xy * spectrum_x + self.yy * spectrum_y, s=self.padded)[:by, :bx]
        return ux, uy


@dataclass(frozen=True)
class NormalSolution:
    """The normal problem's solution on a grid (:func:`solve_normal`)."""

    grid: ContactGrid
    influence: Influence
    shear_modulus: float  # [Pa]
    poisson_ratio: float  # [1]
    pressure: np.ndarray  # (mx, my) [Pa]
    approach: float  # [m]
    load: float  # [N]
    iterations: int
    difference: float = 0.0  # Kalker's K [1]
    gap: np.ndarray | None = None  # (mx, my) the undeformed gap solved for [m]; None for a prescribed pressure

    @property
    def in_contact(self) -> np.ndarray:
        """(mx, my) True where the pressure is positive."""
        return self.pressure > 0.0

    @property
    def area(self) -> float:
        """Area of the elements in contact. [m2]"""
        return float(self.in_contact.sum()) * self.grid.dx * self.grid.dy


#: Elements clipped or admitted in one conjugate-gradient step whose displacements are added
#: directly (a column of influence coefficients each); more, and they are recomputed by FFT.
_DIRECT_CHANGES = 64


#: :func:`solve_normal`'s stopping rule and iteration limit, also those of the normal problem
#: :func:`solve_rolling` solves again for bodies of different materials.
_NORMAL_TOLERANCE, _NORMAL_MAX_ITERATIONS = 1e-10, 2000


def solve_normal(grid: ContactGrid, gap: np.ndarray, load: float, shear_modulus: float, poisson_ratio: float,
                 tolerance: float = _NORMAL_TOLERANCE, max_iterations: int = _NORMAL_MAX_ITERATIONS,
                 difference: float = 0.0) -> NormalSolution:  # fmt: skip
    """Pressure of the normal problem of an undeformed ``gap`` (mx, my) [m] under ``load`` [N].

    Polonsky & Keer's conjugate gradients (the reference, section 3): on the elements in
    contact the mean deformed gap is the approach; pressures are clipped at 0, elements that
    would overlap are re-admitted with the conjugacy restarted, and the pressures are scaled
    to the load after each step. One FFT product per step (the displacements of the search
    direction); the pressures' displacements follow the step, with those of the few elements
    clipped or admitted added directly. Stops when the relative change of the pressures is
    below ``tolerance``. ``difference``: Kalker's K of the two bodies (:func:`combined_materials`);
    if not 0, :func:`solve_rolling` solves this problem again with the tangential tractions'
    normal displacements (the gap is kept for that).

    Raises
    ------
    ValueError
        If the load is not positive, the gap's shape is not the grid's, or the iteration does
        not converge within ``max_iterations``.
    """
    gap = np.ascontiguousarray(gap, dtype=np.float64)
    if gap.shape != grid.shape:
        raise ValueError(f"the gap has shape {gap.shape}, the grid {grid.shape}: give one value per element")
    if not load > 0:
        raise ValueError(f"the normal load must be positive (got {load} N)")
    influence = influence_coefficients(grid, shear_modulus, poisson_ratio, difference)
    pressure, approach, iterations = _normal_pressure(grid, influence.nn, gap, load, tolerance, max_iterations)
    return NormalSolution(grid, influence, shear_modulus, poisson_ratio, pressure, approach, load, iterations,
                          difference, gap)  # fmt: skip


def _normal_pressure(grid: ContactGrid, kernel: np.ndarray, gap: np.ndarray, load: float, tolerance: float,
                     max_iterations: int) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """:func:`solve_normal`'s iteration with the coefficients ``kernel``: ``(pressure, approach, iterations)``."""
    product = _Convolution(kernel, grid.shape)
    mean_pressure = load / (grid.dx * grid.dy * gap.size)
    # first guess: a uniform pressure where the gap is below its median
    pressure = np.where(gap <= np.median(gap), 1.0, 0.0)
    pressure *= mean_pressure * gap.size / pressure.sum()
    displacement = product(pressure)
    residual, direction = np.zeros_like(pressure), np.zeros_like(pressure)
    changed, changes = np.zeros(_DIRECT_CHANGES, dtype=np.int64), np.zeros(_DIRECT_CHANGES)
    previous_norm, conjugate = 1.0, False
    for iteration in range(1, max_iterations + 1):
        previous_norm = kernels.conjugate_direction(pressure, displacement, gap, residual, direction, previous_norm,
                                                    conjugate)  # fmt: skip
        response = product(direction)
        admitted, exact, change = kernels.conjugate_step(kernel, pressure, residual, direction, response,
                                                         displacement, mean_pressure, changed, changes)  # fmt: skip
        conjugate = not admitted
        if not exact:
            displacement = product(pressure)
        if change <= tolerance:
            contact = pressure > 0.0
            return pressure, float((product(pressure) + gap)[contact].mean()), iteration
    raise ValueError(f"the normal problem did not converge in {max_iterations} iterations; refine or enlarge the grid")


def hertz_pressure(grid: ContactGrid, a: float, b: float, load: float, shear_modulus: float,
                   poisson_ratio: float, difference: float = 0.0) -> NormalSolution:  # fmt: skip
    """Hertz's pressure ``p0 sqrt(1 - x^2/a^2 - y^2/b^2)`` on the elements whose centres lie in the ellipse.

    Prescribed instead of solved (CONTACT's Hertz option, as Kalker's tables are computed):
    scaled so that the elements carry ``load`` [N]; on a strip grid (2D) the ellipse is the
    strip ``|x| < a``. The approach is not computed (NaN). With a ``difference`` parameter K
    != 0 the pressure still is Hertz's, and only its tangential displacements enter the
    tangential problem.
    """
    x, y = grid.mesh()
    ratio = 1.0 - (x / a) ** 2 - (0.0 if grid.strip else (y / b) ** 2)
    pressure = np.sqrt(np.clip(ratio, 0.0, None))
    pressure *= load / (pressure.sum() * grid.dx * grid.dy)
    influence = influence_coefficients(grid, shear_modulus, poisson_ratio, difference)
    return NormalSolution(grid, influence, shear_modulus, poisson_ratio, pressure, np.nan, load, 0, difference)


@dataclass(frozen=True)
class RollingSolution:
    """The tangential problem's solution (:func:`solve_rolling`, :func:`solve_shift`). Forces on body 1."""

    normal: NormalSolution
    traction_x: np.ndarray  # (mx, my) [Pa]
    traction_y: np.ndarray
    slip_x: np.ndarray  # (mx, my) the slip over one element step, divided by it (a creepage) [1]
    slip_y: np.ndarray
    stick: np.ndarray  # (mx, my) bool: in contact and adhering
    force_x: float  # [N]
    force_y: float
    moment_z: float  # about the grid's origin [N m]
    frictional_power: float  # the tractions' power on the slip per unit rolling speed, <= 0 [N]
    sweeps: int  # of the last tangential solve
    alternations: int = 1  # normal and tangential solves in turn (bodies of different materials)

    @property
    def stick_area(self) -> float:
        """Area of the adhering elements. [m2]"""
        return float(self.stick.sum()) * self.normal.grid.dx * self.normal.grid.dy


#: Elements in contact from which each tangential sweep starts from all slips recomputed by FFT
#: and keeps only those of the elements still to visit current (half the direct updates of a
#: sweep that keeps them all); below, one FFT product costs more than that half.
_FFT_REFRESH_FROM = 700


def _tangential(normal: NormalSolution, rigid: tuple[np.ndarray, np.ndarray], friction: float, steady: bool,
                tolerance: float, max_sweeps: int, relaxation: float) -> RollingSolution:  # fmt: skip
    if not 0.0 < relaxation <= 1.0:
        raise ValueError(f"relaxation must lie in (0, 1] (got {relaxation}); 0.7 is the default")
    grid, influence = normal.grid, normal.influence
    contact = normal.in_contact
    with np.errstate(invalid="ignore"):  # inf friction times 0 pressure outside the contact
        bound = np.where(contact, friction * normal.pressure, 0.0)
    # the sweeps' arrays transposed, [y, x]: the lines they visit in turn are contiguous
    kernels_yx = tuple(np.ascontiguousarray(array[1:-1].T) for array in (influence.xx, influence.xy, influence.yy))
    rigid_x, rigid_y, bound, inside = (np.ascontiguousarray(array.T) for array in (*rigid, bound, contact))
    lines, columns = np.flatnonzero(inside.any(axis=1)), np.flatnonzero(inside.any(axis=0))
    first = np.full(inside.shape[0], inside.shape[1], dtype=np.int64)  # each line's span in contact
    last = np.zeros(inside.shape[0], dtype=np.int64)
    first[lines] = inside[lines].argmax(axis=1)
    last[lines] = inside.shape[1] - inside[lines, ::-1].argmax(axis=1)
    # q can be nonzero in contact and, rolling, at the element behind each line's trailing edge (q = -p ahead)
    box = (lines[0], lines[-1] + 1, max(columns[0] - 1, 0) if steady else columns[0], columns[-1] + 1)
    displacements = _TangentialConvolution(influence, box)
    px, py, qx, qy = (np.zeros(inside.shape) for _ in range(4))
    sx, sy = rigid_x.copy(), rigid_y.copy()
    state = np.where(inside, 2, 0).astype(np.int64)
    source_x = np.zeros(kernels.BLOCK, dtype=np.int64)
    delta_x, delta_y = np.zeros(kernels.BLOCK), np.zeros(kernels.BLOCK)
    causal = contact.sum() >= _FFT_REFRESH_FROM
    change, largest, sweeps = np.inf, 0.0, 0
    while sweeps < max_sweeps and change > tolerance * largest:
        if causal and sweeps > 0:  # all slips of the last sweep's q: it kept only those still to visit current
            ux, uy = displacements(qx, qy)
            sx, sy = rigid_x + ux, rigid_y + uy
        change, largest = kernels.tangential_sweep(*kernels_yx, bound, state, steady, px, py, qx, qy, sx, sy, first,
                                                   last, source_x, delta_x, delta_y, relaxation, causal)  # fmt: skip
        sweeps += 1
    if change > tolerance * max(largest, 1e-300):
        raise ValueError(
            f"the tangential problem did not converge in {max_sweeps} sweeps (last change {change:.3g} "
            "Pa); raise max_sweeps or the tolerance"
        )
    ux, uy = displacements(qx, qy)
    sx, sy, px, py, stick = (rigid_x + ux).T, (rigid_y + uy).T, px.T, py.T, (state == 1).T
    x, y = grid.mesh()
    area = grid.dx * grid.dy
    slip_x, slip_y = np.where(contact, sx / grid.dx, 0.0), np.where(contact, sy / grid.dx, 0.0)
    return RollingSolution(
        normal=normal, traction_x=px, traction_y=py, slip_x=slip_x, slip_y=slip_y, stick=stick,
        force_x=float(px.sum() * area), force_y=float(py.sum() * area), moment_z=float(np.sum(x * py - y * px) * area),
        frictional_power=float(np.sum(px * slip_x + py * slip_y) * area), sweeps=sweeps,
    )  # fmt: skip


def solve_rolling(normal: NormalSolution, creepage: tuple[float, float], spin: float, friction: float,
                  spin_lever: float = 1 / 6, tolerance: float = 1e-9, max_sweeps: int = 5000,
                  relaxation: float = 0.7, max_alternations: int = 100) -> RollingSolution:  # fmt: skip
    """Steady rolling in +x at creepages ``(xi, eta)`` [1] and ``spin`` [rad m-1], Coulomb ``friction`` [1].

    ``friction = inf``: no slip anywhere (the linear theory). The spin turns about the grid's
    origin; its lever arm in the lateral slip is taken ``spin_lever * dx`` ahead. The default
    1/6 is CONTACT's (``kin%facphi``, ``shared/reference/rolling-contact.md`` section 1): it
    cancels most of the scheme's first-order error in the spin's lateral force (C23); 0 keeps
    the rigid slip at the element centres. Sweeps stop when the largest change of a traction
    is within ``tolerance`` times the largest traction; the moment is about the origin.
    ``relaxation`` (0 to 1) scales each adhesive change; it does not change the solution, only
    the sweeps it takes: 0.7 takes about two thirds of those of full steps
    (``tools/bench_rolling.py``; CONTACT's SteadyGS under-relaxes adhesion too, by 0.8-0.9).

    Bodies of different materials (``normal.difference``, Kalker's K, not 0): the pressure's
    tangential displacements add to the slip, and the tractions' normal displacements to the
    gap of a pressure solved from one (:func:`solve_normal`), which is solved again (to its
    default tolerance); the two problems in turn (Panagiotopoulos' process, the reference
    section 1) until the pressure changes by no more than ``tolerance`` of its peak, at most
    ``max_alternations`` times. The returned tractions are those of the returned ``normal``'s
    pressure.

    Raises
    ------
    ValueError
        If the sweeps do not converge within ``max_sweeps``, or the alternation within
        ``max_alternations``.
    """
    grid = normal.grid
    xi, eta = creepage
    x, y = grid.mesh()
    rigid = (grid.dx * (xi - spin * y), grid.dx * (eta + spin * (x + spin_lever * grid.dx)))
    if normal.difference == 0.0:
        return _tangential(normal, rigid, friction, True, tolerance, max_sweeps, relaxation)
    influence = normal.influence
    coupling = {name: _Convolution(getattr(influence, name), grid.shape) for name in ("xn", "yn")}
    current = normal
    for alternation in range(1, max_alternations + 1):
        # the steady pressure's slip over a step: sum_J A_tn(I - J) (p_J - p_(J+1)), J + 1 the element ahead
        change_ahead = current.pressure - np.concatenate([current.pressure[1:], np.zeros((1, grid.shape[1]))])
        coupled = (rigid[0] + coupling["xn"](change_ahead), rigid[1] + coupling["yn"](change_ahead))
        result = _tangential(current, coupled, friction, True, tolerance, max_sweeps, relaxation)
        if normal.gap is None:  # a prescribed pressure: nothing to solve again
            return result
        # the tractions' normal displacements, A_nx = -A_xn, A_ny = -A_yn
        lift = -(coupling["xn"](result.traction_x) + coupling["yn"](result.traction_y))
        pressure, approach, iterations = _normal_pressure(grid, influence.nn, normal.gap + lift, normal.load,
                                                          _NORMAL_TOLERANCE, _NORMAL_MAX_ITERATIONS)  # fmt: skip
        change = float(np.abs(pressure - current.pressure).max())
        if change <= tolerance * float(pressure.max()):
            return replace(result, alternations=alternation)
        current = replace(normal, pressure=pressure, approach=approach, iterations=iterations)
    raise ValueError(
        f"the normal and tangential problems did not agree within {max_alternations} alternations (K = "
        f"{normal.difference:.3g}); raise max_alternations or the tolerance"
    )


def solve_shift(normal: NormalSolution, shift: tuple[float, float], friction: float, tolerance: float = 1e-9,
                max_sweeps: int = 5000, relaxation: float = 0.7) -> RollingSolution:  # fmt: skip
    """Body 1 shifted by ``shift`` (x, y) [m] from rest without traction (Cattaneo, Mindlin): ``S = shift + u``.

    The slips are returned divided by the grid's ``dx``, like the rolling ones; the
    frictional power then is the work of the shift per ``dx``. The iteration's options are
    :func:`solve_rolling`'s. Quasi-identical bodies only: with a difference parameter K != 0
    the tractions at rest under load are not 0 and depend on how the load was applied.

    Raises
    ------
    ValueError
        If ``normal.difference`` is not 0, or the sweeps do not converge.
    """
    if normal.difference != 0.0:
        raise ValueError(
            f"solve_shift takes quasi-identical bodies (difference 0, got {normal.difference:.3g}): with K != 0 "
            "the state at rest depends on the loading history; solve steady rolling instead"
        )
    grid = normal.grid
    rigid = (np.full(grid.shape, float(shift[0])), np.full(grid.shape, float(shift[1])))
    return _tangential(normal, rigid, friction, False, tolerance, max_sweeps, relaxation)
