"""Motorcycle reference system ([Riazian & Zarkandy]): the double bump at 40 km/h
over a 4-DOF motorcycle, passive viscous vs friction dampers with electromagnetic drive
under balance logic, with actuator delay 0/10/20/30 ms and with/without chatter removal.

Components (plain identifiers, wired by the port contract only):

- ``road_front``, ``road_rear``: Road.fmu, profile ``double_bump`` ([Riazian & Zarkandy] eq. 12), speed
  40 km/h; the rear one ``offset`` = wheelbase a + b of the Motorcycle FMU, so the rear wheel
  sees the same road wheelbase/speed later.
- ``bike``: Motorcycle.fmu (Sharp 1994 set; [Riazian & Zarkandy]'s Ducati table is lost).
- semi-active only: ``ctrl_front``, ``ctrl_rear`` (Balance.fmu) and ``damper_front``,
  ``damper_rear`` (FrictionDamper.fmu).

Passive variant: the plant's OWN passive dampers at the Sharp values (fork 550 N.s/m, rear
1100 N.s/m), no damper or controller FMU. Why: the "conventional passive suspension" of the
paper is a continuous viscous damper, and inside the plant it is integrated with the RK4
sub-steps, exactly; a ViscousDamper FMU would give the force of the communication point,
held over the 1 ms step (a half-step delay in a damping loop). The tests check that the
FMU route (ViscousDamper + PassiveController) gives the same numbers to < 1 %, so both are
the same benchmark.
"""

from __future__ import annotations

import pathlib
import sys
import time

import fmpy
import numpy as np

from .. import runs, ssp

SPEED = 40.0 / 3.6  # [Riazian & Zarkandy]: "the motor speed is considered 40 kilometers per hour"
STOP_TIME = 5.0  # both bumps (0.5-0.75 s and 3-3.25 s at the front) and their decay
STEP = 1e-3
DELAYS = (0.0, 0.010, 0.020, 0.030)  # [Riazian & Zarkandy]: ideal, 10, 20, 30 ms
# Sharp (1994) passive dampers (the plant's descriptions name them): fork, rear.
C_PASSIVE = {"front": 550.0, "rear": 1100.0}
CORNERS = ("front", "rear")
SENSORS = ("deflection", "v_rel", "v_body", "a_body", "v_wheel", "a_wheel", "f_spring", "f_tyre_dyn")
# The plant's online metrics and the signals the paper plots, recorded in every run.
RECORD = (
    "bike.cg.aw",
    "bike.front.aw",
    "bike.rear.aw",
    "bike.cg.a",
    "bike.cg.a_pitch",
    "bike.front.a_body",
    "bike.rear.a_body",
    "bike.front.deflection",
    "bike.rear.deflection",
    "bike.front.v_rel",
    "bike.rear.v_rel",
    "bike.front.f_tyre_dyn",
    "bike.rear.f_tyre_dyn",
    "bike.front.f_tyre_rms",
    "bike.rear.f_tyre_rms",
    "bike.front.f_tyre_max",
    "bike.rear.f_tyre_max",
    "bike.front.f_susp",
    "bike.rear.f_susp",
)
# [Riazian & Zarkandy] Table 3 (its own half-vehicle model, not the Ducati) and Table 4 (Ducati,
# balance with chatter removal at 10 ms).
PAPER_TABLE3 = {
    "passive": {"aw": 0.0757, "awf": 0.0986, "awr": 0.1460},
    "balance_delay30": {"aw": 0.0648, "awf": 0.0721, "awr": 0.1132},
    "balance_delay20_chatter": {"aw": 0.0511, "awf": 0.0644, "awr": 0.0982},
}
PAPER_TABLE4 = {
    "passive": {"awf": 0.6706, "awr": 1.002},
    "balance_delay10_chatter": {"awf": 0.2144, "awr": 0.3015},
}
PAPER_PEAK_FRONT = {"passive": "> 4", "balance": "about 2.5"}  # m/s2, [Riazian & Zarkandy] Fig. 3 text


def _md_start(fmu_dir, fmu, name):
    md = fmpy.read_model_description(str(pathlib.Path(fmu_dir) / fmu))
    return float(next(v for v in md.modelVariables if v.name == name).start)


