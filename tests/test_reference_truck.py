"""Seed 001 §7.6 (MR truck, hybrid balance) claims, issue 6 items 5-10, on the Truck
reference system (tests/cosim/systems/truck.py) run by our FMPy master.

Each run happens once (module cache). Grid: smooth highway and gravel at 5, 15, 25 m/s,
12 s of metrics after the trailer axle has passed the road's fade-in (the reference table
adds 10 and 20 m/s). All runs of a road use the same road realization, so every comparison
is paired.
"""

import itertools

import numpy as np
import pytest

from cosim import runs, ssp
from cosim.systems import truck
from cosim.systems.truck import Case

SPEEDS = (5.0, 15.0, 25.0)
GRID = list(itertools.product(truck.RANDOM_ROADS, SPEEDS))
_cache = {}


@pytest.fixture(scope="module")
def get(dist):
    run = runs.fmpy_runner(dist)

    def get(case):
        if case not in _cache:
            system = truck.build(dist, case)
            _cache[case] = truck.metrics(run(system, record=truck.record(system)))
        return _cache[case]

    return get


def _table(rows):
    return "\n".join("  " + r for r in rows)


def test_variants_are_plain_identifiers_and_write_as_ssp(dist, tmp_path):
    variants = truck.systems(dist)
    assert set(truck.INTEROP_VARIANTS) <= set(variants)
    for name, system in variants.items():
        assert ssp.IDENTIFIER.match(name) and name.startswith("Truck_") and name == system.name
    path = ssp.write_ssp(variants["Truck_hb100_gravel15"], dist, tmp_path / "t.ssp")
    back = ssp.read_ssp(path)
    assert {c.name for c in back.components} == {
        "road_steer", "road_drive", "road_trailer", "truck", "damper_drive", "damper_trailer", "ctrl_drive", "ctrl_trailer"}
    assert back.component("road_trailer").parameters["offset"] == pytest.approx(16.307)
    assert back.component("ctrl_trailer").parameters["c_crit"] == pytest.approx(44506 / 0.2, rel=2e-3)


def test_ideal_variant_swaps_only_the_damper_fmu(dist):
    """Issue 15: the ideal-device variant is the MR variant with only the damper .fmu (and
    its parameters) replaced: same controller FMU and parameters, same wiring."""
    variants = truck.systems(dist)
    for road in truck.RANDOM_ROADS:
        for tau in truck.TAUS:
            mr = truck.build(dist, Case("hb", road, 15.0, tau=tau))
            ideal = variants[Case("hb", road, 15.0, tau=tau, device="ideal").name]  # ships in dist/
            assert mr.connections == ideal.connections
            for a, b in zip(mr.components, ideal.components):
                assert a.name == b.name
                if a.name.startswith("damper_"):
                    assert (a.fmu, b.fmu) == ("MRDamper.fmu", "IdealVariableDamper.fmu")
                    assert b.parameters == {"c_min": truck.IDEAL_C_MIN, "c_max": truck.IDEAL_C_MAX, "tau": tau}
                else:
                    assert (a.fmu, a.parameters) == (b.fmu, b.parameters)


def test_deterministic_and_switches_rebuilt_exactly(dist):
    run = runs.fmpy_runner(dist)
    system = truck.build(dist, Case("hb", "bump", 10.0, noise=True))
    a = run(system, record=truck.record(system))
    b = run(system, record=truck.record(system))
    assert np.array_equal(a.view(np.float64), b.view(np.float64))
    for corner in truck.CORNERS:
        on, mismatch = truck.controller_states(a, corner)
        assert mismatch < 1e-6  # N: the rebuilt law (with the FMU's noise) is the FMU's
        assert 0 < np.count_nonzero(on) < len(on)


def test_claim5_hybrid_balance_lowers_tyre_forces_and_damage(get):
    rows, failures = [], []
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v))
        for axle in truck.CORNERS:
            for key in ("rms", "max", "damage"):
                k = f"{axle}.{key}"
                ok = s[k] < p[k]
                rows.append(f"{road:6s} {v:4.0f} m/s {k:14s} passive {p[k]:10.4g}  hb100 {s[k]:10.4g}  {'ok' if ok else 'FAIL'}")
                if not ok:
                    failures.append(rows[-1])
        assert s["total.damage"] < p["total.damage"]
    assert not failures, "\n" + _table(rows)


def test_claim6_passive_mr_at_0A_is_worse_than_viscous(get):
    for road, v in GRID:
        p, m = get(Case("passive", road, v)), get(Case("mr0", road, v))
        for axle in truck.CORNERS:
            for key in ("rms", "max", "damage"):
                assert m[f"{axle}.{key}"] > p[f"{axle}.{key}"], (road, v, axle, key)


