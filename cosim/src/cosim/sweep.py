"""The design-study engine: a study's runs on Dask distributed, results in Parquet.

* One task per run, named by the run's content key (`study.content_key`). The client keeps
  a bounded window of tasks in flight (a 100 000-run study does not flood the scheduler).
* Nothing twice: a result file already holding a key is not run again; results are
  appended in small Parquet parts while the study runs (at most `FLUSH_SECONDS` of work is
  lost to a killed client) and merged into the one result file at the end.
* Nothing lost: a worker that dies mid-run has its task rescheduled by the Dask scheduler on
  another worker (Dask's `allowed-failures` retries); the client writes a key only once.
* A run that fails (an FMU refusing a parameter, a step that fails, a metric that is not
  finite) is a row with status "failed" and the FMU's own log messages; the study goes on.

The SSP and any swapped FMU travel to the workers once (`Client.scatter`, by content), so a
cluster needs the `cosim` package installed but no shared file system.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import pathlib
import sys
import tempfile
import time
import traceback

import numpy as np

from . import study as study_module

FLUSH_SECONDS = 2.0
STATUS_OK, STATUS_FAILED = "ok", "failed"
# Columns every row has (parameters and metrics follow, named as in the study file).
BASE_COLUMNS = ("key", "study", "series", "design", "seed", "status", "error", "wall_s", "worker", "ssp", "ssp_sha256", "fmu_sha256")


# ---------------------------------------------------------------------------------------
# On the worker.

_extracted = {}  # content hash -> local path, per worker process


def _local_file(sha, data, suffix):
    """The file with content `data` (its SHA-256 `sha`) on this worker, written once."""
    if sha not in _extracted:
        root = pathlib.Path(tempfile.gettempdir()) / f"cosim-sweep-{os.getpid()}"
        root.mkdir(parents=True, exist_ok=True)
        path = root / f"{sha}{suffix}"
        path.write_bytes(data)
        _extracted[sha] = path
    return _extracted[sha]


def _ssp_fmus(ssp_sha, ssp_path):
    """The FMUs inside the SSP, unpacked once per worker."""
    from . import ssp

    tag = f"fmus:{ssp_sha}"
    if tag not in _extracted:
        d = ssp_path.parent / f"{ssp_sha}.fmus"
        d.mkdir(exist_ok=True)
        _extracted[tag] = ssp.extract_fmus(ssp_path, d)
    return _extracted[tag]


def _statistic(values, stat):
    x = np.asarray(values, dtype=float)
    if stat == "final":
        return float(x[-1])
    if x.size == 0:
        return math.nan
    return float({
        "rms": lambda: np.sqrt(np.mean(x * x)),
        "mean": lambda: np.mean(x),
        "std": lambda: np.std(x),
        "min": lambda: np.min(x),
        "max": lambda: np.max(x),
        "maxabs": lambda: np.max(np.abs(x)),
    }[stat]())


def execute(run: dict, blobs: dict) -> dict:
    """Run one simulation; never raises for a failure of the run itself (that is a row).

    `run`: a `study.Run` as a dict; `blobs`: {sha256: bytes} of the SSP and swapped FMUs."""
    from . import master, ssp

    started = time.perf_counter()
    row = {"key": run["key"], "status": STATUS_OK, "error": "", "worker": f"{os.uname().nodename}:{os.getpid()}"}
    log = io.StringIO()
    try:
        ssp_path = _local_file(run["ssp_sha256"], blobs[run["ssp_sha256"]], ".ssp")
        fmus = dict(_ssp_fmus(run["ssp_sha256"], ssp_path))
        system = ssp.read_ssp(ssp_path)
        for comp, sha in run["swap_sha256"].items():
            name = f"{sha}.fmu"
            fmus[name] = _local_file(sha, blobs[sha], ".fmu")
            system.component(comp).fmu = name
        for name, value in run["parameters"].items():
            comp, variable = name.split(".", 1)
            system.component(comp).parameters[variable] = value
        metrics = [study_module.Metric.parse(m) for m in run["metrics"]]
        record = []
        for m in metrics:
            if m.signal not in record:
                record.append(m.signal)
        # FMPy's default logger prints the FMU's messages ("[ERROR] ...") to stdout: keep
        # them for the row (one run at a time per worker process: threads_per_worker = 1).
        with contextlib.redirect_stdout(log):
            result = master.simulate(system, fmus, record=record, stop_time=run["stop_time"])
        t = np.asarray(result["time"])
        window = t >= run["metrics_from"] - 1e-12
        for m in metrics:
            values = result[m.signal] if m.statistic == "final" else np.asarray(result[m.signal])[window]
            row[m.text] = _statistic(values, m.statistic)
        bad = [m.text for m in metrics if not math.isfinite(row[m.text])]
        if bad:
            row["status"] = STATUS_FAILED
            row["error"] = f"not finite (diverged?): {', '.join(bad)}"
    except Exception as e:  # noqa: BLE001 - every failure of a run is a result row
        row["status"] = STATUS_FAILED
        messages = log.getvalue().strip()
        row["error"] = f"{type(e).__name__}: {e}" + (f"\n{messages}" if messages else "")
        if not messages and not isinstance(e, (KeyError, ValueError)):
            row["error"] += "\n" + traceback.format_exc(limit=3)
    row["wall_s"] = time.perf_counter() - started
    return row


# ---------------------------------------------------------------------------------------
# Results (Parquet).


def _parts_dir(out: pathlib.Path):
    return out.with_name(out.name + ".parts")


def read_results(out):
    """Every row of a study's result file and its unmerged parts, as a pyarrow Table (or None)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = pathlib.Path(out)
    tables = []
    if out.exists():
        tables.append(pq.read_table(out))
    parts = _parts_dir(out)
    if parts.is_dir():
        for p in sorted(parts.glob("*.parquet")):
            try:
                tables.append(pq.read_table(p))
            except Exception:  # noqa: BLE001 - a part a killed client left half written
                pass
    if not tables:
        return None
    return pa.concat_tables(tables, promote_options="permissive")