def wheelbase(fmu_dir):
    """a + b of the Motorcycle FMU's defaults (Sharp: 0.907 + 0.632 = 1.539 m)."""
    return _md_start(fmu_dir, "Motorcycle.fmu", "a") + _md_start(fmu_dir, "Motorcycle.fmu", "b")


def _roads(fmu_dir):
    road = {"profile": "double_bump", "speed": SPEED}
    comps = [
        ssp.Component("road_front", "Road.fmu", dict(road, offset=0.0)),
        ssp.Component("road_rear", "Road.fmu", dict(road, offset=wheelbase(fmu_dir))),
    ]
    conns = []
    for corner in CORNERS:
        for port in ("z_road", "dz_road"):
            conns.append(ssp.Connection(f"road_{corner}.{port}", f"bike.{corner}.{port}"))
    return comps, conns


def passive(fmu_dir, name="Motorcycle_passive"):
    comps, conns = _roads(fmu_dir)
    params = {"metrics_start": 0.0}
    for corner in CORNERS:
        params[f"{corner}.c_bound"] = C_PASSIVE[corner]
        params[f"{corner}.c_rebound"] = C_PASSIVE[corner]
    comps.append(ssp.Component("bike", "Motorcycle.fmu", params))
    return ssp.System(
        name=name,
        components=comps,
        connections=conns,
        stop_time=STOP_TIME,
        step_size=STEP,
        description="[Riazian & Zarkandy] motorcycle on the double bump at 40 km/h, passive viscous "
        "suspension (the plant's own dampers at Sharp's 550/1100 N.s/m)",
    )


def controlled(
    fmu_dir,
    name,
    controller="Balance.fmu",
    damper="FrictionDamper.fmu",
    controller_params=None,
    damper_params=None,
    description="",
):
    """Road x2 -> bike <-> controller -> damper -> bike, one controller and damper per corner."""
    comps, conns = _roads(fmu_dir)
    comps.append(ssp.Component("bike", "Motorcycle.fmu", {"metrics_start": 0.0}))
    for corner in CORNERS:
        ctrl, damp = f"ctrl_{corner}", f"damper_{corner}"
        comps.append(ssp.Component(ctrl, controller, dict(controller_params or {})))
        comps.append(ssp.Component(damp, damper, dict(damper_params or {})))
        for s in SENSORS:
            conns.append(ssp.Connection(f"bike.{corner}.{s}", f"{ctrl}.{s}"))
        conns.append(ssp.Connection(f"bike.{corner}.v_rel", f"{damp}.v_rel"))
        conns.append(ssp.Connection(f"bike.{corner}.deflection", f"{damp}.deflection"))
        conns.append(ssp.Connection(f"{ctrl}.force_demand", f"{damp}.force_demand"))
        conns.append(ssp.Connection(f"{damp}.force", f"bike.{corner}.f_damper"))
    return ssp.System(
        name=name, components=comps, connections=conns, stop_time=STOP_TIME, step_size=STEP,
        description=description,
    )


# The friction damper as [Riazian & Zarkandy] models it (§3: "the simplified model of Coulomb friction";
# the delay is the only actuator dynamics, "delay ... ideal and zero" in its first example):
#  - tau = 0: no coil lag beside the transport delay (the FMU's default 11 ms is [Guglielmino 2008]'s);
#  - v_stick = 0.01 m/s: a near-Coulomb stick band (default 0.05). With 0.05 the stick band
#    acts as a 24 kN.s/m viscous damper near v_rel = 0 and the balance logic hardly chatters
#    (chatter removal then changes almost nothing); at 0.01 the on/off law and the nearly
#    discontinuous friction force flip v_rel near the switching points, which is the
#    chattering [Riazian & Zarkandy] describes. The loop gain mu*N/(v_stick*m_wheel)*h exceeds 1 there,
#    so the chatter's fine structure is set by the 1 ms sampled loop, as for any sampled
#    Coulomb device (the FMU README's stability note), and it stays bounded by mu*N.
FRICTION = {"tau": 0.0, "v_stick": 0.01}


