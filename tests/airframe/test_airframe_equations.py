"""The equations of motion: inertia coupling, quaternion kinematics, 4-DOF = 6-DOF wings level."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airframe_setup import CRUISE_ALTITUDE, CRUISE_SPEED, default_model

from fmus.airframe.equations_of_motion import euler_from_quaternion, quaternion_from_euler
from fmus.common.integration import rk4
from fmus.airframe.trim import trim
from fmus.common.isa import G0, atmosphere


def test_angular_accelerations_are_the_inverse_tensor_times_the_moments():
    """An aileron moment change gives omega_dot = J^-1 dM, J with -Ixz off the diagonal (6.79)."""
    model = default_model()
    solution = trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED)
    state = solution.state
    u, v, w = state[:3]
    speed = math.sqrt(u * u + v * v + w * w)
    _, _, rho, sound = atmosphere(state[-1])

    def moments():
        f = model.aero.forces(solution.alpha, 0.0, speed, 0.5 * rho * speed ** 2, speed / sound,
                              0, 0, 0, 0)
        return np.array(f[3:6])

    base, base_moments = model.derivatives_6dof(state), moments()
    model.adjust_controls(xi=model.xi + 0.01)
    deflected, deflected_moments = model.derivatives_6dof(state), moments()
    tensor = np.array(model.mass_properties.tensor())
    # at the trim the rates are zero, so omega x J omega does not change
    expected = np.linalg.solve(tensor, deflected_moments - base_moments)
    got = np.array(deflected[3:6]) - np.array(base[3:6])
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-15)
    assert model.mass_properties.ixz > 0 and got[2] != 0.0   # Ixz couples roll into yaw


def test_quaternion_and_euler_angles_round_trip():
    for angles in ((0.3, -0.2, 2.5), (-1.0, 0.7, -3.0), (0.0, 0.0, 0.0)):
        assert euler_from_quaternion(*quaternion_from_euler(*angles)) == pytest.approx(angles)


def test_consistency_quaternion_attitude_turns_at_the_trimmed_turn_rate():
    """In a steady coordinated turn the Euler angles hold and the heading grows at Omega."""
    model = default_model()
    solution = trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED, bank=math.radians(30.0))
    state = solution.state
    roll_0, pitch_0, yaw_0 = euler_from_quaternion(*state[6:10])
    for _ in range(500):                                   # 10 s
        state = rk4(model.derivatives_6dof, state, 0.02, 1, model.normalise_6dof)
    roll, pitch, yaw = euler_from_quaternion(*state[6:10])
    assert (roll, pitch) == pytest.approx((roll_0, pitch_0), abs=1e-9)
    assert yaw - yaw_0 == pytest.approx(solution.turn_rate * 10.0, rel=1e-9)
    norm = math.sqrt(sum(e * e for e in state[6:10]))
    assert norm == pytest.approx(1.0, abs=1e-15)


def test_consistency_4dof_and_6dof_fly_the_same_elevator_response_wings_level():
    """The same planar rigid-body physics: trajectories agree to integration accuracy."""
    four, six = default_model(), default_model()
    s4 = trim(four, 4, CRUISE_ALTITUDE, CRUISE_SPEED).state
    s6 = trim(six, 6, CRUISE_ALTITUDE, CRUISE_SPEED).state
    trim_delta = four.delta_t
    for k in range(3000):                      # 60 s at 20 ms, a 1 s elevator pulse
        delta = trim_delta + (0.01 if k < 50 else 0.0)
        four.adjust_controls(delta_t=delta)
        six.adjust_controls(delta_t=delta)
        s4 = rk4(four.derivatives_4dof, s4, 0.02)
        s6 = rk4(six.derivatives_6dof, s6, 0.02, 1, six.normalise_6dof)
    speed_6 = math.sqrt(s6[0] ** 2 + s6[1] ** 2 + s6[2] ** 2)
    alpha_6 = math.atan2(s6[2], s6[0])
    assert speed_6 == pytest.approx(s4[0], abs=1e-6)
    assert alpha_6 == pytest.approx(s4[6], abs=1e-9)
    assert s6[4] == pytest.approx(s4[5], abs=1e-9)          # pitch rate
    assert s6[-1] == pytest.approx(s4[-1], abs=1e-5)        # altitude
    assert s6[10] == pytest.approx(s4[7], abs=1e-4)         # distance north
    assert abs(s4[-1] - CRUISE_ALTITUDE) > 1.0               # the pulse did move the aircraft


# ---------------------------------------------------------------------------------------
# independent references: Newton-Euler in body axes with numpy, attitude with scipy
from scipy.spatial.transform import Rotation  # noqa: E402

from fmus.airframe.equations_of_motion import euler_from_wind  # noqa: E402

ROLL, PITCH, YAW = 0.3, 0.08, 0.4


def _scipy_quaternion(rotation, near):
    """scipy's (x, y, z, w) as (e0, e1, e2, e3), on the same hemisphere as ``near``."""
    x, y, z, w = rotation.as_quat()
    e = np.array([w, x, y, z])
    return e if np.dot(e, near) >= 0 else -e


