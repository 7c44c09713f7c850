"""[Riazian & Zarkandy], the motorcycle claims of issue 6, items 1-4.

Every shipped variant runs once (module fixture, ~0.5 s each with the FMPy master); the
tests assert the paper's directions and orderings. Magnitudes are not asserted against the
paper: its Table 3 vehicle and its Ducati parameter table (Table 4) are lost, our plant is
the Sharp (1994) motorcycle; `reference()` prints both side by side.
"""

import re
import zipfile

import fmpy
import numpy as np
import pytest

from cosim import runs, ssp
from cosim.systems import motorcycle as mc

PASSIVE = "Motorcycle_passive"
SEMI = [mc.variant_name(d, c) for c in (False, True) for d in mc.DELAYS]


@pytest.fixture(scope="module")
def run(dist):
    """The FMPy runner, each system (by name) run once per module."""
    fmpy_run = runs.fmpy_runner(dist)
    cache = {}

    def cached(system, record=()):
        key = (system.name, tuple(record))
        if key not in cache:
            cache[key] = fmpy_run(system, record=record)
        return cache[key]

    return cached


@pytest.fixture(scope="module")
def results(run, dist):
    return mc.run_all(run, fmu_dir=dist, log=None)


@pytest.fixture(scope="module")
def m(results):
    return {name: mc.metrics(r) for name, r in results.items()}


def test_variants_are_the_paper_system_wired_by_the_port_contract(dist, tmp_path):
    variants = mc.systems(dist)
    assert set(variants) == {PASSIVE, *SEMI}
    md = fmpy.read_model_description(str(dist / "Motorcycle.fmu"))
    start = {v.name: v.start for v in md.modelVariables}
    wheelbase = float(start["a"]) + float(start["b"])
    assert wheelbase == pytest.approx(1.539)
    # variables every controller of the swap chain has (tests/test_swap.py)
    common = set.intersection(*[
        {v.name for v in fmpy.read_model_description(str(dist / f"{c}.fmu")).modelVariables}
        for c in ("Balance", "SkyhookOnOff", "PassiveController")
    ])
    assert "chatter_removal" in common and "b" not in common
    for name, system in variants.items():
        assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) and system.name == name
        assert system.step_size == 1e-3 and system.stop_time == mc.STOP_TIME
        front, rear = system.component("road_front"), system.component("road_rear")
        for road in (front, rear):
            assert road.parameters["profile"] == "double_bump"
            assert road.parameters["speed"] == pytest.approx(40 / 3.6)
        assert front.parameters["offset"] == 0.0 and rear.parameters["offset"] == wheelbase
        ends = {c.end for c in system.connections}
        for corner in mc.CORNERS:
            assert f"bike.{corner}.z_road" in ends and f"bike.{corner}.dz_road" in ends
        if name == PASSIVE:
            assert [c.name for c in system.components] == ["road_front", "road_rear", "bike"]
            for corner in mc.CORNERS:
                assert system.component("bike").parameters[f"{corner}.c_bound"] == mc.C_PASSIVE[corner]
        else:
            delay = int(name.split("delay")[1].split("_")[0]) / 1000
            for corner in mc.CORNERS:
                damper = system.component(f"damper_{corner}")
                assert damper.fmu == "FrictionDamper.fmu" and damper.parameters["delay"] == pytest.approx(delay)
                ctrl = system.component(f"ctrl_{corner}")
                assert ctrl.fmu == "Balance.fmu"
                # swappable: only parameters every controller FMU has are bound
                assert set(ctrl.parameters) <= common
                assert ctrl.parameters.get("chatter_removal", False) == name.endswith("_chatter")
                assert f"damper_{corner}.force" in {c.start for c in system.connections}
                for s in mc.SENSORS:
                    assert ssp.Connection(f"bike.{corner}.{s}", f"ctrl_{corner}.{s}") in system.connections
        path = ssp.write_ssp(system, dist, tmp_path / f"{name}.ssp")
        with zipfile.ZipFile(path) as z:
            assert "SystemStructure.ssd" in z.namelist()
        back = ssp.read_ssp(path)
        assert [c.name for c in back.components] == [c.name for c in system.components]
        assert back.connections == system.connections


def test_claim1_balance_lowers_aw_awf_awr_and_peak_front_against_passive(m):
    """Paper Tables 3-4 and Fig. 3: every balance variant beats the passive viscous
    suspension on aw (CG), awf, awr and the peak front body acceleration."""
    p = m[PASSIVE]
    for name in SEMI:
        for key in ("aw", "awf", "awr", "peak_front"):
            assert m[name][key] < p[key], f"{name}: {key} {m[name][key]:.4f} not below passive {p[key]:.4f}"
    # Table 4's case (chatter removal, 10 ms): paper awf -68 %, awr -70 %; ours must at
    # least be a clear improvement (we get about -41 % / -29 % with the Sharp motorcycle).
    c10 = m["Motorcycle_balance_delay10_chatter"]
    assert c10["awf"] < 0.8 * p["awf"] and c10["awr"] < 0.8 * p["awr"]
    # Fig. 3 (no delay): the peak front acceleration falls by a clear margin (paper > 4 -> 2.5).
    assert m["Motorcycle_balance_delay0"]["peak_front"] < 0.85 * p["peak_front"]


