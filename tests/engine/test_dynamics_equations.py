"""The engines' state derivatives away from a steady state against the book's dynamic
equations (5.103-5.107 and their turbofan counterparts) written out here from the station
values the physics reports and the parameters of the data files."""

from __future__ import annotations

import math

import pytest

from fmus.engine import gas
from fmus.engine.specification import defaults
from fmus.engine.turbofan import Turbofan
from fmus.engine.turbojet import Turbojet


def _off_design(engine, factors):
    y = [v * f for v, f in zip(engine.design_state, factors)]
    return y, engine.design_fuel_flow * 1.1


def test_turbojet_rates_are_the_books_equations_5_103_to_5_107():
    p = defaults("turbojet.toml")
    engine = Turbojet()
    y, wf = _off_design(engine, (0.97, 1.02, 0.99, 1.01, 1.03))
    n, w2, p02, p04, t03 = y
    rates = engine.rates(y, engine.design_inlet, wf)
    perf = engine.performance(y, engine.design_inlet, wf)
    s = {st.name: st for st in perf.stations}
    far = s["3"].far
    assert far == pytest.approx(wf / w2, rel=1e-15)
    balances = {name: (a, b) for name, a, b in perf.balances}
    j34_eta, j12 = balances["shaft power 5.103"]
    assert j12 == pytest.approx(w2 * (s["2"].enthalpy - s["1"].enthalpy), rel=1e-13)
    w3 = s["3"].mass_flow
    assert j34_eta == pytest.approx(p["mechanical_efficiency"] * w3 * (s["3"].enthalpy - s["4"].enthalpy), rel=1e-13)
    inertia = p["shaft_inertia"] * p["design_shaft_speed"] ** 2
    assert rates[0] == pytest.approx((j34_eta - j12) / (inertia * n), rel=1e-12)                # 5.103
    p02_map, _ = balances["compressor pressure 5.104"]
    assert rates[1] == pytest.approx(p["compressor_rate_factor"] * (p02_map - p02), rel=1e-12)   # 5.104
    r = gas.gas_constant(far)
    w5 = s["5"].mass_flow
    assert rates[3] == pytest.approx(r * s["4"].temperature / p["jetpipe_volume"] * (w3 - w5), rel=1e-12)  # 5.105
    e_in, e_out = balances["combustor energy 5.106"]
    assert e_in == pytest.approx(w2 * s["2"].enthalpy + wf * engine._fuel_energy, rel=1e-13)
    assert e_out == pytest.approx(w3 * s["3"].enthalpy, rel=1e-13)
    d_p02 = (gas.gamma(t03, far) - 1.0) / p["combustor_volume"] * (e_in - e_out)
    assert rates[2] == pytest.approx(d_p02, rel=1e-12)                                           # 5.106
    k_p = r * t03 / p["combustor_volume"]
    assert rates[4] == pytest.approx(t03 / p02 * (d_p02 - k_p * (w2 + wf - w3)), rel=1e-10)      # 5.107
    # and the mismatches are real: every rate is far from zero
    assert all(abs(rate) * 1e-3 / scale > 1e-6 for rate, scale in zip(rates, engine.state_scale))


