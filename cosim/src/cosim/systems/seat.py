"""Seat reference system: MR seat suspension with (fuzzy) variable-structure control, [Guglielmino 2008] §7.5.

[Guglielmino 2008] §7.5 (Guglielmino, Stammers et al. 2005): a 3-DOF seat
and seated-body model (eq. 7.2, Table 7.1) on a random floor ("seat base") motion of
0.02 m RMS; the seat suspension is a linear spring K1 plus either a passive viscous damper
(B1 = 180 N.s/m), an MR damper at 0 A ("passive MRD"), or an MR damper driven by the crisp
variable-structure (balance) law eq. (7.4) or its fuzzified form eq. (7.5). Measure:
RMS of the upper and lower body accelerations and their mean (Table 7.3).

FMUs: Road (`noise`) -> Seat <-> damper [<- FuzzyVSC]. The crisp law (7.4) is the same
FuzzyVSC FMU with its fuzzy ramps shrunk to 1e-6 (its crisp limit: u is exactly 0 or 1
outside |x| < 1e-6 m, |v| < 1e-6 m/s), so crisp and fuzzy differ only in the switching.
Parameter choices (the seat MR damper's current-dependent coefficients, the floor PSD, the
gain) are explained in `seat.md` and below.
"""

from __future__ import annotations

import pathlib

import numpy as np

from .. import runs, ssp

STOP = 30.0
STEP = 1e-3
# Averages start after the noise fade-in and the seat's first-mode transient (1.46 Hz,
# several periods).
T_SETTLE = 2.0

# [Guglielmino 2008] Table 7.1: passive linear damper.
B1 = 180.0  # N.s/m
K1 = 4500.0  # N/m

# Floor ("seat base") motion: the study's measured base PSD is not printed; only its RMS
# (0.02 m) and that the band of interest reaches ~6 Hz. We take the Road FMU's band-limited
# white noise of 0.02 m RMS over 0..BANDWIDTH Hz.
NOISE_RMS = 0.02  # m, study: sigma_x0 = 0.02 m
BANDWIDTH = 6.0  # Hz: the study's "frequency range of interest for comfort is up to around 6 Hz"
ROAD = {"profile": "noise", "speed": 0.0, "noise.rms": NOISE_RMS, "noise.bandwidth": BANDWIDTH, "noise.fade_in": 1.0, "seed": 7}

# Seat MR damper. Table 7.1 gives the Bouc-Wen shape A = 2000, beta = gamma = 2000 m^-2,
# n = 2 and an offset f0 = 15 N; the current-dependent coefficients are not printed
# (assumptions, seat.md): yield force alpha*z_max with z_max = sqrt(A/(beta+gamma)) =
# 0.707 m, viscous post-yield term c, no shear thinning (v0 large), no accumulator spring
# (the seat spring K1 is in the plant). f0 = 0: a constant force only shifts the static
# position, which the plant's static equilibrium already holds.
MR = {
    "A": 2000.0,
    "beta": 2000.0,
    "gamma": 2000.0,
    "n": 2.0,
    "f0": 0.0,
    "k": 0.0,
    "v0": 1000.0,
    "p": 1.0,
    "alpha_0": 28.0,  # N/m -> 20 N yield force at 0 A
    "alpha_i": 200.0,  # N/(m.A) -> +141 N per A
    "c_0": 50.0,  # N.s/m at 0 A (a quarter of the viscous B1)
    "c_i": 200.0,  # N.s/(m.A)
    "i_max": 2.0,
    "tau": 0.005,  # s, a small seat MR damper (study: "extremely swift")
    "delay": 0.0,
}
# Gain of eqs. (7.4)/(7.5): "proportional to the suspension spring stiffness"; eta = K1 is
# full cancellation of the spring force while the damper can dissipate (balance logic).
ETA = K1
FUZZY = {"x_width": 0.01, "v_width": 0.05}  # FuzzyVSC defaults (Fig. 7.35 not extracted)
CRISP = {"x_width": 1e-6, "v_width": 1e-6}

SENSITIVITY = (
    ("c_0 = 25 N.s/m", {"c_0": 25.0}, None),
    ("c_0 = 100 N.s/m", {"c_0": 100.0}, None),
    ("c_0 = 150 N.s/m", {"c_0": 150.0}, None),
    ("alpha_0 = 42 N/m (30 N yield at 0 A)", {"alpha_0": 42.0}, None),
    ("alpha_0 = 14 N/m (10 N yield at 0 A)", {"alpha_0": 14.0}, None),
    ("eta = 1.5 K1", None, 1.5 * K1),
    ("eta = 2 K1", None, 2.0 * K1),
    ("MR lag tau = 0", {"tau": 0.0}, None),
)

NOISE_SEEDS = (1, 2, 3, 4, 5)

