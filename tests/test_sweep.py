"""The design-study engine (`cosim sweep`) on a real Dask LocalCluster with 2 worker processes.

Small on purpose (CI time): a quarter car on a random road, 1-2 s of simulated time per run.
A worker process killed mid-study, an interrupted study resumed, a parameter an FMU refuses.
"""

import hashlib
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import DIST
from cosim import ssp, study, sweep, tradeoff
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
    with pytest.raises(study.StudyError, match="ViscousDamper.fmu has no variable 'c_bnd'"):
        study.expand({**base, "parameters": {"damper.c_bnd": [1.0]}}, tmp_path, DIST)
    with pytest.raises(study.StudyError, match="'front.f_tyre_rms' of QuarterCar.fmu is an output"):
        study.expand({**base, "parameters": {"plant.front.f_tyre_rms": [1.0]}}, tmp_path, DIST)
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


def test_pareto_front_is_the_set_no_point_beats_in_both():
    xs = np.array([1.0, 2.0, 3.0, 2.5, 1.5, 4.0])
    ys = np.array([5.0, 3.0, 1.0, 3.5, 6.0, 0.5])
    assert sorted(tradeoff.pareto(xs, ys)) == [0, 1, 2, 5]


def chromium_render(page, tmp_path, screenshot=None):
    """Load `page` in headless Chromium; returns the DOM after load, with a `data-rendered`
    attribute on <body>: "<figures with naturalWidth > 0>/<figures>"."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("chromium is not installed (scripts/test.sh installs Debian's chromium)")
    probe = tmp_path / f"probe-{page.name}"
    check = ("<script>window.addEventListener('load', () => { const imgs = [...document.images]; "
             "document.body.setAttribute('data-rendered', imgs.filter(i => i.complete && i.naturalWidth > 0).length "
             "+ '/' + imgs.length); });</script>")
    probe.write_text(page.read_text().replace("</body>", check + "</body>"))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars",
             f"--user-data-dir={tmp_path / 'chromium-profile'}", "--virtual-time-budget=5000"]
    dom = subprocess.run([exe, *flags, "--dump-dom", probe.as_uri()], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    if screenshot is not None:
        shot = subprocess.run([exe, *flags, f"--screenshot={screenshot}", "--window-size=1000,1900", probe.as_uri()],
                              capture_output=True, text=True, timeout=120)
        assert shot.returncode == 0 and pathlib.Path(screenshot).stat().st_size > 0, shot.stderr[-2000:]
    return dom.stdout


REPORT_STUDY = """
name = "tiny_tradeoff"
stop_time = 1.5
metrics_from = 0.3
metrics = ["plant.body.aw", "plant.front.f_tyre_rms", "rms(plant.front.deflection)"]
[set]
"plant.metrics_start" = 0.3
[report]
comfort = "plant.body.aw"
road_holding = ["plant.front.f_tyre_rms"]
travel = "rms(plant.front.deflection)"
[[series]]
name = "passive"
ssp = "QC_passive.ssp"
[series.parameters]
c = {values = [500.0, 2000.0, 8000.0], scales = {"damper.c_bound" = 1.0, "damper.c_rebound" = 1.0}}
[[series]]
name = "SkyhookContinuous"
ssp = "QC_skyhookcont.ssp"
[series.parameters]
"controller.c_sky" = [2000.0, 20000.0]
"""


def test_the_tradeoff_report_renders_every_figure_in_chromium(ssp_dir, client, tmp_path):
    path = ssp_dir / "tiny_tradeoff.toml"
    path.write_text(REPORT_STUDY)
    _, runs = study.load(path, DIST)
    out = tmp_path / "tiny.parquet"
    sweep.run_study(runs, out, client, progress=False)
    page = tradeoff.write_report(path, out, tmp_path / "report")
    text = page.read_text()
    assert "http://" not in text and "https://" not in text, "the report must open offline"
    dom = chromium_render(page, tmp_path)
    rendered = re.search(r'data-rendered="(\d+)/(\d+)"', dom)
    assert rendered, "the page did not finish loading in chromium"
    assert rendered.group(1) == rendered.group(2) == "2", f"figures rendered: {rendered.group(0)}"
    assert "Pareto front" in dom and "SkyhookContinuous" in dom


def test_reference_runs_on_the_pool_give_the_serial_metrics(client, dist, tmp_path):
    """The main job's path: a reference module's cases on the cluster (metrics computed on the
    workers, kept records shipped back) equal the same cases run one at a time."""
    from cosim import runs
    from cosim.systems import truck

    cases = [truck.Case("passive", "bump", truck.IMPULSE_SPEED), truck.Case("hb", "bump", truck.IMPULSE_SPEED)]
    run = runs.fmpy_runner(dist)
    run.pool = sweep.SystemPool(client, dist, progress=False)
    pooled = truck._Runner(run, dist, tmp_path / "pool", keep=cases[:1], log=None)
    pooled.prefetch(cases)
    assert pooled.serial == 0 and set(pooled.metrics) == set(cases)
    serial = truck._Runner(runs.fmpy_runner(dist), dist, tmp_path / "serial", keep=cases[:1], log=None)
    for case in cases:
        assert repr(sorted(pooled.metrics[case].items())) == repr(sorted(serial(case).items())), case.name
    assert set(pooled.results) == {cases[0]}
    assert (tmp_path / "pool" / f"{cases[0].name}.csv").read_bytes() == (tmp_path / "serial" / f"{cases[0].name}.csv").read_bytes()


def test_the_same_study_runs_on_an_existing_cluster_by_its_address(ssp_dir, client, tmp_path, monkeypatch):
    """`cosim sweep --scheduler ADDRESS` / DASK_SCHEDULER_ADDRESS: no LocalCluster of its own."""
    name, runs = _study(ssp_dir, "remote", seeds=1, values=(1000.0, 2000.0))
    path = ssp_dir / "remote.toml"
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", client.scheduler.address)
    _, out, table, stats = sweep.run_file(path, DIST, out=tmp_path / "remote.parquet", progress=False)
    assert stats["ran"] == 2 and stats["failed"] == 0
    workers = set(client.run(os.getpid).values())
    assert {int(r["worker"].rsplit(":", 1)[1]) for r in table.to_pylist()} <= workers, "ran on the existing cluster's workers"
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS")
    _study(ssp_dir, "remote", seeds=1, values=(1000.0, 2000.0, 3000.0))  # one run more
    _, out, table, stats = sweep.run_file(path, DIST, out=tmp_path / "remote.parquet", scheduler=client.scheduler.address, progress=False)
    assert stats["ran"] == 1 and stats["skipped"] == 2
    assert {int(r["worker"].rsplit(":", 1)[1]) for r in table.to_pylist()} <= workers
