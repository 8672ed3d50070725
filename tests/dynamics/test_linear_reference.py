"""The simulator against a textbook linear wheelset and bogie written here: stability, curving, energy.

The reference is the classical linear model of a wheelset on straight track (Wickens; Garg
& Dukkipati, "Dynamics of Railway Vehicle Systems", ch. 4; Iwnicki, "Handbook of Railway
Vehicle Dynamics", ch. 7), built from the contact table's centred geometry only (node values
and central differences of the Dataset, not the simulator's lookup), with:

- Kalker's linear creep coefficients f11 = G c^2 C11, f22 = G c^2 C22, f23 = G c^3 C23,
  f33 = G c^4 C33 (c^2 = a b at each wheel's normal force, Hertz: c^2 ~ N^(2/3));
- the creepages of a wheel rolling at Omega = V / r0 in its contact plane (tilted by the
  contact angle delta): longitudinal 1 - r / r0 - b psi' / V, lateral
  (y' (1 + sigma r0) - V psi) / (V cos delta) (the roll phi = sigma y moves the contact point
  by r0 phi'), spin (psi' cos delta - Omega (sin delta -+ phi cos delta)) / V;
- the normal forces from each wheel's vertical balance N cos delta -+ F_y sin delta = Q and
  their lateral components (the gravitational stiffness) and, through the yaw lever arm
  from the axle, the gravitational yaw moment;
- the gyroscopic moments of the spinning wheelset, H = I_y Omega: -H phi' in yaw, and the
  roll moment -H psi' carried by a load transfer between the wheels;
- the primary, secondary and car-body suspension as linear springs and dampers.

The simulator's Jacobian is its full nonlinear model differentiated by central differences
(``dynamics.jacobian``). Both must agree on the linear critical speed and the hunting
frequency within 1 %, on a cone and on S1002/60E1 on the default 0.1 mm table, Kalker's
linear law, at any linearisation step from 1e-9 to 1e-5; the bogie's settled curving on the
steady state of the same equations within 2 %; and in a steady curve the power dissipated
at the contacts must be the speed times the resistance to motion.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

import contact_tables as ct
import dynamics
import profiles_db
from dynamics.vehicles.vehicle import load_preset

GRAVITY = 9.80665  # [m s-2]
SIDES = ("left", "right")
SIGN = (-1.0, 1.0)  # the lateral component of each side's contact normal, per sin(delta)


def _s1002_dataset():
    psi = np.round(np.arange(-3, 4) * 2.5e-3, 12)  # the default psi spacing, a narrower range
    return ct.build_table(ct.Assembly(wheel="S1002", rail="60E1", inclination=1 / 40), psi=psi, progress=False)


def _cone_dataset():
    assembly = ct.Assembly(wheel=profiles_db.load("cone", tan_gamma=0.05), rail=profiles_db.load("circle-rail-R300"),
                           inclination=0.0)  # fmt: skip
    y = np.round(np.arange(-40, 41) * 1e-4, 12)
    psi = np.round(np.arange(-3, 4) * 2.5e-3, 12)
    return ct.build_table(assembly, y=y, psi=psi, progress=False)


@pytest.fixture(scope="module", params=["cone", "s1002"])
def dataset(request):
    return _cone_dataset() if request.param == "cone" else _s1002_dataset()


@pytest.fixture(scope="module")
def table(dataset):
    return dynamics.ContactTable.from_dataset(dataset)


def _centred(dataset):
    """Each wheel's touching contact at the centred pose: values and slopes by y (and contact_x by psi).

    Node values of the Dataset at y = 0, +-h and psi = 0, +-d, central differences. Returns
    ``(wheels, sigma, assembly)``: per side a dict of ``name -> (value, d/dy)``, the roll's
    slope [rad m-1] and the assembly's JSON.
    """
    y, psi = dataset["y"].values, dataset["psi"].values
    i, j = int(np.flatnonzero(y == 0.0)[0]), int(np.flatnonzero(psi == 0.0)[0])
    h, d = y[i + 1] - y[i], psi[j + 1] - psi[j]
    wheels = []
    for side in SIDES:
        at = dataset.sel(side=side)
        k = int(at["active"].values[i, j])
        assert (at["active"].values[[i - 1, i + 1], j] == k).all()  # one branch about the centre
        quantity = {}
        for name in ("rolling_radius", "contact_angle", "contact_y", "semi_axis_a", "semi_axis_b", "kalker_c11",
                     "kalker_c22", "kalker_c23", "kalker_c33", "s_wheel"):  # fmt: skip
            values = at[name].values[:, j, k]
            quantity[name] = (values[i], (values[i + 1] - values[i - 1]) / (2 * h))
        shift = at["contact_x"].values[i, :, k]
        quantity["contact_x_by_psi"] = (shift[j + 1] - shift[j - 1]) / (2 * d)
        wheels.append(quantity)
    roll = dataset["roll_angle"].values[:, j]
    sigma = (roll[i + 1] - roll[i - 1]) / (2 * h)
    return wheels, sigma, json.loads(dataset.attrs["assembly"])


class TextbookWheelset:
    """Lateral force and yaw moment of the contacts on a wheelset, linear in its pose and rates.

    Built from the centred geometry (:func:`_centred`) and the vehicle's parameters; every
    geometric quantity varies linearly with y about its centred value.
    """

    def __init__(self, dataset, parameters):
        self.wheels, self.sigma, assembly = _centred(dataset)
        self.shear_modulus = assembly["youngs_modulus"] / (2 * (1 + assembly["poisson_ratio"]))
        self.reference_load = assembly["reference_load"]
        self.wheel_centre = assembly["flange_back"] / 2 + assembly["tape_offset"]
        self.r0 = np.mean([w["rolling_radius"][0] for w in self.wheels])
        self.b = 0.5 * (self.wheels[0]["contact_y"][0] - self.wheels[1]["contact_y"][0])
        self.load = parameters.axle_mass * GRAVITY / 2
        self.spin_inertia = parameters.wheelset_spin_inertia
        self.roll_stiffness = 2 * parameters.primary_vertical_stiffness * parameters.primary_half_spacing**2
        self.roll_damping = 2 * parameters.primary_vertical_damping * parameters.primary_half_spacing**2

    def _at(self, side, name, y):
        value, slope = self.wheels[side][name]
        return value + slope * y

    def _yaw_lever(self, side):
        """d(px)/d(psi): the contact's track-x distance from the axle's centre per yaw. [m rad-1]

        The table's contact_x counts from below the wheel circle's centre, which lies at
        -sin(psi) (+-(b_w + s_wheel)) from the wheelset centre (docs/contact_tables.md).
        """
        along_axle = (self.wheel_centre + self.wheels[side]["s_wheel"][0]) * (1.0 if side == 0 else -1.0)
        return self.wheels[side]["contact_x_by_psi"] - along_axle

    def forces(self, speed, y, psi, vy, vpsi, support_roll=0.0, support_roll_rate=0.0, curvature=0.0, transfer=0.0):
        """``(F_Y [N], M_Z [N m], M_roll [N m])`` of the contacts on the wheelset, the gyroscopic yaw moment included.

        ``y, psi, vy, vpsi`` relative to the track; on a curve of ``curvature`` [m-1] the
        wheelset turns at ``vpsi + V curvature``; ``transfer`` [N] moves load to the left
        wheel from the right (the cant deficiency's); ``M_roll`` is the primary suspension's
        roll moment on the wheelset, from the support's roll relative to the track.
        """
        omega = speed / self.r0
        momentum = self.spin_inertia * omega
        roll_rate = self.sigma * vy
        turning = vpsi + speed * curvature
        # the primary roll moment and the gyroscopic roll moment -H psi' carried by the wheel loads
        moment = self.roll_stiffness * (support_roll - self.sigma * y) + self.roll_damping * (
            support_roll_rate - roll_rate
        )
        shift = (moment + momentum * turning) / (2 * self.b)
        lateral = yaw = 0.0
        for side in range(2):
            sign = SIGN[side]
            load = self.load + transfer - shift if side == 0 else self.load - transfer + shift
            radius = self._at(side, "rolling_radius", y)
            delta = self._at(side, "contact_angle", y)
            sd, cd = math.sin(delta), math.cos(delta)
            py = self._at(side, "contact_y", y) - y
            xi_x = 1 - radius / self.r0 - turning * py / speed
            tilt = math.cos(self.wheels[side]["contact_angle"][0])  # the contact plane's, at the centre
            xi_y = (vy * (1 + self.sigma * self.r0) - speed * psi) / (speed * tilt)
            spin = (turning * cd + omega * (sign * sd + self.sigma * y * cd)) / speed
            # Kalker's linear forces at the normal force N, solved with the creep force's vertical part
            normal = load / cd
            for _ in range(100):
                size = (normal / self.reference_load) ** (1 / 3)
                c2 = self._at(side, "semi_axis_a", y) * self._at(side, "semi_axis_b", y) * size**2
                c = math.sqrt(c2)
                f11 = self.shear_modulus * c2 * self._at(side, "kalker_c11", y)
                f22 = self.shear_modulus * c2 * self._at(side, "kalker_c22", y)
                f23 = self.shear_modulus * c2 * c * self._at(side, "kalker_c23", y)
                f33 = self.shear_modulus * c2 * c2 * self._at(side, "kalker_c33", y)
                fx, fy = -f11 * xi_x, -f22 * xi_y - f23 * spin
                mz = f23 * xi_y - f33 * spin
                updated = (load + sign * fy * sd) / cd
                if abs(updated - normal) < 1e-12 * normal:
                    break
                normal = updated
            force_y = normal * sign * sd + fy * cd
            px = self._yaw_lever(side) * psi
            lateral += force_y
            yaw += px * force_y - py * fx + mz * cd
        yaw -= momentum * roll_rate
        return lateral, yaw, moment


def _wheelset_rhs(model, parameters, speed):
    p = parameters
    yaw_arm = 2 * p.primary_half_spacing**2

    def rhs(x):
        y, psi, vy, vpsi = x
        lateral, yaw, _ = model.forces(speed, y, psi, vy, vpsi)
        lateral -= 2 * (p.primary_lateral_stiffness * y + p.primary_lateral_damping * vy)
        yaw -= yaw_arm * (p.primary_longitudinal_stiffness * psi + p.primary_longitudinal_damping * vpsi)
        return np.array([vy, vpsi, lateral / p.wheelset_mass, yaw / p.wheelset_yaw_inertia])

    return rhs, 4


def _bogie_rhs(model, parameters, speed):
    """Two wheelsets at +-a on a frame (y_f, psi_f) and a half car body y_c (Cooperrider's layout, no roll)."""
    p = parameters
    a = p.half_wheelbase
    body_mass = p.car_body_mass / 2
    primary_yaw = 2 * p.primary_half_spacing**2
    secondary_yaw = 2 * p.secondary_half_spacing**2

    def rhs(x):
        q, v = x[:7], x[7:]
        y1, psi1, y2, psi2, yf, psif, yc = q
        dy1, dpsi1, dy2, dpsi2, dyf, dpsif, dyc = v
        acc = np.zeros(7)
        frame_force = frame_moment = 0.0
        for w, (y, psi, dy, dpsi, x_w) in enumerate(((y1, psi1, dy1, dpsi1, a), (y2, psi2, dy2, dpsi2, -a))):
            lateral, yaw, _ = model.forces(speed, y, psi, dy, dpsi)
            spring = -2 * (p.primary_lateral_stiffness * (y - yf - x_w * psif)
                           + p.primary_lateral_damping * (dy - dyf - x_w * dpsif))  # fmt: skip
            torque = -primary_yaw * (p.primary_longitudinal_stiffness * (psi - psif)
                                     + p.primary_longitudinal_damping * (dpsi - dpsif))  # fmt: skip
            acc[2 * w] = (lateral + spring) / p.wheelset_mass
            acc[2 * w + 1] = (yaw + torque) / p.wheelset_yaw_inertia
            frame_force -= spring
            frame_moment -= torque + x_w * spring
        secondary = -2 * (p.secondary_lateral_stiffness * (yf - yc) + p.secondary_lateral_damping * (dyf - dyc))
        secondary_moment = -(secondary_yaw * p.secondary_longitudinal_stiffness + p.secondary_yaw_stiffness) * psif
        secondary_moment -= secondary_yaw * p.secondary_longitudinal_damping * dpsif
        acc[4] = (frame_force + secondary) / p.frame_mass
        acc[5] = (frame_moment + secondary_moment) / p.frame_yaw_inertia
        acc[6] = -secondary / body_mass
        return np.concatenate([v, acc])

    return rhs, 14


def _reference_eigenvalues(rhs, n):
    """Eigenvalues of the reference's state matrix (its forces are linear: any small step gives it)."""
    h = 1e-6
    matrix = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        matrix[:, j] = (rhs(e) - rhs(-e)) / (2 * h)
    return np.linalg.eigvals(matrix)


def _least_damped(values):
    """The least damped oscillatory eigenvalue (positive imaginary part)."""
    oscillating = values[values.imag > 1e-6]
    return oscillating[np.argmax(oscillating.real)]


def _critical(growth, speeds):
    """Speed where ``growth(speed)`` (the least damped real part) crosses zero, bracketed on ``speeds``."""
    values = [growth(v) for v in speeds]
    for lo, hi, g_lo, g_hi in zip(speeds[:-1], speeds[1:], values[:-1], values[1:], strict=True):
        if g_lo < 0 <= g_hi:
            return brentq(growth, lo, hi, xtol=1e-4)
    raise AssertionError(f"no crossing over {speeds}: {values}")


CASES = {
    "wheelset": (lambda parameters, table: dynamics.presets.wheelset(parameters, table), _wheelset_rhs),
    "bogie": (lambda parameters, table: dynamics.presets.bogie(parameters, table), _bogie_rhs),
}


@pytest.mark.parametrize("model", ["wheelset", "bogie"])
def test_linear_critical_speed_and_hunting_frequency_agree_with_the_textbook_model(dataset, table, model):
    parameters = load_preset("cooperrider")
    make, reference_rhs = CASES[model]
    vehicle = make(parameters, table)
    reference = TextbookWheelset(dataset, parameters)
    speeds = np.arange(10.0, 400.0, 10.0)

    def reference_growth(speed):
        return _least_damped(_reference_eigenvalues(*reference_rhs(reference, parameters, speed))).real

    expected = _critical(reference_growth, speeds)
    expected_frequency = _least_damped(_reference_eigenvalues(*reference_rhs(reference, parameters, expected))).imag
    for step in (1e-9, 1e-7, 1e-5):

        def growth(speed, step=step):
            return _least_damped(np.linalg.eigvals(dynamics.jacobian(vehicle, speed, creep="kalker_linear",
                                                                      step=step))).real  # fmt: skip

        got = _critical(growth, speeds)
        values = np.linalg.eigvals(dynamics.jacobian(vehicle, got, creep="kalker_linear", step=step))
        # 1 % is the bound; the two are the same equations, apart from the reference's
        # exact N^(2/3) and N dependence of the creep coefficients where the simulator scales
        # the creep forces with N between its two load shares: measured within 2e-4.
        assert got == pytest.approx(expected, rel=0.01), step
        assert _least_damped(values).imag == pytest.approx(expected_frequency, rel=0.01), step


def _bogie_in_a_curve(model, parameters, speed, curvature, track_roll):
    """The steady residual of the bogie (two wheelsets, frame with roll, half car body) on a constant curve.

    Unknowns ``(y1, psi1, y2, psi2, y_f, psi_f, phi_f, y_c)`` relative to the track; zero where
    every body is in equilibrium in the track frame: the track's lateral acceleration
    ``a = -g sin(theta) - V^2 kappa`` on every mass, the frame's points above the axles
    ``kappa x^2 / 2`` towards the curve's centre and turned by ``kappa x``, the car body's axis
    the chord to the other bogie (yaw ``-kappa L``), the frame rolling on the primary and
    secondary roll stiffnesses and under the lateral forces' lever arms (counted from their
    steady values ``(m_f + m_b) a`` and ``m_b a``, which the wheel loads' transfer carries).
    """
    p = parameters
    a, arm_p, arm_s = p.half_wheelbase, p.primary_lateral_arm, p.secondary_lateral_arm
    body_mass = p.car_body_mass / 2
    lateral_acceleration = -GRAVITY * math.sin(track_roll) - speed**2 * curvature
    axle_height = 0.5 * sum(model.wheels[side]["rolling_radius"][0] for side in range(2))
    transfer = p.axle_mass * lateral_acceleration * p.load_transfer_height(axle_height) / (2 * model.b)
    primary_yaw = 2 * p.primary_half_spacing**2
    secondary_yaw = 2 * p.secondary_half_spacing**2 * p.secondary_longitudinal_stiffness + p.secondary_yaw_stiffness

    def residual(q):
        y1, psi1, y2, psi2, yf, psif, phif, yc = q
        out = np.zeros(8)
        frame_force = frame_moment = frame_roll = 0.0
        for w, (y, psi, x_w) in enumerate(((y1, psi1, a), (y2, psi2, -a))):
            lateral, yaw, roll_moment = model.forces(speed, y, psi, 0.0, 0.0, support_roll=phif, curvature=curvature,
                                                     transfer=transfer)  # fmt: skip
            support = yf + x_w * psif - 0.5 * curvature * x_w**2 + arm_p * phif
            spring = -2 * p.primary_lateral_stiffness * (y - support)
            torque = -primary_yaw * p.primary_longitudinal_stiffness * (psi - (psif - curvature * x_w))
            out[2 * w] = lateral + spring + p.wheelset_mass * lateral_acceleration
            out[2 * w + 1] = yaw + torque
            frame_force -= spring
            frame_moment -= torque + x_w * spring
            frame_roll -= roll_moment + arm_p * spring
        secondary = -2 * p.secondary_lateral_stiffness * (yf - arm_s * phif - yc)
        out[4] = frame_force + secondary + p.frame_mass * lateral_acceleration
        out[5] = frame_moment - secondary_yaw * (psif + curvature * p.half_bogie_distance)
        steady = arm_p * (p.frame_mass + body_mass) + arm_s * body_mass
        out[6] = frame_roll - p.secondary_roll_stiffness * phif - arm_s * secondary + steady * lateral_acceleration
        out[7] = -secondary + body_mass * lateral_acceleration
        return out

    return residual


@pytest.fixture(scope="module")
def wide_cone():
    """The cone's table over +-10 mm (the curves below take the wheelsets 5 mm out)."""
    assembly = ct.Assembly(wheel=profiles_db.load("cone", tan_gamma=0.05), rail=profiles_db.load("circle-rail-R300"),
                           inclination=0.0)  # fmt: skip
    y = np.round(np.arange(-100, 101) * 1e-4, 12)
    dataset = ct.build_table(assembly, y=y, psi=np.round(np.arange(-4, 5) * 2.5e-3, 12), progress=False)
    return dataset, dynamics.ContactTable.from_dataset(dataset)


def _track_roll(radius, cant):
    """Track roll angle on a curve (Rx sense: the outer rail up, the right one for a left curve). [rad]"""
    return -math.copysign(math.asin(cant / 1.5), radius)  # dynamics.Track's 1.5 m between the rails


CURVES = {"balanced": (8000.0, 1.5 * 20.0**2 / (GRAVITY * 8000.0)), "uncanted": (5000.0, 0.0)}
_RUNS = {}


def _steady_run(wide_cone, vehicle_name, curve):
    """The settled state at 20 m/s on a circular curve (no transition), Kalker linear; cached per case."""
    key = (vehicle_name, curve)
    if key not in _RUNS:
        _, table = wide_cone
        make = dynamics.presets.bogie if vehicle_name == "bogie" else dynamics.presets.wheelset
        radius, cant = CURVES[curve]
        track = dynamics.Track([dynamics.Curve(radius=radius, length=2000.0, cant=cant)])
        result = dynamics.simulate(make("manchester-1", table), track, speed=20.0, duration=40.0,
                                   creep="kalker_linear", progress=False)  # fmt: skip
        assert result.attrs["event"] == "none"
        settled = result["lateral_displacement"].values
        assert np.abs(settled[-1] - settled[-20]).max() < 1e-9  # steady: the last 0.2 s move less than 1 nm
        _RUNS[key] = result.isel(time=-1)
    return _RUNS[key]


def test_a_yaw_free_wheelset_settles_on_its_pure_rolling_line(wide_cone):
    # Without yaw stiffness no moment holds the wheelset against its longitudinal creep forces:
    # in a 2000 m curve at balanced cant it runs out until its rolling radii roll it round the
    # curve, delta r = 2 b r0 / R (b the contact half distance). A lateral spring (a tenth of
    # Manchester's) keeps it on the table; the lateral creep force that balances it couples
    # through the spin moment into a small yaw moment, within 1 % here.
    dataset, table = wide_cone
    parameters = dataclasses.replace(load_preset("manchester-1"), primary_longitudinal_stiffness=0.0,
                                     primary_lateral_stiffness=3.884e5)  # fmt: skip
    radius, speed = 2000.0, 10.0
    track = dynamics.Track([dynamics.Curve(radius=radius, length=2000.0, cant=1.5 * speed**2 / (GRAVITY * radius))])
    result = dynamics.simulate(dynamics.presets.wheelset(parameters, table), track, speed=speed, duration=100.0,
                               creep="kalker_linear", progress=False)  # fmt: skip
    y = float(result["lateral_displacement"][-1, 0])
    assert abs(float(result["lateral_displacement"][-50, 0]) - y) < 1e-9  # settled
    reference = TextbookWheelset(dataset, parameters)
    delta_r = reference._at(0, "rolling_radius", y) - reference._at(1, "rolling_radius", y)  # the table's r(y)
    assert y < 0  # out, to the right of a left curve
    assert -delta_r == pytest.approx(2 * reference.b * reference.r0 / radius, rel=0.01)


@pytest.mark.parametrize("curve", list(CURVES))
def test_the_bogies_steady_curving_is_the_linear_steady_state(wide_cone, curve):
    # The Manchester bogie (frame roll, half car body) settled on a large-radius curve against
    # the steady state of the textbook equations above, solved here: each wheelset's lateral
    # displacement and yaw within 2 %, with cant (balanced) and without.
    dataset, _ = wide_cone
    parameters = load_preset("manchester-1")
    radius, cant = CURVES[curve]
    residual = _bogie_in_a_curve(TextbookWheelset(dataset, parameters), parameters, 20.0, 1.0 / radius,
                                 _track_roll(radius, cant))  # fmt: skip
    expected = fsolve(residual, np.zeros(8), xtol=1e-12)
    assert np.abs(residual(expected)).max() < 1e-6  # [N, N m]
    end = _steady_run(wide_cone, "bogie", curve)
    got = np.array([end["lateral_displacement"][0], end["yaw_angle"][0], end["lateral_displacement"][1],
                    end["yaw_angle"][1]])  # fmt: skip
    np.testing.assert_allclose(got, expected[:4], rtol=0.02)


@pytest.mark.parametrize("vehicle_name", ["wheelset", "bogie"])
@pytest.mark.parametrize("curve", list(CURVES))
def test_the_power_dissipated_at_the_contacts_is_the_speed_times_the_resistance(wide_cone, vehicle_name, curve):
    # At constant speed on a steady curve nothing stores energy and only the contacts dissipate
    # it (the dampers do not move): their power sum_contacts -V (F . creepages + M_z spin) is
    # what keeps the vehicle going, V R, with R the resistance to motion, the contact forces'
    # components against their points' directions of travel. The vehicle turns about the
    # curve's centre at V / R_c, so each wheelset's share is its contact forces' moment about
    # that centre over R_c: sum F_x (1 - kappa y) plus kappa times their yaw moment about its
    # centre, which the primary yaw springs hold in the steady state. 0.5 % allowed.
    parameters = load_preset("manchester-1")
    radius, _ = CURVES[curve]
    curvature, speed = 1.0 / radius, 20.0
    end = _steady_run(wide_cone, vehicle_name, curve)
    resistance = 0.0
    for w in range(end["lateral_displacement"].size):
        if vehicle_name == "bogie":
            x_w = parameters.half_wheelbase * (1.0 if w == 0 else -1.0)
            support_yaw = float(end["frame_yaw_angle"]) - curvature * x_w
        else:
            support_yaw = 0.0  # the frame follows the track
        spring_moment = (
            -2
            * parameters.primary_half_spacing**2
            * parameters.primary_longitudinal_stiffness
            * (float(end["yaw_angle"][w]) - support_yaw)
        )
        force_x = float(np.nansum(end["creep_force_x"].values[w]))
        resistance -= force_x * (1 - curvature * float(end["lateral_displacement"][w])) - curvature * spring_moment
    power = float(end["dissipated_power"].sum())
    assert power > 0.0
    assert power == pytest.approx(speed * resistance, rel=5e-3)
