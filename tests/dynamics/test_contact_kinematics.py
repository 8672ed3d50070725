"""Rigid-body kinematics at the contact: a held pose has no relative velocity along any contact normal.

Two rigid bodies that stay in contact have no relative velocity along their common normal.
A wheelset held at a pose (no lateral, yaw or roll motion) and moving forward at V, its
wheels spinning about the axle, must therefore show v . n = 0 at every contact, whatever the
spin: the wheel is a surface of revolution, so its normal lies in the plane of the axle and
the contact point, and the spin moves the point across that plane. The simulator's lever
arms (``dynamics._kernels.vehicles.wheelset_forces.contact_point``) are checked here against that law,
with the velocity ``V e_x + Omega e_axle x p`` and the normal computed in the test, on
tables (interpolated poses, tread and flange, yaw up to +-30 mrad, both sides), on a
single-wheel table and on the online search; and at table nodes against the table's own
contact position (``contact_x`` from below the wheel circle's centre, docs/contact_tables.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import contact_tables as ct
import dynamics
from dynamics import FIELDS
from dynamics._kernels.contact.kinematics import WheelMotion, axle_direction
from dynamics._kernels.contact.online import online_contact
from dynamics._kernels.vehicles.wheelset_forces import contact_point
from dynamics.contact.online import online_source


def _contact_point(f, side, sin_delta, cos_delta, y_ref, axle_height, axle):
    """The simulator's contact point (``contact_point``) from a reference point on an axle along ``axle``."""
    reference = WheelMotion(y_ref, axle_height, 1.0, 0.0, *axle, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # rates unused
    return contact_point(f, side, sin_delta, cos_delta, reference)


SPEED = 30.0  # [m s-1]
YAW_LIMIT = 0.03  # [rad]
Y_LIMIT = 0.0112  # [m]: tread and flange contact on both wheels of S1002/60E1 1:40
F = {name: n for n, name in enumerate(FIELDS)}
ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
PSI = np.round(np.arange(-4, 5) * 7.5e-3, 12)
#: The gap change below which contact_tables' search stops polishing a minimum. [m]
GAP_RESOLUTION = 1e-15


@pytest.fixture(scope="module")
def wheelset_table():
    y = np.round(np.arange(-46, 47) * 2.5e-4, 12)
    return dynamics.ContactTable.from_dataset(ct.build_table(ASSEMBLY, y=y, psi=PSI, progress=False))


@pytest.fixture(scope="module")
def single_wheel_table():
    y = np.round(np.arange(-46, 47) * 2.5e-4, 12)
    table = ct.build_single_wheel_table(ASSEMBLY, y=y, psi=PSI, phi=np.array([-5e-3, 0.0, 5e-3]), progress=False)
    return dynamics.ContactTable.from_dataset(table)


def _normal_velocities(fields, valid, roll, heights, y_ref, psi, radii):
    """v . n / V at every valid candidate of both sides, the pose held, each wheel at its rolling speed.

    ``y_ref`` and ``heights`` (2,): the reference point on the axle of each side, track y and z.
    """
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    axle = np.array(axle_direction(cos_psi, sin_psi, roll))
    ratios = []
    for side in range(2):
        sign = -1.0 if side == 0 else 1.0
        for k in np.flatnonzero(valid[side]):
            f = fields[side, k]
            delta = f[F["contact_angle"]]
            sd, cd = math.sin(delta), math.cos(delta)
            p = np.array(_contact_point(f, side, sd, cd, y_ref[side], heights[side], axle))
            normal = np.array([0.0, sign * sd, cd])
            spin = SPEED / f[F["rolling_radius"]]
            velocity = np.array([SPEED, 0.0, 0.0]) + spin * np.cross(axle, p)
            ratios.append(velocity @ normal / SPEED)
    return np.array(ratios)


def _table_pose(table, y, psi):
    """A table lookup as the wheelset kernels see it: fields, valid, roll, axle heights (radius + drop)."""
    result = table.lookup(y, psi)
    heights = ASSEMBLY.radius("left") + result["vertical_displacement"]
    return result["fields"], result["valid"], result["roll_angle"], heights


settings_ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@settings_
@given(y=st.floats(-Y_LIMIT, Y_LIMIT), psi=st.floats(-YAW_LIMIT, YAW_LIMIT))
def test_a_held_wheelset_has_no_velocity_along_its_contact_normals(wheelset_table, y, psi):
    fields, valid, roll, heights = _table_pose(wheelset_table, y, psi)
    ratios = _normal_velocities(fields, valid, roll, heights, (y, y), psi, None)
    assert ratios.size >= 2
    np.testing.assert_array_less(np.abs(ratios), 1e-9)


@settings_
@given(y=st.floats(-Y_LIMIT, Y_LIMIT), psi=st.floats(-YAW_LIMIT, YAW_LIMIT))
def test_a_held_independent_wheel_has_no_velocity_along_its_contact_normals(single_wheel_table, y, psi):
    # The single-wheel table packed as a left wheel and its mirror (dynamics.ContactTable);
    # the reference point is each wheel's own centre, at track y +-(0.75 m + y).
    fields, valid, roll, heights = _table_pose(single_wheel_table, y, psi)
    centre = single_wheel_table.attrs["wheel_centre_y"]
    ratios = _normal_velocities(fields, valid, roll, heights, (centre + y, -centre + y), psi, None)
    assert ratios.size >= 2
    np.testing.assert_array_less(np.abs(ratios), 1e-9)


@settings(max_examples=60, deadline=None)
@given(y=st.floats(-Y_LIMIT, Y_LIMIT), psi=st.floats(-YAW_LIMIT, YAW_LIMIT))
def test_the_online_search_holds_the_contacts_too(y, psi):
    source = _online_source()
    k = 3
    fields, valid = np.zeros((2, k, len(FIELDS))), np.zeros((2, k))
    active, pose = np.zeros(2, dtype=np.int64), np.zeros(9)
    assert online_contact(source, y, psi, fields, valid, active, pose, np.empty((3, len(FIELDS)))) == 0
    heights = ASSEMBLY.radius("left") + pose[1:3]
    ratios = _normal_velocities(fields, valid > 0, pose[0], heights, (y, y), psi, None)
    np.testing.assert_array_less(np.abs(ratios), 1e-9)


_SOURCE = []


def _online_source():
    if not _SOURCE:
        _SOURCE.append(online_source(ASSEMBLY))
    return _SOURCE[0]


@pytest.fixture(scope="module")
def wheelset_dataset():
    y = np.round(np.arange(-23, 24) * 5e-4, 12)
    return ct.build_table(ASSEMBLY, y=y, psi=PSI, progress=False)


def test_the_lever_arm_at_a_node_is_the_tables_contact_position(wheelset_dataset):
    # At a node the table's contact_x is measured from below the wheel circle's centre, which
    # lies at -sin(psi) cos(phi) (+-(0.75 m + s_wheel)) from the wheelset centre along x
    # (left +, right -): their sum is the lever arm from the axle, for every candidate. The
    # node values are read from the Dataset, each side's axle height being its nominal radius
    # plus its vertical displacement. Tolerance: the table's contact angle is the rail's slope
    # at the polished gap minimum, which contact_tables' search accepts to within GAP_RESOLUTION
    # of the gap; the minimum is flat, so its lateral place is known to dy = sqrt(2 eps / g''),
    # g'' = (k_w + k_r) / cos^3(delta) the gap's curvature across the track (k_w + k_r the two
    # profiles' relative curvature), the angle to (k_w + k_r) dy / cos(delta), and the lever
    # arm to that times its slope |ax pz| / cos^2(delta) (the old lever arm, contact_x alone,
    # is off by about b psi: 22 mm at 30 mrad).
    table = wheelset_dataset
    half_distance = 0.5 * ASSEMBLY.flange_back + ASSEMBLY.tape_offset
    compared = 0
    for psi in table["psi"].values:
        for y in table["y"].values:
            node = table.sel(y=y, psi=psi)
            roll = float(node["roll_angle"])
            axle = axle_direction(math.cos(psi), math.sin(psi), roll)
            for side, name in enumerate(("left", "right")):
                at_side = node.sel(side=name)
                height = ASSEMBLY.radius(name) + float(at_side["vertical_displacement"])
                for k in np.flatnonzero(at_side["valid"].values):
                    f = np.array([float(at_side[field].values[k]) if field in at_side else 0.0 for field in FIELDS])
                    delta = f[F["contact_angle"]]
                    px = _contact_point(f, side, math.sin(delta), math.cos(delta), y, height, axle)[0]
                    along_axle = (half_distance + f[F["s_wheel"]]) * (1.0 if side == 0 else -1.0)
                    expected = f[F["contact_x"]] - math.sin(psi) * math.cos(roll) * along_axle
                    relative = abs(f[F["wheel_curvature"]] + f[F["rail_curvature"]])
                    dy = math.sqrt(2 * GAP_RESOLUTION * math.cos(delta) ** 3 / max(relative, 1e-3))
                    slope = abs(axle[0] * (f[F["contact_z"]] - height)) / math.cos(delta) ** 2
                    tolerance = 1e-12 + slope * relative * dy / math.cos(delta)
                    assert px == pytest.approx(expected, abs=tolerance), (y, psi, name, k)
                    compared += 1
    assert compared > 2 * table.sizes["y"] * table.sizes["psi"]
