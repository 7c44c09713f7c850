"""A fixed-step co-simulation master on FMPy's FMI 2.0 and FMI 3.0 CS APIs.

Each FMU is driven through the standard its modelDescription.xml declares (FMPy's FMU2Slave
or FMU3Slave; FMI 3.0 without Event Mode), so a system may mix FMI 2.0 and FMI 3.0 FMUs.
FMPy loads, instantiates and sets the parameters; the per-step calls go straight to the C
functions it loaded (see `_c_function`).

Every connection is exchanged every communication step. Components are visited in the
order of their direct-feedthrough dependencies (from each FMU's ModelStructure), so a
controller or damper whose output depends on its inputs sees this step's inputs; a second
write pass then hands every input (the plant's f_damper too) the values of this
communication point. The loop plant -> controller -> damper -> plant so has no delay but
the plant's own step, as in a master that orders by connections (OMSimulator); libcosim
(Jacobi) adds one step per feedthrough link. A cycle through feedthrough is an algebraic
loop and is refused.
"""

from __future__ import annotations

import ctypes
import pathlib
import shutil
import sys
import tempfile
import time

import fmpy
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from . import ssp


def _set_parameter3(fmu, v, value):
    """Set one start value through FMPy's FMU3Slave by the variable's FMI 3.0 type."""
    vr = [v.valueReference]
    if v.type == "Float64":
        fmu.setFloat64(vr, [float(value)])
    elif v.type == "Int32":
        fmu.setInt32(vr, [_item_value(v, value)])
    elif v.type == "Enumeration":
        fmu.setInt64(vr, [_item_value(v, value)])
    elif v.type == "Boolean":
        fmu.setBoolean(vr, [bool(value)])
    else:
        fmu.setString(vr, [str(value)])


def _item_value(v, value):
    """The value of a selector set by item name ("double_bump"): FMI 3.0 declares the items
    in the variable's EnumerationType, FMI 2.0 (an Integer, see modelDescription's Selector)
    lists them in its description as "Items: 1 = flat; 2 = ...". Numbers pass unchanged."""
    if not isinstance(value, str):
        return int(value)
    items = getattr(v.declaredType, "items", None) or []
    for item in items:
        if item.name == value:
            return int(item.value)
    _, _, listing = (v.description or "").partition("Items: ")
    for entry in listing.split("; ") if listing else ():
        number, _, rest = entry.partition(" = ")
        if rest.split(" (")[0] == value:
            return int(number)
    raise ValueError(f"{v.name}: {value!r} is not one of its items")