SENSORS = ("deflection", "v_rel", "v_body", "a_body", "v_wheel", "a_wheel", "f_spring", "f_tyre_dyn")
VARIANTS = ("viscous", "passiveMR", "crispVSC", "fuzzyVSC")
LABELS = {
    "viscous": "Passive linear viscous damper",
    "passiveMR": "Passive MRD",
    "crispVSC": "VSC (crisp) with MRD",
    "fuzzyVSC": "Fuzzy control with MRD",
}
# [Guglielmino 2008] Table 7.3: sigma(x2''), sigma(x3''), mean [m/s2].
PAPER_TABLE73 = {
    "viscous": (3.06, 3.23, 3.14),
    "passiveMR": (3.68, 3.94, 3.81),
    "crispVSC": (2.03, 2.52, 2.27),
    "fuzzyVSC": (2.20, 2.75, 2.48),
}

RECORD = ("plant.upper.a", "plant.lower.a", "plant.upper.aw", "plant.lower.aw", "plant.seat.a_body", "damper.force")
MR_RECORD = ("damper.current", "damper.current_command")


def build(variant, stop=STOP, road=None, mr=None, eta=None):
    """One seat system; `mr` overrides MRDamper parameters, `eta` the VSC gain (sensitivity)."""
    mr = dict(MR, **(mr or {}))
    eta = ETA if eta is None else eta
    comps = [
        ssp.Component("road", "Road.fmu", dict(ROAD if road is None else road)),
        ssp.Component("plant", "Seat.fmu", {"metrics_start": T_SETTLE}),
    ]
    conns = [
        ssp.Connection("road.z_road", "plant.seat.z_road"),
        ssp.Connection("road.dz_road", "plant.seat.dz_road"),
        ssp.Connection("plant.seat.v_rel", "damper.v_rel"),
        ssp.Connection("plant.seat.deflection", "damper.deflection"),
        ssp.Connection("damper.force", "plant.seat.f_damper"),
    ]
    if variant == "viscous":
        comps.append(ssp.Component("damper", "ViscousDamper.fmu", {"c_bound": B1, "c_rebound": B1}))
    elif variant == "passiveMR":
        comps.append(ssp.Component("damper", "MRDamper.fmu", dict(mr, fail_safe=True)))
    else:
        widths = CRISP if variant == "crispVSC" else FUZZY
        comps.append(ssp.Component("controller", "FuzzyVSC.fmu", dict(widths, eta=eta)))
        comps.append(ssp.Component("damper", "MRDamper.fmu", mr))
        conns += [ssp.Connection(f"plant.seat.{s}", f"controller.{s}") for s in SENSORS]
        conns.append(ssp.Connection("controller.force_demand", "damper.force_demand"))
    return ssp.System(
        name=f"Seat_{variant}",
        components=comps,
        connections=conns,
        stop_time=stop,
        step_size=STEP,
        description=f"[Guglielmino 2008] 7.5 seat, {LABELS[variant]}, random floor 0.02 m RMS",
    )


def systems(fmu_dir=None):
    return {f"Seat_{v}": build(v) for v in VARIANTS}


INTEROP_VARIANTS = ("Seat_fuzzyVSC", "Seat_crispVSC")


def record_for(variant):
    return RECORD + (MR_RECORD if variant != "viscous" else ())


def record(system):
    """Outputs `metrics` and the plots read beyond the connected signals."""
    mr = any(c.fmu == "MRDamper.fmu" for c in system.components)
    return list(RECORD + (MR_RECORD if mr else ()))


def metrics(result):
    """RMS of the upper and lower body accelerations after T_SETTLE and their mean (the
    study's Table 7.3 measure), the plant's Wk-weighted aw at the final time, and the RMS
    of the jerk of the upper mass (the study's argument for fuzzy over crisp)."""
    t = np.asarray(result["time"])
    sel = t >= T_SETTLE - 1e-9
    out = {}
    for point in ("upper", "lower"):
        a = np.asarray(result[f"plant.{point}.a"], dtype=float)[sel]
        out[f"rms_{point}"] = runs.rms(a)
        out[f"max_{point}"] = float(np.max(np.abs(a)))
        if f"plant.{point}.aw" in result.dtype.names:
            out[f"aw_{point}"] = float(result[f"plant.{point}.aw"][-1])
    out["rms_mean"] = 0.5 * (out["rms_upper"] + out["rms_lower"])
    a = np.asarray(result["plant.upper.a"], dtype=float)[sel]
    out["rms_jerk_upper"] = runs.rms(np.diff(a) / STEP)
    out["rms_floor"] = runs.rms(np.asarray(result["road.z_road"], dtype=float)[sel])
    out["rms_stroke"] = runs.rms(np.asarray(result["plant.seat.deflection"], dtype=float)[sel])
    return out


def _run(run, system, record):
    return runs.timed_run(run, system, record)