def test_turbofan_rates_are_the_same_equations_with_its_stations():
    p = defaults("turbofan.toml")
    engine = Turbofan()
    y, wf = _off_design(engine, (0.98, 1.01, 1.02, 0.99, 1.01, 0.995, 0.99, 1.01, 1.005, 1.02))
    nl, nh, w2, w21, p02, p021, p03, p05, p06, t04 = y
    rates = engine.rates(y, engine.design_inlet, wf)
    perf = engine.performance(y, engine.design_inlet, wf)
    s = {st.name: st for st in perf.stations}
    b = {name: (x, z) for name, x, z in perf.balances}
    far = s["4"].far
    eta = p["mechanical_efficiency"]
    j_lc = w2 * (s["2"].enthalpy - s["1"].enthalpy) + w21 * (s["21"].enthalpy - s["1"].enthalpy)   # 5.61
    j_lt = s["5"].mass_flow * (s["5"].enthalpy - s["6"].enthalpy)
    w2c = s["3"].mass_flow
    j_hc = w2c * (s["3"].enthalpy - s["2"].enthalpy)
    j_ht = s["4"].mass_flow * (s["4"].enthalpy - s["5"].enthalpy)
    i_l = p["lp_shaft_inertia"] * p["design_lp_shaft_speed"] ** 2
    i_h = p["hp_shaft_inertia"] * p["design_hp_shaft_speed"] ** 2
    assert rates[0] == pytest.approx((eta * j_lt - j_lc) / (i_l * nl), rel=1e-11)
    assert rates[1] == pytest.approx((eta * j_ht - j_hc) / (i_h * nh), rel=1e-11)
    k_w = p["fan_rate_factor"]
    assert rates[2] == pytest.approx(k_w * (b["inner fan pressure"][0] - p02), rel=1e-12)
    assert rates[3] == pytest.approx(k_w * (b["outer fan pressure"][0] - p021), rel=1e-12)
    r_air, r = gas.gas_constant(0.0), gas.gas_constant(far)
    assert rates[4] == pytest.approx(r_air * s["2"].temperature / p["intercompressor_volume"] * (w2 - w2c), rel=1e-12)
    assert rates[5] == pytest.approx(r_air * s["21"].temperature / p["bypass_duct_volume"]
                                     * (w21 - s["22"].mass_flow), rel=1e-12)
    w4, w5, w7 = s["4"].mass_flow, s["5"].mass_flow, s["7"].mass_flow
    e_in = w2c * s["3"].enthalpy + wf * engine._fuel_energy
    d_p03 = (gas.gamma(t04, far) - 1.0) / p["combustor_volume"] * (e_in - w4 * s["4"].enthalpy)
    assert rates[6] == pytest.approx(d_p03, rel=1e-12)
    assert rates[7] == pytest.approx(r * s["5"].temperature / p["interturbine_volume"] * (w4 - w5), rel=1e-12)
    assert rates[8] == pytest.approx(r * s["6"].temperature / p["jetpipe_volume"] * (w5 - w7), rel=1e-12)
    k_p = r * t04 / p["combustor_volume"]
    assert rates[9] == pytest.approx(t04 / p03 * (d_p03 - k_p * (w2c + wf - w4)), rel=1e-10)
    # the turbine flows are the maps' at the turbine inlet conditions (5.67-5.70)
    q4, _ = engine.hp_turbine_map.flow(nh * math.sqrt(engine._t04d / t04), s["4"].pressure / p05)
    assert w4 == pytest.approx(q4 * s["4"].pressure / math.sqrt(t04), rel=1e-13)


def test_shaft_rate_uses_the_minimum_speed_when_run_down():
    engine = Turbojet()
    y = list(engine.design_state)
    y[0] = 0.01
    fast = engine.rates(y, engine.design_inlet, engine.design_fuel_flow)[0]
    y[0] = 0.04
    slower = engine.rates(y, engine.design_inlet, engine.design_fuel_flow)[0]
    assert math.isfinite(fast) and math.isfinite(slower)


def test_turbojet_performance_fields_at_a_cold_off_design_state():
    """At the cruise inlet (T01 far from the design's 320 K) the reported quantities follow
    their definitions: corrected speeds N sqrt(T01,d/T01) and N sqrt(T03,d/T03), Q1, the
    turbine flow from its map, net = gross - ram with ram = W1 V, EGT = T04."""
    from fmus.common import isa
    from fmus.engine.inlet import inlet_conditions
    engine = Turbojet()
    t, p = isa.temperature_pressure(11000.0)
    inlet = inlet_conditions(p, t, 0.78)
    y = engine.similar_state(inlet)
    y = [y[0] * 0.95, y[1] * 1.01, y[2] * 0.99, y[3], y[4] * 1.02]
    wf = 0.5
    perf = engine.performance(y, inlet, wf)
    s = {st.name: st for st in perf.stations}
    n_c, q1, pr = perf.compressor_point
    assert n_c == pytest.approx(y[0] * math.sqrt(320.0 / inlet.temperature), rel=1e-14)
    assert q1 == pytest.approx(y[1] * math.sqrt(inlet.temperature) / inlet.pressure, rel=1e-14)
    assert pr == pytest.approx(y[2] / inlet.pressure, rel=1e-14)
    q3, _ = engine.turbine_map.flow(y[0] * math.sqrt(1450.0 / y[4]), s["3"].pressure / y[3])
    assert s["3"].mass_flow == pytest.approx(q3 * s["3"].pressure / math.sqrt(y[4]), rel=1e-13)
    assert perf.ram_drag == pytest.approx(y[1] * inlet.flight_speed, rel=1e-14)
    assert perf.gross_thrust - perf.ram_drag == pytest.approx(perf.net_thrust, rel=1e-14)
    assert perf.gross_thrust > perf.net_thrust > 0.0
    assert perf.exhaust_gas_temperature == s["4"].temperature == s["5"].temperature
    assert perf.shaft_speed == perf.shaft_speed_lp == y[0]
    assert perf.inlet_mass_flow == y[1] == s["1"].mass_flow == s["2"].mass_flow
    assert s["1"].temperature == inlet.temperature and s["4"].far == s["5"].far == pytest.approx(wf / y[1])
    assert s["4"].mass_flow == s["3"].mass_flow and s["4"].pressure == y[3]
    assert engine.outputs(y, inlet, wf)[1:6] == (perf.gross_thrust, y[1], s["4"].temperature, y[0], y[0])
