"""The Motorcycle and Truck reference systems run with the FMI 3.0 FMUs of dist/3.0/ in our
runner (FMPy's FMU3Slave) and give bit for bit the results and metrics of the FMI 2.0 runs:
the two ABIs share one core and one physics."""

import numpy as np
import pytest

from conftest import DIST
from cosim import master, runs
from cosim.systems import motorcycle, truck

MODULES = {"motorcycle": motorcycle, "truck": truck}
CASES = [(m, name) for m, module in MODULES.items() for name in module.systems(DIST)]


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
