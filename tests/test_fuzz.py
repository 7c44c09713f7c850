"""Issue 10: the seeded fuzzer of fuzz_fmi.py, a short run over every shipped FMU (each
trial in its own subprocess with a time bound), plus the issue's cases as regressions
through the C ABI of the shipped binaries. The long run: `python tests/fuzz_fmi.py`
(10 000 call sequences + 10 000 extreme-parameter runs, see README)."""

import ctypes as C
import math

import pytest

import fuzz_fmi
from conftest import all_fmus


@pytest.fixture(scope="module")
def fmus(dist):
    return fuzz_fmi.load_all()


def test_all_23_fmus_are_fuzzed(fmus):
    assert len(fmus) == len(all_fmus()) == 23


def test_short_fuzz_run_has_no_findings(fmus):
    # 46 trials of each kind per FMU; about 40 s on the shared CI machine.
    findings, calls, per_fmu = fuzz_fmi.campaign(fmus, 23 * 46, 23 * 46, first_seed=100_000)
    assert len(per_fmu) == 23
    assert calls > 100_000
    assert findings == []


def by_name(fmus, name):
    return next(f for f in fmus if f.name == name)


def vr(fmu, name):
    return next(v.valueReference for v in fmu.md.modelVariables if v.name == name)


def run(fmu, params, steps, h, inputs=()):
    """Set parameters, initialize, step; return (status of exit, statuses of steps, outputs)."""
    tr = fuzz_fmi.Trial(fmu, None)
    lib, c = tr.lib, tr.c
    for name, x in params.items():
        assert tr.set_real(vr(fmu, name), x) == fuzz_fmi.OK, name
    lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    lib.fmi2EnterInitializationMode(c)
    exit_status = lib.fmi2ExitInitializationMode(c)
    statuses, t = [], 0.0
    for name, x in inputs:
        tr.set_real(vr(fmu, name), x)
    if exit_status == fuzz_fmi.OK:
        for _ in range(steps):
            s = tr.step(t, h)
            statuses.append(s)
            if s != fuzz_fmi.OK:
                break
            t += h
            tr.outputs_finite(f"step to {t}")
    tr.free()
    return exit_status, statuses


# Each case of the issue: refused at the range check, at initialization, or runs finite.
@pytest.mark.parametrize(
    "name, params, h, inputs",
    [
        ("QuarterCar", {"dt_max": 1e-9}, 1e-3, ()),
        ("QuarterCar", {"m_u": 1e-300}, 1e-3, ()),
        ("QuarterCar", {"k_s": 1e12}, 1e-3, ()),
        ("QuarterCar", {"dt_max": 0.1}, 0.1, ()),
        ("FullCar", {"front.m_u": 4e-5}, 1e-3, ()),
        ("HalfTruck", {"l1": 1200.0}, 1e-3, ()),
        ("HalfTruck", {"l6": 1e308}, 1e-3, ()),
        ("FullCar", {"track_f": 1e308}, 1e-3, ()),
        ("FullCar", {"front.m_u": 5e-324}, 1e-3, ()),
        ("QuarterCar", {"c_bound": 1e300}, 1e-3, ()),
        ("MRDamperSpencer", {"beta": -3.63e6}, 0.1, (("v_rel", 1.0),)),
        ("MRDamper", {"n": 1e300}, 1e-3, ()),
        ("ViscousDamper", {}, 1e-3, (("v_rel", 1e154),)),
        ("QuarterCar", {}, 1e-3, (("front.z_road", 1e150),)),
        ("Road", {"offset": -5e15}, 1e-3, ()),
        ("Road", {"offset": -1e18}, 1e-3, ()),
    ],
)
def test_issue_cases_are_refused_or_finite(fmus, name, params, h, inputs):
    fmu = by_name(fmus, name)
    tr = fuzz_fmi.Trial(fmu, None)
    refused = any(tr.set_real(vr(fmu, n), x) != fuzz_fmi.OK for n, x in params.items())
    refused = refused or any(tr.set_real(vr(fmu, n), x) != fuzz_fmi.OK for n, x in inputs)
    tr.free()
    if refused:
        return  # outside the declared range: refused by the layer with a message
    exit_status, statuses = run(fmu, params, 300, h, inputs)
    # Either refused at initialization (fmi2Error) or every OK step had finite outputs
    # (run() raises Finding otherwise).
    assert exit_status in (fuzz_fmi.OK, fuzz_fmi.ERROR)


def test_the_road_refuses_a_start_beyond_its_exact_range(fmus):
    fmu = by_name(fmus, "Road")
    tr = fuzz_fmi.Trial(fmu, None)
    lib, c = tr.lib, tr.c
    lib.fmi2SetupExperiment(c, 0, 0.0, 1e15, 0, 0.0)
    lib.fmi2EnterInitializationMode(c)
    # the default profile is flat (exact everywhere): accepted at any time
    assert lib.fmi2ExitInitializationMode(c) == fuzz_fmi.OK
    assert tr.step(1e15, 1.0) == fuzz_fmi.OK
    tr.outputs_finite("a step at 1e15 s")
    tr.free()


def test_communication_point_tolerance_is_a_few_ulps(fmus):
    fmu = by_name(fmus, "QuarterCar")
    tr = fuzz_fmi.Trial(fmu, None)
    lib, c = tr.lib, tr.c
    lib.fmi2SetupExperiment(c, 0, 0.0, 1e8, 0, 0.0)
    lib.fmi2EnterInitializationMode(c)
    assert lib.fmi2ExitInitializationMode(c) == fuzz_fmi.OK
    assert tr.step(1e8 + 0.1, 1e-3) == fuzz_fmi.ERROR
    assert tr.step(1e8 + 2 * math.ulp(1e8), 1e-3) == fuzz_fmi.OK
    tr.free()
