"""Seeded fuzzer of the shipped FMUs through their C ABI (issue 10).

Two kinds of trial, each run in its own forked subprocess with a time bound, so that a
crash (a signal) or a hang (the alarm fires) is a finding, not the end of the run:

- ``params``: extreme but declared-valid parameters (each Real/Integer parameter with
  probability 1/2 set to its min, its max, a value next to them, or a log-uniform value in
  between), then initialization and steps of random size with inputs at extreme in-range
  values;
- ``sequence``: a random sequence of FMI calls (setup, enter/exit initialization, steps at
  right and wrong communication points, get/set of valid and invalid value references,
  FMU state get/set/serialize/deserialize of intact and damaged buffers, reset, terminate).

A finding is: a crash, a hang past the bound, fmi2OK with a NaN/inf among the Real
outputs, a status outside the FMI enumeration, or fmi2OK where the standard demands an
error (a step before initialization or after terminate, a step at a communication point
other than the instance's time, exitInitialization outside initialization mode).

The FMUs are read with FMPy (``read_model_description``, ``extract``) from ``dist/``;
the binary is called with ctypes. Same seed, same trial: ``--replay KIND SEED``.

    python tests/fuzz_fmi.py --sequences 10000 --params 10000     # the long run
    python tests/fuzz_fmi.py --replay params 1234                 # one trial, in-process
"""

import argparse
import ctypes as C
import math
import os
import pathlib
import random
import signal
import struct
import sys
import time

from fmpy import extract, read_model_description

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = pathlib.Path(os.environ.get("FUZZ_DIST", ROOT / "dist"))
TIME_BOUND_S = 20
OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)


class Callbacks(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", C.c_void_p),
        ("freeMemory", C.c_void_p),
        ("stepFinished", C.c_void_p),
        ("componentEnvironment", C.c_void_p),
    ]


def _quiet_logger(env, name, status, category, message):
    pass


_LOGGER = LOGGER(_quiet_logger)


class Fmu:
    """One FMU of dist/: its variables (from FMPy's reader) and its loaded binary."""

    def __init__(self, path):
        self.path = path
        md = read_model_description(str(path))
        self.md = md
        self.guid = md.guid.encode()
        self.name = md.coSimulation.modelIdentifier
        unzipped = extract(str(path))
        self.lib = C.CDLL(os.path.join(unzipped, "binaries", "linux64", self.name + ".so"))
        lib = self.lib
        P, U, D, I, S = C.c_void_p, C.c_uint, C.c_double, C.c_int, C.c_size_t
        sig = {
            "fmi2Instantiate": (P, [C.c_char_p, I, C.c_char_p, C.c_char_p, C.POINTER(Callbacks), I, I]),
            "fmi2FreeInstance": (None, [P]),
            "fmi2SetupExperiment": (I, [P, I, D, D, I, D]),
            "fmi2EnterInitializationMode": (I, [P]),
            "fmi2ExitInitializationMode": (I, [P]),
            "fmi2Terminate": (I, [P]),
            "fmi2Reset": (I, [P]),
            "fmi2GetReal": (I, [P, C.POINTER(U), S, C.POINTER(D)]),
            "fmi2SetReal": (I, [P, C.POINTER(U), S, C.POINTER(D)]),
            "fmi2GetInteger": (I, [P, C.POINTER(U), S, C.POINTER(I)]),
            "fmi2SetInteger": (I, [P, C.POINTER(U), S, C.POINTER(I)]),
            "fmi2GetFMUstate": (I, [P, C.POINTER(P)]),
            "fmi2SetFMUstate": (I, [P, P]),
            "fmi2FreeFMUstate": (I, [P, C.POINTER(P)]),
            "fmi2SerializedFMUstateSize": (I, [P, P, C.POINTER(S)]),
            "fmi2SerializeFMUstate": (I, [P, P, C.c_char_p, S]),
            "fmi2DeSerializeFMUstate": (I, [P, C.c_char_p, S, C.POINTER(P)]),
            "fmi2DoStep": (I, [P, D, D, I]),
        }
        for fname, (res, args) in sig.items():
            f = getattr(lib, fname)
            f.restype = res
            f.argtypes = args
        v = md.modelVariables
        self.reals = [x for x in v if x.type == "Real"]
        self.real_outputs = [x.valueReference for x in self.reals if x.causality == "output"]
        self.real_params = [x for x in self.reals if x.causality == "parameter"]
        self.int_params = [x for x in v if x.type == "Integer" and x.causality == "parameter"]
        self.real_inputs = [x for x in self.reals if x.causality == "input"]
        self.n_vars = len(v)


