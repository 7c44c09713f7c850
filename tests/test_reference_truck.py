"""[Guglielmino 2008] §7.6 (MR truck, hybrid balance) claims, issue 6 items 5-10, on the Truck
reference system (cosim/src/cosim/systems/truck.py) run by our FMPy master.

Each run happens once (module cache). Grid: smooth highway and gravel at 5, 15, 25 m/s,
12 s of metrics after the trailer axle has passed the road's fade-in (the reference table
adds 10 and 20 m/s). All runs of a road use the same road realization, so every comparison
is paired. Every claim is asserted with each damper device under the same HybridBalance FMU
(issue 15): the MRDamper and the IdealVariableDamper.
"""

import itertools
import math

import fmpy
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
            _cache[case] = truck.metrics(run(system, record=truck.record(system) + truck.record_realization(system)))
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


def test_every_reference_case_sets_parameters_its_fmus_declare(dist):
    """Every parameter value a reference case gives a component lies in the range its FMU
    declares (a value outside is refused at instantiation and stops the main job)."""
    declared = {}
    for case in truck.reference_cases():
        for comp in truck.build(dist, case).components:
            if comp.fmu not in declared:
                md = fmpy.read_model_description(str(dist / comp.fmu))
                declared[comp.fmu] = {v.name: v for v in md.modelVariables}
            for name, value in comp.parameters.items():
                v = declared[comp.fmu][name]
                if isinstance(value, bool) or v.type != "Real":
                    continue
                low = float(v.min) if v.min is not None else -math.inf
                high = float(v.max) if v.max is not None else math.inf
                assert low <= value <= high, f"{case.name} {comp.name}.{name} = {value} outside [{low}, {high}]"


def test_every_ideal_device_stays_inside_the_held_force_stability_limit(dist):
    """A damper force computed at a communication point and held over the step h damps the
    wheel's motion relative to the body as (1 - c*h/mu) per step, mu the reduced mass of the
    wheel and the body point; above c = 2*mu/h the coupling itself is unstable. Every
    IdealVariableDamper ceiling of the reference must stay below it (the earlier ideal_wide,
    10 x critical, did not: c*h/mu = 4.7 / 6.8, and grew 0.5 MN spikes). mu from the plant
    FMU's own masses, inertias and lever arms (drive: tractor point behind its CG by l2,
    trailer: trailer point behind its CG by l6)."""
    md = fmpy.read_model_description(str(dist / "HalfTruck.fmu"))
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    p.update(truck.plant_parameters())
    body_mobility = {
        "drive": 1.0 / p["m_c"] + p["l2"] ** 2 / p["J_c"],
        "trailer": 1.0 / p["m_t"] + p["l6"] ** 2 / p["J_t"],
    }
    mu = {c: 1.0 / (1.0 / p[f"{c}.m_u"] + body_mobility[c]) for c in truck.CORNERS}
    assert mu["drive"] == pytest.approx(293.4, abs=0.1) and mu["trailer"] == pytest.approx(324.2, abs=0.1)
    ceilings = {}
    for case in truck.reference_cases():
        system = truck.build(dist, case)
        for comp in system.components:
            if comp.fmu == "IdealVariableDamper.fmu":
                corner = comp.name.removeprefix("damper_")
                ratio = comp.parameters["c_max"] * system.step_size / mu[corner]
                ceilings[(case.device, corner)] = ratio
                assert ratio < 2.0, f"{case.name} {comp.name}: c_max*h/mu = {ratio:.2f}"
    assert set(ceilings) == {(d, c) for d in ("ideal", "ideal_wide") for c in truck.CORNERS}
    assert ceilings[("ideal_wide", "drive")] == pytest.approx(1.77, abs=0.01)


@pytest.mark.parametrize("device", truck.REFERENCE_DEVICES)
def test_fail_safe_floor_on_gravel_stays_inside_every_declared_range(get, device):
    """The reference's softest cases, each device at its fail-safe floor (0 A, c_min) on the
    gravel road at every reference speed, run to the end: every FMU refuses an input
    outside its declared range with fmi2Error, so a run that ends stayed inside them. The
    main job stopped here once (ideal_wide with c_min = 0, gravel 20 m/s: v_rel 10.06 m/s,
    beyond the damper's declared 10), and no other test runs these speeds."""
    for v in truck.SPEEDS:
        m = get(Case("mr0", "gravel", v, device=device))
        values = [x for x in m.values() if isinstance(x, float)]
        assert values and all(math.isfinite(x) for x in values), (device, v)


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