def test_claim7_trailer_heave_falls_tractor_heave_does_not_improve(get):
    ratios = []
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v))
        assert s["trailer.heave"] < p["trailer.heave"], (road, v)
        ratios.append(s["tractor.heave"] / p["tractor.heave"])
    # "does not improve": nowhere lower by more than 1 %, and higher on average
    assert min(ratios) > 0.99 and np.mean(ratios) > 1.0, ratios


@pytest.mark.xfail(strict=True, reason=(
    "Trailer PITCH does not fall everywhere with our models: hb100/passive RMS pitch "
    "smooth 5 m/s 1.07, 15 m/s 0.94, 25 m/s 1.07; gravel 5 m/s 0.97, 15 m/s 0.93, 25 m/s 1.01. "
    "The controlled drive axle raises tractor heave and pitch (tractor pitch +10..+29 %), and the "
    "fifth wheel (4.134 m behind the tractor CG, 0.67 m ahead of the drive axle) carries that into "
    "the trailer's pitch; trailer heave falls everywhere (test above)."))
def test_claim7_trailer_pitch_falls(get):
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v))
        assert s["trailer.pitch"] < p["trailer.pitch"], (road, v)


def _tau_ratios(get):
    """20 ms / 5 ms ratios of RMS and max dynamic tyre force, per (road, speed, axle)."""
    out = []
    for road, v in GRID:
        fast, slow = get(Case("hb", road, v, tau=0.005)), get(Case("hb", road, v, tau=0.020))
        for axle in truck.CORNERS:
            out.append((road, v, axle, slow[f"{axle}.rms"] / fast[f"{axle}.rms"], slow[f"{axle}.max"] / fast[f"{axle}.max"]))
    return out


def test_claim8_slower_mr_damper_is_worse(get):
    ratios = _tau_ratios(get)
    # RMS rises from 5 to 20 ms everywhere; the max on average over speeds, roads and axles.
    assert all(r[3] > 1.0 for r in ratios), ratios
    assert np.mean([r[4] for r in ratios]) > 1.0, ratios


@pytest.mark.xfail(strict=True, reason=(
    "Fig. 7.55 says the max is MORE sensitive to tau than the RMS; with our models it is less: "
    "20 ms / 5 ms, mean over smooth+gravel x 5/15/25 m/s x drive/trailer: RMS x1.054, max x1.029; "
    "the max falls in 4 of 12 cases (smooth 5 m/s trailer 0.983, smooth 15 m/s 0.996/0.963, gravel "
    "15 m/s trailer 0.988; gravel 25 m/s drive: lift-off, max = static load in both). With the lag "
    "on the coil current the cancellation loop integrates the tyre force with gain ~1/tau: a slower "
    "damper lowers the loop gain at all frequencies (RMS up everywhere), while the single largest "
    "peak is set by a few road events where the damper saturates anyway."))
def test_claim8_max_more_sensitive_to_tau_than_rms(get):
    ratios = _tau_ratios(get)
    assert np.mean([r[4] for r in ratios]) - 1.0 > np.mean([r[3] for r in ratios]) - 1.0, ratios


@pytest.mark.parametrize("road", truck.RANDOM_ROADS)
def test_claim9_noise_raises_switch_count_rms_nearly_unchanged(get, road):
    clean, noisy = get(Case("hb", road, 15.0)), get(Case("hb", road, 15.0, noise=True))
    for axle in truck.CORNERS:
        assert noisy[f"{axle}.switches"] > 1.3 * clean[f"{axle}.switches"]
        assert noisy[f"{axle}.rms"] == pytest.approx(clean[f"{axle}.rms"], rel=0.03)


def _impulse(get, b_2=None, b_3=None):
    rows, ok = [], True
    for road in ("bump", "pothole"):
        p = get(Case("passive", road, truck.IMPULSE_SPEED))
        s = get(Case("hb", road, truck.IMPULSE_SPEED, b_2=b_2, b_3=b_3))
        for axle in truck.CORNERS:
            for key in ("max", "after_rms"):
                k = f"{axle}.{key}"
                rows.append(f"{road} {k}: passive {p[k]:.0f}, hb {s[k]:.0f}")
                ok &= s[k] < p[k]
    return ok, rows


@pytest.mark.xfail(strict=True, reason=(
    "With Table 7.6's b_2 = 0.5 (our reading: 50 % of critical damping while on) control RAISES "
    "the peak and the free oscillation: bump drive max 9280 -> 10363 N, trailer 9045 -> 10023 N, "
    "after-bump RMS drive 1133 -> 1701 N, trailer 1417 -> 1710 N (pothole alike). On a 1 m bump "
    "at 10 m/s more damping transmits more of the impact to the tyre; with the road tuning "
    "b_2 = b_3 = 0.2 (§7.6.4) the claim holds (next test)."))
def test_claim10_bump_pothole_table76(get):
    ok, rows = _impulse(get)
    assert ok, "\n" + _table(rows)


def test_claim10_bump_pothole_road_tuning(get):
    ok, rows = _impulse(get, *truck.B_ROAD)
    assert ok, "\n" + _table(rows)
