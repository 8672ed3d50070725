"""The articulated bogie's wheel-alignment linkage: each wheel's steer from the articulation (numba).

A reduced model of the seed paper's mechanism (reference/001_fe11229b8cb67006.txt, sections
1.1 and 2.1: two crossbars joined at the bogie centre, connecting-rod loops at the front and
the rear). Top view, the front half-frame's axes (x forward, y left), origin at the joint P:

- each half-frame carries its wheel pair's two kingpins, at ``(+-a, +-e)``;
- each wheel's carrier turns about its kingpin by the steer ``sigma`` and has a steering arm
  of length ``c`` pointing inwards: at ``sigma = 0`` its tip is at ``(a, e - c)`` (front left);
- a connecting rod joins the tip to an anchor on the *other* half-frame, at ``(-d, h)``
  (front left) in that half-frame's axes; its length is the distance at ``alpha = 0``.

With the articulation ``alpha = psi_F - psi_R`` the anchor is the point ``Rz(-alpha) (-d, h)``
in the front half-frame's axes, and the rod's length closes the loop ``|T(sigma) - A(alpha)|
= L`` with ``T(sigma) = (a + c sin(sigma), e - c cos(sigma))``. Written ``U sin(sigma) - V
cos(sigma) = Q`` (``U = a - A_x``, ``V = e - A_y``, ``Q = (L^2 - c^2 - U^2 - V^2) / (2c)``) its
root through 0 is ``sigma = atan2(V, U) + asin(Q / hypot(U, V))``. To first order ``sigma =
alpha (h a + d (e - c)) / (c (a + d))`` (the rod's length kept: ``(T - A) . (dT - dA) = 0``):
with the rod along x (``h = e - c``) a gain ``(e - c) / c``, radial (1/2,
:func:`dynamics.vehicles.linkage.radial_arm`) for ``c = 2 e / 3``; a rod through the joint
does not steer. The other wheels follow by
symmetry: mirrored in y (the right wheel) ``sigma_R(alpha) = -sigma_L(-alpha)``; mirrored in x
(the rear pair, whose rods anchor on the front half-frame) ``sigma_rear(alpha) =
-sigma_front(alpha)``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .._jit import jit_borrowing


class Linkage(NamedTuple):
    """The linkage's geometry (module docstring), front left wheel, in its half-frame's axes. [m]"""

    half_wheelbase: float  # a: the kingpins' distance ahead of the joint
    kingpin_offset: float  # e: the kingpins' lateral distance from the centre line
    arm: float  # c: the steering arm, pointing inwards
    anchor_x: float  # d: the rod's anchor, behind the joint on the other half-frame
    anchor_y: float  # h: the anchor's lateral distance from the centre line


@jit_borrowing
def _front_left_steer(linkage, alpha):
    """Steer [rad] of the front left wheel at articulation ``alpha`` [rad], and its derivative by ``alpha``."""
    a, e, c = linkage.half_wheelbase, linkage.kingpin_offset, linkage.arm
    d, h = linkage.anchor_x, linkage.anchor_y
    rod_squared = (a + d) ** 2 + (e - c - h) ** 2
    cos_a, sin_a = math.cos(alpha), math.sin(alpha)
    anchor_x = -d * cos_a + h * sin_a  # Rz(-alpha) (-d, h)
    anchor_y = d * sin_a + h * cos_a
    u, v = a - anchor_x, e - anchor_y
    q = (rod_squared - c * c - u * u - v * v) / (2.0 * c)
    sigma = math.atan2(v, u) + math.asin(q / math.sqrt(u * u + v * v))
    # implicit derivative of |T(sigma) - A(alpha)|^2 = L^2
    rod_x = a + c * math.sin(sigma) - anchor_x
    rod_y = e - c * math.cos(sigma) - anchor_y
    by_alpha = rod_x * anchor_y - rod_y * anchor_x  # (T - A) . (A_y, -A_x)
    by_sigma = c * (rod_x * math.cos(sigma) + rod_y * math.sin(sigma))  # (T - A) . T'(sigma)
    return sigma, by_alpha / by_sigma


@jit_borrowing
def wheel_steer(linkage, alpha, front, left):
    """Steer [rad] of a wheel relative to its half-frame at articulation ``alpha`` [rad], and d(steer)/d(alpha).

    ``front``: the pair at ``+a`` (else the rear pair at ``-a``); ``left``: the left wheel.
    """
    if left:
        sigma, slope = _front_left_steer(linkage, alpha)
    else:
        sigma, slope = _front_left_steer(linkage, -alpha)
        sigma = -sigma
    if not front:
        sigma, slope = -sigma, -slope
    return sigma, slope
