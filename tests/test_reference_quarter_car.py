"""[Ceiling algorithm] (quarter car, skyhook "ceiling" control) claims, through the FMPy master.

Claim (issue 6): skyhook lowers the RMS body acceleration for all four inputs (step, sine,
random, ISO class B) and the peak for step, sine and class B ([Ceiling algorithm] Table 3; for its
random input the two peaks differ by only 0.3 %, so no peak claim there). The paper's
amplitudes, frequencies and speed are not given: only directions are asserted; the
reference table prints our magnitudes beside the publication's. Passive reference: the damper
held at c_max (quarter_car.md explains the choice and prints c_min / mid as well).
"""

import functools
import math

import fmpy
import pytest

from conftest import DIST
from cosim import runs, ssp
from cosim.systems import quarter_car as qc


@functools.lru_cache(maxsize=None)
def _metrics(input_name, control):
    run = runs.fmpy_runner(DIST)
    return qc.metrics(run(qc.build(input_name, control), record=qc.RECORD))


@pytest.fixture(scope="module", autouse=True)
def _fmus(dist):
    return dist


@pytest.mark.parametrize("input_name", list(qc.INPUTS))
def test_skyhook_lowers_rms_body_acceleration(input_name):
    passive = _metrics(input_name, "passive")["rms_a_body"]
    skyhook = _metrics(input_name, "skyhook")["rms_a_body"]
    paper_passive, paper_skyhook = qc.PAPER_TABLE3[input_name]["rms"]
    assert paper_skyhook < paper_passive  # the paper's direction, as transcribed
    assert skyhook < passive, f"{input_name}: skyhook RMS {skyhook:.4f} >= passive {passive:.4f} m/s2"


@pytest.mark.parametrize("input_name", ["step", "sine", "classB"])
def test_skyhook_lowers_peak_body_acceleration(input_name):
    passive = _metrics(input_name, "passive")["max_a_body"]
    skyhook = _metrics(input_name, "skyhook")["max_a_body"]
    paper_passive, paper_skyhook = qc.PAPER_TABLE3[input_name]["max"]
    assert paper_skyhook < paper_passive
    assert skyhook < passive, f"{input_name}: skyhook peak {skyhook:.4f} >= passive {passive:.4f} m/s2"


def test_plant_spring_gives_a_car_body_mode():
    """The chosen k_s = 61200 N/m (Table 2's 6120 with its lost digit) puts the body mode at
    0.99 Hz and the paper's damper range at 0.11..0.64 of critical; as printed, 0.344 Hz.
    Checked with the plant FMU's own calculated parameter f_n1 and the closed form."""
    params = qc.build("step", "passive").component("plant").parameters
    for k_s, expected in ((qc.K_S, 0.9917), (qc.K_S_PRINTED, 0.3441)):
        r = fmpy.simulate_fmu(
            str(DIST / "QuarterCar.fmu"), stop_time=0.002, step_size=1e-3, start_values=dict(params, k_s=k_s), output=["f_n1"]
        )
        assert abs(r["f_n1"][-1] - expected) < 1e-3, (k_s, r["f_n1"][-1])
    # Closed form of the undamped 2-DOF quarter car (the plant's f_n1 is tested against it).
    def f_body(k_s):
        m, mu, kt = qc.M_BODY, qc.M_WHEEL, qc.K_TYRE
        a = m * mu
        b = -(k_s * (m + mu) + kt * m)
        c = k_s * kt
        lam = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
        return math.sqrt(lam) / (2 * math.pi)

    assert abs(f_body(qc.K_S) - 0.9917) < 1e-3
    assert abs(f_body(qc.K_S_PRINTED) - 0.344) < 0.001
    zeta = [c / (2 * math.sqrt(qc.K_S * qc.M_BODY)) for c in (qc.C_MIN, qc.C_MAX)]
    assert 0.1 < zeta[0] < 0.12 and 0.6 < zeta[1] < 0.7


def test_systems_write_as_ssp(tmp_path):
    """Every variant shipped as dist/<name>.ssp: plain identifiers, parameters that exist."""
    systems = qc.systems(DIST)
    assert set(qc.INTEROP_VARIANTS) <= set(systems)
    for name, system in systems.items():
        assert name == system.name and name.startswith("QuarterCar_")
        ssp.write_ssp(system, DIST, tmp_path / f"{name}.ssp")
        back = ssp.read_ssp(tmp_path / f"{name}.ssp")
        assert [c.name for c in back.components] == [c.name for c in system.components]
        assert back.step_size == 1e-3
