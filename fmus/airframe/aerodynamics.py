"""Aerodynamic forces and moments by the book's component build-up (Diston Vol. 2, ch. 1, 4).

Components: the wing-body, the horizontal tail and the fin, with the thrust handled by
the equations of motion.

Longitudinal (wings level, about the CG; lift normal to the airspeed, arms along body x):

* wing-body lift   L_WB = q S_W k_M [a_WB (alpha - alpha_0) + C_L,F delta_F]
                         + (q S_W / 2) k_M a_WB k_twist (theta_stbd + theta_port)     (4.46)
* compressibility  k_M = sqrt(1 - (M_ref cos L)^2) / sqrt(1 - (M cos L)^2): the
                   Prandtl-Glauert factor on the Mach number normal to the quarter-chord
                   line (simple sweep theory), relative to the Mach number M_ref at which
                   the data's lift slopes hold (``lift_slope_mach``, the design cruise).
                   It scales the wing-body lift coefficient and the tail and fin lift
                   slopes alike (the tail's own sweep is not in the data); C_M0 and the
                   lateral wing-body derivatives are held.
* downwash         epsilon = epsilon_0 + epsilon_alpha alpha + epsilon_delta delta_F   (4.114)
* tail lift        L_T = q S_T k_M a_T alpha_T,
                   alpha_T = alpha + delta_T - epsilon + q l_T / V + epsilon_alpha alpha_dot l_T / V
                   (tail/elevator angle delta_T, pitch-rate and downwash-lag terms)     (4.47)
* drag             D = q S_W [C_D0 + K_D C_L,WB^2 + C_D,wave + C_D,F delta_F^2]
                       + q S_T K_T C_L,T^2  (trim drag split wing-body / tail, 4.78-4.80)
                   C_D,wave = 20 (M - M_crit)^4 above M_crit, with Korn's equation
                   M_DD = kappa_A / cos L - (t/c) / cos^2 L - C_L / (10 cos^3 L) and
                   M_crit = M_DD - (0.1 / 80)^(1/3) (Lock's fourth-power law)
* pitching moment  M = q S_W c (C_M0 + C_M,F delta_F) + L_WB (x_WB - x_cg)
                       + L_T (x_T - x_cg)       = M_0 + L_WB (h - h_0) c - L_T l_T     (4.115)
                   (as in the book, arms along body x; vertical offsets of lift and drag from
                   the CG are neglected)

Lateral (1.5.4, and for the 6-DOF model the sideslip, yaw and rudder terms):

* rolling moment of the wing  q S b [C_l,xi xi + C_l,p p' + C_l,beta beta + C_l,r r'],
  p' = p b / (2V), r' = r b / (2V), plus the asymmetric elastic twist
* fin: local sideslip beta_F = beta + (r x_F - p z_F) / V (arms from the CG), side force
  Y_F = q S_F k_M a_F (tau_R zeta - beta_F); it gives weathercock stability, yaw damping,
  roll damping and a dihedral contribution through its arms
* fuselage side force C_Y,beta and (destabilising) yawing moment C_n,beta; wing yawing
  moments C_n,p, C_n,r and adverse aileron yaw C_n,xi

Surface loads (structure ports) are the same terms split per surface, so they add up to
the totals: the wing halves carry the wing-body lift and induced drag (the fuselage's
carry-over lift lumped in) shared by the wing's rolling moment over the MAC station;
the zero-lift, wave and flap drag belong to no surface.

Plain floats and ``math`` only: this runs inside the FMU's derivative function.
"""

from __future__ import annotations

import math

KORN_CREEP = (0.1 / 80.0) ** (1.0 / 3.0)  #: M_DD - M_crit at the 20 drag-count definition


