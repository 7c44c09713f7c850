"""QuarterCar reference system: passive vs skyhook ("ceiling") control, [Ceiling algorithm].

[Ceiling algorithm]: a 2-DOF quarter car (eq. 4, Table 2) with a continuously
variable damper c in [c_min, c_max] = [1910, 11400] N.s/m switched by the skyhook
("ceiling") law eq. (7): c_max if v_body * v_rel > 0, else c_min. That is our
`SkyhookOnOff` controller (its eq. (6) form, c = c_sky v_body / v_rel clipped, is
`SkyhookContinuous`, run here as a second semi-active variant) driving an
`IdealVariableDamper` without lag or delay (the paper's Simulink damper follows at once).
Inputs (Road FMU): step, sine, random (band-limited white noise) and ISO 8608 class B by
the paper's own forming filter (eq. 3, `iso8608_filter`).

Parameter choices where the paper is silent or garbled are in `quarter_car.md` and below.
"""

from __future__ import annotations

import pathlib

import numpy as np

from .. import runs, ssp

# [Ceiling algorithm] Table 2, except the spring (see K_S).
M_BODY = 1280.1  # kg
M_WHEEL = 89.9  # kg
K_TYRE = 268000.0  # N/m
C_MIN = 1910.0  # N.s/m
C_MAX = 11400.0  # N.s/m
# Table 2 prints k = 6120 N/m. With M = 1280.1 kg that is a 0.344 Hz body mode and a static
# deflection M g / k = 2.05 m (no car), and it makes the paper's own damper range 2.0 to 0.34
# times critical (c_max overdamped: the "suspension" would be the damper). k = 61200 N/m
# (a lost digit) gives 0.99 Hz (1.10 Hz uncoupled), a 0.205 m static deflection and damping ratios 0.108 (c_min)
# .. 0.644 (c_max): the usual car values and the usual semi-active range. We use 61200; the
# reference table also prints the as-printed 6120 for comparison.
K_S = 61200.0  # N/m
K_S_PRINTED = 6120.0
# The paper gives no passive damping value (Table 2 lists only the semi-active range). The
# passive reference is the same damper held at a fixed setting; the claims are checked
# against the hard setting c_max (the passive damper the semi-active one replaces has to
# control the body and the wheel on its own), and the table also prints the soft c_min and
# the mid value.
C_PASSIVE = {"hard": C_MAX, "mid": 0.5 * (C_MIN + C_MAX), "soft": C_MIN}
PASSIVE_MAIN = "hard"
C_SKY = 8000.0  # N.s/m, SkyhookContinuous only (the paper's calibration value is not given)

STOP = 10.0
STEP = 1e-3
# Road FMU parameters per input. The paper gives none of the amplitudes, frequencies or the
# speed; all our comparisons are ratios, and on-off skyhook with a linear plant is positively
# homogeneous (scaling the input scales every response), so amplitudes matter only for
# tyre lift-off (none occurs here).
INPUTS = {
    # Ideal 10 mm step (Road default height) at t = 0.5 s.
    "step": {"profile": "step", "step.height": 0.01, "step.rise_time": 0.0, "t_start": 0.5},
    # Road default sine: 5 mm at 2 Hz (the [Guglielmino 2008] Figs. 7.40-7.42 sine). The [Ceiling algorithm] gives
    # no frequency; the reference also sweeps 0.5..8 Hz (quarter_car.md: at 1 Hz, next to the
    # 0.99 Hz body mode, on-off skyhook's peak is 5 % above the hard passive one).
    "sine": {"profile": "sine", "sine.amplitude": 0.005, "sine.frequency": 2.0},
    # "Random fluctuation": band-limited white noise, Road defaults (5 mm RMS, 0..25 Hz).
    "random": {"profile": "noise", "noise.rms": 0.005, "noise.bandwidth": 25.0, "seed": 4},
    # ISO 8608 class B by the paper's forming filter eq. (3) at 20 m/s (72 km/h).
    "classB": {"profile": "iso8608_filter", "iso8608.class": "B", "speed": 20.0, "seed": 4},
}
INPUT_LABELS = {"step": "Step input", "sine": "Sinusoidal input", "random": "Random fluctuation", "classB": "Class B pavement"}

# [Ceiling algorithm] Table 3 (the extracted table shifts its row labels by one; realigned: four RMS
# rows, then four maximum rows, in the order step, sine, random, class B).
PAPER_TABLE3 = {
    "step": {"rms": (0.5487, 0.3221), "max": (7.6297, 2.3611)},
    "sine": {"rms": (1.2556, 0.1710), "max": (1.8291, 0.2882)},
    "random": {"rms": (1.0217, 0.3184), "max": (2.1721, 2.1660)},
    "classB": {"rms": (6.5600, 2.5918), "max": (19.6050, 7.4071)},
}

