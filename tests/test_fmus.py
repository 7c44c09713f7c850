"""Every packaged FMU, as an FMI importer sees it: FMPy validates and simulates it."""

import os
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import all_fmus

FMUS = all_fmus()


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_fmpy_validates_without_problems(fmu):
    assert validate_fmu(str(fmu)) == []


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_archive_layout(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        xml = z.read("modelDescription.xml")
    assert names[0] == "modelDescription.xml"
    assert f"binaries/linux64/{fmu.stem}.so" in names
    # scripts/test.sh builds win64 too (FMU_CROSS_TESTS=1); the release adds darwin64.
    if os.environ.get("FMU_CROSS_TESTS") == "1":
        assert f"binaries/win64/{fmu.stem}.dll" in names
    binaries = sorted(n for n in names if n.startswith("binaries/"))
    expected = {"linux64": ".so", "win64": ".dll", "darwin64": ".dylib"}
    for n in binaries:
        _, folder, file = n.split("/")
        assert file == fmu.stem + expected[folder], n
    assert "documentation/index.html" in names
    assert all("\\" not in n and not n.startswith("./") for n in names)
    assert not xml.startswith(b"\xef\xbb\xbf"), "no UTF-8 BOM"


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_fmpy_simulates_with_default_parameters(fmu):
    md = fmpy.read_model_description(str(fmu))
    assert md.coSimulation is not None and md.modelExchange is None
    result = fmpy.simulate_fmu(str(fmu), stop_time=0.2, output_interval=1e-3)
    assert len(result) >= 200
    for name in result.dtype.names:
        if name != "time" and result[name].dtype.kind == "f":
            assert np.all(np.isfinite(result[name])), name


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_outputs_and_dependencies_are_consistent(fmu):
    md = fmpy.read_model_description(str(fmu))
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable for u in md.outputs] == outputs
    for unknown in md.outputs:
        for dep in unknown.dependencies:
            assert dep.causality == "input", f"{unknown.variable.name} depends on {dep.name}"


def test_the_runner_records_integer_and_boolean_outputs(dist):
    """A controller's switch counter and on/off state come out of the runner as recorded."""
    from cosim import master, ssp

    system = ssp.System(
        "CounterCheck",
        [ssp.Component("road", "Road.fmu", {"profile": "sine", "sine.amplitude": 0.01}),
         ssp.Component("car", "QuarterCar.fmu"),
         ssp.Component("ctrl", "SkyhookOnOff.fmu"),
         ssp.Component("damper", "IdealVariableDamper.fmu")],
        [ssp.Connection("road.z_road", "car.front.z_road"), ssp.Connection("road.dz_road", "car.front.dz_road")]
        + [ssp.Connection(f"car.front.{s}", f"ctrl.{s}") for s in
           ("deflection", "v_rel", "v_body", "a_body", "v_wheel", "a_wheel", "f_spring", "f_tyre_dyn")]
        + [ssp.Connection("car.front.v_rel", "damper.v_rel"), ssp.Connection("car.front.deflection", "damper.deflection"),
           ssp.Connection("ctrl.force_demand", "damper.force_demand"), ssp.Connection("damper.force", "car.front.f_damper")],
        stop_time=2.0,
    )
    fmus = {p.name: p for p in dist.glob("*.fmu")}
    r = master.simulate(system, fmus, record=["ctrl.switch_count", "ctrl.damper_on"])
    count = r["ctrl.switch_count"]
    assert count[-1] > 0 and np.all(np.diff(count) >= 0) and np.all(count == np.round(count))
    assert set(np.unique(r["ctrl.damper_on"])) <= {0.0, 1.0}
    # Each increment of the counter is a change of the on/off state.
    changes = np.count_nonzero(np.diff(r["ctrl.damper_on"]))
    assert abs(changes - (count[-1] - count[0])) <= 1