def _done_keys(out):
    table = read_results(out)
    return set() if table is None else set(table.column("key").to_pylist())


class _Writer:
    """Appends rows as Parquet parts; `merge()` writes the one result file, each key once."""

    def __init__(self, out: pathlib.Path):
        self.out = out
        self.parts = _parts_dir(out)
        self.pending = []
        self.last = time.monotonic()
        self.count = len(list(self.parts.glob("*.parquet"))) if self.parts.is_dir() else 0

    def add(self, row):
        self.pending.append(row)
        if time.monotonic() - self.last > FLUSH_SECONDS:
            self.flush()

    def flush(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.last = time.monotonic()
        if not self.pending:
            return
        self.parts.mkdir(parents=True, exist_ok=True)
        # Every column any row has (a failed row has no metrics; from_pylist alone would
        # take the first row's keys).
        columns = list(BASE_COLUMNS)
        for row in self.pending:
            columns += [k for k in row if k not in columns]
        table = pa.table({c: [row.get(c) for row in self.pending] for c in columns})
        tmp = self.parts / f".part-{self.count:06d}.tmp"
        pq.write_table(table, tmp)
        tmp.rename(self.parts / f"part-{self.count:06d}.parquet")  # atomic: no half part is read
        self.count += 1
        self.pending = []

    def merge(self):
        import pyarrow.parquet as pq
        import pyarrow.compute as pc

        self.flush()
        table = read_results(self.out)
        if table is None:
            return None
        # Each key once (a part and the merged file can overlap only if a merge was cut short).
        keys = table.column("key").to_pylist()
        first = {}
        for i, k in enumerate(keys):
            first.setdefault(k, i)
        if len(first) != len(keys):
            table = table.take(sorted(first.values()))
        order = pc.sort_indices(table, sort_keys=[("series", "ascending"), ("key", "ascending")])
        table = table.take(order)
        tmp = self.out.with_name(self.out.name + ".tmp")
        pq.write_table(table, tmp)
        tmp.rename(self.out)
        if self.parts.is_dir():
            for p in self.parts.iterdir():
                p.unlink()
            self.parts.rmdir()
        return table


# ---------------------------------------------------------------------------------------
# The client.


def _static_columns(run: study_module.Run, ssp_sha, fmu_shas):
    row = {"key": run.key, "study": run.study, "series": run.series, "design": json.dumps(run.design, sort_keys=True), "seed": run.seed,
           "ssp": pathlib.Path(run.ssp).name, "ssp_sha256": ssp_sha, "fmu_sha256": json.dumps(fmu_shas, sort_keys=True)}
    for name, value in run.design.items():
        row[name] = value
    for name, value in run.parameters.items():
        if name not in row:
            row[name] = study_module._plain(value)
    return row


def _fmu_hashes(run, ssp_path):
    """SHA-256 of every FMU the run uses: the SSP's embedded ones, or the swapped-in files."""
    import zipfile
    import hashlib

    from . import ssp as ssp_module

    system = ssp_module.read_ssp(ssp_path)
    shas = {}
    with zipfile.ZipFile(ssp_path) as z:
        for c in system.components:
            if c.name in run.fmus:
                path = pathlib.Path(run.fmus[c.name])
                shas[c.name] = {"fmu": path.name, "sha256": study_module.sha256_file(path)}
            else:
                shas[c.name] = {"fmu": c.fmu, "sha256": hashlib.sha256(z.read(f"resources/{c.fmu}")).hexdigest()}
    return shas


def connect(scheduler=None, workers=None, quiet=False):
    """A Dask client: on `scheduler` (or $DASK_SCHEDULER_ADDRESS), else on a new LocalCluster
    with one single-threaded worker process per core (`workers` to choose)."""
    import dask
    from distributed import Client, LocalCluster

    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        return Client(address), None
    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.worker.daemon": False}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",  # any free port: several clusters may run on one machine
                               silence_logs=40 if quiet else 30)
    return Client(cluster), cluster


