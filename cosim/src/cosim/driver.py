"""The same co-simulation with another platform's binaries: `fmi-cs`'s `cosim_driver`
example (a fixed-step master on the FMU libraries' C ABI, built for Linux and for Windows)
runs a plan made here from the Python master's own schedule (`master._order`, its reads and
writes), with the `binaries/<platform>/` libraries of the FMUs. The Windows build runs under
Wine. Used to compare the win64 binaries against the linux64 ones on the reference systems.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import tempfile
import zipfile

import fmpy
import numpy as np

from . import master, ssp

ROOT = pathlib.Path(__file__).resolve().parents[3]  # cosim/src/cosim/driver.py -> the repository
EXTENSIONS = {"linux64": "so", "win64": "dll"}
TYPE_CODES = {"Real": "R", "Integer": "I", "Boolean": "B", "String": "S"}


def _wine_path(path):
    return "Z:" + str(path).replace("/", "\\")


def _value(v, value):
    # A selector may be given by its item name: its number, as the SSP writer stores it.
    value = ssp.parameter_value(v, value) if v.type in ("Real", "Integer", "Boolean") else value
    if v.type == "Boolean":
        return "1" if value in (True, 1, "true", "1") else "0"
    if v.type == "Real":
        return repr(float(value))
    return str(int(value)) if v.type == "Integer" else str(value)


def plan(system, fmus, record, platform, unzip_root, schedule="ordered"):
    """The driver's plan (see fmi-cs-testing/examples/cosim_driver.rs) and the signal names."""
    path = _wine_path if platform == "win64" else str
    lines = []
    stop = system.stop_time
    steps = int(round((stop - system.start_time) / system.step_size))
    lines.append(["time", repr(system.start_time), repr(stop), repr(system.step_size), str(steps), schedule])
    slaves = {}
    for c in system.components:
        fmu = fmus[c.fmu]
        md = fmpy.read_model_description(str(fmu))
        ident = md.coSimulation.modelIdentifier
        member = f"binaries/{platform}/{ident}.{EXTENSIONS[platform]}"
        target = unzip_root / c.name / member
        target.parent.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(fmu) as z:
            target.write_bytes(z.read(member))
        lines.append(["component", c.name, path(target), md.guid])
        variables = {v.name: v for v in md.modelVariables}
        for name, value in c.parameters.items():
            v = variables[name]
            lines.append(["parameter", c.name, TYPE_CODES[v.type], str(v.valueReference), _value(v, value)])
        slaves[c.name] = (variables, {d.name for u in md.outputs for d in u.dependencies})

    class _Structure:  # what master._order reads of a slave
        def __init__(self, feedthrough):
            self.feedthrough_inputs = feedthrough

    order = master._order({n: _Structure(f) for n, (_, f) in slaves.items()}, system.connections)
    signals = master.recorded_signals(system, record)
    for s in signals:
        comp, name = s.split(".", 1)
        v = slaves[comp][0][name]
        lines.append(["signal", comp, TYPE_CODES[v.type], str(v.valueReference)])
    for name in order:
        indices = [str(i) for i, s in enumerate(signals) if s.split(".", 1)[0] == name]
        if indices:
            lines.append(["read", name, *indices])
        conns = [c for c in system.connections if c.end_element == name]
        if conns:
            variables = slaves[name][0]
            lines.append(["write", name, *[f"{variables[c.end_connector].valueReference}:{signals.index(c.start)}" for c in conns]])
    lines.append(["order", *order])
    return "\n".join("\t".join(l) for l in lines) + "\n", signals


def driver_command(platform):
    """How to start the driver built for `platform` (see scripts/test-foreign.sh)."""
    if platform == "linux64":
        # Built with the Rust tests' profile (scripts/test-foreign.sh): their libraries are
        # already compiled, and the driver's own arithmetic is the same in any profile.
        return [str(ROOT / "target" / "release-test" / "examples" / "cosim_driver")]
    exe = ROOT / "target" / "cross" / "x86_64-pc-windows-gnu" / "release" / "examples" / "cosim_driver.exe"
    return ["wine", str(exe)]


def simulate(system, fmus, record=(), platform="linux64", schedule="ordered"):
    """Run `system` with the driver on the `platform` binaries; the same array as
    `master.simulate` returns."""
    with tempfile.TemporaryDirectory(prefix="driver-") as d:
        d = pathlib.Path(d)
        text, signals = plan(system, fmus, record, platform, d, schedule)
        (d / "plan.tsv").write_text(text)
        path = _wine_path if platform == "win64" else str
        subprocess.run([*driver_command(platform), path(d / "plan.tsv"), path(d / "out.csv")],
                       check=True, env=os.environ.copy())
        data = np.loadtxt(d / "out.csv", delimiter=",", ndmin=2)
    dtype = [("time", float)] + [(s, float) for s in signals]
    return np.rec.fromarrays(data.T, dtype=dtype)
