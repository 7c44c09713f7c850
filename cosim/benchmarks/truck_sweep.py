"""Benchmark of the design-study engine: the truck reference's 118 runs ([Guglielmino 2008] section 7.6
half truck, MR damper + hybrid balance and the passive variants) serially in this process,
then on a Dask LocalCluster, in one invocation. Prints each figure beside its bound.

    .venv/bin/python cosim/benchmarks/truck_sweep.py              # all 118 runs, 2 workers
    .venv/bin/python cosim/benchmarks/truck_sweep.py --runs 6     # a quick check of the script

Speed-up = serial wall time / cluster wall time (cluster start excluded, printed apart).
Engine overhead per run = (cluster wall time x workers - sum of the runs' own times on the
workers) / runs: the time a worker spends on anything but simulating (scheduling, shipping
the system and the metrics, idle at the end), relative to the mean run time. Both need an
otherwise idle machine with as many cores as workers.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from cosim import master, runs, sweep
from cosim.systems import truck

SPEEDUP_BOUND = 1.7
OVERHEAD_BOUND = 0.05


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, help="only the first N of the 118 runs")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--dist", default=str(runs.DIST))
    args = parser.parse_args(argv)

    cases = [c for c in truck.reference_cases() if c.device == "mr"][: args.runs]
    systems = [truck.build(args.dist, c) for c in cases]
    jobs = [(s, truck.record(s) + truck.record_realization(s), "cosim.systems.truck:metrics", False) for s in systems]
    n = len(jobs)
    print(f"{n} truck runs, {os.cpu_count()} cores, {args.workers} workers; load average {os.getloadavg()[0]:.2f}", flush=True)

    fmus = runs.fmus(args.dist)
    started = time.perf_counter()
    serial_metrics, serial_times = [], []
    for system, record, _, _ in jobs:
        t0 = time.perf_counter()
        serial_metrics.append(truck.metrics(master.simulate(system, fmus, record=record)))
        serial_times.append(time.perf_counter() - t0)
    serial = time.perf_counter() - started
    print(f"serial:  {serial:8.1f} s  ({serial / n:.2f} s per run)", flush=True)

    t0 = time.perf_counter()
    client, cluster = sweep.connect(workers=args.workers, quiet=True)
    startup = time.perf_counter() - t0
    try:
        client.wait_for_workers(args.workers)
        # One warm-up task per worker (imports, FMPy), as every long study has paid it early on.
        client.run(lambda: __import__("cosim.master"))
        pool = sweep.SystemPool(client, args.dist, progress=False)
        t0 = time.perf_counter()
        done = pool.map(jobs, label="truck")
        parallel = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    for (m, _, _), s in zip(done, serial_metrics):
        if repr(sorted(m.items())) != repr(sorted(s.items())):  # NaN-safe, bit for bit
            sys.exit("the cluster's metrics differ from the serial run's: not the same computation")
    on_workers = sum(w for _, _, w in done)
    speedup = serial / parallel
    overhead = (parallel * args.workers - on_workers) / n
    mean_run = on_workers / n
    print(f"cluster: {parallel:8.1f} s  on {args.workers} workers (cluster start {startup:.1f} s, not included); "
          f"metrics identical to the serial run's")
    print(f"speed-up            {speedup:6.2f} x   (bound >= {SPEEDUP_BOUND} x: {'yes' if speedup >= SPEEDUP_BOUND else 'NO'})")
    print(f"overhead per run    {overhead:6.3f} s = {100 * overhead / mean_run:5.1f} % of a run's {mean_run:.2f} s "
          f"(bound <= {100 * OVERHEAD_BOUND:.0f} %: {'yes' if overhead <= OVERHEAD_BOUND * mean_run else 'NO'})")
    per_core = 3600.0 / (mean_run + max(overhead, 0.0))
    print(f"throughput          {per_core:6.0f} runs/hour/core of this study "
          f"(mean {mean_run:.2f} s per run on a worker)")
    hours = 100_000 / (100 * per_core)
    print(f"100 000 such runs on a 100-core Dask cluster: {hours:.1f} h ({hours * 60:.0f} min), "
          "at this per-core rate, scheduler limits aside")
    return 0


if __name__ == "__main__":
    sys.exit(main())
