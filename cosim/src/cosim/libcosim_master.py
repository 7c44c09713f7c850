"""Run an .ssp archive in libcosim (through libcosimpy), as a second, independent master.

libcosim itself reads the SSP (`CosimExecution.from_ssp_file`, libcosim's `ssp_loader`):
components, connections, the inline `ssv:ParameterValues` of each component's first
ParameterBinding, and the fixed step size from the `osp:FixedStepAlgorithm` annotation of
`ssd:DefaultExperiment`. Nothing is re-done here from our own SSP reader except what
libcosim does not take from the file: the stop time (libcosim's SSP execution ignores
`stopTime`), and the list of signals to record. Our reader is also used to CHECK libcosim:
the slave names, the step size it actually takes, and that every SSP parameter really
arrived in the FMU (libcosim only logs a warning and carries on when it cannot apply one).

Stepping (libcosim `fixed_step_algorithm`, Jacobi type): every slave steps t -> t+h
concurrently with the inputs transferred at t; right after its doStep libcosim reads all
of a slave's outputs, and only then transfers outputs to inputs, which reach the FMU
(fmi2SetReal) just before its NEXT doStep. So each connection carries the value its
source had at the last communication point, including feedthrough outputs, which were
computed from the source's own inputs of the previous step. A plant input that comes
through a chain of k feedthrough components (damper: k = 1; controller -> damper: k = 2)
is k steps old when the plant steps; our ordered FMPy master (cosim.master) gives the
plant 1 step for any k. So the two agree exactly for plant -> stateless damper -> plant,
and differ by one more step of loop delay once a controller sits in the loop (for a
damper or controller WITH state, libcosim also reads that state one step later).

Initialization (fixed_step_algorithm::initialize): libcosim sets the SSP parameters and
the connected inputs in Initialization Mode (N rounds of set/get, N = number of
components, then set, fmi2ExitInitializationMode, get), so t0 outputs that an FMU computes
from its inputs at initialization (e.g. the Seat plant's v_rel from dz_road) differ from
cosim.master, which sets inputs only after fmi2ExitInitializationMode. Time: integer ns;
doStep gets t = ns / 1e9 and h = t_next - t in double (h jitters by an ulp).
"""

from __future__ import annotations

import ctypes
import io
import pathlib
import tempfile
import xml.etree.ElementTree as ET
import zipfile

import numpy as np

from . import master, ssp

try:  # optional: cosim.master and the FMPy replica below work without the wheel
    from libcosimpy import CosimLogging
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message, libcosimc
except ImportError as e:  # pragma: no cover - depends on the environment
    LIBCOSIMPY_ERROR = e
else:
    LIBCOSIMPY_ERROR = None

NS_PER_S = 1_000_000_000


def to_ns(seconds):
    """libcosim's clock: integer nanoseconds (cosim::to_duration rounds to nearest)."""
    return int(round(seconds * NS_PER_S))


def _last_error():
    try:
        return get_last_error_message()
    except Exception:  # noqa: BLE001 - only used to decorate another error
        return "(no libcosim error message)"


_OWN = []


def _own_libcosimc():
    """A CDLL handle of our own on libcosimpy's libcosimc (same loaded library), so that
    setting argtypes here does not change the function objects libcosimpy uses."""
    if not _OWN:
        _OWN.append(ctypes.CDLL(libcosimc()._name))
    return _OWN[0]


def _real_samples(observer, slave, reference, n):
    """All n Real samples (steps 0..n-1) of a time-series observer.

    Calls libcosimc directly: libcosimpy 0.0.6 `time_series_real_samples` trims its result
    by counting zero step numbers, so it drops one sample whenever step 0 is included.
    """
    fn = _own_libcosimc().cosim_observer_slave_get_real_samples
    fn.restype = ctypes.c_int64
    fn.argtypes = [
        ctypes.c_void_p,
        ctypes.c_int,
        ctypes.c_uint32,
        ctypes.c_int64,
        ctypes.c_size_t,
        ctypes.POINTER(ctypes.c_double),
        ctypes.POINTER(ctypes.c_int64),
        ctypes.POINTER(ctypes.c_int64),
    ]
    values = (ctypes.c_double * n)()
    steps = (ctypes.c_int64 * n)()
    times = (ctypes.c_int64 * n)()
    ptr = ctypes.cast(observer.ptr(), ctypes.c_void_p)
    got = fn(ptr, slave, reference, 0, n, values, steps, times)
    if got < 0:
        raise RuntimeError(f"libcosim: cannot read samples of slave {slave} vr {reference}: {_last_error()}")
    return np.ctypeslib.as_array(values)[:got].copy(), np.ctypeslib.as_array(steps)[:got].copy(), np.ctypeslib.as_array(times)[:got].copy()


