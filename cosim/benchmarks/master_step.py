"""Benchmark of the FMPy runner's own cost per communication step, beside its bound.

    .venv/bin/python cosim/benchmarks/master_step.py                      # Truck_hb100_gravel15
    .venv/bin/python cosim/benchmarks/master_step.py dist/Seat_fuzzyVSC.ssp --seconds 5

Runs a shipped SSP with `master.simulate` (the FMUs of the archive itself; per step, the
set-up taken out) and, in the same
process, the bound: a loop making exactly the FMI calls one step of that run makes (every
fmiXDoStep, every get and set of the run's blocks, through the same C functions and
buffers) with no bookkeeping between them. The bound is what any master built on FMPy's
ctypes functions pays for these FMUs; the runner's figure beside it is what its exchange
(values from outputs to inputs, recording) adds. Interleaved rounds, fastest kept.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import tempfile
import time

from cosim import master, ssp


def bound_per_step(system, fmus, steps):
    """Seconds per step of the FMI calls alone (instances set up as the runner does)."""
    unzip_root = pathlib.Path(tempfile.mkdtemp(prefix="cosim-bench-"))
    slaves = {c.name: master._Slave(c, fmus[c.fmu], unzip_root) for c in system.components}
    for s in slaves.values():
        s.instantiate(system.start_time, system.stop_time)
    order = master._order(slaves, system.connections)
    signals = master.recorded_signals(system)
    calls = []
    for name in order:
        conns = [c for c in system.connections if c.end_element == name]
        if conns:
            block = master._RealBlock(slaves[name], [c.end_connector for c in conns])
            calls.append((block.set_call, block.args))
        names = [sig.split(".", 1)[1] for sig in signals if sig.split(".", 1)[0] == name]
        for block, _ in master._read_blocks(slaves[name], names) if names else ():
            calls.append((block.get_call if isinstance(block, master._RealBlock) else block.call, block.args))
    steppers = [master._Stepper(slaves[name]) for name in order]
    h, t = system.step_size, system.start_time
    started = time.perf_counter()
    for k in range(steps):
        for stepper in steppers:
            stepper.call(stepper.component, t, h, *stepper.tail)
        for call, args in calls:
            call(*args)
        t = system.start_time + (k + 1) * h
    elapsed = time.perf_counter() - started
    for s in slaves.values():
        s.free()
    return elapsed / steps


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("ssp", nargs="?", default="dist/Truck_hb100_gravel15.ssp")
    parser.add_argument("--seconds", type=float, default=12.0, help="simulated time per round")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    system = ssp.read_ssp(args.ssp)
    steps = int(round(args.seconds / system.step_size))
    stop = system.start_time + steps * system.step_size
    with tempfile.TemporaryDirectory(prefix="ssp-") as d:
        fmus = ssp.extract_fmus(pathlib.Path(args.ssp), pathlib.Path(d))
        def run(stop_time):
            started = time.perf_counter()
            master.simulate(system, fmus, stop_time=stop_time)
            return time.perf_counter() - started

        runner, bound = [], []
        for _ in range(args.rounds):
            # Per step without the set-up (extracting, loading, instantiating): a run of one
            # step subtracted from a run of all of them.
            whole, one = run(stop), run(system.start_time + system.step_size)
            runner.append((whole - one) / (steps - 1))
            bound.append(bound_per_step(system, fmus, steps))
    load = os.getloadavg()[0]
    print(f"{system.name}: {len(system.components)} FMUs, {steps} steps of {system.step_size * 1e3:g} ms per round, "
          f"{args.rounds} rounds, load {load:.1f}")
    print(f"  FMPy runner (master.simulate, set-up excluded): {min(runner) * 1e6:8.1f} us per step")
    print(f"  bound (the same FMI calls, nothing between):    {min(bound) * 1e6:8.1f} us per step")
    print(f"  ratio {min(runner) / min(bound):.2f}; one simulated second {min(runner) / system.step_size:.3f} s "
          f"({system.step_size / min(runner):.1f}x real time)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