@pytest.mark.parametrize("products", [False, True])
def test_6dof_derivatives_are_newton_euler_in_body_axes_at_non_zero_rates(products):
    """Every 6-DOF derivative against its textbook form evaluated here with numpy/scipy.

    Sideslip, all three rates and unequal thrusts are non-zero, so the gyroscopic term
    omega x J omega (sign included), the sideslip drag in the side force and the thrust
    yawing moment all show: J omega_dot = M - omega x J omega, m (V_dot + omega x V) = F +
    m g, e_dot the rate of the body-from-NED quaternion (finite-differenced from scipy's
    rotation composition), position rate = C_nb V.
    """
    model = default_model()
    trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED)
    if products:   # the default aircraft is symmetric (I_xy = I_yz = 0): give it all six
        model.set_mass(model.mass_properties._replace(ixy=3.0e4, iyz=-2.0e4, y=0.1),
                       reconfigure=False)
    model.adjust_controls(xi=0.02, zeta=-0.01, thrust_1=model.thrust_1 * 1.2)
    body_to_ned = Rotation.from_euler("ZYX", [YAW, PITCH, ROLL])
    e = np.array(quaternion_from_euler(ROLL, PITCH, YAW))
    velocity = np.array([225.0, 6.0, 14.0])
    omega = np.array([0.05, -0.03, 0.04])
    state = [*velocity, *omega, *e, 100.0, -50.0, 10500.0]
    d, extra = model.derivatives_6dof(state, detail=True)

    speed = np.linalg.norm(velocity)
    v_hat = velocity / speed
    alpha, beta = math.atan2(velocity[2], velocity[0]), math.asin(velocity[1] / speed)
    _, _, rho, sound = atmosphere(10500.0)
    # alpha_dot from the derivatives themselves (the model solves it implicitly)
    u, _, w = velocity
    alpha_dot = (u * d[2] - w * d[0]) / (u * u + w * w)
    lift, drag, side, l, m, n, _ = model.aero.forces(alpha, beta, speed, 0.5 * rho * speed ** 2,
                                                     speed / sound, *omega, alpha_dot)
    lift_dir = np.cross([0.0, 1.0, 0.0], v_hat)          # normal to V and to body y
    lift_dir /= np.linalg.norm(lift_dir)
    mp = model.mass_properties
    cg = np.array([mp.x, mp.y, mp.z])
    engines = [(np.array(position), thrust) for position, thrust in
               zip(model.engines, (model.thrust_1, model.thrust_2))]
    force = lift * lift_dir - drag * v_hat + side * np.array([0.0, 1.0, 0.0])
    moment = np.array([l, m, n])
    for position, thrust in engines:
        force += [thrust, 0.0, 0.0]
        moment += np.cross(position - cg, [thrust, 0.0, 0.0])
    gravity = body_to_ned.inv().apply([0.0, 0.0, G0])
    expected_v_dot = force / mp.mass + gravity - np.cross(omega, velocity)
    tensor = np.array(mp.tensor())
    expected_omega_dot = np.linalg.solve(tensor, moment - np.cross(omega, tensor @ omega))

    assert np.array(extra["accel"]) == pytest.approx(force / mp.mass, rel=1e-12)
    loads = extra["loads"]                  # the detail carries the surface loads
    assert loads[0] + loads[1] + loads[4] == pytest.approx(lift, rel=1e-12)
    assert np.array(d[0:3]) == pytest.approx(expected_v_dot, rel=1e-10, abs=1e-12)
    assert np.array(d[3:6]) == pytest.approx(expected_omega_dot, rel=1e-10, abs=1e-15)
    gyroscopic = np.linalg.solve(tensor, np.cross(omega, tensor @ omega))
    assert np.all(np.abs(gyroscopic) > 1e4 * 1e-10 * np.abs(expected_omega_dot))  # it shows
    assert drag * abs(v_hat[1]) > 1e3 * 1e-10 * abs(force[1])                      # so does D sin(beta)

    dt = 1e-5
    plus = _scipy_quaternion(body_to_ned * Rotation.from_rotvec(omega * dt), e)
    minus = _scipy_quaternion(body_to_ned * Rotation.from_rotvec(-omega * dt), e)
    # central difference: error ~ dt^2 |omega|^3 ~ 1e-14
    assert np.array(d[6:10]) == pytest.approx((plus - minus) / (2 * dt), abs=1e-10)
    ned_rate = body_to_ned.apply(velocity)
    assert d[10:12] == pytest.approx(ned_rate[:2], rel=1e-12)
    assert d[12] == pytest.approx(-ned_rate[2], rel=1e-12)