class _Slaves:
    """libcosim's own view of the loaded system: instance name -> index, variables."""

    def __init__(self, execution):
        self.index = {}
        self.variables = {}
        for info in execution.slave_infos():
            name = info.name.decode()
            self.index[name] = info.index
            self.variables[name] = {v.name.decode(): v for v in execution.slave_variables(info.index)}

    def variable(self, signal):
        component, name = signal.split(".", 1)
        if component not in self.index:
            raise KeyError(f"libcosim has no slave {component!r} (has {sorted(self.index)})")
        try:
            return self.index[component], self.variables[component][name]
        except KeyError:
            raise KeyError(f"libcosim: slave {component!r} has no variable {name!r}") from None


def _set_initial(execution, slave, variable, value, label):
    kind = CosimVariableType(variable.type)
    if kind == CosimVariableType.REAL:
        ok = execution.real_initial_value(slave, variable.reference, float(value))
    elif kind == CosimVariableType.INTEGER:
        ok = execution.integer_initial_value(slave, variable.reference, int(value))
    elif kind == CosimVariableType.BOOLEAN:
        ok = execution.boolean_initial_value(slave, variable.reference, bool(value))
    else:
        ok = execution.string_initial_value(slave, variable.reference, str(value))
    if not ok:
        raise RuntimeError(f"libcosim refused initial value {label} = {value!r}: {_last_error()}")


def _observed(observer, slave, variable):
    kind = CosimVariableType(variable.type)
    ref = [variable.reference]
    if kind == CosimVariableType.REAL:
        return observer.last_real_values(slave, ref)[0]
    if kind == CosimVariableType.INTEGER:
        return observer.last_integer_values(slave, ref)[0]
    if kind == CosimVariableType.BOOLEAN:
        return bool(observer.last_boolean_values(slave, ref)[0])
    return observer.last_string_values(slave, ref)[0].decode()


def _same(expected, got, kind):
    if kind == CosimVariableType.REAL:
        return float(expected) == got
    if kind == CosimVariableType.INTEGER:
        return int(expected) == got
    if kind == CosimVariableType.BOOLEAN:
        return bool(expected) == got
    return str(expected) == got


def _refuse_what_crashes_libcosim(ssd):
    """Fail in Python on SSD content that takes the whole process down inside libcosim.

    libcosim 0.11 (ssp_parser.cpp) COSIM_PANICs -> std::terminate on an ssc:Enumeration
    or ssc:Binary connector type and on a parameter value that is not ssv:Real, Integer,
    Boolean or String; and with no osp:FixedStepAlgorithm it builds an execution without
    an algorithm and segfaults on the first step.
    """
    root = ET.fromstring(ssd)
    for kind in ("Enumeration", "Binary"):
        hit = root.find(f".//ssd:Connector/ssc:{kind}/..", ssp.NS)
        if hit is not None:
            raise ValueError(f"connector {hit.get('name')!r} is ssc:{kind}: libcosim aborts on it")
    for p in root.iterfind(".//ssv:Parameter", ssp.NS):
        if not any(p.find(f"ssv:{t}", ssp.NS) is not None for t in ("Real", "Integer", "Boolean", "String")):
            raise ValueError(f"parameter {p.get('name')!r} is not Real/Integer/Boolean/String: libcosim aborts on it")
    experiment = root.find("ssd:DefaultExperiment", ssp.NS)
    step = None if experiment is None else experiment.find(
        "ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm", ssp.NS
    )
    if step is None or step.get("baseStepSize") is None:
        raise ValueError(
            "no ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
            "/osp:Algorithm/osp:FixedStepAlgorithm[@baseStepSize]: libcosim has no step size (it crashes)"
        )


def simulate_ssp(path, record=(), stop_time=None, parameters=None, log_level="WARNING"):
    """Run an .ssp archive (or an unpacked SSP directory) with libcosim.

    Same result as `cosim.master.simulate_ssp`: a numpy record array with `time` (s, from
    libcosim's integer-ns clock), every connection source "component.variable" (in
    connection order) and then every extra entry of `record`, sampled at the start
    (after initialization) and after every communication step.

    `parameters` ({component: {name: value}}) overrides or adds start values through
    libcosim's initial-value API (the SSP's own ParameterValues are applied by libcosim's
    loader); every parameter, from the file or from here, is checked after the run to have
    reached the FMU.
    """
    if LIBCOSIMPY_ERROR is not None:
        raise ImportError(f"libcosimpy is not available: {LIBCOSIMPY_ERROR}")
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel[log_level])
    path = pathlib.Path(path).resolve()
    with tempfile.TemporaryDirectory(prefix="libcosim-ssp-") as tmp:
        if path.is_dir():
            ssd = (path / "SystemStructure.ssd").read_bytes()
            load_from = str(path)
        else:
            with zipfile.ZipFile(path) as z:
                ssd = z.read("SystemStructure.ssd")
                if path.suffix == ".ssp":
                    load_from = str(path)  # libcosim unzips *.ssp itself
                else:  # libcosim only unzips by file extension: unpack anything else here
                    z.extractall(tmp)
                    load_from = tmp
        _refuse_what_crashes_libcosim(ssd)
        buffer = io.BytesIO()  # our reader takes an archive
        with zipfile.ZipFile(buffer, "w") as z:
            z.writestr("SystemStructure.ssd", ssd)
        system = ssp.read_ssp(buffer)
        parameters = parameters or {}
        if not path.is_dir():  # selector item names -> numbers, from the embedded FMUs
            parameters = ssp.resolve_parameters(path, system, parameters)
        return _run(system, load_from, record, stop_time, parameters)


