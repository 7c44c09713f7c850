"""[Guglielmino 2008] §7.5 (MR seat suspension) claims, through the FMPy master.

Claim (issue 6, [Guglielmino 2008] Table 7.3): on a random floor input of 0.02 m RMS, crisp and
fuzzy variable-structure control (with an MR damper) lower the mean of the upper and
lower body RMS accelerations against the passive viscous seat damper, crisp more than
fuzzy, and the passive MR damper (0 A) is worse than the viscous one. The MR damper's
current-dependent coefficients and the floor PSD are not in the study (seat.md): the
directions are asserted, and the floor RMS, which the study does give.
"""

import functools

import numpy as np
import pytest

from conftest import DIST
from cosim import runs, ssp
from cosim.systems import seat

# Shorter records than reference() (30 s): 20 s, averaged from 2 s.
STOP = 20.0


@functools.lru_cache(maxsize=None)
def _result(variant):
    run = runs.fmpy_runner(DIST)
    return run(seat.build(variant, stop=STOP), record=seat.record_for(variant))


@functools.lru_cache(maxsize=None)
def _mean(variant):
    return seat.metrics(_result(variant))["rms_mean"]


@pytest.fixture(scope="module", autouse=True)
def _fmus(dist):
    return dist


def test_floor_input_has_the_study_rms():
    rms = seat.metrics(_result("viscous"))["rms_floor"]
    assert abs(rms / seat.NOISE_RMS - 1) < 0.1, f"floor RMS {rms:.4f} m, seed 0.02 m"


@pytest.mark.parametrize("variant", ["crispVSC", "fuzzyVSC"])
def test_vsc_lowers_mean_body_rms_against_viscous(variant):
    assert seat.PAPER_TABLE73[variant][2] < seat.PAPER_TABLE73["viscous"][2]
    ours, viscous = _mean(variant), _mean("viscous")
    assert ours < viscous, f"{variant}: mean RMS {ours:.3f} >= viscous {viscous:.3f} m/s2"


def test_crisp_lower_than_fuzzy():
    assert seat.PAPER_TABLE73["crispVSC"][2] < seat.PAPER_TABLE73["fuzzyVSC"][2]
    crisp, fuzzy = _mean("crispVSC"), _mean("fuzzyVSC")
    assert crisp < fuzzy, f"crisp {crisp:.4f} >= fuzzy {fuzzy:.4f} m/s2"


def test_passive_mr_worse_than_viscous():
    assert seat.PAPER_TABLE73["passiveMR"][2] > seat.PAPER_TABLE73["viscous"][2]
    mr, viscous = _mean("passiveMR"), _mean("viscous")
    assert mr > viscous, f"passive MR {mr:.3f} <= viscous {viscous:.3f} m/s2"


def test_vsc_demands_only_dissipative_forces_and_uses_the_current():
    r = _result("fuzzyVSC")
    i = np.asarray(r["damper.current"])
    assert 0.0 <= i.min() and i.max() <= seat.MR["i_max"] + 1e-12
    assert i.max() > 0.2, "the controller never asked for current"
    assert np.all(np.asarray(r["controller.force_demand"]) * np.asarray(r["plant.seat.v_rel"]) <= 1e-9)


def test_deterministic():
    again = runs.fmpy_runner(DIST)(seat.build("fuzzyVSC", stop=5.0), record=seat.record_for("fuzzyVSC"))
    first = _result("fuzzyVSC")
    n = len(again)
    for name in again.dtype.names:
        assert np.array_equal(again[name], first[name][:n]), name


def test_systems_write_as_ssp(tmp_path):
    systems = seat.systems(DIST)
    assert set(seat.INTEROP_VARIANTS) <= set(systems)
    for name, system in systems.items():
        assert name == system.name and name.startswith("Seat_")
        ssp.write_ssp(system, DIST, tmp_path / f"{name}.ssp")
        assert ssp.read_ssp(tmp_path / f"{name}.ssp").step_size == 1e-3