def balance(fmu_dir, delay, chatter):
    """Friction dampers under balance logic. The controllers bind only `chatter_removal`
    (a parameter every controller FMU has) and only when it is on, so a controller FMU can be
    swapped without touching the SSD: Balance's law parameters keep their defaults
    (b = 2.5 with mu = 0.4: full cancellation, b*mu = 1, [Guglielmino 2008] §7.4; z1 = z2 = 0: paper
    000's pure position law, eq. 10)."""
    ms = int(round(delay * 1000))
    name = f"Motorcycle_balance_delay{ms}" + ("_chatter" if chatter else "")
    return controlled(
        fmu_dir,
        name,
        controller_params={"chatter_removal": True} if chatter else {},
        damper_params=dict(FRICTION, delay=float(delay)),
        description=f"[Riazian & Zarkandy] motorcycle on the double bump at 40 km/h, friction dampers "
        f"(electromagnetic drive, {ms} ms delay) under balance logic"
        + (", with chatter removal" if chatter else ""),
    )


def passive_fmu(fmu_dir, name="Motorcycle_passive_viscous_fmu"):
    """The passive benchmark the other way round: ViscousDamper FMUs at the Sharp values
    (PassiveController in the controller slot; the viscous damper ignores its demand).
    Not shipped; the tests check it against `passive` (coupling error of the held force)."""
    s = controlled(fmu_dir, name, controller="PassiveController.fmu", damper="ViscousDamper.fmu")
    for corner in CORNERS:
        s.component(f"damper_{corner}").parameters.update(
            {"c_bound": C_PASSIVE[corner], "c_rebound": C_PASSIVE[corner]}
        )
    return s


def variant_name(delay, chatter):
    return f"Motorcycle_balance_delay{int(round(delay * 1000))}" + ("_chatter" if chatter else "")


def systems(fmu_dir):
    out = {}
    s = passive(fmu_dir)
    out[s.name] = s
    for chatter in (False, True):
        for d in DELAYS:
            s = balance(fmu_dir, d, chatter)
            out[s.name] = s
    return out


# Table 3's two semi-active columns (libcosim comparison).
INTEROP_VARIANTS = ("Motorcycle_balance_delay30", "Motorcycle_balance_delay20_chatter")


def record(system):
    """Plant outputs the metrics and plots need beyond the connected signals."""
    return list(RECORD)


def switches(demand, threshold=1.0):
    """On/off switches of one controller from its recorded force demand, on = |demand| >=
    on_threshold (the controller's default 1 N). The masters record only Real signals, so
    the FMU's Integer `switch_count` cannot be read; this is its rule (the balance law's
    off demand is exactly 0; while smoothing, the FMU itself uses |demand| >= on_threshold).
    It can differ from the FMU only where the law is on with |demand| < 1 N, i.e. for a
    deflection below 0.11 mm (front) / 0.04 mm (rear)."""
    on = np.abs(np.asarray(demand)) >= threshold
    return int(np.count_nonzero(on[1:] != on[:-1]))


def metrics(result):
    """aw at the CG, front and rear (the plant's online ISO 2631 Wk RMS over the whole record,
    read at the final time), peak |body acceleration| front/rear (sampled at the 1 ms
    communication points), RMS dynamic tyre forces, and the total controller switch count."""
    names = result.dtype.names
    m = {
        "aw": float(result["bike.cg.aw"][-1]),
        "awf": float(result["bike.front.aw"][-1]),
        "awr": float(result["bike.rear.aw"][-1]),
        "peak_front": float(np.max(np.abs(result["bike.front.a_body"]))),
        "peak_rear": float(np.max(np.abs(result["bike.rear.a_body"]))),
        "f_tyre_rms_front": float(result["bike.front.f_tyre_rms"][-1]),
        "f_tyre_rms_rear": float(result["bike.rear.f_tyre_rms"][-1]),
    }
    if "ctrl_front.force_demand" in names:
        m["switches"] = float(
            switches(result["ctrl_front.force_demand"]) + switches(result["ctrl_rear.force_demand"])
        )
    return m


# ---------------------------------------------------------------------------------------
# The comparison with the paper.