class Aerodynamics:
    """The aerodynamic model of one aircraft (an :class:`~.aircraft.AircraftData`).

    :meth:`configure` sets what a communication step holds constant (surface angles,
    elastic twist, CG); :meth:`lift` and :meth:`forces` then evaluate the flow state.
    """

    def __init__(self, data):
        v = data.values
        self.data_values = v
        self.s = v["wing_area"]
        self.b = v["wing_span"]
        self.c = v["wing_mac"]
        self.y_lift = v["wing_mac_y"]
        self.a_wb = v["wing_body_lift_slope"]
        self.alpha_0 = v["zero_lift_alpha"]
        self.x_wb = -v["wing_body_ac"] * self.c          # MAC leading edge at x = 0
        self.x_ea = -v["wing_elastic_axis"] * self.c
        self.cm0 = v["wing_body_cm0"]
        self.cd0 = v["zero_lift_drag"]
        self.k_wb = v["induced_drag_factor"]
        self.k_twist = v["twist_effectiveness"]
        self.cl_flap = v["flap_lift"]
        self.cm_flap = v["flap_moment"]
        self.cd_flap = v["flap_drag"]
        self.eps_flap = v["flap_downwash"]
        sweep = v["wing_sweep"]
        cos_sweep = math.cos(sweep)
        self._cos2_sweep = cos_sweep * cos_sweep
        reference = v["lift_slope_mach"] * cos_sweep
        if not 0.0 <= reference < 1.0:
            raise ValueError(f"lift_slope_mach {v['lift_slope_mach']} must lie in 0 .. 1")
        self._beta_reference = math.sqrt(1.0 - reference * reference)
        self.korn_mach = (v["korn_factor"] / cos_sweep
                          - v["wing_thickness_ratio"] / cos_sweep ** 2 - KORN_CREEP)
        self.korn_cl = 1.0 / (10.0 * cos_sweep ** 3)
        self.s_t = v["htail_area"]
        self.x_t = v["htail_ac_x"]
        self.a_t = v["htail_lift_slope"]
        self.eps_0 = v["downwash_zero"]
        self.eps_alpha = v["downwash_slope"]
        self.k_t = v["htail_induced_drag_factor"]
        self.s_f = v["fin_area"]
        self.x_f = v["fin_ac_x"]
        self.z_f = v["fin_ac_z"]
        self.a_f = v["fin_lift_slope"]
        self.tau_r = v["rudder_effectiveness"]
        self.cl_xi = v["aileron_roll"]
        self.cn_xi = v["aileron_yaw"]
        self.cl_p = v["roll_damping"]
        self.cl_beta = v["dihedral_effect"]
        self.cl_r = v["roll_due_to_yaw"]
        self.cn_p = v["yaw_due_to_roll"]
        self.cn_r = v["body_yaw_damping"]
        self.cy_beta = v["body_side_force"]
        self.cn_beta = v["body_weathercock"]
        # products of constants the force evaluation uses (it runs inside the RK4 stages)
        self._twist_lift = 0.5 * self.a_wb * self.k_twist           # per unit q S and twist
        self._tail_drag = self.k_t / self.s_t                       # D_T = this L_T^2 / q
        self._tail_slope = self.s_t * self.a_t
        self._fin_force = self.s_f * self.a_f
        self._half_span = 0.5 * self.b
        self._arm_ea = self.x_wb - self.x_ea
        # a neutral configuration until the first configure() (the flight model configures
        # before any evaluation, so these values are never used: no mutations)
        self.configure(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, self.x_wb, 0.0, 0.0)  # pragma: no mutate

    # ------------------------------------------------------------------ configuration
    def configure(self, delta_t, xi, zeta, flap, twist_stbd, twist_port, x_cg, y_cg, z_cg):
        """Set the surface angles (absolute, rad), the elastic tip twists and the CG.

        They are held over a communication step, so every term that depends on them alone
        is formed here once rather than in each force evaluation.
        """
        self.delta_t, self.xi, self.zeta, self.flap = delta_t, xi, zeta, flap
        self.twist_stbd, self.twist_port = twist_stbd, twist_port
        self.x_cg, self.y_cg, self.z_cg = x_cg, y_cg, z_cg
        twist_lift = self._twist_lift * (twist_stbd + twist_port)
        self._lift_offset = -self.a_wb * self.alpha_0 + self.cl_flap * flap + twist_lift
        self._tail_offset = delta_t - self.eps_0 - self.eps_flap * flap
        self._tail_alpha = 1.0 - self.eps_alpha
        self._tail_arm = x_cg - self.x_t                            # l_T, positive
        self._wing_arm = self.x_wb - x_cg
        self._drag_offset = self.cd0 + self.cd_flap * flap * flap
        self._moment_offset = self.c * (self.cm0 + self.cm_flap * flap)
        self._roll_offset = self.cl_xi * xi                         # per q S b
        self._twist_roll = self.y_lift * self._twist_lift * (twist_stbd - twist_port)  # per q S
        self._yaw_offset = self.cn_xi * xi
        self._rudder = self.tau_r * zeta
        self._fin_x = self.x_f - x_cg
        self._fin_z = self.z_f - z_cg

    # ------------------------------------------------------------------ building blocks
    def compressibility(self, mach: float) -> float:
        """Prandtl-Glauert factor k_M of the lift slopes at ``mach`` (1 at lift_slope_mach).

        Subsonic only: the Mach number normal to the sweep stays below 1 for M < 1 /cos L.
        """
        return self._beta_reference / math.sqrt(1.0 - mach * mach * self._cos2_sweep)

    def lift_slope(self, mach: float) -> float:
        """Wing-body lift-curve slope a_WB k_M at ``mach`` (1/rad)."""
        return self.a_wb * self.compressibility(mach)

    def critical_mach(self, cl: float) -> float:
        """Korn's critical Mach number at wing-body lift coefficient ``cl``."""
        return self.korn_mach - self.korn_cl * cl

    def wave_drag(self, mach: float, cl: float) -> float:
        """Wave-drag coefficient 20 (M - M_crit)^4 above the critical Mach number."""
        excess = mach - (self.korn_mach - self.korn_cl * cl)
        return 20.0 * excess ** 4 if excess > 0.0 else 0.0

    def lift(self, alpha, speed, qbar, q, mach):
        """(L_WB, L_T without the alpha-dot term, dL_T/d(alpha_dot)) in N and N.s.

        The equations of motion need the lift before alpha-dot is known (alpha-dot depends
        on the lift); the tail lift is linear in alpha-dot, so they solve for it exactly.
        """
        k = self._beta_reference / math.sqrt(1.0 - mach * mach * self._cos2_sweep)
        arm_rate = self._tail_arm / speed
        tail = k * qbar * self._tail_slope
        return (k * qbar * self.s * (self.a_wb * alpha + self._lift_offset),
                tail * (self._tail_alpha * alpha + self._tail_offset + q * arm_rate),
                tail * self.eps_alpha * arm_rate)

    # ------------------------------------------------------------------ all forces
    def forces(self, alpha, beta, speed, qbar, mach, p, q, r, alpha_dot, lift_parts=None,
               surface_loads=True):
        """Aerodynamic forces and moments about the CG and their split per surface.

        Returns ``(L, D, Y, l, m, n, loads)``: lift and drag (wind axes, N), side force
        (body y, N), rolling, pitching and yawing moments about the CG (body axes, N.m),
        and ``loads = (L_stbd, L_port, D_stbd, D_port, L_T, D_T, Y_F, M_stbd, M_port)``:
        lift and induced drag of each wing half, of the tail, the fin side force, and each
        wing half's pitching moment about its elastic axis. The controls and CG are those
        of :meth:`configure`. ``lift_parts`` is what :meth:`lift` returned for the same
        arguments, when the caller has it already; with ``surface_loads=False`` the split
        is skipped (``loads`` is None), as the integrator's stages do not need it.
        """
        if lift_parts is None:
            lift_parts = self.lift(alpha, speed, qbar, q, mach)
        lift_wb, lift_t0, lift_t_rate = lift_parts
        lift_t = lift_t0 + lift_t_rate * alpha_dot
        qs = qbar * self.s
        cl_wb = lift_wb / qs
        induced_wb = self.k_wb * lift_wb * cl_wb
        drag_t = self._tail_drag * lift_t * lift_t / qbar
        drag = qs * (self._drag_offset + self.wave_drag(mach, cl_wb)) + induced_wb + drag_t
        moment_0 = qs * self._moment_offset
        pitching = moment_0 + lift_wb * self._wing_arm - lift_t * self._tail_arm

        # lateral: wing-body terms, then the fin as a component
        half_span_rate = self._half_span / speed
        p_hat = p * half_span_rate
        r_hat = r * half_span_rate
        qsb = qs * self.b
        roll_wing = (qsb * (self._roll_offset + self.cl_p * p_hat + self.cl_beta * beta
                            + self.cl_r * r_hat) - qs * self._twist_roll)
        fin_x, fin_z = self._fin_x, self._fin_z
        k = self._beta_reference / math.sqrt(1.0 - mach * mach * self._cos2_sweep)
        side_fin = k * qbar * self._fin_force * (self._rudder - beta - (r * fin_x - p * fin_z) / speed)
        side = qs * self.cy_beta * beta + side_fin
        lift = lift_wb + lift_t
        # a lateral CG offset: lift and drag act on the centreline, y_cg from the CG
        rolling = roll_wing - fin_z * side_fin + self.y_cg * lift
        yawing = (qsb * (self.cn_beta * beta + self.cn_p * p_hat + self.cn_r * r_hat
                         + self._yaw_offset) + fin_x * side_fin - self.y_cg * drag)
        if not surface_loads:
            return lift, drag, side, rolling, pitching, yawing, None

        # per-surface split: the wing's rolling moment shares the lift over the halves
        # (twist asymmetry already is in roll_wing), arm y_lift either side
        lift_shift = -0.5 * roll_wing / self.y_lift
        lift_stbd = 0.5 * lift_wb + lift_shift
        lift_port = 0.5 * lift_wb - lift_shift
        half_moment = 0.5 * moment_0
        arm_ea = self._arm_ea
        loads = (lift_stbd, lift_port, 0.5 * induced_wb, 0.5 * induced_wb, lift_t, drag_t,
                 side_fin, half_moment + lift_stbd * arm_ea, half_moment + lift_port * arm_ea)
        return lift, drag, side, rolling, pitching, yawing, loads