def load_all():
    return [Fmu(p) for p in sorted(DIST.glob("*.fmu"))]


class Finding(Exception):
    pass


def extreme(rng, var, nominal):
    """A declared-valid value of `var` at or near the edges of its range."""
    lo = float(var.min) if var.min is not None else -1e300
    hi = float(var.max) if var.max is not None else 1e300
    choice = rng.randrange(6)
    if choice == 0:
        x = lo
    elif choice == 1:
        x = hi
    elif choice == 2:
        x = lo + abs(lo) * 1e-12 + 5e-324
    elif choice == 3:
        x = hi - abs(hi) * 1e-12
    elif choice == 4:
        x = nominal * 10.0 ** rng.uniform(-2, 2)
    else:
        # log-uniform between the magnitudes of the bounds (sign chosen to fit)
        a, b = max(abs(lo), 1e-300), max(abs(hi), 1e-300)
        m = 10.0 ** rng.uniform(math.log10(min(a, b)) - 3, math.log10(max(a, b)))
        x = m if rng.random() < 0.5 or lo >= 0 else -m
    return min(max(x, lo), hi)


class Trial:
    def __init__(self, fmu, rng):
        self.fmu, self.rng, self.lib = fmu, rng, fmu.lib
        self.cb = Callbacks(_LOGGER, None, None, None, None)
        self.c = self.lib.fmi2Instantiate(b"fuzz", 1, fmu.guid, None, C.byref(self.cb), 0, 0)
        if not self.c:
            raise Finding("fmi2Instantiate returned NULL for a valid GUID")
        self.calls = 0

    def status(self, s, what):
        self.calls += 1
        if s not in (OK, WARNING, DISCARD, ERROR, FATAL):
            raise Finding(f"{what}: status {s} is not an fmi2Status")
        return s

    def set_real(self, vr, x):
        vrs, vals = (C.c_uint * 1)(vr), (C.c_double * 1)(x)
        return self.status(self.lib.fmi2SetReal(self.c, vrs, 1, vals), f"fmi2SetReal({vr}, {x})")

    def set_int(self, vr, x):
        vrs, vals = (C.c_uint * 1)(vr), (C.c_int * 1)(x)
        return self.status(self.lib.fmi2SetInteger(self.c, vrs, 1, vals), f"fmi2SetInteger({vr}, {x})")

    def outputs_finite(self, what):
        n = len(self.fmu.real_outputs)
        if n == 0:
            return
        vrs = (C.c_uint * n)(*self.fmu.real_outputs)
        vals = (C.c_double * n)()
        s = self.status(self.lib.fmi2GetReal(self.c, vrs, n, vals), "fmi2GetReal")
        if s == OK:
            bad = [(self.fmu.real_outputs[i], vals[i]) for i in range(n) if not math.isfinite(vals[i])]
            if bad:
                raise Finding(f"fmi2OK with non-finite outputs after {what}: {bad}")

    def step(self, t, h):
        return self.status(self.lib.fmi2DoStep(self.c, t, h, 1), f"fmi2DoStep({t}, {h})")

    def free(self):
        self.lib.fmi2FreeInstance(self.c)