def run_all(run, names=None, fmu_dir=runs.DIST, log=sys.stderr):
    """name -> record array for every shipped variant (or `names`), one stderr line per run."""
    variants = systems(fmu_dir)
    out = {}
    pool = getattr(run, "pool", None)  # cosim.sweep.SystemPool: all at once on its cluster
    if pool is not None:
        chosen = list(names or variants)
        done = pool.map([(variants[n], record(variants[n]), None, True) for n in chosen], label="motorcycle")
        return {n: result for n, (_, result, _) in zip(chosen, done)}
    for name in names or variants:
        started = time.time()
        system = variants[name]
        out[name] = run(system, record=record(system))
        if log is not None:
            print(f"  {name}: {time.time() - started:.2f} s", file=log, flush=True)
    return out


def _yes(flag):
    return "yes" if flag else "NO"


def claims(m):
    """The issue-6 claims 1-4 on the metrics of every variant: list of (claim, holds, detail)."""
    p = m["Motorcycle_passive"]
    semi = [variant_name(d, c) for c in (False, True) for d in DELAYS]
    out = []
    for key in ("aw", "awf", "awr", "peak_front"):
        worst = max(m[v][key] for v in semi)
        out.append((f"1: balance lowers {key} vs passive (all 8 variants)", worst < p[key], f"passive {p[key]:.4g}, worst balance {worst:.4g}"))
    for chatter in (False, True):
        aw = [m[variant_name(d, chatter)]["aw"] for d in DELAYS]
        out.append((
            f"2: aw grows 0 -> 10 -> 20 -> 30 ms ({'with' if chatter else 'no'} chatter removal)",
            all(a < b for a, b in zip(aw, aw[1:])),
            " -> ".join(f"{a:.4f}" for a in aw),
        ))
    b30, c20 = m["Motorcycle_balance_delay30"], m["Motorcycle_balance_delay20_chatter"]
    for key in ("aw", "awf", "awr"):
        out.append((
            f"3: {key}: passive > balance 30 ms > chatter removal 20 ms",
            p[key] > b30[key] > c20[key],
            f"{p[key]:.4f} > {b30[key]:.4f} > {c20[key]:.4f}",
        ))
    for d in DELAYS:
        n0, n1 = m[variant_name(d, False)]["switches"], m[variant_name(d, True)]["switches"]
        out.append((f"4: chatter removal lowers switches at {d * 1000:.0f} ms", n1 < n0, f"{n0:.0f} -> {n1:.0f}"))
    return out


