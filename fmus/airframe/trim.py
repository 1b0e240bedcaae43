"""Trim: the controls and attitude of steady flight at a given condition.

Steady flight (straight and level, steady climb or descent, steady coordinated turn) is a
zero of the model's own derivative function, so the trim holds in the simulation exactly.

* 4-DOF: unknowns alpha, tail/elevator angle delta_T and thrust T; equations
  V_dot = 0, gamma_dot = 0, q_dot = 0 at p = 0 and the turn's pitch rate
  q = g cos(gamma) sin(mu) tan(mu) / V (zero wings level).
* 6-DOF: unknowns alpha, beta, delta_T, T, aileron, rudder and the turn rate Omega;
  equations u_dot = v_dot = w_dot = p_dot = q_dot = r_dot = 0 with body rates
  Omega (-sin(theta), sin(phi) cos(theta), cos(phi) cos(theta)) and no lateral specific
  force (coordinated), pitch attitude theta from the flight-path angle.

Solved by Newton's method with a central-difference Jacobian until every residual force
(and moment over the MAC) is below ``tolerance`` times the weight.

A trim beyond stall is refused (:class:`StallError`, naming the limit): a wing-body lift
coefficient above C_Lmax = cl_max_clean + cl_max_flap * flap, or an angle of attack above
alpha_stall (both in the data's ``[airframe.envelope]``). The analyses that sweep speeds
trim with ``check_stall=False`` and flag such points instead (:func:`stall_problems`).
A trim is also refused when it needs a control beyond its travel (:func:`control_limits`)
or negative thrust (a descent steeper than the glide at that speed).

Sign conventions: positive tail/elevator angle delta_T noses down (more tail lift),
positive aileron xi rolls right, positive rudder zeta noses left, positive flap is down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..common.isa import G0, atmosphere
from .equations_of_motion import FlightModel, quaternion_from_euler


class TrimError(ValueError):
    """No steady flight at the requested condition (or Newton's method did not converge)."""


class StallError(TrimError):
    """The steady flight asked for needs more lift than the wing gives before it stalls."""


def cl_max(data_values, flap: float) -> float:
    """Maximum wing-body lift coefficient at a flap angle (rad)."""
    return data_values["cl_max_clean"] + data_values["cl_max_flap"] * flap


def stall_problems(model: FlightModel, alpha: float, speed: float, altitude: float) -> list[str]:
    """What is beyond stall at angle of attack ``alpha`` (the model's controls as set)."""
    v = model.aero.data_values
    _, _, rho, sound = atmosphere(altitude, model.isa_temperature_deviation)
    qbar = 0.5 * rho * speed * speed
    lift_wb = model.aero.lift(alpha, speed, qbar, 0.0, speed / sound)[0]
    cl_wb = lift_wb / (qbar * model.aero.s)
    problems = []
    limit = cl_max(v, model.flap)
    if cl_wb > limit:
        problems.append(f"wing-body C_L {cl_wb:.3f} exceeds C_Lmax {limit:.3f} at flap "
                        f"{math.degrees(model.flap):.1f} deg (cl_max_clean + cl_max_flap * flap)")
    if alpha > v["alpha_stall"]:
        problems.append(f"angle of attack {math.degrees(alpha):.2f} deg exceeds the stall angle "
                        f"alpha_stall {math.degrees(v['alpha_stall']):.2f} deg")
    return problems


def control_limits(data_values) -> dict[str, tuple[float, float]]:
    """Travel of each control, absolute angles (rad): name -> (lowest, highest)."""
    v = data_values
    return {"elevator": (v["tail_angle_min"], v["tail_angle_max"]),
            "aileron": (-v["aileron_max"], v["aileron_max"]),
            "rudder": (-v["rudder_max"], v["rudder_max"]),
            "flap": (0.0, v["flap_max"])}


def _refuse(model, solution, speed, altitude):
    """Refuse a trim beyond stall, beyond a control's travel or with negative thrust."""
    problems = stall_problems(model, solution.alpha, speed, altitude)
    if problems:
        raise StallError(f"beyond stall at {speed:.1f} m/s, {altitude:.0f} m: "
                         + "; ".join(problems))
    angles = {"elevator": solution.delta_t, "aileron": solution.aileron,
              "rudder": solution.rudder, "flap": model.flap}
    for name, (low, high) in control_limits(model.aero.data_values).items():
        if not low <= angles[name] <= high:
            problems.append(f"{name} {math.degrees(angles[name]):.2f} deg is beyond its travel "
                            f"{math.degrees(low):.1f} .. {math.degrees(high):.1f} deg")
    if solution.thrust < 0.0:
        problems.append(f"thrust {solution.thrust / 1e3:.2f} kN is negative: the descent is "
                        "steeper than the glide at this speed")
    if problems:
        raise TrimError(f"no trim at {speed:.1f} m/s, {altitude:.0f} m: " + "; ".join(problems))


@dataclass(frozen=True)
class Trim:
    """A trimmed steady flight."""

    alpha: float
    delta_t: float
    thrust: float
    state: list[float]
    residual: float                 #: largest residual force / weight
    beta: float = 0.0
    aileron: float = 0.0
    rudder: float = 0.0
    turn_rate: float = 0.0
    iterations: int = 0
    residuals: list[float] = field(default_factory=list)


def _newton(residual, x0, steps, tolerance, max_iterations=30):
    x = np.array(x0, dtype=float)
    r = np.array(residual(x))
    for iteration in range(max_iterations):
        if np.max(np.abs(r)) < tolerance:
            return x, r, iteration
        jacobian = np.empty((len(r), len(x)))
        for k, dx in enumerate(steps):
            up, down = x.copy(), x.copy()
            up[k] += dx
            down[k] -= dx
            jacobian[:, k] = (np.array(residual(up)) - np.array(residual(down))) / (2.0 * dx)
        x = x - np.linalg.solve(jacobian, r)
        r = np.array(residual(x))
    if np.max(np.abs(r)) < tolerance:
        return x, r, max_iterations
    raise TrimError(f"trim did not converge: residual {np.max(np.abs(r)):.3g} of the weight")


def state_4dof(speed, altitude, gamma, mu, heading, alpha) -> list[float]:
    q = G0 * math.cos(gamma) * math.sin(mu) * math.tan(mu) / speed
    return [speed, gamma, heading, mu, 0.0, q, alpha, 0.0, 0.0, altitude]


def trim_4dof(model: FlightModel, altitude, speed, gamma=0.0, bank=0.0, heading=0.0,
              flap=0.0, tolerance=1e-12, check_stall=True) -> Trim:
    """Trim the 4-DOF model (the model's mass must be set; its controls are overwritten)."""
    m, c = model.mass, model.aero.c
    twist = (model.twist_stbd, model.twist_port)
    # the residuals as fractions of the weight (and of the weight times the MAC): how the
    # tolerance reads; scales, difference steps and first guess change the path of Newton's
    # method to the zero, not the zero, so mutation testing leaves them alone
    scale = (1.0 / G0, speed / G0, model.iyy / (m * G0 * c))  # pragma: no mutate

    def residual(x):
        alpha, delta_t, thrust = x
        # (the 4-DOF residuals hold no roll equation: aileron and rudder are placeholders)
        model.set_controls(0.5 * thrust, 0.5 * thrust, delta_t, 0.0, 0.0, flap,  # pragma: no mutate
                           *twist)
        d = model.derivatives_4dof(state_4dof(speed, altitude, gamma, bank, heading, alpha))
        return [d[0] * scale[0], d[1] * scale[1], d[5] * scale[2]]  # pragma: no mutate

    guess = _initial_guess(model, altitude, speed, gamma, bank)  # pragma: no mutate
    x, r, iterations = _newton(residual, guess, (1e-6, 1e-6, 1.0), tolerance)  # pragma: no mutate
    alpha, delta_t, thrust = (float(v) for v in x)
    model.set_controls(0.5 * thrust, 0.5 * thrust, delta_t, 0.0, 0.0, flap, *twist)
    solution = Trim(alpha, delta_t, thrust,
                    state_4dof(speed, altitude, gamma, bank, heading, alpha),
                    float(np.max(np.abs(r))), iterations=iterations,
                    residuals=[float(v) for v in r])
    if check_stall:
        _refuse(model, solution, speed, altitude)
    return solution


def pitch_attitude(alpha, beta, gamma, phi) -> float:
    """Pitch angle theta giving flight-path angle gamma at alpha, beta and roll phi."""
    a = math.cos(alpha) * math.cos(beta)
    b = math.sin(phi) * math.sin(beta) + math.cos(phi) * math.sin(alpha) * math.cos(beta)
    sg = math.sin(gamma)
    return math.atan2(a * b + sg * math.sqrt(a * a - sg * sg + b * b), a * a - sg * sg)


def state_6dof(speed, altitude, gamma, phi, heading, alpha, beta, turn_rate) -> list[float]:
    theta = pitch_attitude(alpha, beta, gamma, phi)
    rates = (-turn_rate * math.sin(theta), turn_rate * math.sin(phi) * math.cos(theta),
             turn_rate * math.cos(phi) * math.cos(theta))
    velocity = (speed * math.cos(alpha) * math.cos(beta), speed * math.sin(beta),
                speed * math.sin(alpha) * math.cos(beta))
    return [*velocity, *rates, *quaternion_from_euler(phi, theta, heading), 0.0, 0.0, altitude]


def trim_6dof(model: FlightModel, altitude, speed, gamma=0.0, bank=0.0, heading=0.0,
              flap=0.0, tolerance=1e-12, check_stall=True) -> Trim:
    """Trim the 6-DOF model in a steady coordinated (possibly turning, climbing) flight."""
    m, c = model.mass, model.aero.c
    twist = (model.twist_stbd, model.twist_port)
    # as in trim_4dof: scales, steps and the first guess are left alone by mutation testing
    moment_scale = (model.ixx / (m * G0 * c), model.iyy / (m * G0 * c),  # pragma: no mutate
                    model.izz / (m * G0 * c))  # pragma: no mutate

    def residual(x):
        alpha, beta, delta_t, thrust, xi, zeta, turn_rate = x
        model.set_controls(0.5 * thrust, 0.5 * thrust, delta_t, xi, zeta, flap, *twist)
        s = state_6dof(speed, altitude, gamma, bank, heading, alpha, beta, turn_rate)
        d, extra = model.derivatives_6dof(s, detail=True)
        return [d[0] / G0, d[1] / G0, d[2] / G0,  # pragma: no mutate
                d[3] * moment_scale[0], d[4] * moment_scale[1],  # pragma: no mutate
                d[5] * moment_scale[2], extra["accel"][1] / G0]  # pragma: no mutate

    # pragma: no mutate start
    longitudinal = trim_4dof(model, altitude, speed, gamma, 0.0, heading, flap,
                             check_stall=False)
    guess = (longitudinal.alpha, 0.0, longitudinal.delta_t, longitudinal.thrust, 0.0, 0.0,
             G0 * math.tan(bank) / speed)
    x, r, iterations = _newton(residual, guess, (1e-6, 1e-6, 1e-6, 1.0, 1e-6, 1e-6, 1e-6),
                               tolerance)
    # pragma: no mutate end
    alpha, beta, delta_t, thrust, xi, zeta, turn_rate = (float(v) for v in x)
    model.set_controls(0.5 * thrust, 0.5 * thrust, delta_t, xi, zeta, flap, *twist)
    solution = Trim(alpha, delta_t, thrust,
                    state_6dof(speed, altitude, gamma, bank, heading, alpha, beta, turn_rate),
                    float(np.max(np.abs(r))), beta, xi, zeta, turn_rate, iterations,
                    [float(v) for v in r])
    if check_stall:
        _refuse(model, solution, speed, altitude)
    return solution


def _initial_guess(model, altitude, speed, gamma, bank):  # pragma: no mutate block
    """Lift = weight / cos(bank) on the wing-body alone, thrust = drag estimate + climb."""
    aero = model.aero
    rho = atmosphere(altitude, model.isa_temperature_deviation)[2]
    qs = 0.5 * rho * speed * speed * aero.s
    cl = model.mass * G0 * math.cos(gamma) / (math.cos(bank) * qs)
    alpha = aero.alpha_0 + cl / aero.a_wb
    drag = qs * (aero.cd0 + aero.k_wb * cl * cl)
    delta_t = aero.eps_0 + aero.eps_alpha * alpha - alpha
    return alpha, delta_t, drag + model.mass * G0 * math.sin(gamma)


def trim(model: FlightModel, dof: int, altitude, speed, gamma=0.0, bank=0.0, heading=0.0,
         flap=0.0, tolerance=1e-12, check_stall=True) -> Trim:
    """Trim the 4-DOF (``dof=4``) or 6-DOF (``dof=6``) model."""
    solver = {4: trim_4dof, 6: trim_6dof}.get(dof)
    if solver is None:
        raise ValueError(f"equations of motion must be 4 or 6 (DOF), not {dof}")
    return solver(model, altitude, speed, gamma, bank, heading, flap, tolerance, check_stall)
