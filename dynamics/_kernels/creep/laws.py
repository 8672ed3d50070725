"""Creep laws (numba).

Sources: ``shared/reference/kalker-hertz.md`` (linear theory, FASTSIM flexibilities), Shen,
Hedrick & Elkins (1983) for the saturation, Kalker (1982) for FASTSIM, Polach (1999), "A fast
wheel-rail forces calculation computer code", Vehicle System Dynamics 33 (suppl.) 728-739, for
the Polach law; ``contact_tables.creep_table`` for the tabulated exact theory.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from .._jit import jit, jit_borrowing_inline
from ..contact.interp import cell_by_bisection

#: Strips across and elements along the contact ellipse in FASTSIM by default.
FASTSIM_STRIPS = 40
FASTSIM_ELEMENTS = 40
#: The most strips (elements) a FASTSIM grid may have.
MAX_FASTSIM_GRID = 999


@jit
def kalker_linear(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Kalker's linear theory (kalker-hertz.md section 2).

    ``fx = -G a b C11 xi_x``, ``fy = -G a b (C22 xi_y + sqrt(ab) C23 spin)``,
    ``mz = -G (ab)^1.5 (-C23 xi_y + sqrt(ab) C33 spin)``.
    """
    c = math.sqrt(a * b)
    fx = -shear_modulus * a * b * c11 * xi_x
    fy = -shear_modulus * a * b * (c22 * xi_y + c * c23 * spin)
    mz = -shear_modulus * a * b * c * (-c23 * xi_y + c * c33 * spin)
    return fx, fy, mz


