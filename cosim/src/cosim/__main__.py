"""Command line of the co-simulation runner (FMPy as the master).

    python -m cosim reference [--out DIR] [--only motorcycle,truck]
        run the reference comparisons with the publications, print our numbers beside the publications'
    python -m cosim run SYSTEM.ssp [--csv FILE] [--stop T] [--master fmpy|libcosim]
        run any SSP and write every connected signal to CSV
    python -m cosim ssp [--dist DIR]
        write every reference system as DIR/<name>.ssp (the FMUs must be in DIR)
    python -m cosim sweep STUDY.toml [--out FILE.parquet] [--scheduler ADDRESS] [--workers N]
        run a design study on Dask (cosim/src/cosim/study.py describes the file format)

Installed as the `cosim` command (`pip install -e cosim`; scripts/python-env.sh does it).
"""

from __future__ import annotations

import argparse
import importlib
import pathlib
import sys
import time

from . import master, runs, ssp
from .systems import MAIN_JOB, MODULES


def _module(name):
    return importlib.import_module(f"cosim.systems.{name}")


def all_systems(dist):
    out = {}
    for name in MODULES:
        for key, system in _module(name).systems(dist).items():
            if key in out:
                raise ValueError(f"system name {key} defined twice")
            out[key] = system
    return out


def write_ssps(dist: pathlib.Path):
    written = []
    for name, system in sorted(all_systems(dist).items()):
        path = ssp.write_ssp(system, dist, dist / f"{name}.ssp")
        written.append(path)
    return written


def cmd_reference(args):
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run = runs.fmpy_runner(args.dist, progress=not args.quiet)
    names = args.only.split(",") if args.only else list(MAIN_JOB)
    client = cluster = None
    if not args.serial:
        # The runs of a reference go to the design-study engine's cluster, all at once.
        from . import sweep

        client, cluster = sweep.connect(args.scheduler, args.workers, quiet=True)
        run.pool = sweep.SystemPool(client, args.dist, progress=not args.quiet)
        print(f"[Dask: {len(client.nthreads())} workers, {sum(client.nthreads().values())} threads]", flush=True)
    try:
        for name in names:
            started = time.time()
            print(f"\n=== {name} (FMPy master, results in {out / name}) ===", flush=True)
            table = _module(name).reference(run, out / name)
            print(table)
            print(f"[{name}: wall time {time.time() - started:.1f} s]", flush=True)
    finally:
        if client is not None:
            client.close()
            if cluster is not None:
                cluster.close()
    return 0


def cmd_run(args):
    path = pathlib.Path(args.ssp)
    started = time.time()
    if args.master == "libcosim":
        from . import libcosim_master

        result = libcosim_master.simulate_ssp(path, stop_time=args.stop)
    else:
        result = master.simulate_ssp(path, stop_time=args.stop, progress=True, clock=args.clock)
    csv_path = pathlib.Path(args.csv or path.with_suffix(".csv").name)
    runs.write_csv(result, csv_path)
    print(f"{path.name}: {len(result)} samples, {len(result.dtype.names) - 1} signals -> {csv_path} "
          f"({time.time() - started:.1f} s with {args.master})")
    return 0


def cmd_ssp(args):
    for path in write_ssps(pathlib.Path(args.dist)):
        print(path)
    return 0


def cmd_sweep(args):
    from . import study, sweep

    try:
        name, out, table, stats = sweep.run_file(args.study, pathlib.Path(args.dist), out=args.out, scheduler=args.scheduler,
                                                 workers=args.workers, progress=not args.quiet)
    except study.StudyError as e:
        print(f"cosim sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: the finished runs are kept; the same command runs only the missing ones", file=sys.stderr)
        return 130
    print(sweep.summary(name, out, stats))
    if args.report:
        from . import tradeoff

        print(f"report: {tradeoff.write_report(args.study, out, args.report)}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="cosim", description=__doc__.split("\n")[0])
    parser.add_argument("--dist", default=str(runs.DIST), help="folder with the FMUs (default: dist/)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("reference", help="run the reference comparisons with the publications")
    p.add_argument("--out", default=str(runs.ROOT / "out"))
    p.add_argument("--only", help=f"comma-separated subset of {','.join(MODULES)} (default {','.join(MAIN_JOB)})")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--serial", action="store_true", help="run in this process, one run at a time (no Dask)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: $DASK_SCHEDULER_ADDRESS, "
                   "else a LocalCluster with one worker process per core)")
    p.add_argument("--workers", type=int, help="worker processes of the LocalCluster (default: one per core)")
    p.set_defaults(func=cmd_reference)
    p = sub.add_parser("run", help="run one SSP")
    p.add_argument("ssp")
    p.add_argument("--csv")
    p.add_argument("--stop", type=float)
    p.add_argument("--master", choices=("fmpy", "libcosim"), default="fmpy")
    p.add_argument("--clock", choices=master.CLOCKS, default="exact",
                   help="fmpy master: t = k*h (exact) or t += h with OMSimulator's tiny last step (accumulate)")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("ssp", help="write every reference system as an SSP into --dist")
    p.set_defaults(func=cmd_ssp)
    p = sub.add_parser("sweep", help="run a design study (a TOML study file) on Dask")
    p.add_argument("study")
    p.add_argument("--out", help="result file (default: the study file's name with .parquet)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: $DASK_SCHEDULER_ADDRESS, "
                   "else a LocalCluster with one worker process per core)")
    p.add_argument("--workers", type=int, help="worker processes of the LocalCluster (default: one per core)")
    p.add_argument("--report", help="also write the trade-off HTML report into this folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