@pytest.mark.parametrize("angles", [(ROLL, PITCH, YAW), (-1.0, 0.7, -3.0), (2.5, -1.2, 1.0),
                                    (0.0, 0.0, 0.0)])
def test_quaternion_and_euler_conversions_match_scipy(angles):
    roll, pitch, yaw = angles
    reference = Rotation.from_euler("ZYX", [yaw, pitch, roll])       # body -> NED
    e = np.array(quaternion_from_euler(roll, pitch, yaw))
    assert e == pytest.approx(_scipy_quaternion(reference, e), abs=1e-15)
    random = Rotation.from_rotvec(np.array(angles) * [0.7, -0.4, 1.3])
    q = _scipy_quaternion(random, [1, 0, 0, 0])
    yaw_r, pitch_r, roll_r = random.as_euler("ZYX")
    assert euler_from_quaternion(*q) == pytest.approx((roll_r, pitch_r, yaw_r), abs=1e-12)


def test_wind_angles_give_the_body_attitude_of_scipy_rotations():
    # body -> NED = R_z(chi) R_y(gamma) R_x(mu) R_y(alpha): the wind frame, then alpha
    for chi, gamma, mu, alpha in ((0.4, 0.1, 0.5, 0.06), (-2.0, -0.2, -0.8, 0.1),
                                  (3.0, 0.05, 0.0, -0.03)):
        rotation = Rotation.from_euler("ZYX", [chi, gamma, mu]) * Rotation.from_euler("Y", alpha)
        yaw, pitch, roll = rotation.as_euler("ZYX")
        assert euler_from_wind(chi, gamma, mu, alpha) == pytest.approx((roll, pitch, yaw), abs=1e-12)


def test_euler_angle_rates_of_the_reduced_6dof_state_match_scipy():
    """phi_dot, theta_dot, psi_dot of modes.reduced_6dof against the rotation composition."""
    from fmus.airframe.analysis.modes import reduced_6dof
    model = default_model()
    trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED)
    function, to_reduced = reduced_6dof(model)
    omega = np.array([0.05, -0.03, 0.04])
    y = [225.0, 6.0, 14.0, *omega, ROLL, PITCH, YAW, 10500.0]
    rates = function(y)[6:9]
    body_to_ned = Rotation.from_euler("ZYX", [YAW, PITCH, ROLL])
    dt = 1e-6
    ahead = (body_to_ned * Rotation.from_rotvec(omega * dt)).as_euler("ZYX")
    behind = (body_to_ned * Rotation.from_rotvec(-omega * dt)).as_euler("ZYX")
    yaw_rate, pitch_rate, roll_rate = (ahead - behind) / (2 * dt)
    assert rates == pytest.approx([roll_rate, pitch_rate, yaw_rate], rel=1e-7)
    state = [225.0, 6.0, 14.0, *omega, *quaternion_from_euler(ROLL, PITCH, YAW), 0.0, 0.0, 10500.0]
    assert to_reduced(state) == pytest.approx(y, abs=1e-12)