# Issue 15: every claim with each damper device under the same HybridBalance FMU: "mr" (the
# MRDamper of the reference variants, lag on the coil current) and "ideal" (the
# IdealVariableDamper at the truck MR damper's level, lag on c); truck.md says which physical
# property of the device decides each claim.
DEVICES = ("mr", "ideal")


def _devices(**xfail):
    """Parametrize over DEVICES; a device named here is a strict xfail with that reason."""
    return pytest.mark.parametrize("device", [
        pytest.param(d, marks=pytest.mark.xfail(strict=True, reason=xfail[d])) if d in xfail else d for d in DEVICES])


@_devices()
def test_claim5_hybrid_balance_lowers_tyre_forces_and_damage(get, device):
    rows, failures = [], []
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v, device=device))
        for axle in truck.CORNERS:
            for key in ("rms", "max", "damage"):
                k = f"{axle}.{key}"
                ok = s[k] < p[k]
                rows.append(f"{road:6s} {v:4.0f} m/s {k:14s} passive {p[k]:10.4g}  hb100 {s[k]:10.4g}  {'ok' if ok else 'FAIL'}")
                if not ok:
                    failures.append(rows[-1])
        assert s["total.damage"] < p["total.damage"]
    assert not failures, "\n" + _table(rows)


@_devices()
def test_claim6_passive_mr_at_0A_is_worse_than_viscous(get, device):
    # the device's fail-safe floor: MR at 0 A; the ideal device held at c_min
    for road, v in GRID:
        p, m = get(Case("passive", road, v)), get(Case("mr0", road, v, device=device))
        for axle in truck.CORNERS:
            for key in ("rms", "max", "damage"):
                assert m[f"{axle}.{key}"] > p[f"{axle}.{key}"], (road, v, axle, key)


@_devices()
def test_claim7_trailer_heave_falls(get, device):
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v, device=device))
        assert s["trailer.heave"] < p["trailer.heave"], (road, v)


@_devices(ideal=(
    "With the ideal device the tractor heave DOES improve at 25 m/s (hb/passive 0.957 on both roads; "
    "1.007 at 5 m/s, 1.009 at 15 m/s) and its pitch falls everywhere (0.87): the ideal device goes as "
    "soft as hybrid balance asks (unrealized at c_min on 1-4 % of the steps) and never pushes with "
    "the motion, so the controlled drive axle no longer shakes the tractor. The book's 'tractor not "
    "improved' is a property of its MR damper (floor and hysteresis), reproduced with ours."))
def test_claim7_tractor_heave_does_not_improve(get, device):
    ratios = []
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v, device=device))
        ratios.append(s["tractor.heave"] / p["tractor.heave"])
    # "does not improve": nowhere lower by more than 1 %, and higher on average
    assert min(ratios) > 0.99 and np.mean(ratios) > 1.0, ratios


@_devices(mr=(
    "Trailer PITCH does not fall everywhere with our MR damper: hb100/passive RMS pitch "
    "smooth 5 m/s 1.07, 15 m/s 0.94, 25 m/s 1.07; gravel 5 m/s 0.97, 15 m/s 0.93, 25 m/s 1.01. "
    "The MR-controlled drive axle raises tractor pitch (+10..+29 %) and the fifth wheel (0.67 m "
    "ahead of the drive axle) carries it into the trailer. It is the device: the MR damper cannot "
    "go as soft as asked (demand unrealized at 0 A on 16-39 % of the steps) and its hysteretic "
    "force pushes with the motion after reversals; with the ideal device under the same controller "
    "tractor pitch falls 10-13 % and trailer pitch 6-22 % (the ideal case passes)."))