def reference(run, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for v in VARIANTS:
        s = build(v)
        results[v] = r = _run(run, s, record_for(v))
        runs.write_csv(r, out / f"{s.name}.csv")
    ms = {v: metrics(results[v]) for v in VARIANTS}
    lines = [
        f"Seat ([Guglielmino 2008] Table 7.3): RMS body accelerations [m/s2] after {T_SETTLE} s of {STOP} s; floor noise "
        f"{NOISE_RMS} m RMS, 0..{BANDWIDTH} Hz (measured {ms['viscous']['rms_floor']:.4f} m)",
        f"{'variant':32} {'study up':>8} {'study lo':>8} {'study mean':>9} {'ours up':>8} {'ours lo':>8} {'ours mean':>9} {'aw up':>7} {'aw lo':>7} {'jerk up':>8} {'stroke':>7}",
    ]
    for v in VARIANTS:
        su, sl, sm = PAPER_TABLE73[v]
        m = ms[v]
        lines.append(
            f"{LABELS[v]:32} {su:8.2f} {sl:8.2f} {sm:9.2f} {m['rms_upper']:8.3f} {m['rms_lower']:8.3f} {m['rms_mean']:9.3f}"
            f" {m['aw_upper']:7.3f} {m['aw_lower']:7.3f} {m['rms_jerk_upper']:8.1f} {m['rms_stroke']:7.4f}"
        )
    base = ms["viscous"]["rms_mean"]
    paper_base = PAPER_TABLE73["viscous"][2]
    lines.append("")
    lines.append(f"{'claim':58} {'study':>6} {'ours':>6}")
    claims = [
        ("crisp VSC mean RMS below viscous (change vs viscous)", "crispVSC"),
        ("fuzzy VSC mean RMS below viscous (change vs viscous)", "fuzzyVSC"),
        ("passive MR mean RMS above viscous (change vs viscous)", "passiveMR"),
    ]
    for text, v in claims:
        lines.append(f"{text:58} {100 * (PAPER_TABLE73[v][2] / paper_base - 1):+5.0f}% {100 * (ms[v]['rms_mean'] / base - 1):+5.0f}%")
    ok = lambda b: "yes" if b else "no"
    lines.append(
        f"{'ordering crisp < fuzzy < viscous < passive MR holds':58} {'yes':>6} "
        f"{ok(ms['crispVSC']['rms_mean'] < ms['fuzzyVSC']['rms_mean'] < ms['viscous']['rms_mean'] < ms['passiveMR']['rms_mean']):>6}"
    )

    lines.append("")
    lines.append("Sensitivity to the assumed seat MR damper (0 A: yield alpha_0*0.707 N, viscous c_0) and the gain eta: mean RMS [m/s2]")
    lines.append(f"{'case':44} {'viscous':>8} {'pas MR':>8} {'crisp':>8} {'fuzzy':>8}  ordering holds")
    for label, mr, eta in SENSITIVITY:
        row = [ms["viscous"]["rms_mean"]]
        for v in VARIANTS[1:]:
            s = build(v, mr=mr, eta=eta)
            row.append(metrics(_run(run, s, record_for(v)))["rms_mean"])
        holds = row[2] < row[3] < row[0] < row[1]
        lines.append(f"{label:44} " + " ".join(f"{x:8.3f}" for x in row) + f"  {ok(holds)}")

    lines.append("")
    lines.append("Other floor-noise realizations (Road seed; the table above uses seed 7): mean RMS [m/s2]")
    lines.append(f"{'Road seed':44} {'viscous':>8} {'pas MR':>8} {'crisp':>8} {'fuzzy':>8}  ordering holds")
    for seed in NOISE_SEEDS:
        road = dict(ROAD, seed=seed)
        row = [metrics(_run(run, build(v, road=road), record_for(v)))["rms_mean"] for v in VARIANTS]
        holds = row[2] < row[3] < row[0] < row[1]
        lines.append(f"{seed:<44} " + " ".join(f"{x:8.3f}" for x in row) + f"  {ok(holds)}")

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    win = (results["viscous"]["time"] >= 10.0) & (results["viscous"]["time"] <= 14.0)
    for v, style in (("viscous", "-"), ("crispVSC", "--"), ("fuzzyVSC", ":")):
        r = results[v]
        axes[0].plot(r["time"][win], r["plant.upper.a"][win], style, lw=0.8, label=LABELS[v])
        axes[1].plot(r["time"][win], r["plant.lower.a"][win], style, lw=0.8, label=LABELS[v])
    for v, style in (("crispVSC", "--"), ("fuzzyVSC", "-")):
        r = results[v]
        axes[2].plot(r["time"][win], r["damper.current_command"][win], style, lw=0.8, label=LABELS[v])
    axes[0].set_ylabel("upper a [m/s2]")
    axes[1].set_ylabel("lower a [m/s2]")
    axes[2].set_ylabel("current demand [A]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "Seat_accelerations.png", dpi=80)
    plt.close(fig)
    return "\n".join(lines)