def run_params(fmu, rng, steps=60):
    tr = Trial(fmu, rng)
    for var in fmu.real_params:
        if rng.random() < 0.5:
            nominal = float(var.start) if var.start not in (None, "") else 1.0
            tr.set_real(var.valueReference, extreme(rng, var, nominal or 1.0))
    for var in fmu.int_params:
        if rng.random() < 0.3 and var.min is not None and var.max is not None:
            lo, hi = int(float(var.min)), int(float(var.max))
            tr.set_int(var.valueReference, rng.choice([lo, hi, rng.randint(lo, hi)]))
    tr.status(tr.lib.fmi2SetupExperiment(tr.c, 0, 0.0, 0.0, 0, 0.0), "setup")
    tr.status(tr.lib.fmi2EnterInitializationMode(tr.c), "enter")
    if tr.status(tr.lib.fmi2ExitInitializationMode(tr.c), "exit") != OK:
        tr.free()
        return tr.calls
    tr.outputs_finite("initialization")
    t = 0.0
    for _ in range(steps):
        for var in fmu.real_inputs:
            if rng.random() < 0.3:
                tr.set_real(var.valueReference, extreme(rng, var, 0.01))
        h = rng.choice([1e-3, 1e-3, 1e-4, 1e-2, 0.1, 1.0])
        s = tr.step(t, h)
        if s == OK:
            t += h
            tr.outputs_finite(f"a step to t = {t}")
        else:
            break
    tr.free()
    return tr.calls


def run_sequence(fmu, rng, length=120):
    tr = Trial(fmu, rng)
    lib, c = tr.lib, tr.c
    state = "instantiated"  # as far as the standard lets us know from outside
    t, saved, blob = 0.0, C.c_void_p(), None
    for _ in range(length):
        op = rng.randrange(12)
        if op == 0:
            s = tr.status(lib.fmi2SetupExperiment(c, 0, 0.0, rng.choice([0.0, 0.0, 1.0, 1e6]), 0, 0.0), "setup")
            if s == OK:
                t = None  # the start time may have changed: relearn it on the next step
        elif op == 1:
            s = tr.status(lib.fmi2EnterInitializationMode(c), "enter")
            if s == OK:
                state = "init"
        elif op == 2:
            s = tr.status(lib.fmi2ExitInitializationMode(c), "exit")
            if s == OK and state in ("instantiated", "step", "terminated"):
                raise Finding(f"fmi2ExitInitializationMode OK in state {state}")
            if s == OK:
                state = "step"
                t = None
            elif state == "init":
                state = "unknown"
        elif op in (3, 4, 5):
            h = rng.choice([1e-3, 1e-3, 1e-4, 0.05, 1.0])
            if t is None:
                # learn the instance's time from the only points the FMU may accept
                for guess in (0.0, 1.0, 1e6):
                    if tr.step(guess, h) == OK:
                        if state not in ("step", "unknown"):
                            raise Finding(f"fmi2DoStep OK in state {state}")
                        t = guess + h
                        state = "step"
                        tr.outputs_finite("a step")
                        break
                continue
            if rng.random() < 0.2:
                off = rng.choice([1e-3, 0.5, 1.0, -1e-3])
                s = tr.step(t + off, h)
                if s == OK:
                    raise Finding(f"fmi2DoStep OK at {t + off}, the instance is at {t}")
                continue
            s = tr.step(t, h)
            if s == OK:
                if state in ("instantiated", "init", "terminated"):
                    raise Finding(f"fmi2DoStep OK in state {state}")
                t += h
                tr.outputs_finite("a step")
        elif op == 6:
            n = rng.randint(0, 4)
            vrs = (C.c_uint * max(n, 1))(*[rng.randrange(fmu.n_vars + 3) for _ in range(n)])
            vals = (C.c_double * max(n, 1))(
                *[rng.choice([0.0, 1.0, -1.0, 1e300, -1e300, float("nan"), 1e-300]) for _ in range(n)]
            )
            tr.status(lib.fmi2SetReal(c, vrs, n, vals), "fmi2SetReal")
        elif op == 7:
            if state == "step":
                tr.outputs_finite("fmi2SetReal")
        elif op == 8:
            if tr.status(lib.fmi2GetFMUstate(c, C.byref(saved)), "get state") == OK and saved:
                size = C.c_size_t()
                if tr.status(lib.fmi2SerializedFMUstateSize(c, saved, C.byref(size)), "size") == OK:
                    buf = C.create_string_buffer(size.value)
                    if tr.status(lib.fmi2SerializeFMUstate(c, saved, buf, size.value), "serialize") == OK:
                        blob = bytearray(buf.raw)
        elif op == 9:
            if saved:
                if tr.status(lib.fmi2SetFMUstate(c, saved), "set state") == OK:
                    t, state = None, "unknown"
        elif op == 10:
            if blob is not None:
                data = bytearray(blob)
                if rng.random() < 0.7 and len(data) > 40:
                    for _ in range(rng.randint(1, 4)):
                        data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
                st = C.c_void_p()
                if tr.status(lib.fmi2DeSerializeFMUstate(c, bytes(data), len(data), C.byref(st)), "deserialize") == OK:
                    if tr.status(lib.fmi2SetFMUstate(c, st), "set state") == OK:
                        t, state = None, "unknown"
                    lib.fmi2FreeFMUstate(c, C.byref(st))
        else:
            if rng.random() < 0.5:
                if tr.status(lib.fmi2Terminate(c), "terminate") == OK:
                    state = "terminated"
            else:
                if tr.status(lib.fmi2Reset(c), "reset") == OK:
                    state, t = "instantiated", None
    if saved:
        lib.fmi2FreeFMUstate(c, C.byref(saved))
    tr.free()
    return tr.calls