def _run(system, load_from, record, stop_time, overrides):
    stop = system.stop_time if stop_time is None else stop_time
    h_ns = to_ns(system.step_size)
    start_ns = to_ns(system.start_time)
    n_steps = int(round((to_ns(stop) - start_ns) / h_ns))
    if n_steps < 1:
        raise ValueError(f"stop time {stop} gives no step of {system.step_size} s")

    try:
        execution = CosimExecution.from_ssp_file(load_from)
    except AssertionError:
        raise RuntimeError(f"libcosim could not load {load_from}: {_last_error()}") from None
    slaves = _Slaves(execution)
    expected_names = {c.name for c in system.components}
    if set(slaves.index) != expected_names:
        raise RuntimeError(f"libcosim loaded slaves {sorted(slaves.index)}, the SSP has {sorted(expected_names)}")

    # Parameters: the SSP's (applied by libcosim's loader) plus the caller's overrides
    # (applied here as initial values, set before libcosim enters initialization).
    wanted = {c.name: dict(c.parameters) for c in system.components}
    for component, values in overrides.items():
        if component not in wanted:
            raise KeyError(f"no component {component!r} to set parameters on")
        for name, value in values.items():
            slave, variable = slaves.variable(f"{component}.{name}")
            _set_initial(execution, slave, variable, value, f"{component}.{name}")
            wanted[component][name] = value

    signals = master.recorded_signals(system, record)

    # Explicit buffer: the default time-series observer of libcosimc 0.11 keeps only the
    # last 10000 samples (found by the sample-count check below on a 10 s run).
    series = CosimObserver.create_time_series(buffer_size=n_steps + 1)
    last = CosimObserver.create_last_value()
    if not (execution.add_observer(series) and execution.add_observer(last)):
        raise RuntimeError(f"libcosim: cannot add observers: {_last_error()}")
    handles = []
    for sig in signals:
        slave, variable = slaves.variable(sig)
        if CosimVariableType(variable.type) != CosimVariableType.REAL:
            raise TypeError(f"{sig}: only Real signals are recorded (libcosim type {CosimVariableType(variable.type).name})")
        if not series.start_time_series(slave, variable.reference, CosimVariableType.REAL):
            raise RuntimeError(f"libcosim: cannot observe {sig}: {_last_error()}")
        handles.append((slave, variable.reference))

    # One call: libcosim initializes on the first step, then takes n_steps steps.
    if not execution.step(n_steps):
        status = execution.status()
        raise RuntimeError(f"libcosim step failed at t = {status.current_time / NS_PER_S} s: {_last_error()}")
    status = execution.status()
    if status.current_time != start_ns + n_steps * h_ns:
        raise RuntimeError(
            f"libcosim ended at {status.current_time} ns, expected {start_ns + n_steps * h_ns} ns: "
            "it did not take the step size of the osp:FixedStepAlgorithm annotation"
        )

    # Every parameter must have reached the FMU (libcosim drops bad ones with a warning).
    for component, values in wanted.items():
        for name, value in values.items():
            slave, variable = slaves.variable(f"{component}.{name}")
            causality = CosimVariableCausality(variable.causality)
            if causality not in (CosimVariableCausality.PARAMETER, CosimVariableCausality.INPUT):
                raise RuntimeError(f"{component}.{name} has causality {causality.name}: libcosim does not apply it")
            got = _observed(last, slave, variable)
            if not _same(value, got, CosimVariableType(variable.type)):
                raise RuntimeError(f"libcosim did not apply {component}.{name} = {value!r} (FMU reports {got!r})")

    n = n_steps + 1
    data = np.zeros((n, len(signals) + 1))
    reference_times = None
    for k, (slave, ref) in enumerate(handles):
        values, steps, times = _real_samples(series, slave, ref, n)
        if len(values) != n or not np.array_equal(steps, np.arange(n)):
            raise RuntimeError(f"libcosim: {signals[k]} has {len(values)} samples, expected {n}")
        if reference_times is None:
            reference_times = times
        elif not np.array_equal(times, reference_times):
            raise RuntimeError(f"libcosim: {signals[k]} sampled at other times than {signals[0]}")
        data[:, k + 1] = values
    if reference_times is None:  # nothing recorded: the clock alone
        reference_times = start_ns + h_ns * np.arange(n, dtype=np.int64)
    expected_times = start_ns + h_ns * np.arange(n, dtype=np.int64)
    if not np.array_equal(reference_times, expected_times):
        raise RuntimeError("libcosim sample times are not start + k * step")
    data[:, 0] = reference_times / NS_PER_S

    del series, last, execution  # frees the FMU instances now, not at interpreter exit
    dtype = [("time", float)] + [(s, float) for s in signals]
    return np.rec.fromarrays(data.T, dtype=dtype)