PLANT_METRICS = ("plant.body.aw", "plant.front.f_tyre_rms", "plant.front.f_tyre_max")

SENSORS = ("deflection", "v_rel", "v_body", "a_body", "v_wheel", "a_wheel", "f_spring", "f_tyre_dyn")


def _plant(k_s):
    return ssp.Component("plant", "QuarterCar.fmu", {"m_s": M_BODY, "m_u": M_WHEEL, "k_s": k_s, "k_t": K_TYRE})


def _road_connections():
    return [
        ssp.Connection("road.z_road", "plant.front.z_road"),
        ssp.Connection("road.dz_road", "plant.front.dz_road"),
    ]


SINE_SWEEP = (0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0)


def build(input_name, control, k_s=K_S, c_passive=None, sine_frequency=None):
    """One quarter-car system: `control` is 'passive', 'skyhook' (on-off, eq. 7) or
    'skyhookcont' (eq. 6, clipped)."""
    road = ssp.Component("road", "Road.fmu", dict(INPUTS[input_name]))
    if sine_frequency is not None:
        road.parameters["sine.frequency"] = float(sine_frequency)
    comps = [road, _plant(k_s)]
    conns = _road_connections()
    if control == "passive":
        c = C_PASSIVE[PASSIVE_MAIN] if c_passive is None else c_passive
        comps.append(ssp.Component("damper", "ViscousDamper.fmu", {"c_bound": c, "c_rebound": c}))
        conns += [
            ssp.Connection("plant.front.v_rel", "damper.v_rel"),
            ssp.Connection("plant.front.deflection", "damper.deflection"),
        ]
    else:
        fmu = {"skyhook": "SkyhookOnOff.fmu", "skyhookcont": "SkyhookContinuous.fmu"}[control]
        params = {"c_min": C_MIN, "c_max": C_MAX}
        if control == "skyhookcont":
            params["c_sky"] = C_SKY
        comps.append(ssp.Component("controller", fmu, params))
        comps.append(ssp.Component("damper", "IdealVariableDamper.fmu", {"c_min": C_MIN, "c_max": C_MAX, "tau": 0.0, "delay": 0.0}))
        conns += [ssp.Connection(f"plant.front.{s}", f"controller.{s}") for s in SENSORS]
        conns += [
            ssp.Connection("plant.front.v_rel", "damper.v_rel"),
            ssp.Connection("plant.front.deflection", "damper.deflection"),
            ssp.Connection("controller.force_demand", "damper.force_demand"),
        ]
    conns.append(ssp.Connection("damper.force", "plant.front.f_damper"))
    name = f"QuarterCar_{control}_{input_name}"
    if k_s != K_S:
        name += f"_k{int(k_s)}"
    if control == "passive" and c_passive is not None and c_passive != C_PASSIVE[PASSIVE_MAIN]:
        name += f"_c{int(c_passive)}"
    return ssp.System(
        name=name,
        components=comps,
        connections=conns,
        stop_time=STOP,
        step_size=STEP,
        description=f"[Ceiling algorithm] quarter car, {control}, {INPUT_LABELS[input_name]}",
    )


def systems(fmu_dir=None):
    out = {}
    for inp in INPUTS:
        for control in ("passive", "skyhook", "skyhookcont"):
            s = build(inp, control)
            out[s.name] = s
    return out


# libcosim steps Jacobi: bit-identical to our runner's Jacobi schedule. Against our ordered
# schedule it has two more steps of loop delay (controller -> damper -> plant): 1.1-1.4 %
# for the continuous law on the sine, 1.0-3.0 % for on-off (quarter_car.md: up to 12 % for
# on-off on 25 Hz white noise, which is why that one is not offered here).
INTEROP_VARIANTS = ("QuarterCar_skyhookcont_sine", "QuarterCar_skyhook_sine")

RECORD = PLANT_METRICS + ("plant.front.a_body", "plant.front.f_susp", "plant.front.f_tyre_dyn", "plant.front.deflection")


def record(system):
    """Outputs `metrics` and the plots read beyond the connected signals."""
    return list(RECORD)


def metrics(result):
    """RMS and peak body acceleration over the whole record ([Ceiling algorithm]'s measures), plus
    the plant's online metrics read at the final time."""
    a = np.asarray(result["plant.front.a_body"], dtype=float)
    out = {"rms_a_body": runs.rms(a), "max_a_body": float(np.max(np.abs(a)))}
    for name in PLANT_METRICS:
        if name in result.dtype.names:
            out[name.split(".", 1)[1]] = float(result[name][-1])
    return out