def test_normalising_divides_each_quaternion_component_by_the_norm():
    state = [0.0] * 6 + [0.5, 0.5, 0.5, 1.5] + [1.0, 2.0, 3.0]
    default_model().normalise_6dof(state)
    norm = math.sqrt(0.25 * 3 + 2.25)
    assert state[6:10] == pytest.approx([0.5 / norm, 0.5 / norm, 0.5 / norm, 1.5 / norm], rel=1e-15)
    assert state[:6] == [0.0] * 6 and state[10:] == [1.0, 2.0, 3.0]


def test_4dof_position_rates_and_wind_axis_rates_in_a_steady_turn_by_hand():
    model = default_model()
    bank, heading = math.radians(25.0), 0.7
    solution = trim(model, 4, CRUISE_ALTITUDE, CRUISE_SPEED, bank=bank, heading=heading)
    d, extra = model.derivatives_4dof(solution.state, detail=True)
    turn_rate = G0 * math.tan(bank) / CRUISE_SPEED
    assert d[2] == pytest.approx(turn_rate, rel=1e-9)                   # chi_dot
    assert d[7:9] == pytest.approx([CRUISE_SPEED * math.cos(heading),
                                    CRUISE_SPEED * math.sin(heading)], rel=1e-12)
    # yaw rate about the wind z axis in a level turn: Omega cos(mu)
    assert extra["rates"][2] == pytest.approx(turn_rate * math.cos(bank), rel=1e-9)
    assert extra["beta"] == 0.0 and extra["cos_beta"] == 1.0 and extra["accel"][1] == 0.0


def test_adjusting_one_control_keeps_the_others_and_refuses_unknown_names():
    model = default_model()
    model.set_controls(1000.0, 2000.0, -0.02, 0.01, 0.03, 0.1, 0.004, -0.005)
    model.adjust_controls(xi=0.05)
    assert (model.thrust_1, model.thrust_2, model.delta_t, model.xi, model.zeta, model.flap,
            model.twist_stbd, model.twist_port) == (1000.0, 2000.0, -0.02, 0.05, 0.03, 0.1,
                                                    0.004, -0.005)
    with pytest.raises(KeyError, match="unknown controls.*'spoiler'"):
        model.adjust_controls(spoiler=0.1)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_euler_angles_at_a_vertical_attitude_survive_rounding(sign):
    # (cos 45, 0, +-sin 45, 0): 2 e0 e2 rounds to 1.0000000000000002; asin needs the clamp
    s = math.sqrt(0.5)
    roll, pitch, yaw = euler_from_quaternion(s, 0.0, sign * s, 0.0)
    assert pitch == sign * math.pi / 2


def test_a_new_flight_model_has_no_thrust_and_neutral_controls_and_checks_its_mass():
    from fmus.airframe.equations_of_motion import FlightModel
    from airframe_setup import AIRCRAFT
    model = FlightModel(AIRCRAFT)
    assert (model.thrust_1, model.thrust_2, model.delta_t, model.xi, model.zeta, model.flap,
            model.twist_stbd, model.twist_port) == (0.0,) * 8
    model.set_controls(1.0, 2.0, 0.01, 0.02, 0.03, 0.04)
    assert (model.twist_stbd, model.twist_port) == (0.0, 0.0)
    light = model.mass_properties._replace(mass=0.5)
    model.set_mass(light)                            # half a kilogram is a mass
    with pytest.raises(ValueError, match="total mass 0 kg is not positive"):
        model.set_mass(light._replace(mass=0.0))
    with pytest.raises(ValueError, match="not positive definite"):
        model.set_mass(light._replace(ixx=0.0, iyy=0.0, izz=0.0, ixy=0.0, ixz=0.0, iyz=0.0))


def test_4dof_wind_axis_yaw_rate_out_of_trim():
    # r_w = -gamma_dot sin(mu) + chi_dot cos(gamma) cos(mu) at a state that is not steady
    model = default_model()
    trim(model, 4, CRUISE_ALTITUDE, CRUISE_SPEED)
    state = [220.0, 0.1, 0.3, 0.4, 0.01, 0.02, 0.05, 0.0, 0.0, 10000.0]
    d, extra = model.derivatives_4dof(state, detail=True)
    assert d[1] != 0.0
    assert extra["rates"][2] == pytest.approx(-d[1] * math.sin(0.4) + d[2] * math.cos(0.1)
                                              * math.cos(0.4), rel=1e-12)
    loads = extra["loads"]
    assert loads[0] + loads[1] + loads[4] == pytest.approx(extra["lift"], rel=1e-12)
