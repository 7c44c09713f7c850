"""The design-study engine (`cosim sweep`) on a real Dask LocalCluster with 2 worker processes.

Small on purpose (CI time): a quarter car on a random road, 1-2 s of simulated time per run.
A worker process killed mid-study, an interrupted study resumed, a parameter an FMU refuses.
"""

import hashlib
import json
import os
import signal
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import DIST
from cosim import ssp, study, sweep
from cosim.systems import quarter_car

distributed = pytest.importorskip("distributed")

STUDY = """
name = "small"
ssp = "QC_passive.ssp"
stop_time = {stop}
metrics_from = 0.2
design = "zip"
metrics = ["plant.body.aw", "plant.front.f_tyre_rms", "rms(plant.front.f_tyre_dyn)", "maxabs(plant.front.deflection)"]
[set]
"plant.metrics_start" = 0.2
[seeds]
parameters = ["road.seed"]
count = {seeds}
[parameters]
"damper.c_bound" = {values}
"damper.c_rebound" = {values}
"""


@pytest.fixture(scope="module")
def ssp_dir(tmp_path_factory, dist):
    d = tmp_path_factory.mktemp("sweep")
    ssp.write_ssp(quarter_car.build("random", "passive"), dist, d / "QC_passive.ssp")
    ssp.write_ssp(quarter_car.build("random", "skyhookcont"), dist, d / "QC_skyhookcont.ssp")
    return d


@pytest.fixture(scope="module")
def client():
    c, cluster = sweep.connect(workers=2, quiet=True)
    yield c
    c.close()
    cluster.close()


def _study(directory, name, stop=1.0, seeds=2, values=(1000.0, 2500.0, 6000.0)):
    text = STUDY.format(stop=stop, seeds=seeds, values=list(values))
    path = directory / f"{name}.toml"
    path.write_text(text)
    return study.load(path, DIST)


def test_designs_expand_as_specified(ssp_dir, tmp_path):
    doc = {
        "ssp": str(ssp_dir / "QC_passive.ssp"), "metrics": ["plant.body.aw"],
        "series": [
            {"name": "grid", "parameters": {"damper.c_bound": [1.0, 2.0, 3.0], "damper.c_rebound": {"min": 1.0, "max": 100.0, "num": 3, "log": True}}},
            {"name": "zip", "design": "zip", "parameters": {"damper.c_bound": [1.0, 2.0], "damper.c_rebound": [3.0, 4.0]}},
            {"name": "lhs", "design": "lhs", "samples": 10, "design_seed": 3,
             "parameters": {"damper.c_bound": {"min": 0.0, "max": 10.0}, "damper.c_rebound": {"min": 0.0, "max": 1.0}}},
            {"name": "scaled", "parameters": {"damping": {"values": [0.5, 2.0], "scales": {"damper.c_bound": 100.0, "damper.c_rebound": 300.0}}},
             "seeds": {"parameters": ["road.seed"], "values": [7, 8]}},
        ],
    }
    _, runs = study.expand(doc, tmp_path, DIST)
    by = {}
    for r in runs:
        by.setdefault(r.series, []).append(r)
    assert len(by["grid"]) == 9
    assert sorted({r.parameters["damper.c_rebound"] for r in by["grid"]}) == pytest.approx([1.0, 10.0, 100.0])
    assert [(r.parameters["damper.c_bound"], r.parameters["damper.c_rebound"]) for r in by["zip"]] == [(1.0, 3.0), (2.0, 4.0)]
    # Latin hypercube: one sample in each tenth of every range.
    for name, hi in (("damper.c_bound", 10.0), ("damper.c_rebound", 1.0)):
        strata = sorted(int(r.parameters[name] / hi * 10) for r in by["lhs"])
        assert strata == list(range(10))
    assert {(r.parameters["damper.c_bound"], r.parameters["damper.c_rebound"], r.parameters["road.seed"]) for r in by["scaled"]} == {
        (50.0, 150.0, 7), (50.0, 150.0, 8), (200.0, 600.0, 7), (200.0, 600.0, 8)}
    # Content keys: stable, and different for every run.
    _, again = study.expand(doc, tmp_path, DIST)
    assert [r.key for r in runs] == [r.key for r in again]
    assert len({r.key for r in runs}) == len(runs)


def test_bad_study_files_are_refused_with_the_key_named(ssp_dir, tmp_path):
    base = {"ssp": str(ssp_dir / "QC_passive.ssp"), "metrics": ["plant.body.aw"]}
    with pytest.raises(study.StudyError, match="design 'sobol'"):
        study.expand({**base, "design": "sobol", "parameters": {"damper.c_bound": [1.0]}}, tmp_path, DIST)
    with pytest.raises(study.StudyError, match="no component 'dampr'"):
        study.expand({**base, "parameters": {"dampr.c_bound": [1.0]}}, tmp_path, DIST)
    with pytest.raises(study.StudyError, match="unknown statistic 'median'"):
        study.expand({**base, "metrics": ["median(plant.body.a)"]}, tmp_path, DIST)
    with pytest.raises(study.StudyError, match="zip design needs lists of one length"):
        study.expand({**base, "design": "zip", "parameters": {"damper.c_bound": [1.0], "damper.c_rebound": [1.0, 2.0]}}, tmp_path, DIST)


