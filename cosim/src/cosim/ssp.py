"""SSP 1.0 (System Structure and Parameterization) files: write and read.

One flat system of FMU components, written so that libcosim, OMSimulator and FMPy-based
masters all run it as it is (each tool's reader was looked up in its source):

- every connector typed (ssc:Real with unit), ASCII identifiers without hyphens;
- inline ParameterValues of ssv:Real, ssv:Integer and ssv:Boolean only: OMSimulator's
  importStartValuesHelper (Values.cpp) applies no other type (an ssv:String is dropped
  with "Unknown ParameterBinding-type"), libcosim's ssp_parser takes these three (and
  String); a selector parameter (an FMU Integer whose description lists "Items: 1 = flat;
  2 = ...") may be given by item name and is written as its ssv:Integer number;
- `ssd:DefaultExperiment` with startTime/stopTime (read by both) and, inside it, the
  `osp:FixedStepAlgorithm baseStepSize` annotation libcosim reads (ssp_parser.cpp reads
  the step only there);
- the system-level `ssd:System/ssd:Annotations/ssc:Annotation[@type="org.openmodelica"]/
  oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster` (description="oms-ma",
  stepSize): OMSimulator (Model::getSystemType, SystemWC::importFromSSD_Simulation-
  Information) takes the system's master type and step only from there (without it the
  import fails: "[NewSystem] internal error"), and reads only the FIRST ssc:Annotation of
  that ssd:Annotations, so it is the only one there. OMSimulator's API (importFile +
  simulate) runs to the SSD's stopTime; its command line sets its own --stopTime (default
  1 s) over it, so run `OMSimulator --stopTime=<the SSD's stopTime> X.ssp`.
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
        raise TypeError(f"{name}: {value!r} is no Real, Integer or Boolean (the binding types every tool applies)")
    return p


# The fixed form in which our model descriptions list a selector's items (generated from
# the variable table, modelDescription `Var::description_text`): "... Items: 1 = flat;
# 2 = iso8608 (ISO 8608 class, ...); ...".
_ITEM = re.compile(r"^(\d+) = ([A-Za-z_][A-Za-z0-9_]*)(?: \(.*\))?$")


def selector_items(variable):
    """{item name: value} of a selector variable (FMPy ModelVariable), {} for any other."""
    if variable.type != "Integer" or not variable.description or " Items: " not in f" {variable.description}":
        return {}
    listing = f" {variable.description}".rsplit(" Items: ", 1)[1]
    items = {}
    for entry in listing.split("; "):
        m = _ITEM.match(entry)
        if not m:
            return {}
        items[m.group(2)] = int(m.group(1))
    return items


def parameter_value(variable, value, where=""):
    """`value` as the FMI type of `variable`: a selector's item name becomes its number."""
    where = where or variable.name
    if variable.type == "Real":
        return float(value)
    if variable.type == "Integer":
        items = selector_items(variable)
        if isinstance(value, str):
            if value not in items:
                valid = ", ".join(f"{v} = {k}" for k, v in items.items()) or "(it is no selector)"
                raise ValueError(f"{where}: {value!r} is not one of its items: {valid}")
            return items[value]
        if isinstance(value, (bool, np.bool_)) or int(value) != value:
            raise ValueError(f"{where} is an Integer, got {value!r}")
        if items and int(value) not in items.values():
            raise ValueError(f"{where}: {value!r} is not one of its items {items}")
        return int(value)
    if variable.type == "Boolean":
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{where} is a Boolean, got {value!r}")
        return bool(value)
    raise ValueError(f"{where}: {variable.type} parameters are not applied by every tool (OMSimulator: Real, Integer, Boolean only)")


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
                # The ssv element type must be the FMU variable's type: libcosim drops a
                # mismatch (e.g. ssv:Integer for a Boolean) with only a log warning.
                value = parameter_value(variables[name], value, f"{c.name}.{name}")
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
    # OMSimulator: master and step from the system's own annotations (see the module doc);
    # relativeTolerance is read with them (0 when absent), written as OMSimulator does.
    sys_annotations = ET.SubElement(sys_el, q("ssd", "Annotations"))
    oms = ET.SubElement(sys_annotations, q("ssc", "Annotation"), type="org.openmodelica")
    oms_ann = ET.SubElement(oms, q("oms", "Annotations"))
    info = ET.SubElement(oms_ann, q("oms", "SimulationInformation"))
    ET.SubElement(
        info, q("oms", "FixedStepMaster"), description="oms-ma", stepSize=_fmt(system.step_size), relativeTolerance="0.0001"
    )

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
    for tag, conv in (("Real", float), ("Integer", int), ("Boolean", lambda s: s == "true")):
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


def resolve_parameters(path, system, parameters):
    """{component: {name: value}} with every selector item name replaced by its number,
    from the model descriptions of the FMUs embedded in the .ssp at `path`."""
    if not any(isinstance(v, str) for values in parameters.values() for v in values.values()):
        return parameters
    out = {}
    with zipfile.ZipFile(path) as z:
        for component, values in parameters.items():
            with z.open(f"resources/{system.component(component).fmu}") as f:
                md = fmpy.read_model_description(io.BytesIO(f.read()))
            variables = {v.name: v for v in md.modelVariables}
            out[component] = {
                name: parameter_value(variables[name], value, f"{component}.{name}") if name in variables else value
                for name, value in values.items()
            }
    return out
