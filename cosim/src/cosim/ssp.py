"""SSP 1.0 (System Structure and Parameterization) files: write and read.

One flat system of FMU components. Written for portability across masters: every
connector typed (ssc:Real with unit), ASCII identifiers without hyphens, inline
ParameterValues, DefaultExperiment with start/stop and the step size in both the
`osp:` (libcosim) and `oms:` (OMSimulator) annotations.
"""

from __future__ import annotations

import dataclasses
import io
import pathlib
import re
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import numpy as np

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
# These exact prefixes are REQUIRED, not cosmetic: libcosim reads the SSD with
# boost::property_tree and looks up "ssd:System", "ssc:Real", "osp:Algorithm"... by their
# prefixed names, ignoring the namespace URIs (any other prefix: "No such node").
for prefix, uri in NS.items():
    ET.register_namespace(prefix, uri)

IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def q(prefix, tag):
    return f"{{{NS[prefix]}}}{tag}"


@dataclasses.dataclass
class Component:
    name: str
    fmu: str  # file name inside resources/, e.g. "Road.fmu"
    parameters: dict = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class Connection:
    start: str  # "component.variable"
    end: str

    @property
    def start_element(self):
        return self.start.split(".", 1)[0]

    @property
    def start_connector(self):
        return self.start.split(".", 1)[1]

    @property
    def end_element(self):
        return self.end.split(".", 1)[0]

    @property
    def end_connector(self):
        return self.end.split(".", 1)[1]


@dataclasses.dataclass
class System:
    name: str
    components: list
    connections: list
    stop_time: float
    step_size: float = 1e-3
    start_time: float = 0.0
    description: str = ""

    def component(self, name):
        return next(c for c in self.components if c.name == name)


def _fmt(x):
    return repr(float(x))


def _parameter_element(name, value):
    p = ET.Element(q("ssv", "Parameter"), name=name)
    if isinstance(value, bool):
        ET.SubElement(p, q("ssv", "Boolean"), value="true" if value else "false")
    elif isinstance(value, int):
        ET.SubElement(p, q("ssv", "Integer"), value=str(value))
    elif isinstance(value, float):
        ET.SubElement(p, q("ssv", "Real"), value=_fmt(value))
    else:
        ET.SubElement(p, q("ssv", "String"), value=str(value))
    return p