def _enter_initialization(slave, start, stop):
    """cosim.master's instantiate up to (not out of) Initialization Mode."""
    fmu = slave.fmu
    fmu.instantiate()
    fmu.setupExperiment(startTime=start, stopTime=stop)
    for name, value in slave.parameters.items():
        master.set_parameter(fmu, slave.vars[name], value, f"{slave.name}.{name}")
    fmu.enterInitializationMode()


def simulate_ssp_fmpy_jacobi(path, record=(), stop_time=None, parameters=None):
    """FMPy replica of libcosim's fixed-step exchange, for telling scheduling from import.

    Same FMUs, same parameters as `cosim.master`, but libcosim's order of calls
    (fixed_step_algorithm.cpp, slave_simulator.cpp): during initialization the connections
    are transferred in Initialization Mode as many times as there are components, once
    more just before fmi2ExitInitializationMode (so an FMU's t0 outputs see its connected
    inputs, unlike in cosim.master, which sets inputs only after initialization); then every
    step is: set each component's inputs from the outputs last read, doStep every
    component, read every output; with libcosim's time arithmetic. With deterministic
    FMUs this gives bit for bit the libcosim run; where it differs from `cosim.master`
    the difference is the schedule (Jacobi with one-step delay per connection versus
    ordered Gauss-Seidel), not an importer difference.
    """

    path = pathlib.Path(path)
    system = ssp.read_ssp(path)
    for name, values in (parameters or {}).items():
        system.component(name).parameters.update(values)
    stop = system.stop_time if stop_time is None else stop_time
    h = system.step_size
    n_steps = int(round((stop - system.start_time) / h))
    with tempfile.TemporaryDirectory(prefix="jacobi-") as d:
        d = pathlib.Path(d)
        fmus = ssp.extract_fmus(path, d)
        slaves = {}
        for c in system.components:
            slaves[c.name] = master._Slave(c, fmus[c.fmu], d)
        for s in slaves.values():
            _enter_initialization(s, system.start_time, stop)
        signals = master.recorded_signals(system, record)
        reads = []
        for name, s in slaves.items():
            names = [sig.split(".", 1)[1] for sig in signals if sig.split(".", 1)[0] == name]
            if names:
                reads.append((master._RealBlock(s, names), [signals.index(f"{name}.{n}") for n in names]))
        writes = []
        for name, s in slaves.items():
            conns = [c for c in system.connections if c.end_element == name]
            if conns:
                writes.append((master._RealBlock(s, [c.end_connector for c in conns]), [signals.index(c.start) for c in conns]))
        values = np.zeros(len(signals))

        def read_all():
            for block, indices in reads:
                got = block.get()
                for k, i in enumerate(indices):
                    values[i] = got[k]

        def set_all():
            for block, sources in writes:
                block.set([values[i] for i in sources])

        data = np.zeros((n_steps + 1, len(signals) + 1))
        # libcosim's initialize(): in Initialization Mode, N rounds of set inputs / get
        # outputs; then set inputs once more, exitInitializationMode, get outputs.
        read_all()
        for _ in range(len(slaves)):
            set_all()
            read_all()
        set_all()
        for s in slaves.values():
            s.fmu.exitInitializationMode()
        read_all()
        data[0, 0] = system.start_time
        data[0, 1:] = values
        # libcosim's clock: integer ns; doStep gets t = ns / 1e9 and h = t_next - t, both
        # in double (cosim::to_double_time_point / to_double_duration), so h jitters by an
        # ulp around the nominal step. Same arithmetic here -> bitwise the same run.
        start_ns, h_ns = to_ns(system.start_time), to_ns(h)
        for k in range(1, n_steps + 1):
            t = (start_ns + (k - 1) * h_ns) / NS_PER_S
            t_next = (start_ns + k * h_ns) / NS_PER_S
            set_all()
            for s in slaves.values():
                s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            read_all()
            data[k, 0] = t_next
            data[k, 1:] = values
        for s in slaves.values():
            s.free()
    dtype = [("time", float)] + [(s, float) for s in signals]
    return np.rec.fromarrays(data.T, dtype=dtype)
