"""Running systems built from the FMUs in dist/, with one master or the other."""

from __future__ import annotations

import csv
import sys
import time
import pathlib

import numpy as np

from . import master, ssp

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = ROOT / "dist"


def fmus(dist=DIST):
    """File name -> path of every FMU in `dist`."""
    return {p.name: p for p in sorted(pathlib.Path(dist).glob("*.fmu"))}


def fmpy_runner(dist=DIST, progress=False):
    """`run(system, record=())` with our FMPy master on the FMUs of `dist`."""
    available = fmus(dist)

    def run(system: ssp.System, record=()):
        return master.simulate(system, available, record=record, progress=progress)

    return run


def write_csv(result, path: pathlib.Path):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(result.dtype.names)
        for row in result:
            w.writerow([repr(float(x)) for x in row])


def rms(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def timed_run(run, system, record=(), label=None):
    """`run(system, record)`, with one progress line (name, wall time) on stderr."""
    started = time.time()
    result = run(system, record=record)
    print(f"  {label or system.name}: {time.time() - started:.1f} s", file=sys.stderr, flush=True)
    return result