def _plot(results, pairs, path, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for ax, corner in zip(axes, CORNERS):
        for name, label, style in pairs:
            r = results[name]
            ax.plot(r["time"], r[f"bike.{corner}.a_body"], style, lw=0.9, label=label)
        ax.set_ylabel(f"{corner} body acc. [m/s²]")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def reference(run, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = run_all(run)
    for name, r in results.items():
        runs.write_csv(r, out / f"{name}.csv")
    m = {name: metrics(r) for name, r in results.items()}

    P = "Motorcycle_passive"
    _plot(results, [(P, "passive viscous", "C0-"), ("Motorcycle_balance_delay0", "balance, 0 ms", "C3-")],
          out / "fig3_passive_vs_balance_delay0.png", "[Riazian & Zarkandy] Fig. 3: passive vs friction damper + balance, no delay")
    _plot(results, [("Motorcycle_balance_delay0", "balance, 0 ms", "C3-"), ("Motorcycle_balance_delay30", "balance, 30 ms", "C2-")],
          out / "fig4_balance_delay30.png", "[Riazian & Zarkandy] Fig. 4: balance with 30 ms delay (vs 0 ms)")
    _plot(results, [(P, "passive viscous", "C0-"), ("Motorcycle_balance_delay20_chatter", "balance, 20 ms, chatter removal", "C1-")],
          out / "fig5_balance_delay20_chatter.png", "[Riazian & Zarkandy] Fig. 5: chatter removal at 20 ms delay vs passive")
    _plot(results, [(P, "passive viscous", "C0-"), ("Motorcycle_balance_delay10_chatter", "balance, 10 ms, chatter removal", "C1-")],
          out / "fig6_balance_delay10_chatter.png", "[Riazian & Zarkandy] Fig. 6 (Table 4 case): chatter removal at 10 ms vs passive")

    lines = []
    w = lines.append
    w("Motorcycle ([Riazian & Zarkandy]): Sharp-1994 motorcycle, double bump (eq. 12) at 40 km/h, 0-5 s,")
    w("aw = ISO 2631 Wk RMS over the whole record. Paper numbers are for ITS vehicles (Table 3: a")
    w("half-vehicle model, Table 4: a Ducati, parameters lost), so magnitudes are not comparable;")
    w("the claims are directions and orderings.")
    w("")
    w(f"{'variant':40s} {'aw':>8s} {'awf':>8s} {'awr':>8s} {'peak f':>8s} {'peak r':>8s} {'Ftyre f':>8s} {'Ftyre r':>8s} {'switch':>7s}")
    for name, x in m.items():
        sw = f"{x['switches']:7.0f}" if "switches" in x else f"{'-':>7s}"
        w(f"{name:40s} {x['aw']:8.4f} {x['awf']:8.4f} {x['awr']:8.4f} {x['peak_front']:8.3f} {x['peak_rear']:8.3f} "
          f"{x['f_tyre_rms_front']:8.1f} {x['f_tyre_rms_rear']:8.1f} {sw}")
    w("(peak = max |body acceleration| [m/s2], Ftyre = RMS dynamic tyre force [N], switch = on/off switches front + rear)")
    w("")
    w("Paper Table 3 vs ours                  paper aw  awf     awr    | ours aw  awf     awr    | ours/passive")
    for key, name in (("passive", P), ("balance_delay30", "Motorcycle_balance_delay30"), ("balance_delay20_chatter", "Motorcycle_balance_delay20_chatter")):
        s, o = PAPER_TABLE3[key], m[name]
        w(f"  {key:34s} {s['aw']:7.4f} {s['awf']:7.4f} {s['awr']:7.4f} | {o['aw']:7.4f} {o['awf']:7.4f} {o['awr']:7.4f} | "
          f"{o['aw'] / m[P]['aw']:.3f} {o['awf'] / m[P]['awf']:.3f} {o['awr'] / m[P]['awr']:.3f} "
          f"(paper {s['aw'] / PAPER_TABLE3['passive']['aw']:.3f} {s['awf'] / PAPER_TABLE3['passive']['awf']:.3f} {s['awr'] / PAPER_TABLE3['passive']['awr']:.3f})")
    w("")
    w("Paper Table 4 (Ducati, chatter removal, 10 ms) vs ours   paper awf  awr    | ours awf  awr")
    c10 = m["Motorcycle_balance_delay10_chatter"]
    w(f"  passive                                                {PAPER_TABLE4['passive']['awf']:7.4f} {PAPER_TABLE4['passive']['awr']:7.4f} | {m[P]['awf']:7.4f} {m[P]['awr']:7.4f}")
    w(f"  semi-active                                            {PAPER_TABLE4['balance_delay10_chatter']['awf']:7.4f} {PAPER_TABLE4['balance_delay10_chatter']['awr']:7.4f} | {c10['awf']:7.4f} {c10['awr']:7.4f}")
    w(f"  ratio semi/passive                                     {0.2144 / 0.6706:7.3f} {0.3015 / 1.002:7.3f} | {c10['awf'] / m[P]['awf']:7.3f} {c10['awr'] / m[P]['awr']:7.3f}")
    w("")
    w(f"Peak front body acceleration (paper Fig. 3 text: passive > 4, semi-active about 2.5 m/s2): "
      f"passive {m[P]['peak_front']:.2f}, balance 0 ms {m['Motorcycle_balance_delay0']['peak_front']:.2f}, "
      f"balance 10 ms + chatter removal {c10['peak_front']:.2f} m/s2")
    w("")
    w("Claims (issue 6, motorcycle items 1-4):")
    for claim, ok, detail in claims(m):
        w(f"  [{_yes(ok):>3s}] {claim:62s} {detail}")
    return "\n".join(lines)