@jit
def shen_hedrick_elkins(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Kalker's linear forces saturated after Shen, Hedrick and Elkins (1983); the spin moment bounded.

    With ``u = |F_linear| / (mu N)`` the resultant becomes ``mu N (u - u^2/3 + u^3/27)`` for
    ``u <= 3`` and ``mu N`` beyond, in the linear force's direction. The spin moment is
    :func:`saturated_spin_moment` (scaling Kalker's linear moment by the force factor, as is
    commonly done, leaves it unbounded: up to 5 times the full-slip moment).
    """
    fx, fy, _ = kalker_linear(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
    limit = friction * normal
    if limit <= 0.0:
        return 0.0, 0.0, 0.0
    mz = saturated_spin_moment(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
    linear = math.sqrt(fx * fx + fy * fy)
    if linear == 0.0:  # no force to saturate (at most a spin moment)
        return fx, fy, mz
    scale = _cubic_saturation(linear / limit) * limit / linear
    return fx * scale, fy * scale, mz


@jit
def _cubic_saturation(u):
    """Shen-Hedrick-Elkins' saturated share of mu N at ``u`` times the saturation force: u - u^2/3 + u^3/27 up to 1."""
    return u - u * u / 3.0 + u * u * u / 27.0 if u <= 3.0 else 1.0


#: Weight of the spin's lateral creepage in :func:`saturated_spin_moment`'s saturation (fitted
#: to Kalker's exact theory: long ellipses, a/b up to 10).
SPIN_LATERAL_WEIGHT = 0.3


@jit
def full_slip_spin_moment(a, b, friction, normal):
    """``mu int p r dA = 3 mu N P / 32``: a Hertzian contact's largest spin moment (pure spin, full slip). [N m]

    ``P`` the ellipse's perimeter, by Ramanujan's second approximation (below the true one by
    less than 1.2e-5 up to a/b = 10, 4e-4 at 1000); ``shared/reference/rolling-contact.md``
    section 4.
    """
    h = ((a - b) / (a + b)) ** 2
    perimeter = math.pi * (a + b) * (1.0 + 3.0 * h / (10.0 + math.sqrt(4.0 - 3.0 * h)))
    return 3.0 * friction * normal * perimeter / 32.0


@jit
def saturated_spin_moment(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """A spin moment about the contact normal that saturates as Kalker's exact theory does. [N m]

    Two parts, each Kalker's linear one at small creepage:

    - the lateral creepage's ``G c^3 C23 xi_y (1 - s)``, ``s`` the Shen-Hedrick-Elkins share
      of ``mu N`` of the linear force: in full slip the traction of a translation has no moment;
    - the spin's ``-G c^4 C33 spin`` saturated towards its full-slip value ``M_s``:
      ``M_s h(u)``, ``h(u) = u / (1 + u^(4/3))^(3/4)`` (the exponent fitted to Kalker's exact
      theory for pure spin on a circle), ``u = max(|G c^4 C33 spin| / M_s, w G c^3 C23 |spin| /
      (mu N))`` (:data:`SPIN_LATERAL_WEIGHT` w: on long ellipses the spin's lateral traction
      saturates first). ``M_s`` is the full-slip spin moment :func:`full_slip_spin_moment`
      ``M_0`` while the spin's pole ``v x e_z / spin`` (``v = (xi_x, xi_y)``) lies inside the
      contact, falling outside it to its limit ``mu N |spin| (v_x^2 a^2 + v_y^2 b^2) / (5
      |v|^3)`` (the first order in ``spin / |v|`` of ``-mu int p (x w_y - y w_x) / |w| dA``):
      ``M_s = M_0 max(1 - e^2, k / sqrt(1 + k^2))``, ``e`` the pole's distance over the
      contact's semi-axis that way and ``k`` that limit over M_0.

    The result has the sign of the exact theory and stays within ``M_0`` (checked against the
    exact half-space solution of tests/dynamics/test_rolling_contact_oracle.py over a/b 0.1
    to 10).
    """
    limit = friction * normal
    if limit <= 0.0:
        return 0.0
    area = a * b  # c^2
    coupling = shear_modulus * area * math.sqrt(area) * c23  # G c^3 C23
    fx = -shear_modulus * area * c11 * xi_x  # Kalker's linear forces
    fy = -shear_modulus * area * c22 * xi_y - coupling * spin
    moment = coupling * xi_y * (1.0 - _cubic_saturation(math.sqrt(fx * fx + fy * fy) / limit))
    bound = full_slip_spin_moment(a, b, friction, normal)
    if spin != 0.0:
        size = abs(spin)
        vx2, vy2 = xi_x * xi_x, xi_y * xi_y
        along = vx2 + vy2
        level = bound
        if along > 0.0:
            k = limit * size * (vx2 * a * a + vy2 * b * b) / (5.0 * math.sqrt(along) * along * bound)
            pole = along * along / (spin * spin * (vx2 * b * b + vy2 * a * a))  # e^2
            level = bound * max(1.0 - pole, k / math.sqrt(1.0 + k * k))
        linear = shear_modulus * area * area * c33 * size  # |G c^4 C33 spin|
        u = max(linear / level, SPIN_LATERAL_WEIGHT * coupling * size / limit)
        root = math.sqrt(1.0 + u * np.cbrt(u))  # (1 + u^(4/3))^(1/2)
        moment -= math.copysign(level * u / (root * math.sqrt(root)), spin)
    return min(max(moment, -bound), bound)


class CreepContact(NamedTuple):
    """A contact as :func:`creep_forces` takes it: the first nine arguments of every law, in their order."""

    a: float  # semi-axis along the rolling direction [m]
    b: float  # lateral semi-axis [m]
    c11: float  # Kalker's coefficients [1]
    c22: float
    c23: float
    c33: float
    shear_modulus: float  # G [Pa]
    friction: float  # friction coefficient [1]
    normal: float  # normal force [N]


class PolachTraction(NamedTuple):
    """The parameters of Polach's 2005 extension for traction (:func:`polach_extended`); all 1 but B: the 1999 model."""

    k_adhesion: float  # k_A, the initial slope's reduction [1]
    k_slip: float  # k_S, the slope's reduction in the slip area [1]
    friction_ratio: float  # A = mu_inf / mu0 [1]
    friction_decay: float  # B, the friction's decay with slip velocity [s m-1]


@jit
def polach(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Polach's (1999) creep forces with spin: :func:`polach_extended` with k_A = k_S = A = 1."""
    contact = CreepContact(a, b, c11, c22, c23, c33, shear_modulus, friction, normal)
    return polach_extended(PolachTraction(1.0, 1.0, 1.0, 0.0), 0.0, contact, xi_x, xi_y, spin)


@jit
def polach_extended(traction, speed, contact, xi_x, xi_y, spin):
    """Polach's closed-form creep forces with spin (1999), with his 2005 extension for traction.

    ``contact`` a :class:`CreepContact`, ``traction`` a :class:`PolachTraction`, ``speed``
    the rolling speed [m s-1].

    The spin enlarges the lateral creepage where it adds to it, ``xi_yc = xi_y + a spin`` if
    ``|xi_y + a spin| > |xi_y|`` (else ``xi_y``), and ``s_c = hypot(xi_x, xi_yc)``. With the
    stress gradient ``eps = pi G a b C_jj s_c / (4 mu N)``, ``C_jj`` the Kalker coefficient
    blended by the creepage direction, the resultant is ``2 mu N / pi (k_A eps / (1 + (k_A
    eps)^2) + atan(k_S eps))``, shared out as ``xi_x / s_c`` and ``xi_y / s_c``. The spin's own
    lateral force is ``9/16 a mu N k_s K_M spin / s_c`` with ``k_s = 1 + 6.3 (1 - exp(-a/b))``,
    ``eps_M = 8/3 G b sqrt(ab) C23 |xi_yc| / (k_s mu N)``, ``d = (eps_M^2 - 1) / (eps_M^2 + 1)``
    and ``K_M = eps_M (d^2/2 - d^3/3 - 1/6) + (1 - d^2)^1.5 / 3``: ``2/3 eps_M`` for small spin,
    so at small creepage the forces are Kalker's linear ones (exactly for pure longitudinal,
    pure lateral and lateral-plus-spin creepage; with both ``xi_x`` and ``xi_y`` through
    ``C_jj``). Where a lateral creepage opposite to the spin is reversed by it (``s_c <
    |a spin|``) the spin's force grows up to twice its pure-spin value, and with strong spin the
    lateral force departs from the exact theory's (docs/validation.md). Polach gives no
    spin moment: it is :func:`saturated_spin_moment`.

    The 2005 extension (Polach, "Creep forces in simulations of traction vehicles running on
    adhesion limit", Wear 258 (2005) 992-1000): ``k_adhesion`` (k_A) and ``k_slip`` (k_S), 0 <
    k_S <= k_A <= 1, lower the initial slope (k_A) and the slope in the slip area (k_S); the
    friction falls with the slip velocity ``w = V hypot(xi_x, xi_y)`` [m s-1] as ``mu = mu0 ((1 -
    A) exp(-B w) + A)``, ``friction_ratio`` A = mu_inf / mu0 and ``friction_decay`` B [s m-1].
    k_A = k_S = A = 1 is the 1999 model (then ``speed`` [m s-1] does not matter).
    """
    a, b, c11, c22, c23, c33 = contact.a, contact.b, contact.c11, contact.c22, contact.c23, contact.c33
    shear_modulus, friction, normal = contact.shear_modulus, contact.friction, contact.normal
    k_adhesion, k_slip = traction.k_adhesion, traction.k_slip
    friction_ratio, friction_decay = traction.friction_ratio, traction.friction_decay
    if normal <= 0.0 or friction <= 0.0:
        return 0.0, 0.0, 0.0
    with_spin = xi_y + a * spin
    lateral = with_spin if abs(with_spin) > abs(xi_y) else xi_y
    # Square roots of sums of squares rather than math.hypot (creepages cannot overflow) and
    # w sqrt(w) rather than w ** 1.5 below: with both, a call takes a quarter of the time.
    combined = math.sqrt(xi_x * xi_x + lateral * lateral)
    if combined == 0.0:
        return 0.0, 0.0, 0.0
    translational = math.sqrt(xi_x * xi_x + xi_y * xi_y)
    if friction_ratio != 1.0:
        friction = friction * ((1.0 - friction_ratio) * math.exp(-friction_decay * speed * translational)
                               + friction_ratio)  # fmt: skip
    limit = friction * normal
    if translational > 0.0:
        coefficient = math.sqrt((c11 * xi_x) ** 2 + (c22 * xi_y) ** 2) / translational
    else:
        coefficient = c22  # pure spin: the translational forces below are zero anyway
    gradient = math.pi * shear_modulus * a * b * coefficient * combined / (4.0 * limit)
    adhesion = k_adhesion * gradient
    resultant = 2.0 * limit / math.pi * (adhesion / (1.0 + adhesion * adhesion) + math.atan(k_slip * gradient))
    fx = -resultant * xi_x / combined
    fy = -resultant * xi_y / combined
    if spin != 0.0:
        spin_factor = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        spin_gradient = 8.0 * shear_modulus * b * math.sqrt(a * b) * c23 * abs(lateral) / (3.0 * spin_factor * limit)
        d = (spin_gradient * spin_gradient - 1.0) / (spin_gradient * spin_gradient + 1.0)
        w = 1.0 - d * d
        moment_factor = spin_gradient * (d * d / 2.0 - d * d * d / 3.0 - 1.0 / 6.0) + w * math.sqrt(w) / 3.0
        fy -= 9.0 / 16.0 * a * limit * spin_factor * moment_factor * spin / combined
    mz = saturated_spin_moment(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin)
    return fx, fy, mz


@jit
def fastsim(a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """FASTSIM on the default grid (:data:`FASTSIM_STRIPS` by :data:`FASTSIM_ELEMENTS`): :func:`fastsim_on_grid`."""
    contact = CreepContact(a, b, c11, c22, c23, c33, shear_modulus, friction, normal)
    return fastsim_on_grid(FASTSIM_STRIPS, FASTSIM_ELEMENTS, contact, xi_x, xi_y, spin)


@jit
def fastsim_on_grid(strips, elements, contact, xi_x, xi_y, spin):
    """Kalker's simplified theory (FASTSIM) at ``contact`` on ``strips`` strips of ``elements`` elements each.

    ``contact`` a :class:`CreepContact`.

    Flexibilities ``L1 = 8a / (3 C11 G)``, ``L2 = 8a / (3 C22 G)``, ``L3 = pi a sqrt(a/b) /
    (4 C23 G)`` (kalker-hertz.md section 2, as in CONTACT ``simpflex``): in adhesion the
    traction grows from the leading edge by ``dp_x = -(xi_x / L1 - y spin / L3) dx``,
    ``dp_y = -(xi_y / L2 + x spin / L3) dx``, and is capped at ``mu p(x, y)`` with the
    simplified theory's parabolic pressure ``p = 2N / (pi a b) (1 - x^2/a^2 - y^2/b^2)``
    (it integrates to N, so full sliding gives mu N; its peak is scaled so that it does so
    exactly on the grid).
    Small-creepage forces equal Kalker's linear ones; the spin moment is the simplified
    theory's own (it does not use C33).
    """
    a, b, c11, c22, c23 = contact.a, contact.b, contact.c11, contact.c22, contact.c23
    shear_modulus, friction, normal = contact.shear_modulus, contact.friction, contact.normal
    if normal <= 0.0 or friction <= 0.0:
        return 0.0, 0.0, 0.0
    inverse_l1 = 3.0 * c11 * shear_modulus / (8.0 * a)
    inverse_l2 = 3.0 * c22 * shear_modulus / (8.0 * a)
    inverse_l3 = 4.0 * c23 * shear_modulus / (math.pi * a * math.sqrt(a / b))
    dy = 2.0 * b / strips
    n = elements
    shape_integral = 0.0  # sum of (1 - x^2/a^2 - y^2/b^2) dx dy over the element centres, in closed form
    for strip in range(strips):
        y = -b + (strip + 0.5) * dy
        half_squared = a * a * max(1.0 - (y / b) ** 2, 0.0)
        dx = 2.0 * math.sqrt(half_squared) / n
        shape_integral += (half_squared * n * dx - dx**3 * n * (n * n - 1) / 12.0) / (a * a) * dy
    peak = normal / shape_integral  # 2N / (pi a b) in the limit; exactly N over the grid
    fx = fy = mz = 0.0
    for strip in range(strips):
        y = -b + (strip + 0.5) * dy
        half = a * math.sqrt(max(1.0 - (y / b) ** 2, 0.0))
        dx = 2.0 * half / elements
        px = py = 0.0
        previous_x = half
        for element in range(elements):
            x = half - (element + 0.5) * dx  # element centres, from the leading edge (x = +a) back
            step = previous_x - x  # dx / 2 to the first centre, then dx: the midpoint rule
            px -= (xi_x * inverse_l1 - y * spin * inverse_l3) * step
            py -= (xi_y * inverse_l2 + 0.5 * (x + previous_x) * spin * inverse_l3) * step
            previous_x = x
            bound = friction * peak * max(1.0 - (x / a) ** 2 - (y / b) ** 2, 0.0)
            size = math.hypot(px, py)
            if size > bound:
                scale = bound / size
                px *= scale
                py *= scale
            area = dx * dy
            fx += px * area
            fy += py * area
            mz += (x * py - y * px) * area
    return fx, fy, mz


@jit
def evaluate_batch(law, contact, speed, creepages, out):
    """The ``law`` (:func:`creep_forces`) at ``contact``, each creepage row ``(xi_x, xi_y, spin)``: ``out`` (n, 3)."""
    for k in range(creepages.shape[0]):
        fx, fy, mz = _law_forces(law, contact, creepages[k, 0], creepages[k, 1], creepages[k, 2], speed)
        out[k, 0] = fx
        out[k, 1] = fy
        out[k, 2] = mz


#: Integer codes of the built-in laws (``dynamics.creep.CREEP_LAWS``). The simulation kernels
#: take a built-in law as ``(code, options)`` (``dynamics.creep.CreepLaw``), ``options`` a
#: tuple of :data:`N_OPTIONS` floats: for Polach :data:`POLACH_OPTIONS`, for FASTSIM its grid
#: (strips, elements). A code is the law's own: a law added later takes a new one.
KALKER_LINEAR, SHEN_HEDRICK_ELKINS, POLACH, FASTSIM = range(4)
N_OPTIONS = 4
#: Polach's options, in the order of ``options``, and their defaults: the 1999 model.
POLACH_OPTIONS = ("ka", "ks", "a", "b")
POLACH_DEFAULTS = (1.0, 1.0, 1.0, 0.0)


class RegisteredCreepLaw(NamedTuple):
    """A creep law registered at run time (``dynamics.creep.register_creep_law``): its numba function.

    The kernels call ``function`` directly, chosen by this type when numba compiles them.
    numba's on-disk cache cannot key on a function, so kernels taking one are compiled again
    in each process (the built-in laws, taken by code, are not).
    """

    function: object


class CreepTable(NamedTuple):
    """Kalker's exact theory tabulated (``contact_tables.creep_table``), as the kernels take it: axes and values.

    The forces over (ln a/b, t_size, angle, spin_angle) in the table's normalisation, less the
    linear theory near rest (:func:`linear_near_rest`, subtracted by :func:`subtract_linear_near_rest`):
    ``values[..., 0]`` and ``[..., 1]`` the force over ``mu N`` along and across its full-slip
    direction ``beta = atan2(eta^ / C22, xi^ / C11)``, ``[..., 2] = M_z / (mu N c)``.
    It is the law ``exact_table`` as the kernels take it (:func:`tabulated`), a type of its
    own so that the other laws carry no arrays into the kernels; the kernels taking it are
    compiled once for it, and cached.
    """

    log_ratios: np.ndarray  # (nr,) ln(a/b), increasing
    sizes: np.ndarray  # (nt,) the compactified size's nodes, 0 .. 2
    angles: np.ndarray  # (na,) the creepage's direction, 0 .. pi/2 [rad]
    spin_angles: np.ndarray  # (ns,) the spin's share, -pi/2 .. pi/2 [rad]
    values: np.ndarray  # (nr * nt * na * ns * 3,) float32, the (nr, nt, na, ns, 3) values, C order, flat


@jit_borrowing_inline
def _unit_arctan(x):
    """``atan(x)`` for ``0 <= x <= 1`` within 2e-8 rad [rad].

    Abramowitz & Stegun (1964), formula 4.4.49: ``atan(x) / x`` as an even polynomial of
    degree 16, here by Estrin's scheme (four levels of products instead of eight in a row:
    the law's time is the latency of its chain of operations).
    """
    z = x * x
    z2 = z * z
    z4 = z2 * z2
    low = (1.0 - 0.3333314528 * z) + (0.1999355085 - 0.1420889944 * z) * z2
    high = (0.1065626393 - 0.0752896400 * z) + (0.0429096138 - 0.0161657367 * z) * z2
    return x * (low + (high + 0.0028662257 * z4) * z4)


@jit_borrowing_inline
def _first_quadrant_angle(y, x):
    """``atan2(y, x)`` for ``x, y >= 0`` within 2e-8 rad (:func:`_unit_arctan`); 0 at the origin [rad]."""
    low, high = min(x, y), max(x, y)
    angle = _unit_arctan(low / high) if high > 0.0 else 0.0
    return angle if y <= x else 0.5 * math.pi - angle


@jit_borrowing_inline
def _bracket(nodes, value):
    """``(i, f)``: ``nodes[i] <= value <= nodes[i + 1]`` and the fraction across, ``value`` held at the ends.

    A uniform grid's cell first (the tables' axes are uniform), else a bisection.
    """
    n = nodes.size
    guess = (value - nodes[0]) * ((n - 1) / (nodes[n - 1] - nodes[0]))
    i = int(min(max(guess, 0.0), n - 2.0))
    if not nodes[i] <= value <= nodes[i + 1]:
        i = cell_by_bisection(nodes, value)
    return i, min(max((value - nodes[i]) / (nodes[i + 1] - nodes[i]), 0.0), 1.0)


@jit_borrowing_inline
def linear_near_rest(sizes, t, size, xi_hat, eta_hat, psi_hat, c11, c22, c23, c33):
    """The part of the linear theory a creep table's values leave out: ``(fx, fy, mz)`` normalised.

    Kalker's linear theory in the table's normalisation (``F_x / (mu N) = 3 xi^``, ``F_y / (mu N)
    = 3 eta^ + psi^``, ``M_z / (mu N c) = -3 C23 / C22 eta^ + C33 / C23 psi^``) times a share that
    is 1 up to the first size node ``t_1`` and falls linearly in ``t`` to 0 at the second: the
    creep law adds it back at the query, so that near rest the table holds only what departs
    from the linear theory (of order ``t^2``). Linear in ``t`` between the nodes, the share is
    interpolated exactly. Without it the forces near rest would be ``m`` times an interpolated
    slope, kinked at every direction node, which shortens adaptive integrators' steps. ``t``: the
    compactified size of ``size``, ``m``; ``xi_hat, eta_hat >= 0`` and ``psi_hat`` mapped as in
    :func:`tabulated`.
    """
    t1 = sizes[1]
    t2 = sizes[min(2, sizes.size - 1)]
    if size == 0.0:
        return 0.0, 0.0, 0.0
    if t <= t1:
        share = t / size
    elif t < t2:
        share = t1 * (t2 - t) / ((t2 - t1) * size)
    else:
        return 0.0, 0.0, 0.0
    return (3.0 * xi_hat * share, (3.0 * eta_hat + psi_hat) * share,
            (-3.0 * c23 / c22 * eta_hat + c33 / c23 * psi_hat) * share)  # fmt: skip


@jit
def subtract_linear_near_rest(sizes, normalised_sizes, angles, spin_angles, c11, c22, c23, c33, values):
    """Subtract :func:`linear_near_rest` from a creep table's forces ``values`` (ratio, t, angle, spin angle, 3).

    ``normalised_sizes``: the size ``m`` of each of ``sizes`` (the t nodes); ``c11 .. c33``:
    Kalker's coefficients of each ratio; the forces along and across each node's ``beta``.
    """
    for r in range(values.shape[0]):
        for i in range(values.shape[1]):
            for k in range(values.shape[2]):
                theta = angles[k]
                beta = math.atan2(math.sin(theta) / c22[r], math.cos(theta) / c11[r])
                for m in range(values.shape[3]):
                    size, chi = normalised_sizes[i], spin_angles[m]
                    fx, fy, mz = linear_near_rest(sizes, sizes[i], size, size * math.cos(chi) * math.cos(theta),
                                                  size * math.cos(chi) * math.sin(theta), size * math.sin(chi),
                                                  c11[r], c22[r], c23[r], c33[r])  # fmt: skip
                    values[r, i, k, m, 0] -= fx * math.cos(beta) + fy * math.sin(beta)
                    values[r, i, k, m, 1] -= -fx * math.sin(beta) + fy * math.cos(beta)
                    values[r, i, k, m, 2] -= mz


@jit_borrowing_inline
def tabulated(table, a, b, c11, c22, c23, c33, shear_modulus, friction, normal, xi_x, xi_y, spin):
    """Creep forces by multilinear interpolation of a :class:`CreepTable` (the law ``exact_table``).

    The creepages normalised with the contact's own Kalker coefficients (``xi^ = -G c^2 C11 xi /
    (3 mu N)``, ``eta^`` alike with C22, ``psi^ = -G c^3 C23 phi / (mu N)``, ``c^2 = a b``), mapped
    to ``xi^, eta^ >= 0`` by the symmetries (F_x odd in xi; ``(eta, phi) -> -(eta, phi)`` flips
    F_y and M_z), in the table's coordinates (size ``m`` compactified to ``t``, direction
    ``atan2(eta^, xi^)``, spin share ``asin(psi^ / m)``, both angles within 2e-8 rad) and
    interpolated in (ln a/b, t, angle, spin angle); a/b outside the table's ratios takes the
    nearest. The force comes along and across its full-slip direction ``beta``, turned back by
    the contact's own ``beta``, and the linear theory near rest (:func:`linear_near_rest`, with
    the contact's own coefficients) is added. In the first size cell the values (what departs
    from the linear theory, 0 at rest) are weighted by ``(t / t_1)^2``, so that at rest the law
    is the linear theory to first order. Inlined into its callers. Returns ``(fx, fy, mz)``
    [N, N, N m].
    """
    if normal <= 0.0 or friction <= 0.0:
        return 0.0, 0.0, 0.0
    c = math.sqrt(a * b)
    saturation = friction * normal
    scale = -shear_modulus * a * b / (3.0 * saturation)
    xi_hat = scale * c11 * xi_x
    eta_hat = scale * c22 * xi_y
    psi_hat = 3.0 * scale * c * c23 * spin
    in_plane = math.sqrt(xi_hat * xi_hat + eta_hat * eta_hat)
    size = math.sqrt(in_plane * in_plane + psi_hat * psi_hat)
    if not (size < math.inf and a > 0.0 and b > 0.0):  # NaN or infinite creepage, no ellipse
        return np.nan, np.nan, np.nan
    if size == 0.0:
        return 0.0, 0.0, 0.0
    sign_x = math.copysign(1.0, xi_hat)
    sign_y = math.copysign(1.0, eta_hat)
    t = size if size <= 1.0 else 2.0 - 1.0 / size
    i, fi = _bracket(table.log_ratios, math.log(a / b))
    j, fj = _bracket(table.sizes, t)
    if j == 0:
        fj *= fj  # what departs from the linear theory grows like t^2 from rest
    k, fk = _bracket(table.angles, _first_quadrant_angle(abs(eta_hat), abs(xi_hat)))
    m, fm = _bracket(table.spin_angles, math.copysign(_first_quadrant_angle(abs(psi_hat), in_plane), sign_y * psi_hat))
    values = table.values
    # strides of the flat values (C order over ratio, size, angle, spin angle, component); unsigned: no wraparound
    stride_m = 3
    stride_k = table.spin_angles.size * stride_m
    stride_j = table.angles.size * stride_k
    stride_i = table.sizes.size * stride_j
    base = np.uint64(i * stride_i + j * stride_j + k * stride_k + m * stride_m)
    step_i, step_j, step_k = np.uint64(stride_i), np.uint64(stride_j), np.uint64(stride_k)
    gi, gj, gk, gm = 1.0 - fi, 1.0 - fj, 1.0 - fk, 1.0 - fm
    corners = ((base, gi * gj * gk), (base + step_k, gi * gj * fk), (base + step_j, gi * fj * gk),
               (base + step_j + step_k, gi * fj * fk), (base + step_i, fi * gj * gk),
               (base + step_i + step_k, fi * gj * fk), (base + step_i + step_j, fi * fj * gk),
               (base + step_i + step_j + step_k, fi * fj * fk))  # fmt: skip
    along = across = mz = 0.0
    for corner, weight in corners:
        w0, w1 = weight * gm, weight * fm
        along += w0 * values[corner] + w1 * values[corner + np.uint64(3)]
        across += w0 * values[corner + np.uint64(1)] + w1 * values[corner + np.uint64(4)]
        mz += w0 * values[corner + np.uint64(2)] + w1 * values[corner + np.uint64(5)]
    # beta's direction (xi^ / C11, eta^ / C22); under pure spin the table's first direction, 0
    u, v = abs(scale * xi_x), abs(scale * xi_y)
    norm = math.sqrt(u * u + v * v)
    cos_beta, sin_beta = (u / norm, v / norm) if norm > 0.0 else (1.0, 0.0)
    linear_x, linear_y, linear_mz = linear_near_rest(table.sizes, t, size, abs(xi_hat), abs(eta_hat),
                                                     sign_y * psi_hat, c11, c22, c23, c33)  # fmt: skip
    fx = along * cos_beta - across * sin_beta + linear_x
    fy = along * sin_beta + across * cos_beta + linear_y
    return sign_x * fx * saturation, sign_y * fy * saturation, sign_y * (mz + linear_mz) * saturation * c


@jit
def creep_forces(law, contact, xi_x, xi_y, spin, speed):
    """The creep ``law`` at ``contact`` (:class:`CreepContact`), creepages ``(xi_x, xi_y, spin)`` and rolling ``speed``.

    ``law``: a built-in law ``(code, options)``, a :class:`CreepTable` (``exact_table``) or a
    :class:`RegisteredCreepLaw`; ``speed`` [m s-1]. Returns ``(fx, fy, mz)``; NaN for a code
    that names no law (the run then reports non-finite forces instead of using none).
    """
    return _law_forces(law, contact, xi_x, xi_y, spin, speed)


def _law_forces(law, contact, xi_x, xi_y, spin, speed):
    """:func:`creep_forces` of a registered, tabulated or built-in law, chosen by the type of ``law``. Jitted only."""
    raise NotImplementedError("_law_forces is called from jitted code only")


@overload(_law_forces, inline="always")
def _law_forces_by_type(law, contact, xi_x, xi_y, spin, speed):
    if isinstance(law, types.BaseNamedTuple) and law.instance_class is RegisteredCreepLaw:

        def registered(law, contact, xi_x, xi_y, spin, speed):
            c = contact
            return law.function(c.a, c.b, c.c11, c.c22, c.c23, c.c33, c.shear_modulus, c.friction, c.normal, xi_x,
                                xi_y, spin)  # fmt: skip

        return registered
    if isinstance(law, types.BaseNamedTuple) and law.instance_class is CreepTable:

        def tabulated_law(law, contact, xi_x, xi_y, spin, speed):
            c = contact
            return tabulated(law, c.a, c.b, c.c11, c.c22, c.c23, c.c33, c.shear_modulus, c.friction, c.normal, xi_x,
                             xi_y, spin)  # fmt: skip

        return tabulated_law
    return _built_in_law


def _built_in_law(law, contact, xi_x, xi_y, spin, speed):
    """A built-in law by its code and options (the implementation of :func:`_law_forces` for them)."""
    code, options = law
    if code == POLACH:
        traction = PolachTraction(options[0], options[1], options[2], options[3])
        return polach_extended(traction, speed, contact, xi_x, xi_y, spin)
    if code == FASTSIM:
        strips, elements = int(options[0]), int(options[1])
        if 1 <= strips <= MAX_FASTSIM_GRID and 1 <= elements <= MAX_FASTSIM_GRID:
            return fastsim_on_grid(strips, elements, contact, xi_x, xi_y, spin)
        return np.nan, np.nan, np.nan
    c = contact
    if code == SHEN_HEDRICK_ELKINS:
        return shen_hedrick_elkins(c.a, c.b, c.c11, c.c22, c.c23, c.c33, c.shear_modulus, c.friction, c.normal, xi_x,
                                   xi_y, spin)  # fmt: skip
    if code == KALKER_LINEAR:
        return kalker_linear(c.a, c.b, c.c11, c.c22, c.c23, c.c33, c.shear_modulus, c.friction, c.normal, xi_x, xi_y,
                             spin)  # fmt: skip
    return np.nan, np.nan, np.nan