class _Slave:
    def __init__(self, component, fmu_path, unzip_root):
        self.name = component.name
        self.md = fmpy.read_model_description(str(fmu_path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        unzipdir = fmpy.extract(str(fmu_path), unzipdir=str(unzip_root / component.name))
        self.fmi3 = self.md.fmiVersion.startswith("3.")
        # FMPy reads FMI 3.0's instantiationToken into `guid` too.
        self.fmu = (FMU3Slave if self.fmi3 else FMU2Slave)(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=component.name,
        )
        self.parameters = component.parameters
        # Inputs that act on some output within the same communication point.
        self.feedthrough_inputs = {
            dep.name for unknown in self.md.outputs for dep in unknown.dependencies
        }

    def vr(self, name):
        try:
            return self.vars[name].valueReference
        except KeyError:
            raise KeyError(f"{self.name}: no variable {name!r}") from None

    def instantiate(self, start, stop):
        self.fmu.instantiate()
        if not self.fmi3:
            self.fmu.setupExperiment(startTime=start, stopTime=stop)
        for name, value in self.parameters.items():
            if self.fmi3:
                _set_parameter3(self.fmu, self.vars[name], value)
            else:
                set_parameter(self.fmu, self.vars[name], value, f"{self.name}.{name}")
        if self.fmi3:
            # FMI 3.0 takes the experiment with EnterInitializationMode.
            self.fmu.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def set_parameter(fmu, variable, value, where=""):
    """Set one start value through FMPy's FMU2Slave by the variable's FMI type (a
    selector's item name becomes its number, see `ssp.parameter_value`)."""
    value = ssp.parameter_value(variable, value, where)
    vr = [variable.valueReference]
    if variable.type == "Real":
        fmu.setReal(vr, [value])
    elif variable.type == "Integer":
        fmu.setInteger(vr, [value])
    else:
        fmu.setBoolean(vr, [value])


def _c_function(fmu, name):
    """The C function `name` of an FMPy slave, with the argument types FMPy declared for it.

    The per-step calls (get, set, doStep) go to it straight: FMPy's method adds a Python call,
    a dictionary lookup and its logger test to each, which in a system of eight FMUs was
    most of the master's time. The status is checked at each call site as FMPy checks it
    (anything above a warning raises FMPy's FMICallException)."""
    function = getattr(fmu.dll, name)
    if not function.argtypes:
        raise RuntimeError(f"{name}: FMPy did not declare its argument types")
    return function


def _failed(function, status):
    return FMICallException(function=function, status=status)


class _RealBlock:
    """Preallocated ctypes buffers for one get or set of several Reals on one slave, and a
    numpy view of the same memory (so values move in and out without a Python loop)."""

    def __init__(self, slave, names):
        self.slave = slave
        self.n = len(names)
        self.vrs = (ctypes.c_uint * self.n)(*[slave.vr(n) for n in names])
        self.values = (ctypes.c_double * self.n)()
        self.array = np.ctypeslib.as_array(self.values)
        fmu = slave.fmu
        # FMI 3.0's calls take nValues after the array (one value per scalar variable).
        extra = (ctypes.c_size_t(self.n),) if slave.fmi3 else ()
        self.args = (ctypes.c_void_p(fmu.component), self.vrs, ctypes.c_size_t(self.n), self.values) + extra
        get, put = ("fmi3GetFloat64", "fmi3SetFloat64") if slave.fmi3 else ("fmi2GetReal", "fmi2SetReal")
        self.get_name, self.set_name = get, put
        self.get_call, self.set_call = _c_function(fmu, get), _c_function(fmu, put)

    def get(self):
        status = self.get_call(*self.args)
        if status > 1:
            raise _failed(self.get_name, status)
        return self.array

    def set(self, values):
        self.array[:] = values
        status = self.set_call(*self.args)
        if status > 1:
            raise _failed(self.set_name, status)


class _DiscreteBlock:
    """Preallocated buffers for reading several Integer or Boolean outputs (as floats)."""

    def __init__(self, slave, names, kind):
        self.slave = slave
        self.n = len(names)
        self.vrs = (ctypes.c_uint * self.n)(*[slave.vr(n) for n in names])
        fmu = slave.fmu
        component = ctypes.c_void_p(fmu.component)
        if slave.fmi3:
            # fmi3Boolean is a C bool (one byte), Int32 a C int, Enumerations are Int64.
            ctype, name = {
                "Int32": (ctypes.c_int32, "fmi3GetInt32"),
                "Enumeration": (ctypes.c_int64, "fmi3GetInt64"),
                "Boolean": (ctypes.c_bool, "fmi3GetBoolean"),
            }[kind]
            self.values = (ctype * self.n)()
            self.args = (component, self.vrs, ctypes.c_size_t(self.n), self.values, ctypes.c_size_t(self.n))
        else:
            name = "fmi2GetInteger" if kind in ("Integer", "Enumeration") else "fmi2GetBoolean"
            self.values = (ctypes.c_int * self.n)()
            self.args = (component, self.vrs, ctypes.c_size_t(self.n), self.values)
        self.array = np.ctypeslib.as_array(self.values)
        self.name = name
        self.call = _c_function(fmu, name)

    def get(self):
        status = self.call(*self.args)
        if status > 1:
            raise _failed(self.name, status)
        return self.array


class _Stepper:
    """fmiXDoStep of one slave, called straight (see `_c_function`)."""

    def __init__(self, slave):
        fmu = slave.fmu
        self.component = ctypes.c_void_p(fmu.component)
        if slave.fmi3:
            self.name = "fmi3DoStep"
            # The outputs FMPy's FMU3Slave.doStep passes by reference (and this master, like
            # it, does not act on: no Event Mode).
            self.tail = (
                True,
                ctypes.byref(ctypes.c_bool()),
                ctypes.byref(ctypes.c_bool()),
                ctypes.byref(ctypes.c_bool()),
                ctypes.byref(ctypes.c_double()),
            )
        else:
            self.name = "fmi2DoStep"
            self.tail = (1,)  # noSetFMUStatePriorToCurrentPoint = fmi2True, as FMPy's default
        self.call = _c_function(fmu, self.name)

    def step(self, t, h):
        status = self.call(self.component, t, h, *self.tail)
        if status > 1:
            raise _failed(self.name, status)


def _read_blocks(slave, names):
    """One block per FMI type among `names` (Real, Integer, Boolean), with their positions."""
    by_type = {}
    for k, n in enumerate(names):
        var = slave.vars.get(n)
        if var is None:
            raise KeyError(f"{slave.name}: no variable {n!r}")
        by_type.setdefault(var.type, []).append(k)
    blocks = []
    for kind, positions in by_type.items():
        chosen = [names[k] for k in positions]
        if kind in ("Real", "Float64"):
            blocks.append((_RealBlock(slave, chosen), positions))
        elif kind in ("Integer", "Int32", "Enumeration", "Boolean"):
            blocks.append((_DiscreteBlock(slave, chosen, kind), positions))
        else:
            raise TypeError(f"{slave.name}.{chosen[0]}: {kind} outputs cannot be recorded")
    return blocks


def _order(slaves, connections):
    """Components sorted so that each is visited after the sources of its feedthrough inputs."""
    edges = {s: set() for s in slaves}
    for c in connections:
        target = slaves[c.end_element]
        if c.end_connector in target.feedthrough_inputs and c.start_element != c.end_element:
            edges[c.end_element].add(c.start_element)
    order, done, visiting = [], set(), set()

    def visit(name, path):
        if name in done:
            return
        if name in visiting:
            raise ValueError(f"algebraic loop through direct feedthrough: {' -> '.join(path + [name])}")
        visiting.add(name)
        for upstream in sorted(edges[name]):
            visit(upstream, path + [name])
        visiting.discard(name)
        done.add(name)
        order.append(name)

    for name in slaves:
        visit(name, [])
    return order


SCHEDULES = ("ordered", "jacobi")
# "exact": t_k = start + k*h (every communication point the nearest double to its exact
# value); "accumulate": t += h, as OMSimulator does, so t and h jitter in the last bit, and
# where the accumulated clock ends a hair short of stopTime the FMUs take the tiny step
# that is left (OMSimulator does the same); that step's sample is the final one, so a run
# has as many samples as with the exact clock.
CLOCKS = ("exact", "accumulate")


def recorded_signals(system, record=()):
    """The columns of a run: every connection source once, in connection order, then the
    extra `record` entries ("component.variable")."""
    signals = []
    for name in [c.start for c in system.connections] + list(record):
        if name not in signals:
            signals.append(name)
    return signals


def simulate(system: ssp.System, fmus: dict, record=(), stop_time=None, progress=False, schedule="ordered", clock="exact"):
    """Run `system` with the FMU files in `fmus` (file name -> path).

    `schedule`: "ordered" (default) visits components in feedthrough order as described
    above; "jacobi" is the schedule of libcosim's fixed-step algorithm: all outputs are read
    after the step, then every input gets the value its source had at that communication
    point, so each feedthrough link in a loop adds one step of delay.

    Returns a numpy structured array with `time`, every connected signal (as
    "component.variable" of its source) and every extra "component.variable" in `record`
    (Real, or Integer/Boolean outputs such as a controller's `switch_count`, as floats),
    sampled after each communication step (and at the start). `clock`: one of CLOCKS.
    """
    if clock not in CLOCKS:
        raise ValueError(f"clock {clock!r} is not one of {CLOCKS}")
    stop = system.stop_time if stop_time is None else stop_time
    h = system.step_size
    n_steps = int(round((stop - system.start_time) / h))
    unzip_root = pathlib.Path(tempfile.mkdtemp(prefix="cosim-"))
    slaves = {}
    try:
        for c in system.components:
            slaves[c.name] = _Slave(c, fmus[c.fmu], unzip_root)
        for s in slaves.values():
            s.instantiate(system.start_time, stop)

        order = _order(slaves, system.connections)
        # Per source component: one block read of everything it feeds or we record.
        signals = recorded_signals(system, record)
        reads = {}
        for name in order:
            names = [sig.split(".", 1)[1] for sig in signals if sig.split(".", 1)[0] == name]
            if names:
                indices = [signals.index(f"{name}.{n}") for n in names]
                reads[name] = [
                    (block, np.array([indices[k] for k in positions], dtype=np.intp))
                    for block, positions in _read_blocks(slaves[name], names)
                ]
        writes = {}
        for name in order:
            conns = [c for c in system.connections if c.end_element == name]
            if conns:
                sources = np.array([signals.index(c.start) for c in conns], dtype=np.intp)
                writes[name] = (_RealBlock(slaves[name], [c.end_connector for c in conns]), sources)

        values = np.zeros(len(signals))
        data = np.zeros((n_steps + 1, len(signals) + 1))

        if schedule not in SCHEDULES:
            raise ValueError(f"schedule {schedule!r} is not one of {SCHEDULES}")

        # One visit of the components, as (its write in the first pass or None, its read blocks), then
        # the second write pass. Ordered: a component's inputs are set before its
        # (feedthrough) outputs are read. Jacobi: outputs as they are after the step, inputs
        # set afterwards. The second pass hands every input this communication point's
        # values; in the ordered schedule that covers inputs written before their source was
        # read (the plant's f_damper), which would otherwise lag a step. Its other writes
        # would set the value the first pass set (every source was read before it), so they
        # are left out: the FMUs see the same values.
        position = {name: k for k, name in enumerate(order)}
        source_of = {sig: sig.split(".", 1)[0] for sig in signals}
        visits = [(writes.get(name) if schedule == "ordered" else None, reads.get(name, ())) for name in order]
        rewrites = [
            writes[name]
            for name in order
            if name in writes
            and (
                schedule != "ordered"
                or any(position[source_of[signals[i]]] >= position[name] for i in writes[name][1])
            )
        ]
        steppers = [_Stepper(slaves[name]) for name in order]

        def exchange():
            for write, blocks in visits:
                if write is not None:
                    block, sources = write
                    block.set(values[sources])
                for block, indices in blocks:
                    values[indices] = block.get()
            for block, sources in rewrites:
                block.set(values[sources])

        t = system.start_time
        exchange()
        data[0, 0] = t
        data[0, 1:] = values
        started = time.time()
        report_every = max(1, n_steps // 20)
        # A live counter on a terminal only; in logs the callers print one line per run.
        progress = progress and sys.stderr.isatty()
        def step_all(t, h):
            for stepper in steppers:
                stepper.step(t, h)

        for k in range(1, n_steps + 1):
            if clock == "exact":
                step_all(t, h)
                t = system.start_time + k * h
            else:
                # OMSimulator (SystemWC::stepUntil): the step is clipped at stopTime.
                h_k = min(h, stop - t)
                step_all(t, h_k)
                t = t + h_k
                if k == n_steps and t < stop:
                    step_all(t, stop - t)  # the tiny last step
                    t = stop
            exchange()
            data[k, 0] = t
            data[k, 1:] = values
            if progress and k % report_every == 0:
                print(
                    f"\r  {system.name}: t = {t:6.2f} / {stop:.2f} s ({100 * k // n_steps:3d}%, {time.time() - started:5.1f} s)",
                    end="",
                    file=sys.stderr,
                    flush=True,
                )
        if progress:
            print(file=sys.stderr)
        for s in slaves.values():
            s.free()
    finally:
        shutil.rmtree(unzip_root, ignore_errors=True)

    dtype = [("time", float)] + [(s, float) for s in signals]
    return np.rec.fromarrays(data.T, dtype=dtype)


def simulate_ssp(path, record=(), stop_time=None, progress=False, parameters=None, schedule="ordered", clock="exact"):
    """Run an .ssp archive; `parameters` overrides {component: {name: value}}."""
    path = pathlib.Path(path)
    system = ssp.read_ssp(path)
    for name, values in (parameters or {}).items():
        system.component(name).parameters.update(values)
    with tempfile.TemporaryDirectory(prefix="ssp-") as d:
        fmus = ssp.extract_fmus(path, pathlib.Path(d))
        return simulate(system, fmus, record=record, stop_time=stop_time, progress=progress, schedule=schedule, clock=clock)