def write_ssp(system: System, fmu_dir: pathlib.Path, path: pathlib.Path):
    """Write `system` as an .ssp archive that embeds its FMUs from `fmu_dir`."""
    if not IDENTIFIER.match(system.name):
        raise ValueError(f"system name {system.name!r} is not a plain identifier")
    descriptions = {}
    for c in system.components:
        if not IDENTIFIER.match(c.name):
            raise ValueError(f"component name {c.name!r} is not a plain identifier (no hyphens)")
        if c.fmu not in descriptions:
            descriptions[c.fmu] = fmpy.read_model_description(str(fmu_dir / c.fmu))

    root = ET.Element(q("ssd", "SystemStructureDescription"), version="1.0", name=system.name)
    if system.description:
        root.set("description", system.description)
    sys_el = ET.SubElement(root, q("ssd", "System"), name=system.name)
    elements = ET.SubElement(sys_el, q("ssd", "Elements"))
    used_units = set()
    connected = {}
    for conn in system.connections:
        connected.setdefault(conn.start_element, set()).add(conn.start_connector)
        connected.setdefault(conn.end_element, set()).add(conn.end_connector)
    for c in system.components:
        md = descriptions[c.fmu]
        variables = {v.name: v for v in md.modelVariables}
        comp = ET.SubElement(
            elements,
            q("ssd", "Component"),
            name=c.name,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{c.fmu}",
        )
        connectors = ET.SubElement(comp, q("ssd", "Connectors"))
        # Every input and output is a typed connector, so masters can connect and record it.
        for v in md.modelVariables:
            if v.causality not in ("input", "output") and v.name not in connected.get(c.name, ()):
                continue
            kind = v.causality if v.causality in ("input", "output") else "parameter"
            el = ET.SubElement(connectors, q("ssd", "Connector"), name=v.name, kind=kind)
            if v.type == "Real":
                attrs = {"unit": v.unit} if v.unit else {}
                ET.SubElement(el, q("ssc", "Real"), **attrs)
                if v.unit:
                    used_units.add(v.unit)
            elif v.type == "Integer":
                ET.SubElement(el, q("ssc", "Integer"))
            elif v.type == "Boolean":
                ET.SubElement(el, q("ssc", "Boolean"))
            elif v.type == "String":
                ET.SubElement(el, q("ssc", "String"))
            else:  # libcosim aborts the process on ssc:Enumeration (ssp_parser.cpp COSIM_PANIC)
                raise ValueError(f"{c.name}.{v.name}: {v.type} connectors are not supported by libcosim")
        if c.parameters:
            for name in c.parameters:
                if name not in variables:
                    raise ValueError(f"{c.name}: {c.fmu} has no variable {name!r}")
                # libcosim (ssp_loader.cpp) applies only parameters and inputs, and drops
                # anything else with nothing but a log warning.
                if variables[name].causality not in ("parameter", "input"):
                    raise ValueError(f"{c.name}.{name} is a {variables[name].causality}, not a parameter or input")
            bindings = ET.SubElement(comp, q("ssd", "ParameterBindings"))
            binding = ET.SubElement(bindings, q("ssd", "ParameterBinding"))
            values = ET.SubElement(binding, q("ssd", "ParameterValues"))
            pset = ET.SubElement(values, q("ssv", "ParameterSet"), version="1.0", name=f"{c.name}_parameters")
            params = ET.SubElement(pset, q("ssv", "Parameters"))
            for name, value in c.parameters.items():
                variable = variables[name]
                # The ssv element type must be the FMU variable's type: libcosim drops a
                # mismatch (e.g. ssv:Integer for a Boolean) with only a log warning.
                if variable.type == "Real":
                    value = float(value)
                elif variable.type == "Integer":
                    if isinstance(value, bool) or int(value) != value:
                        raise ValueError(f"{c.name}.{name} is an Integer, got {value!r}")
                    value = int(value)
                elif variable.type == "Boolean":
                    if not isinstance(value, (bool, np.bool_)):
                        raise ValueError(f"{c.name}.{name} is a Boolean, got {value!r}")
                    value = bool(value)
                elif variable.type == "String":
                    value = str(value)
                else:
                    raise ValueError(f"{c.name}.{name}: {variable.type} parameters are not supported by libcosim")
                params.append(_parameter_element(name, value))
    conns = ET.SubElement(sys_el, q("ssd", "Connections"))
    for conn in system.connections:
        for element, connector in ((conn.start_element, conn.start_connector), (conn.end_element, conn.end_connector)):
            md = descriptions[system.component(element).fmu]
            if connector not in {v.name for v in md.modelVariables}:
                raise ValueError(f"{element} ({system.component(element).fmu}) has no variable {connector!r}")
        ET.SubElement(
            conns,
            q("ssd", "Connection"),
            startElement=conn.start_element,
            startConnector=conn.start_connector,
            endElement=conn.end_element,
            endConnector=conn.end_connector,
        )
    units_el = ET.SubElement(root, q("ssd", "Units"))
    unit_defs = {}
    for md in descriptions.values():
        for u in md.unitDefinitions:
            unit_defs[u.name] = u
    for name in sorted(used_units):
        u = unit_defs[name]
        unit = ET.SubElement(units_el, q("ssc", "Unit"), name=name)
        base = {k: str(getattr(u.baseUnit, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad") if u.baseUnit and getattr(u.baseUnit, k)}
        ET.SubElement(unit, q("ssc", "BaseUnit"), **base)
    experiment = ET.SubElement(
        root,
        q("ssd", "DefaultExperiment"),
        startTime=_fmt(system.start_time),
        stopTime=_fmt(system.stop_time),
    )
    annotations = ET.SubElement(experiment, q("ssd", "Annotations"))
    osp = ET.SubElement(annotations, q("ssc", "Annotation"), type="com.opensimulationplatform")
    algorithm = ET.SubElement(osp, q("osp", "Algorithm"))
    ET.SubElement(algorithm, q("osp", "FixedStepAlgorithm"), baseStepSize=_fmt(system.step_size))
    oms = ET.SubElement(annotations, q("ssc", "Annotation"), type="org.openmodelica")
    oms_ann = ET.SubElement(oms, q("oms", "Annotations"))
    info = ET.SubElement(oms_ann, q("oms", "SimulationInformation"))
    ET.SubElement(info, q("oms", "FixedStepMaster"), description="oms-ma", stepSize=_fmt(system.step_size))

    ET.indent(root)
    xml = b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
        def add(name, data):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, data)

        add("SystemStructure.ssd", xml)
        for fmu in sorted(descriptions):
            add(f"resources/{fmu}", (fmu_dir / fmu).read_bytes())
    path.write_bytes(buffer.getvalue())
    return path


def _value(el):
    for tag, conv in (("Real", float), ("Integer", int), ("Boolean", lambda s: s == "true"), ("String", str)):
        child = el.find(f"ssv:{tag}", NS)
        if child is not None:
            return conv(child.get("value"))
    raise ValueError("parameter without a value")


def read_ssp(path: pathlib.Path):
    """The System of an .ssp archive, and its SSD text."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    sys_el = root.find("ssd:System", NS)
    components = []
    for comp in sys_el.find("ssd:Elements", NS).findall("ssd:Component", NS):
        params = {}
        for p in comp.findall(".//ssv:Parameter", NS):
            params[p.get("name")] = _value(p)
        components.append(Component(comp.get("name"), comp.get("source").split("/", 1)[1], params))
    connections = [
        Connection(f"{c.get('startElement')}.{c.get('startConnector')}", f"{c.get('endElement')}.{c.get('endConnector')}")
        for c in sys_el.find("ssd:Connections", NS).findall("ssd:Connection", NS)
    ]
    experiment = root.find("ssd:DefaultExperiment", NS)
    step = experiment.find(".//osp:FixedStepAlgorithm", NS)
    if step is None:
        raise ValueError(f"{path}: no osp:FixedStepAlgorithm step size in ssd:DefaultExperiment")
    return System(
        name=sys_el.get("name"),
        components=components,
        connections=connections,
        start_time=float(experiment.get("startTime", 0.0)),
        stop_time=float(experiment.get("stopTime")),
        step_size=float(step.get("baseStepSize")),
        description=root.get("description", ""),
    )


def extract_fmus(path: pathlib.Path, directory: pathlib.Path):
    """Unpack the FMUs embedded in an .ssp into `directory`; returns name -> path."""
    out = {}
    with zipfile.ZipFile(path) as z:
        for name in z.namelist():
            if name.startswith("resources/") and name.endswith(".fmu"):
                target = directory / name.split("/", 1)[1]
                target.write_bytes(z.read(name))
                out[target.name] = target
    return out