@pytest.mark.parametrize("chatter", [False, True], ids=["raw", "chatter_removal"])
def test_claim2_more_delay_is_worse(m, chatter):
    aw = [m[mc.variant_name(d, chatter)]["aw"] for d in mc.DELAYS]
    assert all(a < b for a, b in zip(aw, aw[1:])), f"aw over 0/10/20/30 ms: {aw}"


@pytest.mark.parametrize("key", ["aw", "awf", "awr"])
def test_claim3_table3_ordering(m, key):
    """Paper Table 3: passive > balance 30 ms > balance with chatter removal at 20 ms."""
    p, b30, c20 = m[PASSIVE][key], m["Motorcycle_balance_delay30"][key], m["Motorcycle_balance_delay20_chatter"][key]
    assert p > b30 > c20, f"{key}: {p:.4f}, {b30:.4f}, {c20:.4f}"


@pytest.mark.parametrize("delay", mc.DELAYS, ids=lambda d: f"{d * 1000:.0f}ms")
def test_claim4_chatter_removal_lowers_the_switch_count(m, delay):
    """Holds with our (feedthrough-ordered) master at the default chatter band; sensitive to
    the band and to the master's schedule (see motorcycle.md: not under libcosim's Jacobi
    exchange at 10-30 ms)."""
    raw = m[mc.variant_name(delay, False)]["switches"]
    smooth = m[mc.variant_name(delay, True)]["switches"]
    assert smooth < raw, f"{delay * 1000:.0f} ms: {raw:.0f} switches without, {smooth:.0f} with chatter removal"


def test_switch_count_rule_matches_the_demand_record(results):
    """The switch count we read from the recorded demand: off demands are exactly 0, on
    demands are the cancelled spring force (b*mu = 1) far above the 1 N threshold, so the
    count does not hinge on the threshold (0.5 N and 2 N give the same within 2 switches)."""
    r = results["Motorcycle_balance_delay0"]
    for corner in mc.CORNERS:
        fd = r[f"ctrl_{corner}.force_demand"]
        off = fd == 0.0
        spring = -r[f"bike.{corner}.f_spring"]
        # the balance law without smoothing: on -> exactly the cancelling force
        np.testing.assert_allclose(fd[~off], spring[~off], rtol=1e-12, atol=1e-9)
        n = mc.switches(fd)
        assert n > 10
        assert abs(mc.switches(fd, 0.5) - n) <= 2 and abs(mc.switches(fd, 2.0) - n) <= 2


def test_passive_benchmark_plant_dampers_equal_viscous_damper_fmus(run, dist, m):
    """The shipped passive variant uses the plant's own dampers; the same Sharp dampers as
    ViscousDamper FMUs through the 1 ms loop give the same metrics within 1 %."""
    system = mc.passive_fmu(dist)
    other = mc.metrics(run(system, record=mc.record(system)))
    for key in ("aw", "awf", "awr", "peak_front", "peak_rear", "f_tyre_rms_front", "f_tyre_rms_rear"):
        assert other[key] == pytest.approx(m[PASSIVE][key], rel=0.01), key


def test_front_and_rear_see_the_same_road_a_wheelbase_apart(results, dist):
    r = results[PASSIVE]
    lag = int(round(mc.wheelbase(dist) / mc.SPEED / mc.STEP))  # 139 steps = 0.1385 s
    z_f, z_r = r["road_front.z_road"], r["road_rear.z_road"]
    assert z_f.max() == pytest.approx(0.07, rel=1e-6)
    # the rear road is the front road delayed by wheelbase/speed (to the sub-step offset)
    shift = mc.wheelbase(dist) / mc.SPEED - lag * mc.STEP
    assert abs(shift) < mc.STEP
    max_rate = 0.035 * 8 * np.pi  # of 0.035 (1 - cos 8 pi t), paper eq. 12
    assert np.max(np.abs(z_r[lag:] - z_f[:-lag])) <= max_rate * abs(shift) * 1.01


def test_runs_are_deterministic(run, dist, results):
    name = "Motorcycle_balance_delay20_chatter"
    fresh = runs.fmpy_runner(dist)(mc.systems(dist)[name], record=mc.record(None))
    for field in results[name].dtype.names:
        assert np.array_equal(fresh[field], results[name][field]), field


def test_reference_table_and_files(run, tmp_path):
    table = mc.reference(run, tmp_path)
    print(table)
    assert "[ NO]" not in table
    assert table.count("[yes]") == 13
    for name in (PASSIVE, *SEMI):
        assert (tmp_path / f"{name}.csv").stat().st_size > 0
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 4
    assert all((tmp_path / p).stat().st_size < 200_000 for p in pngs)