def test_claim7_trailer_pitch_falls(get, device):
    for road, v in GRID:
        p, s = get(Case("passive", road, v)), get(Case("hb", road, v, device=device))
        assert s["trailer.pitch"] < p["trailer.pitch"], (road, v)


def _tau_ratios(get, device="mr"):
    """20 ms / 5 ms ratios of RMS and max dynamic tyre force, per (road, speed, axle)."""
    out = []
    for road, v in GRID:
        fast, slow = get(Case("hb", road, v, tau=0.005, device=device)), get(Case("hb", road, v, tau=0.020, device=device))
        for axle in truck.CORNERS:
            out.append((road, v, axle, slow[f"{axle}.rms"] / fast[f"{axle}.rms"], slow[f"{axle}.max"] / fast[f"{axle}.max"]))
    return out


@_devices(ideal=(
    "Ideal device: the RMS rises from 5 to 20 ms everywhere (x1.004-1.115) but the max on average "
    "does not: mean x0.998 over this grid (it falls in 8 of 12 cases, e.g. 5 m/s trailer x0.926; "
    "x1.012 on the full 5-25 m/s grid). The lag acts where the device follows its demand; the "
    "ideal device cannot on 22-38 % of the steps (c at c_max near velocity reversals), and the "
    "single largest peak per run is set by few road events (truck.md)."))
def test_claim8_slower_mr_damper_is_worse(get, device):
    ratios = _tau_ratios(get, device)
    # RMS rises from 5 to 20 ms everywhere; the max on average over speeds, roads and axles.
    assert all(r[3] > 1.0 for r in ratios), ratios
    assert np.mean([r[4] for r in ratios]) > 1.0, ratios


@_devices(mr=(
    "Fig. 7.55 says the max is MORE sensitive to tau than the RMS; with our models it is less: "
    "20 ms / 5 ms, mean over smooth+gravel x 5/15/25 m/s x drive/trailer: RMS x1.054, max x1.029; "
    "the max falls in 4 of 12 cases (smooth 5 m/s trailer 0.983, smooth 15 m/s 0.996/0.963, gravel "
    "15 m/s trailer 0.988; gravel 25 m/s drive: lift-off, max = static load in both). The lag acts "
    "only while the demand is within the device's reach: the MR damper's demand is out of reach on "
    "27-44 % of the steps (16-39 % at 0 A), and the largest peaks occur while the law is off."),
    ideal=(
    "Ideal device: 20 ms / 5 ms mean RMS x1.044, max x0.998 (the max falls in 8 of 12 cases, "
    "e.g. smooth/gravel 5 m/s trailer 0.926). Its force -c*v_rel vanishes at every velocity "
    "reversal, where hybrid balance asks most: the demand is out of reach (c at c_max) on 22-38 % "
    "of the steps, and there the lag does not matter."))
def test_claim8_max_more_sensitive_to_tau_than_rms(get, device):
    ratios = _tau_ratios(get, device)
    assert np.mean([r[4] for r in ratios]) - 1.0 > np.mean([r[3] for r in ratios]) - 1.0, ratios


@_devices()
@pytest.mark.parametrize("road", truck.RANDOM_ROADS)
def test_claim9_noise_raises_switch_count_rms_nearly_unchanged(get, road, device):
    clean, noisy = get(Case("hb", road, 15.0, device=device)), get(Case("hb", road, 15.0, noise=True, device=device))
    for axle in truck.CORNERS:
        assert noisy[f"{axle}.switches"] > 1.3 * clean[f"{axle}.switches"]
        assert noisy[f"{axle}.rms"] == pytest.approx(clean[f"{axle}.rms"], rel=0.03)


def _impulse(get, b_2=None, b_3=None, device="mr"):
    rows, ok = [], True
    for road in ("bump", "pothole"):
        p = get(Case("passive", road, truck.IMPULSE_SPEED))
        s = get(Case("hb", road, truck.IMPULSE_SPEED, b_2=b_2, b_3=b_3, device=device))
        for axle in truck.CORNERS:
            for key in ("max", "after_rms"):
                k = f"{axle}.{key}"
                rows.append(f"{road} {k}: passive {p[k]:.0f}, hb {s[k]:.0f}")
                ok &= s[k] < p[k]
    return ok, rows


