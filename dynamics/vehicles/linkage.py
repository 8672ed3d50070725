"""The articulated bogie's wheel-alignment linkage and its curve inscription.

The linkage (:mod:`dynamics._kernels.vehicles.linkage`) steers each wheel about its kingpin
from the articulation between the two half-frames. :func:`curve_inscription` places the bogie
quasi-statically in a curve of radius R (the joint and both pairs' centres on the track's
centre line) and gives each wheel's yaw, its angle of attack (its yaw less the track's tangent
at the wheel) and the pair's gauge along the radius: the geometry the linkage is designed for,
the wheels steered towards radial.

Where it simplifies the paper's bogie (reference/001_fe11229b8cb67006.txt, section 2.1): one
connecting rod per wheel in the plane, no pitch joint, no eccentric "enlarging" mechanism: both
kingpins of a pair sit on one half-frame, so the pair's lateral wheel distance is fixed (the
real bogie's wheels sit on different bodies, whose deformation the eccentric compensates).
"""

from __future__ import annotations

import math

import numpy as np

from .._kernels.vehicles.linkage import Linkage, wheel_steer

__all__ = ["Linkage", "radial_arm", "curve_inscription", "WHEELS"]

#: The wheels in the order of :func:`curve_inscription`'s arrays: (front, left) flags.
WHEELS = ((True, True), (True, False), (False, True), (False, False))


def radial_arm(kingpin_offset: float) -> float:
    """The steering arm ``c`` [m] of a rod along x whose linkage steers at half the articulation (radial).

    To first order the steer is ``(e - c) / c`` times the articulation (the kernel module's
    docstring); 1/2 for ``c = 2 e / 3``.
    """
    return 2.0 * kingpin_offset / 3.0


def curve_inscription(linkage: Linkage, radius: float) -> dict[str, np.ndarray]:
    """Each wheel's pose with the bogie inscribed in a curve of ``radius`` [m] (+ turns left).

    The joint on the centre line, tangent frame there (x along the track): each half-frame's
    axis is the chord from the joint to its pair's centre on the arc, yaw ``+-asin(a / 2R)``,
    so the articulation is ``2 asin(a / 2R)``. Returns arrays over :data:`WHEELS`: ``steer``
    and ``yaw`` (relative to the tangent at the joint) [rad], ``angle_of_attack`` (the yaw less
    the tangent's direction at the wheel's kingpin; + nose to the left) [rad], and per pair
    ``radial_gauge`` [m]: the difference of the left and right kingpins' distances from the
    curve's centre (``2 e`` on straight track).
    """
    if not (math.isfinite(radius) and abs(radius) >= linkage.half_wheelbase):
        raise ValueError(f"radius = {radius} m: give a finite curve radius larger than the half wheelbase")
    a, e = linkage.half_wheelbase, linkage.kingpin_offset
    frame_yaw = math.asin(a / (2.0 * radius))
    alpha = 2.0 * frame_yaw
    centre = np.array([0.0, radius])  # the curve's centre in the tangent frame
    out = {name: np.zeros(4) for name in ("steer", "yaw", "angle_of_attack")}
    kingpins = np.zeros((4, 2))
    for n, (front, left) in enumerate(WHEELS):
        yaw_frame = frame_yaw if front else -frame_yaw
        steer, _ = wheel_steer(linkage, alpha, front, left)
        local = np.array([a if front else -a, e if left else -e])
        turn = np.array([[math.cos(yaw_frame), -math.sin(yaw_frame)], [math.sin(yaw_frame), math.cos(yaw_frame)]])
        kingpins[n] = turn @ local
        x, y = kingpins[n]
        tangent = math.atan2(x, radius - y) if radius > 0 else -math.atan2(x, y - radius)
        out["steer"][n] = steer
        out["yaw"][n] = yaw_frame + steer
        out["angle_of_attack"][n] = yaw_frame + steer - tangent
    distance = np.hypot(*(kingpins - centre).T)
    out["radial_gauge"] = np.array([distance[1] - distance[0], distance[3] - distance[2]]) * math.copysign(1.0, radius)
    return out