def _run(run, system, label=None):
    return runs.timed_run(run, system, record(system), label)


def reference(run, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for inp in INPUTS:
        for control in ("passive", "skyhook", "skyhookcont"):
            s = build(inp, control)
            results[(inp, control)] = r = _run(run, s)
            runs.write_csv(r, out / f"{s.name}.csv")
        for key, c in C_PASSIVE.items():
            if key == PASSIVE_MAIN:
                continue
            results[(inp, f"passive_{key}")] = _run(run, build(inp, "passive", c_passive=c))
        results[(inp, "passive_k6120")] = _run(run, build(inp, "passive", k_s=K_S_PRINTED))
        results[(inp, "skyhook_k6120")] = _run(run, build(inp, "skyhook", k_s=K_S_PRINTED))
    for f in SINE_SWEEP:
        for control in ("passive", "skyhook"):
            s = build("sine", control, sine_frequency=f)
            results[(f"sine{f}", control)] = _run(run, s, f"{s.name} {f} Hz")

    lines = [
        "QuarterCar ([Ceiling algorithm] Table 3): sprung-mass acceleration [m/s2], passive c = c_max = 11400 N.s/m vs",
        "skyhook on-off (eq. 7, IdealVariableDamper 1910..11400, no lag); k_s = 61200 N/m (see quarter_car.md)",
        f"{'measure':8} {'input':20} {'paper pas':>9} {'paper SA':>9} {'ours pas':>9} {'ours SA':>9} {'ours cont':>9}  SA lower (paper/ours)",
    ]
    for measure, key in (("RMS", "rms_a_body"), ("Maximum", "max_a_body")):
        for inp in INPUTS:
            sp, ss = PAPER_TABLE3[inp]["rms" if key == "rms_a_body" else "max"]
            p = metrics(results[(inp, "passive")])[key]
            s = metrics(results[(inp, "skyhook")])[key]
            c = metrics(results[(inp, "skyhookcont")])[key]
            note = "  (not claimed: the paper's peaks are 0.3 % apart)" if (inp, key) == ("random", "max_a_body") else ""
            lines.append(
                f"{measure:8} {INPUT_LABELS[inp]:20} {sp:9.4f} {ss:9.4f} {p:9.4f} {s:9.4f} {c:9.4f}  "
                f"{'yes' if ss < sp else 'no'}/{'yes' if s < p else 'no'}{note}"
            )
    lines.append("")
    lines.append("Sine frequency sweep (ours, 5 mm): RMS / max body acceleration [m/s2], passive c_max vs skyhook on-off")
    for f in SINE_SWEEP:
        p = metrics(results[(f"sine{f}", "passive")])
        s = metrics(results[(f"sine{f}", "skyhook")])
        lines.append(
            f"  {f:4.1f} Hz  passive {p['rms_a_body']:6.3f} / {p['max_a_body']:6.3f}   skyhook {s['rms_a_body']:6.3f} / {s['max_a_body']:6.3f}"
            f"   RMS lower {'yes' if s['rms_a_body'] < p['rms_a_body'] else 'no'}, max lower {'yes' if s['max_a_body'] < p['max_a_body'] else 'no'}"
        )
    lines.append("")
    lines.append("Sensitivity (ours): RMS / max body acceleration [m/s2]")
    lines.append(f"{'input':20} {'pas c_min':>15} {'pas mid':>15} {'pas c_max':>15} {'skyhook':>15} | {'pas k=6120':>15} {'sky k=6120':>15}")
    for inp in INPUTS:
        cells = []
        for k in ("passive_soft", "passive_mid", "passive", "skyhook", "passive_k6120", "skyhook_k6120"):
            m = metrics(results[(inp, k)])
            cells.append(f"{m['rms_a_body']:6.3f} / {m['max_a_body']:6.3f}")
        lines.append(f"{INPUT_LABELS[inp]:20} " + " ".join(f"{c:>15}" for c in cells[:4]) + " | " + " ".join(f"{c:>15}" for c in cells[4:]))

    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for ax, inp in zip(axes, INPUTS):
        for control, style in (("passive", "-"), ("skyhook", "--")):
            r = results[(inp, control)]
            ax.plot(r["time"], r["plant.front.a_body"], style, lw=0.8, label=control)
        ax.set_ylabel("a_body [m/s2]")
        ax.set_title(INPUT_LABELS[inp], fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out / "QuarterCar_a_body.png", dpi=80)
    plt.close(fig)
    return "\n".join(lines)