@_devices(mr=(
    "With Table 7.6's b_2 = 0.5 (our reading: 50 % of critical damping while on) control RAISES "
    "the peak and the free oscillation: bump drive max 9280 -> 10363 N, trailer 9045 -> 10023 N, "
    "after-bump RMS drive 1133 -> 1701 N, trailer 1417 -> 1710 N (pothole alike). On a 1 m bump "
    "at 10 m/s more damping transmits more of the impact to the tyre; with the road tuning "
    "b_2 = b_3 = 0.2 (§7.6.4) the claim holds (next test)."),
    ideal=(
    "Ideal device, Table 7.6's b_2 = 0.5: bump drive max 9280 -> 9822 N, trailer 9045 -> 10384 N, "
    "after-bump RMS 1133 -> 1380 N, 1417 -> 1539 N: as with the MR damper, 50 % of critical damping "
    "while on transmits the short impact."))
def test_claim10_bump_pothole_table76(get, device):
    ok, rows = _impulse(get, device=device)
    assert ok, "\n" + _table(rows)


@_devices(ideal=(
    "Ideal device, b_2 = b_3 = 0.2: the free oscillation falls (after-bump RMS drive 1133 -> 691 N, "
    "trailer 1417 -> 939 N) but the trailer's bump peak rises 9045 -> 9185 N (+1.5 %; pothole "
    "11046 -> 9185 N, lower): the device realizes the on-state damping b_2*c_crit on the impact "
    "stroke; the MR damper gives less there (trailer peak 8113 N). Not investigated further."))
def test_claim10_bump_pothole_road_tuning(get, device):
    ok, rows = _impulse(get, *truck.B_ROAD, device=device)
    assert ok, "\n" + _table(rows)


def test_ideal_device_is_scale_free_mr_damper_is_not(get):
    """Why the ideal device's ratios are the same on both roads: plant, hybrid balance and
    c = clamp(-demand/v_rel) are positively homogeneous, so the gravel road (Csp 9.17x the
    smooth one, same realization) gives sqrt(9.17) = 3.028x every tyre force, acceleration
    and demand as long as no wheel lifts off; the MR damper's Bouc-Wen yield force does not
    scale, so it has relatively more authority on the smooth road."""
    scale = math.sqrt(truck.ROADS["gravel"]["wong.Csp"] / truck.ROADS["smooth"]["wong.Csp"])
    for v in (5.0, 15.0):
        for device, ideal in (("ideal", True), ("mr", False)):
            smooth, gravel = get(Case("hb", "smooth", v, device=device)), get(Case("hb", "gravel", v, device=device))
            ratios = [gravel[k] / smooth[k] / scale for k in ("drive.rms", "trailer.rms", "trailer.max", "tractor.heave")]
            if ideal:
                assert ratios == pytest.approx([1.0] * 4, rel=1e-9), (v, ratios)
                assert gravel["drive.unrealized"] == pytest.approx(smooth["drive.unrealized"], abs=2e-3)
            else:
                assert max(abs(r - 1.0) for r in ratios) > 0.01, (v, ratios)


def test_what_the_devices_cannot_deliver(get):
    """Hybrid balance asks for more than either device gives on a fifth to two fifths of the
    steps: the ideal device at its ceiling (c_max: its force -c*v_rel vanishes at velocity
    reversals), the MR damper mostly at its floor (0 A: it cannot go as soft as asked)."""
    for road, v in GRID:
        mr, ideal = get(Case("hb", road, v, tau=0.005)), get(Case("hb", road, v, tau=0.005, device="ideal"))
        for axle in truck.CORNERS:
            # measured: ideal 0.22-0.38 unrealized, 0.010-0.035 at c_min; MR 0.27-0.44, 0.16-0.39 at 0 A
            assert 0.15 < ideal[f"{axle}.unrealized"] < 0.45 and ideal[f"{axle}.unrealized_floor"] < 0.05, (road, v, axle, ideal)
            assert 0.15 < mr[f"{axle}.unrealized"] < 0.5 and mr[f"{axle}.unrealized_floor"] > 0.12, (road, v, axle, mr)
