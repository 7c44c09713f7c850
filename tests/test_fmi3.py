"""The FMI 3.0 archives (dist/3.0/) as FMI 3.0 importers see them: FMPy validates and
simulates each, they declare the same variables as their FMI 2.0 twins (one table), and
FMPy's FMI 3.0 simulation gives bit for bit the results of its FMI 2.0 one."""

import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import DIST, all_fmus, all_fmus3

FMUS3 = all_fmus3()
IDS = [f.stem for f in FMUS3]


def test_every_fmu_ships_for_both_standards(dist):
    assert [f.name for f in FMUS3] == [f.name for f in all_fmus()]
    assert len(FMUS3) == 23


@pytest.mark.parametrize("fmu", FMUS3, ids=IDS)
def test_fmpy_validates_without_problems(fmu):
    assert validate_fmu(str(fmu)) == []


@pytest.mark.parametrize("fmu", FMUS3, ids=IDS)
def test_archive_layout(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        xml = z.read("modelDescription.xml")
    assert names[0] == "modelDescription.xml"
    assert f"binaries/x86_64-linux/{fmu.stem}.so" in names
    assert "documentation/index.html" in names
    assert b'fmiVersion="3.0"' in xml and not xml.startswith(b"\xef\xbb\xbf")


@pytest.mark.parametrize("fmu", FMUS3, ids=IDS)
def test_same_table_as_the_fmi2_description(fmu):
    md3 = fmpy.read_model_description(str(fmu))
    md2 = fmpy.read_model_description(str(DIST / fmu.name))
    assert md3.fmiVersion == "3.0"
    assert md3.coSimulation is not None and md3.modelExchange is None and md3.scheduledExecution is None
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canSerializeFMUstate
    assert md3.coSimulation.canHandleVariableCommunicationStepSize
    fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    rows = [v for v in md3.modelVariables if v.causality != "independent"]
    assert [(v.name, v.valueReference, v.causality, v.variability, v.unit, v.start) for v in rows] == [
        (v.name, v.valueReference, v.causality, v.variability, v.unit, v.start) for v in md2.modelVariables
    ]
    for v3, v2 in zip(rows, md2.modelVariables):
        # Selectors are Integers in FMI 2.0 (libcosim drops Enumerations), Enumerations of
        # the same values in FMI 3.0.
        if v3.type == "Enumeration":
            assert v2.type == "Integer" and (v2.min, v2.max) == ("1", str(len(v3.declaredType.items))), v3.name
            assert [int(i.value) for i in v3.declaredType.items] == list(range(1, len(v3.declaredType.items) + 1))
        else:
            assert v3.type == fmi3_type[v2.type], v3.name
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert (time.name, time.type, time.unit) == ("time", "Float64", "s")
    deps3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md3.outputs}
    deps2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md2.outputs}
    assert deps3 == deps2
    init3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md3.initialUnknowns}
    init2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in md2.initialUnknowns}
    assert init3 == init2


@pytest.mark.parametrize("fmu", FMUS3, ids=IDS)
def test_fmpy_simulates_as_with_fmi2(fmu):
    r3 = fmpy.simulate_fmu(str(fmu), stop_time=0.2, output_interval=1e-3)
    r2 = fmpy.simulate_fmu(str(DIST / fmu.name), stop_time=0.2, output_interval=1e-3)
    assert len(r3) >= 200
    assert r3.dtype.names == r2.dtype.names
    for name in r3.dtype.names:
        a, b = np.asarray(r3[name]), np.asarray(r2[name])
        if a.dtype.kind == "f":
            assert np.all(np.isfinite(a)), name
            assert np.array_equal(a.view(np.uint64), b.astype(float).view(np.uint64)), name
        else:
            assert np.array_equal(a.astype(float), b.astype(float)), name
