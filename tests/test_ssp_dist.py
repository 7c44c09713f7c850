"""Every shipped SSP (dist/*.ssp, as `scripts/release.sh` writes them) has the structure
each tool reads, and runs in libcosim and in our runner as it is.

What each tool reads was looked up in its source (see the docstring of `cosim.ssp`):
OMSimulator takes the master and step from the system-level `oms:` annotation (the FIRST
ssc:Annotation of ssd:System/ssd:Annotations), stopTime from ssd:DefaultExperiment, and
applies ssv:Real, ssv:Integer and ssv:Boolean bindings only; it accepts only ssd:System,
ssd:Units, ssd:Enumerations and ssd:DefaultExperiment under the root ("wrong xml schema
detected" otherwise). libcosim reads the step from the `osp:` annotation inside
ssd:DefaultExperiment and aborts on ssc:Enumeration connectors. OMSimulator itself is not
installable here (no package in apt or PyPI), so its side is checked on the file it reads.
"""

import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from conftest import DIST
from cosim import libcosim_master, master, ssp

NS = ssp.NS
SSPS = sorted(DIST.glob("*.ssp"))
SHORT = 0.02  # s: every SSP is run this long by both masters


def _ssd(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


def test_there_are_shipped_ssps():
    assert len(SSPS) >= 40, f"dist/ has {len(SSPS)} SSPs: run scripts/release.sh"


@pytest.mark.parametrize("path", SSPS, ids=lambda p: p.stem)
def test_structure_every_tool_reads(path):
    root = _ssd(path)
    assert root.get("version") == "1.0"
    allowed = {ssp.q("ssd", t) for t in ("System", "Units", "Enumerations", "DefaultExperiment")}
    assert {child.tag for child in root} <= allowed, [child.tag for child in root]

    # OMSimulator: system-level annotation, first ssc:Annotation, FixedStepMaster oms-ma.
    system = root.find("ssd:System", NS)
    annotations = system.find("ssd:Annotations", NS)
    assert annotations is not None, "no ssd:System/ssd:Annotations (OMSimulator: [NewSystem] internal error)"
    first = annotations.find("ssc:Annotation", NS)
    assert first.get("type") == "org.openmodelica"
    master_el = first.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert master_el is not None and master_el.get("description") == "oms-ma"
    oms_step = float(master_el.get("stepSize"))

    # libcosim: the step in ssd:DefaultExperiment's osp annotation; the same step.
    experiment = root.find("ssd:DefaultExperiment", NS)
    osp = experiment.find(
        "ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm", NS
    )
    assert osp is not None
    assert float(osp.get("baseStepSize")) == oms_step == 1e-3
    # Stop time where both read it.
    start, stop = float(experiment.get("startTime")), float(experiment.get("stopTime"))
    assert start == 0.0 and stop > 1.0
    assert ssp.read_ssp(path).stop_time == stop

    # Bindings: only the types every tool applies, each parameter exactly one value.
    params = system.findall(".//ssv:Parameter", NS)
    assert params, "no parameter bindings"
    for p in params:
        kinds = [child.tag.split("}")[1] for child in p]
        assert len(kinds) == 1 and kinds[0] in ("Real", "Integer", "Boolean"), (p.get("name"), kinds)
    # No connector of a type libcosim aborts on.
    for kind in ("Enumeration", "Binary", "String"):
        assert system.find(f".//ssd:Connector/ssc:{kind}", NS) is None


def _plant_signals(system):
    """Every plant deflection among the connection sources."""
    return [c.start for c in system.connections if c.start.endswith(".deflection")]


@pytest.mark.parametrize("path", SSPS, ids=lambda p: p.stem)
def test_runs_in_libcosim_and_our_runner(path):
    # libcosim_master checks that every SSP parameter reached the FMU (libcosim itself
    # only warns when it drops one), so the selector bindings are applied there too.
    ours = master.simulate_ssp(path, stop_time=SHORT)
    theirs = libcosim_master.simulate_ssp(path, stop_time=SHORT)
    assert len(ours) == len(theirs) == int(round(SHORT / 1e-3)) + 1
    for run in (ours, theirs):
        for name in run.dtype.names:
            assert np.all(np.isfinite(run[name])), name


@pytest.mark.parametrize(
    "name, stop",
    [("QuarterCar_passive_sine", 0.3), ("QuarterCar_passive_classB", 0.5), ("Truck_passive_gravel15", 0.5)],
)
def test_selector_bindings_take_effect(name, stop):
    """A non-flat road selected by an ssv:Integer `profile` binding moves the plant in
    libcosim and in our runner; the same SSP with profile = flat (1) does not."""
    path = DIST / f"{name}.ssp"
    system = ssp.read_ssp(path)
    roads = [c for c in system.components if c.fmu == "Road.fmu"]
    assert roads and all(isinstance(c.parameters["profile"], int) and c.parameters["profile"] > 1 for c in roads)
    signals = _plant_signals(system)
    flat = {c.name: {"profile": "flat"} for c in roads}
    for simulate in (master.simulate_ssp, libcosim_master.simulate_ssp):
        moving = simulate(path, stop_time=stop)
        still = simulate(path, stop_time=stop, parameters=flat)
        assert max(np.ptp(moving[s]) for s in signals) > 1e-6, simulate.__module__
        assert max(np.ptp(still[s]) for s in signals) == 0.0, simulate.__module__