KINDS = {"params": run_params, "sequence": run_sequence}


def trial(fmus, kind, seed):
    rng = random.Random(f"{kind}:{seed}")
    fmu = fmus[seed % len(fmus)]
    return fmu.name, KINDS[kind](fmu, rng)


def forked(fmus, kind, seed, bound=TIME_BOUND_S):
    """Run one trial in a child process. Returns (finding or None, calls)."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        signal.alarm(bound)
        code, msg = 0, b""
        try:
            name, calls = trial(fmus, kind, seed)
            msg = struct.pack("<q", calls)
        except Finding as e:
            code, msg = 1, str(e).encode()[:4000]
        except Exception as e:  # a fuzzer bug is a finding too: never silent
            code, msg = 2, f"fuzzer exception {e!r}".encode()[:4000]
        os.write(w, msg)
        os._exit(code)
    os.close(w)
    data = b""
    while True:
        chunk = os.read(r, 65536)
        if not chunk:
            break
        data += chunk
    os.close(r)
    _, status = os.waitpid(pid, 0)
    name = fmus[seed % len(fmus)].name
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        what = "hang (over %d s)" % bound if sig == signal.SIGALRM else f"crash (signal {sig})"
        return f"{kind} {seed} {name}: {what}", 0
    code = os.WEXITSTATUS(status)
    if code != 0:
        return f"{kind} {seed} {name}: {data.decode(errors='replace')}", 0
    return None, struct.unpack("<q", data)[0]


def campaign(fmus, sequences, params, first_seed=0, progress=False):
    findings, calls = [], 0
    start = time.time()
    per_fmu = {}
    for kind, count in (("sequence", sequences), ("params", params)):
        for k in range(count):
            seed = first_seed + k
            f, n = forked(fmus, kind, seed)
            calls += n
            name = fmus[seed % len(fmus)].name
            per_fmu[name] = per_fmu.get(name, 0) + 1
            if f:
                findings.append(f)
                print("FINDING", f, flush=True)
            if progress and k % 1000 == 999:
                print(f"{kind}: {k + 1}/{count}, {calls} calls, {len(findings)} findings, "
                      f"{time.time() - start:.0f} s", flush=True)
    return findings, calls, per_fmu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sequences", type=int, default=10000)
    ap.add_argument("--params", type=int, default=10000)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--replay", nargs=2, metavar=("KIND", "SEED"))
    a = ap.parse_args()
    fmus = load_all()
    if a.replay:
        print(trial(fmus, a.replay[0], int(a.replay[1])))
        return
    t0 = time.time()
    findings, calls, per_fmu = campaign(fmus, a.sequences, a.params, a.first_seed, progress=True)
    print(f"{a.sequences} call sequences and {a.params} extreme-parameter runs over "
          f"{len(fmus)} FMUs ({min(per_fmu.values())}-{max(per_fmu.values())} trials each), "
          f"{calls} FMI calls in {time.time() - t0:.0f} s: {len(findings)} findings")
    sys.exit(1 if findings else 0)


if __name__ == "__main__":
    main()