def test_small_study_on_two_workers(ssp_dir, client, tmp_path):
    name, runs = _study(ssp_dir, "small")
    assert len(runs) == 6
    out = tmp_path / "small.parquet"
    table, stats = sweep.run_study(runs, out, client, progress=False)
    rows = pq.read_table(out).to_pylist()
    assert stats["ran"] == 6 and stats["failed"] == 0
    assert sorted(r["key"] for r in rows) == sorted(r.key for r in runs)
    assert {r["status"] for r in rows} == {"ok"}
    assert len({r["worker"] for r in rows}) == 2, "both worker processes ran"
    for r in rows:
        assert np.isfinite(r["plant.body.aw"]) and r["plant.body.aw"] > 0
        assert r["rms(plant.front.f_tyre_dyn)"] > 0 and r["wall_s"] > 0
        # The FMUs used are the released ones, byte for byte.
        for comp, entry in json.loads(r["fmu_sha256"]).items():
            assert entry["sha256"] == hashlib.sha256((DIST / entry["fmu"]).read_bytes()).hexdigest(), comp
    # Harder damping: more tyre force on this road, and the seed changes the road.
    by = {(r["seed"], r["damper.c_bound"]): r for r in rows}
    assert by[(1, 6000.0)]["rms(plant.front.f_tyre_dyn)"] != by[(2, 6000.0)]["rms(plant.front.f_tyre_dyn)"]
    # A second invocation finds everything done and runs nothing.
    _, stats = sweep.run_study(runs, out, client, progress=False)
    assert stats["ran"] == 0 and stats["skipped"] == 6


def test_a_killed_worker_loses_nothing_and_repeats_nothing(ssp_dir, client, tmp_path):
    name, runs = _study(ssp_dir, "kill", stop=2.0, seeds=3, values=(800.0, 1500.0, 3000.0))
    pids = client.run(os.getpid)
    killed = {}

    def kill_a_busy_worker(row):
        if killed:
            return
        # A worker that is running a task right now (not the one that just finished).
        for _ in range(100):
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                break
            time.sleep(0.02)
        address = busy[0]
        killed["pid"], killed["tasks"] = pids[address], list(client.processing()[address])
        os.kill(pids[address], signal.SIGKILL)

    out = tmp_path / "kill.parquet"
    _, stats = sweep.run_study(runs, out, client, progress=False, on_row=kill_a_busy_worker)
    rows = pq.read_table(out).to_pylist()
    assert killed and killed["tasks"], "no worker was killed while running a task"
    keys = [r["key"] for r in rows]
    assert sorted(keys) == sorted(r.key for r in runs), "every run exactly once"
    assert {r["status"] for r in rows} == {"ok"}
    survivors = {r["worker"] for r in rows if r["key"] in {k.removeprefix("cosim-run-") for k in killed["tasks"]}}
    assert all(not w.endswith(f":{killed['pid']}") for w in survivors), "the killed worker's runs were redone elsewhere"
    # The cluster is back to two workers (the nanny restarted the killed one).
    client.wait_for_workers(2, timeout=60)


def test_an_interrupted_study_resumes_with_only_the_missing_runs(ssp_dir, client, tmp_path):
    name, runs = _study(ssp_dir, "resume", seeds=3)
    out = tmp_path / "resume.parquet"
    seen = []

    def interrupt(row):
        seen.append(row["key"])
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep.run_study(runs, out, client, progress=False, on_row=interrupt)
    first = [r["key"] for r in pq.read_table(out).to_pylist()]
    assert sorted(first) == sorted(seen), "the rows that arrived before Ctrl-C are kept"
    resumed = []
    _, stats = sweep.run_study(runs, out, client, progress=False, on_row=lambda row: resumed.append(row["key"]))
    assert stats["skipped"] == 3 and stats["ran"] == len(runs) - 3
    assert not set(resumed) & set(first), "no run repeated"
    rows = pq.read_table(out).to_pylist()
    assert sorted(r["key"] for r in rows) == sorted(r.key for r in runs)


def test_a_refused_parameter_is_a_failed_row_with_the_fmus_message(ssp_dir, client, tmp_path):
    name, runs = _study(ssp_dir, "refused", seeds=1, values=(1000.0, -5.0, 2000.0))
    out = tmp_path / "refused.parquet"
    _, stats = sweep.run_study(runs, out, client, progress=False)
    rows = {r["damper.c_bound"]: r for r in pq.read_table(out).to_pylist()}
    assert stats["ran"] == 3 and stats["failed"] == 1
    bad = rows[-5.0]
    assert bad["status"] == "failed"
    # The FMU's own log message, naming the variable and its bound.
    assert "value -5 for 'c_bound' is below its minimum 0" in bad["error"], bad["error"]
    assert bad["plant.body.aw"] is None
    assert rows[1000.0]["status"] == rows[2000.0]["status"] == "ok", "the study went on"