class Progress:
    """done / failed / rate / ETA on a tqdm bar (stderr)."""

    def __init__(self, total, already, label, enabled=True):
        from tqdm import tqdm

        self.failed = 0
        self.bar = tqdm(total=total, initial=already, desc=label, unit="run", disable=not enabled,
                        file=sys.stderr, dynamic_ncols=True, mininterval=1.0, smoothing=0.1)

    def update(self, row):
        if row["status"] != STATUS_OK:
            self.failed += 1
            self.bar.set_postfix(failed=self.failed, refresh=False)
        self.bar.update(1)

    def close(self):
        self.bar.close()


def run_study(runs, out, client, progress=True, label="sweep", window=None, on_row=None):
    """Run every `study.Run` whose key `out` does not hold yet; returns (table, stats).

    `on_row(row)` is called for each new row (tests use it to kill a worker mid-study)."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = _done_keys(out)
    todo = [r for r in runs if r.key not in done]
    writer = _Writer(out)
    stats = {"total": len(runs), "skipped": len(runs) - len(todo), "ran": 0, "failed": 0, "wall_s": 0.0,
             "run_s": 0.0}
    bar = Progress(len(runs), len(runs) - len(todo), label, enabled=progress)
    started = time.perf_counter()
    static, in_flight = {}, set()
    try:
        if todo:
            from distributed import as_completed

            # The SSPs and swapped FMUs once per content, shipped to every worker.
            files = {}
            for r in todo:
                ssp_sha = study_module.sha256_file(r.ssp)
                files[ssp_sha] = r.ssp
                for path in r.fmus.values():
                    files[study_module.sha256_file(path)] = path
            scattered = {sha: client.scatter(pathlib.Path(p).read_bytes(), broadcast=True, hash=False)
                         for sha, p in files.items()}
            fmu_cache = {}
            n_threads = sum(client.nthreads().values()) or 1
            window = window or max(16, 4 * n_threads)
            queue = list(reversed(todo))

            def submit():
                r = queue.pop()
                ssp_sha = study_module.sha256_file(r.ssp)
                swap = {c: study_module.sha256_file(p) for c, p in r.fmus.items()}
                cache_key = (r.ssp, tuple(sorted(r.fmus.items())))
                if cache_key not in fmu_cache:
                    fmu_cache[cache_key] = _fmu_hashes(r, r.ssp)
                static[r.key] = _static_columns(r, ssp_sha, fmu_cache[cache_key])
                spec = {"key": r.key, "ssp_sha256": ssp_sha, "swap_sha256": swap, "parameters": r.parameters,
                        "stop_time": r.stop_time, "metrics_from": r.metrics_from, "metrics": r.metrics}
                needed = {ssp_sha: scattered[ssp_sha], **{s: scattered[s] for s in swap.values()}}
                # pure=False + the content key as the task name: a rerun of the same key on
                # another client is still executed (results live in Parquet, not the cluster).
                future = client.submit(execute, spec, needed, key=f"cosim-run-{r.key}", pure=False, retries=1)
                in_flight.add(future)
                return future

            pending = as_completed([submit() for _ in range(min(window, len(queue)))])
            for future in pending:
                row = future.result()
                in_flight.discard(future)
                future.release()
                row = {**static.pop(row["key"]), **row}
                writer.add(row)
                stats["ran"] += 1
                stats["run_s"] += row["wall_s"]
                if row["status"] != STATUS_OK:
                    stats["failed"] += 1
                bar.update(row)
                if on_row is not None:
                    on_row(row)
                if queue:
                    pending.add(submit())
    finally:
        if in_flight:  # interrupted: what was still running is not recorded, so it stops
            client.cancel(list(in_flight))
        bar.close()
        stats["wall_s"] = time.perf_counter() - started
        table = writer.merge()
    return table, stats


def run_file(path, dist, out=None, scheduler=None, workers=None, progress=True):
    """Load a study file and run it (the `cosim sweep` command)."""
    name, runs = study_module.load(path, dist)
    out = pathlib.Path(out) if out else pathlib.Path(path).with_suffix(".parquet")
    if not {r.key for r in runs} - _done_keys(out):  # nothing missing: no cluster needed
        table, stats = run_study(runs, out, client=None, progress=progress, label=name)
        return name, out, table, stats
    client, cluster = connect(scheduler, workers, quiet=True)
    try:
        table, stats = run_study(runs, out, client, progress=progress, label=name)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return name, out, table, stats


def summary(name, out, stats):
    ran = stats["ran"]
    per_run = stats["run_s"] / ran if ran else 0.0
    return (f"{name}: {stats['total']} runs, {stats['skipped']} already in {out}, {ran} ran "
            f"({stats['failed']} failed) in {stats['wall_s']:.1f} s wall, {per_run:.2f} s per run on a worker")


# ---------------------------------------------------------------------------------------
# Systems built in Python (the reference modules) on the same cluster.


def _run_system(system, record, fmu_dir, metrics_function, keep):
    """On a worker: simulate `system` with the FMUs of `fmu_dir`; returns (metrics or None,
    the record array if `keep` or there is no metrics function, wall time)."""
    import importlib

    from . import master, runs

    started = time.perf_counter()
    result = master.simulate(system, runs.fmus(fmu_dir), record=record)
    metrics = None
    if metrics_function:
        module, function = metrics_function.split(":")
        metrics = getattr(importlib.import_module(module), function)(result)
    return metrics, (result if keep or not metrics_function else None), time.perf_counter() - started


class SystemPool:
    """Runs many `ssp.System`s at once on a Dask client, the metrics computed where the run
    happened (only the few records a caller keeps for plots travel back).

    The reference modules use it through `run.pool` (see `runs.fmpy_runner`); the FMU
    folder must be readable by the workers (a LocalCluster's are)."""

    def __init__(self, client, fmu_dir, progress=True):
        self.client, self.fmu_dir, self.progress = client, str(pathlib.Path(fmu_dir).resolve()), progress

    def map(self, jobs, label="runs"):
        """`jobs`: [(system, record, "module:function" or None, keep)] -> [(metrics, result, wall)]
        in the same order."""
        from distributed import as_completed

        futures = [self.client.submit(_run_system, system, list(record), self.fmu_dir, fn, keep, pure=False,
                                      key=f"cosim-system-{system.name}-{k}")
                   for k, (system, record, fn, keep) in enumerate(jobs)]
        index = {f.key: k for k, f in enumerate(futures)}
        out = [None] * len(futures)
        bar = Progress(len(futures), 0, label, enabled=self.progress)
        try:
            for future in as_completed(futures):
                out[index[future.key]] = future.result()  # a failing reference run stops the job
                bar.update({"status": STATUS_OK})
        finally:
            bar.close()
        return out
