"""Command line of the co-simulation runner (FMPy as the master).

    python -m cosim reference [--out DIR] [--only motorcycle,truck]
        run the seeds' reference comparisons, print our numbers beside the seeds'
    python -m cosim run SYSTEM.ssp [--csv FILE] [--stop T] [--master fmpy|libcosim]
        run any SSP and write every connected signal to CSV
    python -m cosim ssp [--dist DIR]
        write every reference system as DIR/<name>.ssp (the FMUs must be in DIR)

Run it from the `tests/` directory (or with `tests/` on PYTHONPATH).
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
    for name in names:
        started = time.time()
        print(f"\n=== {name} (FMPy master, results in {out / name}) ===", flush=True)
        table = _module(name).reference(run, out / name)
        print(table)
        print(f"[{name}: wall time {time.time() - started:.1f} s]", flush=True)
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


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m cosim", description=__doc__.split("\n")[0])
    parser.add_argument("--dist", default=str(runs.DIST), help="folder with the FMUs (default: dist/)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("reference", help="run the seeds' reference comparisons")
    p.add_argument("--out", default=str(runs.ROOT / "out"))
    p.add_argument("--only", help=f"comma-separated subset of {','.join(MODULES)} (default {','.join(MAIN_JOB)})")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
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
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
