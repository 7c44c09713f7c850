"""Results do not hinge on the last bit of the clock.

OMSimulator accumulates its clock (t += h) and ends with the tiny step left before
stopTime; our runner by default computes t = k*h. With `clock="accumulate"` our runner
does what OMSimulator does (cosim.master.CLOCKS), and every metric of every reference
variant must agree with the exact-multiple clock to 1e-6 relative. What makes that hold
where it did not (Truck hybrid balance over a bump: 1 % in drive-axle body acceleration
RMS) is the controllers' sensor deadband (fmu_controller SENSOR_DEADBAND): a switching
decision no longer turns on a v_rel of 0.0 versus 5.6e-15 m/s.
"""

import importlib

import pytest

from conftest import DIST
from cosim import master, runs
from cosim.systems import MODULES

RTOL = 1e-6


def _variants(module):
    mod = importlib.import_module(f"cosim.systems.{module}")
    return [(module, name) for name in mod.systems(DIST)]


# Measured (exact vs accumulating clock, full stop time): the one variant where a switching
# decision still flips on the clock's last bit, not through a sensor at zero (which the
# deadband covers) but inside the Balance law with the friction damper at 0 ms delay.
FLIPS = {"Motorcycle_balance_delay0": "f_tyre_rms_rear differs by 1.3e-3 relative (aw 1.2e-3)"}

VARIANTS = [
    pytest.param(m, n, id=n, marks=[pytest.mark.xfail(strict=True, reason=FLIPS[n])] if n in FLIPS else [])
    for m in MODULES
    for _, n in _variants(m)
]


@pytest.mark.parametrize("module, name", VARIANTS)
def test_accumulating_clock_gives_the_same_metrics(module, name):
    mod = importlib.import_module(f"cosim.systems.{module}")
    system = mod.systems(DIST)[name]
    fmus = runs.fmus(DIST)
    record = mod.record(system)
    exact = master.simulate(system, fmus, record=record, clock="exact")
    accumulated = master.simulate(system, fmus, record=record, clock="accumulate")
    assert len(exact) == len(accumulated)
    # The clocks differ (else the test shows nothing): in the last bits of t.
    assert (exact["time"] != accumulated["time"]).any()
    m_exact, m_acc = mod.metrics(exact), mod.metrics(accumulated)
    assert m_exact.keys() == m_acc.keys()
    worst = max(
        (abs(m_exact[k] - m_acc[k]) / max(abs(m_exact[k]), abs(m_acc[k]), 1e-300), k) for k in m_exact
    )
    print(f"{name}: worst relative metric difference {worst[0]:.1e} ({worst[1]})")
    for k in m_exact:
        assert m_acc[k] == pytest.approx(m_exact[k], rel=RTOL, abs=1e-12), k


def test_a_refused_step_stops_the_run_with_fmpys_exception(tmp_path):
    """The runner calls fmi2DoStep straight (master._Stepper, not FMPy's method); a step the
    FMU refuses (a communication point that is not the instance's time) still raises FMPy's
    FMICallException naming the function, as FMPy's own call does."""
    from fmpy.fmi1 import FMICallException

    system = next(iter(importlib.import_module("cosim.systems.quarter_car").systems(DIST).values()))
    component = system.components[0]
    slave = master._Slave(component, runs.fmus(DIST)[component.fmu], tmp_path)
    slave.instantiate(0.0, 1.0)
    try:
        stepper = master._Stepper(slave)
        stepper.step(0.0, 1e-3)
        with pytest.raises(FMICallException, match="fmi2DoStep failed with status 3"):
            stepper.step(0.5, 1e-3)
    finally:
        slave.free()
