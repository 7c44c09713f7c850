"""The damper FMUs as FMPy sees them: validation, simulation with the port contract's
inputs, dissipativity, fail-safe mode, bad parameters refused at initialization."""

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import fmu_path

DAMPERS = ["ViscousDamper", "IdealVariableDamper", "FrictionDamper", "MRDamper", "MRDamperSpencer"]


def stroke_input(stop=2.0, dt=1e-3, seed=0):
    """22 mm / 1 Hz stroke plus a random demand, as FMPy input (linearly interpolated)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, stop + dt, dt)
    w = 2 * np.pi
    sig = np.zeros(len(t), dtype=[("time", float), ("v_rel", float), ("deflection", float),
                                  ("force_demand", float)])
    sig["time"] = t
    sig["deflection"] = 0.022 * np.sin(w * t)
    sig["v_rel"] = 0.022 * w * np.cos(w * t)
    sig["force_demand"] = np.repeat(rng.uniform(-6000, 6000, len(t) // 20 + 1), 20)[: len(t)]
    return sig


def simulate(name, start_values=None, stop=2.0, outputs=None):
    return fmpy.simulate_fmu(fmu_path(name), stop_time=stop, output_interval=1e-3,
                             input=stroke_input(stop), start_values=start_values or {},
                             output=outputs)


@pytest.mark.parametrize("name", DAMPERS)
def test_validates_without_problems(name):
    assert validate_fmu(fmu_path(name)) == []


@pytest.mark.parametrize("name", DAMPERS)
def test_port_contract(name):
    md = fmpy.read_model_description(fmu_path(name))
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert inputs == {"v_rel", "deflection", "force_demand"}
    assert {"force", "power", "energy"} <= outputs


@pytest.mark.parametrize("name, per_ampere", [
    ("MRDamper", {"alpha_i": "N/(m.A)", "c_i": "N.s/(m.A)"}),
    ("MRDamperSpencer", {"alpha_i": "N/(m.A)", "c0_i": "N.s/(m.A)", "c1_i": "N.s/(m.A)"}),
])
def test_per_ampere_coefficients_carry_declared_units(name, per_ampere):
    """The MR coefficients per ampere of coil current have units (N/(m.A), N.s/(m.A)), declared
    in UnitDefinitions with their SI base-unit exponents."""
    md = fmpy.read_model_description(fmu_path(name))
    units = {u.name: u.baseUnit for u in md.unitDefinitions}
    for var, unit in per_ampere.items():
        assert next(v for v in md.modelVariables if v.name == var).unit == unit
    a = units["N/(m.A)"]
    assert (a.kg, a.m, a.s, a.A) == (1, 0, -2, -1)
    b = units["N.s/(m.A)"]
    assert (b.kg, b.m, b.s, b.A) == (1, 0, -1, -1)


@pytest.mark.parametrize("name", DAMPERS)
def test_simulates_a_stroke(name):
    res = simulate(name, outputs=["force", "power", "energy"])
    assert len(res) >= 2000
    for col in ("force", "power", "energy"):
        assert np.all(np.isfinite(res[col]))
    assert np.all(np.diff(res["energy"]) >= -1e-9) or name.startswith("MR")
    assert res["energy"][-1] > 0.0
    assert np.max(np.abs(res["force"])) > 100.0


@pytest.mark.parametrize("name", ["ViscousDamper", "IdealVariableDamper", "FrictionDamper"])
def test_semi_active_devices_dissipate_at_every_instant(name):
    res = simulate(name, outputs=["power", "energy"])
    assert np.all(res["power"] >= 0.0)
    assert np.all(np.diff(res["energy"]) >= 0.0)


@pytest.mark.parametrize("name", ["MRDamper", "MRDamperSpencer"])
def test_mr_absorbs_energy_per_cycle_and_fail_safe_holds_zero_current(name):
    res = simulate(name, outputs=["energy", "current", "unrealized_count"])
    per_cycle = np.diff(res["energy"][::1000])
    assert np.all(per_cycle > 0.0), per_cycle
    assert np.max(res["current"]) > 0.0
    passive = simulate(name, start_values={"fail_safe": True}, outputs=["current", "energy"])
    assert np.all(passive["current"] == 0.0)
    assert 0.0 < passive["energy"][-1] < res["energy"][-1] * 2


@pytest.mark.parametrize("name,values", [
    ("IdealVariableDamper", {"c_min": 5000.0, "c_max": 1000.0}),
    ("IdealVariableDamper", {"tau": -0.01}),
    ("FrictionDamper", {"mu": 0.0}),
    ("MRDamper", {"delay": -0.02}),
    ("MRDamperSpencer", {"gamma": 1.0}),
])
def test_bad_parameters_fail_initialization(name, values):
    with pytest.raises(Exception):
        simulate(name, start_values=values, stop=0.01)
