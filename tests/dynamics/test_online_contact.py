"""The online contact search in place of a table: its pose slopes (``online_pose_slopes``), and
how tables converge to its force."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import contact_tables as ct
import dynamics
from dynamics import ContactTable
from dynamics._kernels.contact import interp, online
from dynamics.contact.online import online_source
from dynamics.simulation.run import lateral_contact_force

ASSEMBLY = ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40)
Y_GRID = np.round(np.arange(2.8e-3, 3.31e-3, 1e-4), 12)  # no jump between 2.8 and 3.3 mm at psi 0 [m]
PSI_GRID = np.array([0.0, 2.5e-3])  # [rad]
POSE = (3.04e-3, 0.0)  # y [m], psi [rad]: inside a y-cell, on a psi column
#: Precision of a searched roll [rad] and height [m] (docs/contact_tables.md, "The contact
#: method": roll to 1e-13 rad, positions to about 1e-12 m): a difference quotient over h is
#: good to 2e-12 / h.
PRECISION = 1e-12


def _online_pose(source, y, psi, slots=3):
    """The pose values and slopes (3 N_POSE,) of the online contact at ``(y, psi)``."""
    fields, valid = np.zeros((2, slots, interp.N_FIELDS)), np.zeros((2, slots))
    active, pose, work = np.zeros(2, dtype=np.int64), np.zeros(3 * interp.N_POSE), np.zeros((3, interp.N_FIELDS))
    assert online.online_contact(source, y, psi, fields, valid, active, pose, work) == interp.OK
    return pose


@pytest.fixture(scope="module")
def table():
    return ContactTable.from_dataset(ct.build_table(ASSEMBLY, Y_GRID, PSI_GRID, progress=False))


def test_online_pose_slopes_are_the_derivatives_of_the_pose():
    # Central differences of the searched pose over +-2 um (truncation h^2 |f'''| / 6: far below
    # the bound) against the kernel's forward differences over 1 um, whose truncation is
    # SLOPE_STEP / 2 |f''|, with f'' from the same searches; plus both quotients' rounding.
    source = online_source(ASSEMBLY, pose_slopes=True)
    y, psi = POSE
    h = 2e-6
    pose = _online_pose(source, y, psi)
    for column, offset in ((3, (h, 0.0)), (6, (0.0, h))):
        ahead = _online_pose(source, y + offset[0], psi + offset[1])[:3]
        behind = _online_pose(source, y - offset[0], psi - offset[1])[:3]
        central = (ahead - behind) / (2 * h)
        curvature = np.abs(ahead - 2 * pose[:3] + behind) / h**2
        rounding = 2 * PRECISION / online.SLOPE_STEP + 2 * PRECISION / (2 * h)
        bound = 0.5 * online.SLOPE_STEP * curvature + rounding
        np.testing.assert_array_less(np.abs(pose[column : column + 3] - central), bound)
    assert np.all(_online_pose(online_source(ASSEMBLY), y, psi)[3:] == 0.0)  # without pose_slopes: none


def test_online_pose_slopes_match_the_tables(table):
    # The table's y-slope is the chord over the 0.1 mm cell holding the pose, which differs from
    # the derivative anywhere in the cell by at most the cell's width times |f''|; its pose is
    # the linear interpolant, within width^2 / 8 |f''| of the function.
    y, psi = POSE
    source = online_source(ASSEMBLY, pose_slopes=True)
    pose = _online_pose(source, y, psi)
    k = table.candidates
    fields, valid = np.zeros((2, k, interp.N_FIELDS)), np.zeros((2, k))
    active, tabled, work = np.zeros(2, dtype=np.int64), np.zeros(3 * interp.N_POSE), np.zeros((3, interp.N_FIELDS))
    status = interp.lookup_with_slopes(table.packed, y, psi, fields, valid, active, tabled, work)
    assert status == interp.OK
    width = Y_GRID[1] - Y_GRID[0]
    h = 2e-6
    ahead, behind = _online_pose(source, y + h, psi)[:3], _online_pose(source, y - h, psi)[:3]
    curvature = np.abs(ahead - 2 * pose[:3] + behind) / h**2
    rounding = 2 * PRECISION / online.SLOPE_STEP + 2 * PRECISION / width
    np.testing.assert_array_less(np.abs(pose[3:6] - tabled[3:6]), width * curvature + rounding)
    np.testing.assert_array_less(np.abs(pose[:3] - tabled[:3]), width**2 / 8 * curvature + 2 * PRECISION)


def test_the_table_force_converges_to_the_online_force_which_has_no_step():
    # The quasi-static lateral force on the Manchester wheelset over |y| <= 0.5 mm at yaw 0.
    # The tread's shallow second minimum is kept from 0.09-0.10 mm and dropped at 0.36-0.37
    # mm; before the candidates' sharing weights the online force stepped by about 0.6 kN at
    # each (docs/simulation.md, "Table spacing and small motions"). Now its largest change
    # between 2 um samples is 18 N (measured); a step of a sixth of the old one fails. The
    # tables' force, continuous too, comes closer to it at every halving of the spacing, by
    # more than first-order convergence's factor 0.5 plus a margin: measured mean deviations
    # 121 / 38 / 9.1 N at 0.2 / 0.1 / 0.05 mm.
    ys = np.arange(-0.5e-3, 0.5e-3 + 1e-9, 2e-6)
    wheelset = dynamics.presets.wheelset("manchester-1", ContactTable.from_dataset(_table(1e-4)))
    online_force = lateral_contact_force(dataclasses.replace(wheelset, online=ASSEMBLY, online_pose_slopes=True), ys)
    assert np.abs(np.diff(online_force)).max() < 100.0
    deviations = []
    for spacing in (2e-4, 1e-4, 5e-5):
        tabled = dynamics.presets.wheelset("manchester-1", ContactTable.from_dataset(_table(spacing)))
        deviations.append(np.abs(lateral_contact_force(tabled, ys) - online_force).mean())
    assert deviations[1] < 0.6 * deviations[0] and deviations[2] < 0.6 * deviations[1]


def _table(spacing):
    """S1002 / 60E1 1:40 over |y| <= 1 mm at ``spacing`` [m], psi -2.5, 0, 2.5 mrad."""
    y = np.round(np.arange(-1e-3, 1e-3 + spacing / 2, spacing), 12)
    return ct.build_table(ASSEMBLY, y=y, psi=np.array([-2.5e-3, 0.0, 2.5e-3]), progress=False)
