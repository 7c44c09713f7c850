"""The Motorcycle and Truck reference systems run with the FMI 3.0 FMUs of dist/3.0/ in our
runner (FMPy's FMU3Slave) and give bit for bit the results and metrics of the FMI 2.0 runs:
the two ABIs share one core and one physics.

CI runs the variants that between them use every FMU, road profile and controller feature of
the two reference sets (passive and balance motorcycle with chatter removal and with zero
delay; truck passive over a bump, hybrid balance with sensor noise on gravel, with the MR
damper's lag, over a sine and a pothole with other gains, with the ideal damper); the other
variants differ from these only in parameter values. FMU_ALL_SYSTEMS=1 runs all 42 (the
session that added FMI 3.0 did: all bit-identical).
"""

import os

import numpy as np
import pytest

from conftest import DIST
from cosim import master, runs
from cosim.systems import motorcycle, truck

MODULES = {"motorcycle": motorcycle, "truck": truck}
COVERING = {
    "Motorcycle_passive",
    "Motorcycle_balance_delay0",
    "Motorcycle_balance_delay20_chatter",
    "Truck_passive_bump10",
    "Truck_hb100_noise_gravel15",
    "Truck_hb100_tau10_gravel15",
    "Truck_hb100_sine15",
    "Truck_hb100_b2x20_b3x20_pothole10",
    "Truck_hb100_ideal_tau5_smooth15",
}
ALL_CASES = [(m, name) for m, module in MODULES.items() for name in module.systems(DIST)]
CASES = ALL_CASES if os.environ.get("FMU_ALL_SYSTEMS") == "1" else [c for c in ALL_CASES if c[1] in COVERING]


def test_the_covering_variants_use_every_fmu_and_road_profile_of_the_full_sets():
    """The subset is not allowed to lose an FMU or a road profile when the sets change."""

    def used(cases):
        fmus, profiles = set(), set()
        for module_name, name in cases:
            system = MODULES[module_name].systems(DIST)[name]
            fmus |= {c.fmu for c in system.components}
            profiles |= {c.parameters.get("profile") for c in system.components if c.fmu == "Road.fmu"}
        return fmus, profiles

    assert COVERING <= {name for _, name in ALL_CASES}
    covering = [c for c in ALL_CASES if c[1] in COVERING]
    assert used(covering) == used(ALL_CASES)


@pytest.fixture(scope="module")
def fmus():
    fmi3 = runs.fmus(DIST / "3.0")
    if len(fmi3) != len(runs.fmus(DIST)):
        pytest.fail("dist/3.0/ incomplete: run `cargo run --release -p packaging` first")
    return {2: runs.fmus(DIST), 3: fmi3}


@pytest.mark.parametrize("case", CASES, ids=[name for _, name in CASES])
def test_fmi3_run_is_bit_identical_to_fmi2(fmus, case):
    module_name, name = case
    module = MODULES[module_name]
    system = module.systems(DIST)[name]
    record = module.record(system)
    r2 = master.simulate(system, fmus[2], record=record)
    r3 = master.simulate(system, fmus[3], record=record)
    assert r2.dtype.names == r3.dtype.names
    for signal in r2.dtype.names:
        assert np.array_equal(r2[signal].view(np.uint64), r3[signal].view(np.uint64)), signal
    m2, m3 = module.metrics(r2), module.metrics(r3)
    assert m2.keys() == m3.keys()
    for key in m2:
        assert repr(m2[key]) == repr(m3[key]), key
