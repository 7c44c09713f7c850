"""Truck reference system ([Guglielmino 2008] §7.6, the study of Tsampardoukas, Stammers & Guglielmino): the
tractor-semitrailer half truck of Table 7.4, MR dampers on the drive and trailer axles under
hybrid balance control (eqs. 7.11-7.12), for road damage reduction.

Components (plain identifiers, wired by the port contract only):

- ``road_steer``, ``road_drive``, ``road_trailer``: Road.fmu, same profile, seed and speed;
  ``offset`` = the axle's distance behind the steer axle from the HalfTruck geometry
  (drive: l1 + l2 = 6.0 m; trailer: l1 + l4 + l5 + l6 = 16.307 m), so all axles run over the
  same road, later.
- ``truck``: HalfTruck.fmu. The steer axle keeps the plant's own passive damper (10 kN.s/m,
  Table 7.4); the drive and trailer axles get their force from a damper FMU.
- ``damper_drive``, ``damper_trailer``: ViscousDamper.fmu (the study's benchmark: bilinear,
  damping ratios 0.15 bound / 0.35 rebound, values from the plant's calculated parameters
  ``<axle>.c_bound_benchmark`` / ``c_rebound_benchmark``) or MRDamper.fmu (``fail_safe``:
  0 A, "passive MR"; or driven by the controller).
- ``ctrl_drive``, ``ctrl_trailer`` (semi-active only): HybridBalance.fmu.

Choices (see truck.md for the reasoning):

- Trailer suspension stiffness 1.558 MN/m, not Table 7.4's printed 155800 N/m: the table's
  damping rates are exactly 20 % of critical damping for the drive axle (27627 N.s/m) and,
  with 1.558 MN/m, for the trailer axle too (44506 N.s/m to 0.02 %); with the printed value
  the trailer's would be 63 % of critical, and its suspension frequency 0.7 Hz instead of the
  drive axle's 2.23 Hz. A lost digit.
- ``c_crit`` of the controller = the corner's critical damping 2*sqrt(k_s*m_sprung) (from
  the plant's benchmark values / 0.15), so b_2 = b_3 = 0.2 give Table 7.4's damping rates.
- MR damper sized for the truck: the current-dependent coefficients of the MRDamper's
  assumed 2000-kg-car-sized law times ``MR_SCALE`` (6); the 0 A coefficients unchanged.
- Issue 15: ``Case(device=...)`` swaps only the damper .fmu under the same HybridBalance:
  the IdealVariableDamper at the MR damper's level ("ideal", ships), and two probes for the
  reference ("ideal_wide", "mr_x3"); see DEVICES and truck.md.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import pathlib
import sys
import time

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave

from .. import runs, ssp

STEP = 1e-3
CORNERS = ("drive", "trailer")  # the controlled axles
AXLES = ("steer", "drive", "trailer")
SENSORS = ("deflection", "v_rel", "v_body", "a_body", "v_wheel", "a_wheel", "f_spring", "f_tyre_dyn")
UNSPRUNG = {"drive": 520.0, "trailer": 340.0}  # Table 7.4 m_u2, m_u3 (the plant's defaults)

# Trailer suspension stiffness: Table 7.4 prints 155800 N/m; 1.558 MN/m makes its damping
# rate c_t = 44506 N.s/m exactly 20 % of critical, like the drive axle's (module docstring).
TRAILER_K_S = 1.558e6

# Roads of §7.6.2 (Wong 1993): S(n) = Csp*n^-N, n in cycles/m.
ROADS = {
    "smooth": {"profile": "wong", "wong.Csp": 4.8e-7, "wong.N": 2.1},
    "gravel": {"profile": "wong", "wong.Csp": 4.4e-6, "wong.N": 2.1},
    # Table 7.6, eq. (7.13): 8 mm high / deep, 1 m long; starts 5 m ahead of the steer axle.
    "bump": {"profile": "bump", "bump.height": 0.008, "bump.width": 1.0, "bump.start": 5.0},
    "pothole": {"profile": "pothole", "bump.height": 0.008, "bump.width": 1.0, "bump.start": 5.0},
    # Figs. 7.40-7.42: 5 mm, 2 Hz sine (a road: each axle gets it offset/speed later).
    "sine": {"profile": "sine", "sine.amplitude": 0.005, "sine.frequency": 2.0},
}
RANDOM_ROADS = ("smooth", "gravel")
ROAD_SEED = 1  # the same road realization for every variant: comparisons are paired
FADE_IN = 5.0  # m, the Road's random.fade_in default
SETTLE = 1.0  # s after the trailer axle has passed the fade-in, before the metrics start
MEASURE = 12.0  # s of metrics per random-road run
SPEEDS = (5.0, 10.0, 15.0, 20.0, 25.0)  # m/s, study Figs. 7.43-7.46, 7.55
TAUS = (0.005, 0.010, 0.015, 0.020)  # s, §7.6.8.3 / Fig. 7.55
TAU_DEFAULT = 0.011  # s, §7.6.8.3: 64 % in 11 ms
CANCELLATIONS = (0.25, 0.5, 0.75, 1.0)  # Fig. 7.45
# §7.6.4: b_2 = b_3 = 0.2 of critical damping on the roads; Table 7.6: b_2 = 0.5, b_3 = 0.2
# for the bump and pothole.
B_ROAD = (0.2, 0.2)
B_TABLE76 = (0.5, 0.2)
IMPULSE_SPEED = 10.0  # Table 7.6
IMPULSE_STOP = 5.0  # s: the trailer axle leaves the bump at 2.23 s, then 2.8 s of decay
SINE_SPEED = 15.0
SINE_STOP = 6.0

# MR damper for the truck. The MRDamper FMU's assumed current law (a = 6000 + 20000*I N/m,
# a1 = 2000 + 8000*I N.s/m) gives 0.6 kN at 0 A and 4.9 kN at 2 A on the 22 mm / 1 Hz stroke
# of Fig. 7.39: less than the passive drive damper (3.8/8.8 kN bound/rebound there). Truck
# sizing: the current-dependent parts times MR_SCALE, the 0 A parts as they are (the study:
# "very low damping" at 0 A).
MR_SCALE = 6.0
MR_PARAMS = {"alpha_0": 6000.0, "alpha_i": 20000.0 * MR_SCALE, "c_0": 2000.0, "c_i": 8000.0 * MR_SCALE}

# Measurement noise (§7.6.8): white noise on the measured relative velocity and axle
# acceleration. The study's level is only shown in a lost figure (7.49); chosen ~13 % / ~15 %
# of the drive axle's RMS v_rel (0.077 m/s) and a_wheel (6.3 m/s2) on the smooth road at
# 15 m/s.
NOISE = {"noise_std.v_rel": 0.01, "noise_std.a_wheel": 1.0}
NOISE_SEEDS = {"drive": 11, "trailer": 12}  # independent noise per controller

# Issue 15: the same hybrid balance and controller FMU with only the damper .fmu swapped.
# DEVICES (Case.device):
# - "mr": MRDamper with MR_PARAMS, the lag on the coil current (the reference variants);
# - "ideal": IdealVariableDamper, force = -c*v_rel with the lag on c, at the truck MR
#   damper's level: c_min / c_max = the MR damper's force at 0 A / 2 A on the 22 mm, 1 Hz
#   stroke of Fig. 7.39 (0.64 / 26.4 kN, fmu-damper README) divided by that stroke's peak
#   velocity 2*pi*1*0.022 = 0.138 m/s, the same device on both axles (like the MR damper);
# - "ideal_wide": IdealVariableDamper with c in [IDEAL_C_MIN, wide_ceiling(corner)]: the
#   "ideal" device with only its ceiling raised, as far as the 1 ms coupling can follow, so
#   that the comparison isolates the ceiling; the nearest we have to the independent
#   monolithic model of issue 15 (force lagged, only clipped to f*v_rel <= 0). Its floor
#   was 0 once: then its fail-safe case is a truck without damping on the drive and trailer
#   axles, which on gravel at 20 m/s drove v_rel past 10 m/s (the damper's declared range;
#   the plant has no bump stops).
# - "mr_x<N>": MRDamper with its current-dependent coefficients N times MR_PARAMS' (more
#   force authority at 2 A, the same 0 A floor).
DEVICES = ("mr", "ideal", "ideal_wide")
FIG7_39_PEAK_VELOCITY = 2.0 * math.pi * 1.0 * 0.022  # m/s
IDEAL_C_MIN = 640.0 / FIG7_39_PEAK_VELOCITY  # N.s/m, 4.6 kN.s/m
IDEAL_C_MAX = 26400.0 / FIG7_39_PEAK_VELOCITY  # N.s/m, 191 kN.s/m


def wide_ceiling(corner):
    """c_max of the "ideal_wide" device: the corner's unsprung mass over the communication step
    (520 / 340 kN.s/m, 3.8 / 1.5 x the drive / trailer critical damping).

    Why this and not more: the damper's force is computed from v_rel at a communication point
    and held over the step, an explicit Euler step of the damping term. The relative motion
    of wheel and body then grows as (1 - c*h/mu) per step, mu = the reduced mass of the wheel
    and the body point (drive 293 kg, trailer 324 kg with Table 7.4's masses and inertias), so
    a held-force coupling is unstable above c = 2*mu/h (5.9e5 / 6.5e5 N.s/m at 1 ms).
    The earlier ceiling, 10 x critical damping (1.38e6 / 2.22e6), was beyond that: capped at
    the device's declared 1e6 it grew drive force spikes of 0.53 MN (gravel, 15 m/s, 8 s),
    uncapped one run drove v_rel to -10.3 m/s, past the damper's declared 10 m/s.
    m_u/h keeps c*h/mu at 1.77 / 1.05, inside the limit, and inside the device's declared
    range (tests/test_reference_truck.py checks both against the FMUs' own parameters)."""
    return UNSPRUNG[corner] / STEP


def mr_parameters(device):
    """MRDamper parameters of an "mr" / "mr_x<N>" device."""
    scale = 1.0 if device == "mr" else float(device.removeprefix("mr_x").replace("p", "."))
    return dict(MR_PARAMS, alpha_i=MR_PARAMS["alpha_i"] * scale, c_i=MR_PARAMS["c_i"] * scale)


def _start(fmu_dir, fmu, name):
    md = fmpy.read_model_description(str(pathlib.Path(fmu_dir) / fmu))
    return float(next(v for v in md.modelVariables if v.name == name).start)


@functools.lru_cache(maxsize=None)
def axle_offsets(fmu_dir):
    """Distance of each axle behind the steer axle, from the HalfTruck's default geometry."""
    l1, l2, l4, l5, l6 = (_start(fmu_dir, "HalfTruck.fmu", n) for n in ("l1", "l2", "l4", "l5", "l6"))
    return {"steer": 0.0, "drive": l1 + l2, "trailer": l1 + l4 + l5 + l6}


def plant_parameters():
    return {"trailer.k_s": TRAILER_K_S}


@functools.lru_cache(maxsize=None)
def calculated(fmu_dir):
    """The HalfTruck's calculated parameters (static loads, benchmark dampers) with our
    parameters, read from the FMU itself after initialization."""
    path = pathlib.Path(fmu_dir) / "HalfTruck.fmu"
    md = fmpy.read_model_description(str(path))
    variables = {v.name: v for v in md.modelVariables}
    unzipdir = fmpy.extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="probe")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        for name, value in plant_parameters().items():
            fmu.setReal([variables[name].valueReference], [float(value)])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        names = [n for n, v in variables.items() if v.causality == "calculatedParameter"]
        values = fmu.getReal([variables[n].valueReference for n in names])
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return dict(zip(names, (float(x) for x in values)))


def benchmark_damping(fmu_dir, corner):
    c = calculated(str(fmu_dir))
    return c[f"{corner}.c_bound_benchmark"], c[f"{corner}.c_rebound_benchmark"]


def critical_damping(fmu_dir, corner):
    """2*sqrt(k_s*m_sprung) of the corner: the plant's 0.15-ratio benchmark / 0.15."""
    return benchmark_damping(fmu_dir, corner)[0] / 0.15


@dataclasses.dataclass(frozen=True)
class Case:
    """One run: damper ('passive' viscous benchmark, 'mr0' MR at 0 A, 'hb' MR + hybrid
    balance), road (ROADS key), speed [m/s], MR time constant, cancellation b_r, b_2, b_3,
    measurement noise."""

    damper: str
    road: str
    speed: float
    tau: float = TAU_DEFAULT
    b_r: float = 1.0
    b_2: float | None = None  # None: B_ROAD on roads and the sine, B_TABLE76 on bump/pothole
    b_3: float | None = None
    noise: bool = False
    measure: float = MEASURE
    device: str = "mr"  # DEVICES: the controlled damper of 'hb' (issue 15)

    @property
    def b(self):
        default = B_TABLE76 if self.road in ("bump", "pothole") else B_ROAD
        return (default[0] if self.b_2 is None else self.b_2, default[1] if self.b_3 is None else self.b_3)

    @property
    def name(self):
        if self.damper == "hb":
            label = f"hb{round(self.b_r * 100)}"
            if self.device != "mr":
                label += f"_{self.device}"
            if self.b != (B_TABLE76 if self.road in ("bump", "pothole") else B_ROAD):
                label += f"_b2x{round(self.b[0] * 100):02d}_b3x{round(self.b[1] * 100):02d}"
            if abs(self.tau - TAU_DEFAULT) > 1e-12:
                label += f"_tau{round(self.tau * 1000)}"
            if self.noise:
                label += "_noise"
        elif self.damper == "mr0":
            # the device's fail-safe floor: 0 A for the MR damper, c held at c_min otherwise
            label = "mr0A" if self.device == "mr" else f"{self.device}_{'0A' if self.device.startswith('mr') else 'cmin'}"
        else:
            label = "passive"
        speed = f"{self.speed:g}".replace(".", "p")
        suffix = "" if abs(self.measure - MEASURE) < 1e-12 or self.road not in RANDOM_ROADS else f"_T{self.measure:g}"
        return f"Truck_{label}_{self.road}{speed}{suffix}".replace(".", "p")

    def timing(self, fmu_dir):
        """(metrics_start, stop_time) [s]."""
        if self.road in RANDOM_ROADS:
            start = (axle_offsets(str(fmu_dir))["trailer"] + FADE_IN) / self.speed + SETTLE
            # on the 0.1 s grid, so the stop time is a whole number of 1 ms steps
            start = round(math.ceil(start * 10.0 - 1e-9) / 10.0, 6)
            return start, round(start + self.measure, 6)
        if self.road == "sine":
            return 0.0, SINE_STOP
        return 0.0, IMPULSE_STOP


def build(fmu_dir, case: Case) -> ssp.System:
    fmu_dir = str(fmu_dir)
    offsets = axle_offsets(fmu_dir)
    start, stop = case.timing(fmu_dir)
    comps, conns = [], []
    for axle in AXLES:
        params = dict(ROADS[case.road], speed=float(case.speed), offset=float(offsets[axle]), seed=ROAD_SEED)
        comps.append(ssp.Component(f"road_{axle}", "Road.fmu", params))
        for port in ("z_road", "dz_road"):
            conns.append(ssp.Connection(f"road_{axle}.{port}", f"truck.{axle}.{port}"))
    comps.append(ssp.Component("truck", "HalfTruck.fmu", dict(plant_parameters(), metrics_start=float(start))))
    for corner in CORNERS:
        damp = f"damper_{corner}"
        if case.damper == "passive":
            c_bound, c_rebound = benchmark_damping(fmu_dir, corner)
            comps.append(ssp.Component(damp, "ViscousDamper.fmu", {"c_bound": c_bound, "c_rebound": c_rebound}))
        elif case.damper in ("mr0", "hb") and case.device.startswith("ideal"):
            if case.device == "ideal":
                c_range = {"c_min": IDEAL_C_MIN, "c_max": IDEAL_C_MAX}
            elif case.device == "ideal_wide":
                c_range = {"c_min": IDEAL_C_MIN, "c_max": wide_ceiling(corner)}
            else:
                raise ValueError(f"unknown device {case.device!r}")
            if case.damper == "mr0":
                c_range["c_max"] = c_range["c_min"]
            comps.append(ssp.Component(damp, "IdealVariableDamper.fmu", dict(c_range, tau=float(case.tau))))
        elif case.damper in ("mr0", "hb") and case.device.startswith("mr"):
            params = dict(mr_parameters(case.device), tau=float(case.tau))
            if case.damper == "mr0":
                params["fail_safe"] = True
            comps.append(ssp.Component(damp, "MRDamper.fmu", params))
        else:
            raise ValueError(f"unknown damper {case.damper!r}")
        conns.append(ssp.Connection(f"truck.{corner}.v_rel", f"{damp}.v_rel"))
        conns.append(ssp.Connection(f"truck.{corner}.deflection", f"{damp}.deflection"))
        conns.append(ssp.Connection(f"{damp}.force", f"truck.{corner}.f_damper"))
        if case.damper == "hb":
            ctrl = f"ctrl_{corner}"
            b_2, b_3 = case.b
            params = {
                "b_r": float(case.b_r),
                "m_u": UNSPRUNG[corner],
                "c_crit": critical_damping(fmu_dir, corner),
                "b_2": float(b_2),
                "b_3": float(b_3),
            }
            if case.noise:
                params.update(NOISE)
                params["noise_seed"] = NOISE_SEEDS[corner]
            comps.append(ssp.Component(ctrl, "HybridBalance.fmu", params))
            for s in SENSORS:
                conns.append(ssp.Connection(f"truck.{corner}.{s}", f"{ctrl}.{s}"))
            conns.append(ssp.Connection(f"{ctrl}.force_demand", f"{damp}.force_demand"))
    damper_text = {
        "passive": "passive viscous benchmark dampers (bilinear, damping ratio 0.15 bound / 0.35 rebound)",
        "mr0": "passive MR dampers at 0 A (fail-safe)" if case.device.startswith("mr") else "ideal variable dampers held at c_min",
        "hb": f"{'ideal variable dampers' if case.device.startswith('ideal') else 'MR dampers'} (tau {case.tau * 1000:g} ms) under hybrid balance, {case.b_r * 100:g} % cancellation, "
        f"b_2 {case.b[0]:g}, b_3 {case.b[1]:g}" + (", measurement noise" if case.noise else ""),
    }[case.damper]
    return ssp.System(
        name=case.name,
        components=comps,
        connections=conns,
        stop_time=float(stop),
        step_size=STEP,
        description=f"[Guglielmino 2008] section 7.6 half truck, {case.road} road at {case.speed:g} m/s, drive and trailer axles: {damper_text}",
    )


def shipped_cases():
    """The variants that ship as dist/<name>.ssp (other speeds: build(Case(...)))."""
    cases = []
    for road in RANDOM_ROADS:
        for damper in ("passive", "mr0", "hb"):
            cases.append(Case(damper, road, 15.0))
        cases.append(Case("hb", road, 15.0, noise=True))
    for b_r in CANCELLATIONS[:-1]:
        cases.append(Case("hb", "smooth", 15.0, b_r=b_r))
    for tau in TAUS:
        cases.append(Case("hb", "gravel", 15.0, tau=tau))
    for road in ("bump", "pothole"):
        cases.append(Case("passive", road, IMPULSE_SPEED))
        cases.append(Case("hb", road, IMPULSE_SPEED))
        cases.append(Case("hb", road, IMPULSE_SPEED, b_2=B_ROAD[0], b_3=B_ROAD[1]))
    cases.append(Case("passive", "sine", SINE_SPEED))
    cases.append(Case("hb", "sine", SINE_SPEED))
    # Issue 15: the same controller with the ideal variable damper instead of the MR damper.
    for road in RANDOM_ROADS:
        cases.append(Case("hb", road, 15.0, device="ideal"))
        for tau in TAUS:
            cases.append(Case("hb", road, 15.0, tau=tau, device="ideal"))
    return cases


def systems(fmu_dir):
    out = {}
    for case in shipped_cases():
        s = build(fmu_dir, case)
        if s.name in out:
            raise ValueError(f"duplicate variant name {s.name}")
        out[s.name] = s
    return out


# Closed-loop headline runs. libcosim's Jacobi exchange adds a step of delay per
# feedthrough link (plant -> controller -> damper): the cancellation loop then has 2 ms more
# delay, and libcosim gives 0.2-4 % higher tyre-force metrics, up to 6 % on tractor pitch.
INTEROP_VARIANTS = ("Truck_hb100_smooth15", "Truck_hb100_gravel15")


# ---------------------------------------------------------------------------------------
# Measuring.

RECORD_PLANT = (
    [f"truck.{a}.{m}" for a in AXLES for m in ("f_tyre_dyn", "f_tyre_rms", "f_tyre_max", "damage")]
    + ["truck.tractor.a", "truck.tractor.a_pitch", "truck.semitrailer.a", "truck.semitrailer.a_pitch"]
    + ["truck.tractor.aw", "truck.semitrailer.aw", "truck.metrics_start"]
    + [f"road_{a}.{p}" for a in AXLES for p in ("speed", "offset")]
)
CONTROLLER_PARAMETERS = ("b_r", "m_u", "c_crit", "b_2", "b_3", "noise_std.v_rel", "noise_std.a_wheel", "noise_std.f_spring")


def record(system):
    """Plant metrics and the signals the plots and metrics need, beyond the connected ones."""
    names = {c.name: c.fmu for c in system.components}
    out = list(RECORD_PLANT)
    if names["road_steer"] == "Road.fmu" and "bump.start" in system.component("road_steer").parameters:
        out += ["road_steer.bump.start", "road_steer.bump.width"]
    for corner in CORNERS:
        if names.get(f"damper_{corner}") == "MRDamper.fmu":
            out.append(f"damper_{corner}.current")
            if names.get(f"ctrl_{corner}") is not None:
                out.append(f"damper_{corner}.current_command")
        if names.get(f"damper_{corner}") == "IdealVariableDamper.fmu":
            out += [f"damper_{corner}.damping", f"damper_{corner}.damping_command", f"damper_{corner}.c_min"]
        if names.get(f"ctrl_{corner}") == "HybridBalance.fmu":
            out += [f"ctrl_{corner}.{p}" for p in CONTROLLER_PARAMETERS]
    return out


def record_realization(system):
    """The dampers' Boolean `demand_unrealized` flags of the controlled corners, for the
    realization metrics (issue 15). Separate from `record` because libcosim's observer
    records Reals only; our FMPy master records Booleans as 0/1."""
    names = {c.name for c in system.components}
    return [f"damper_{corner}.demand_unrealized" for corner in CORNERS if f"ctrl_{corner}" in names]


def _splitmix64(z):
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def controller_noise(seed, k, channel):
    """The HybridBalance FMU's measurement noise N(0,1) of sample k on channel `channel`
    (fmu-controller/src/controller.rs `gaussian`: splitmix64 counter hash + Box-Muller),
    so the on/off state can be rebuilt from recorded Reals (masters record no Integers)."""
    k = np.asarray(k, dtype=np.uint64)
    with np.errstate(over="ignore"):
        base = _splitmix64(np.uint64(seed & 0xFFFFFFFF) ^ _splitmix64(k))
        h1 = _splitmix64(base ^ np.uint64(((2 * channel) << 56) | 0x5A5A))
        h2 = _splitmix64(base ^ np.uint64(((2 * channel + 1) << 56) | 0xA5A5))
    u1 = ((h1 >> np.uint64(11)).astype(np.float64) + 1.0) / float(1 << 53)
    u2 = (h2 >> np.uint64(11)).astype(np.float64) / float(1 << 53)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


CHANNEL = {s: i for i, s in enumerate(SENSORS)}


def controller_states(result, corner, lag=0):
    """On/off state per communication point of ctrl_<corner>, rebuilt from the recorded
    sensors, parameters and noise (law of eqs. 7.11-7.12), and the largest mismatch between
    the rebuilt and the recorded force demand [N]. `lag` = 1 for a master whose controller
    sees the plant outputs one step late (libcosim's Jacobi exchange)."""
    p = {name: float(result[f"ctrl_{corner}.{name}"][0]) for name in CONTROLLER_PARAMETERS}
    n = len(result)
    k = np.arange(n - lag, dtype=np.uint64) + np.uint64(lag)

    def measured(sensor):
        x = np.asarray(result[f"truck.{corner}.{sensor}"], dtype=float)[: n - lag]
        sd = p.get(f"noise_std.{sensor}", 0.0)
        if sd > 0.0:
            x = x + sd * controller_noise(NOISE_SEEDS[corner], k, CHANNEL[sensor])
        # The FMU's sensor deadband (fmu-controller SENSOR_DEADBAND): 1e-9 in m, m/s,
        # m/s2; 1e-6 N for forces.
        dead = 1e-6 if sensor.startswith("f_") else 1e-9
        return np.where(np.abs(x) < dead, 0.0, x)

    v, a, fs = measured("v_rel"), measured("a_wheel"), measured("f_spring")
    f_d = -p["c_crit"] * v
    fc = p["b_r"] * (-fs - p["m_u"] * a) + p["b_2"] * f_d
    on = fc * v < 0.0
    demand = np.where(on, fc, p["b_3"] * f_d)
    recorded = np.asarray(result[f"ctrl_{corner}.force_demand"], dtype=float)[lag:]
    # Not the final point: after a master's tiny last step (OMSimulator's accumulating
    # clock, cosim.master clock="accumulate") the controller holds the sample it took at
    # the end of the step before, from the inputs present there.
    return on, float(np.max(np.abs(demand - recorded)[:-1]))


def switches(result, corner):
    """On/off switch count of ctrl_<corner> (the FMU's Integer switch_count, rebuilt), or
    None when the rebuilt demand does not match the recorded one (e.g. an unknown master
    schedule or noise seed)."""
    scale = 1.0 + float(np.max(np.abs(result[f"ctrl_{corner}.force_demand"])))
    for lag in (0, 1):
        on, mismatch = controller_states(result, corner, lag)
        if mismatch <= 1e-6 * scale:
            return int(np.count_nonzero(on[1:] != on[:-1]))
    return None


def _exit_time(result, axle):
    """When `axle` leaves the bump/pothole: (start + width + offset)/speed."""
    start = float(result["road_steer.bump.start"][0]) + float(result["road_steer.bump.width"][0])
    return (start + float(result[f"road_{axle}.offset"][0])) / float(result[f"road_{axle}.speed"][0])


AFTER_BUMP = 1.5  # s of free oscillation measured after an axle leaves the bump


def metrics(result):
    """Per axle (steer, drive, trailer): RMS and max |dynamic tyre force| [N] and the mean
    normalised fourth-power damage (eq. 7.10) from the plant's online metrics (every RK4
    sub-step, from metrics_start, read at the final time); RMS heave [m/s2] and pitch
    [rad/s2] accelerations of tractor and trailer from the 1 ms samples after
    metrics_start; Wk-weighted aw; controller switch counts; after a bump/pothole the RMS
    and max |dynamic tyre force| over AFTER_BUMP s after the axle leaves it (for the drive
    axle at most until the trailer axle reaches it)."""
    names = result.dtype.names
    m = {}
    for axle in AXLES:
        m[f"{axle}.rms"] = float(result[f"truck.{axle}.f_tyre_rms"][-1])
        m[f"{axle}.max"] = float(result[f"truck.{axle}.f_tyre_max"][-1])
        m[f"{axle}.damage"] = float(result[f"truck.{axle}.damage"][-1])
    m["total.damage"] = sum(m[f"{a}.damage"] for a in AXLES)
    t = np.asarray(result["time"])
    window = t >= float(result["truck.metrics_start"][0]) - 1e-9
    for key, sig in (("tractor.heave", "tractor.a"), ("tractor.pitch", "tractor.a_pitch"),
                     ("trailer.heave", "semitrailer.a"), ("trailer.pitch", "semitrailer.a_pitch")):
        m[key] = runs.rms(np.asarray(result[f"truck.{sig}"])[window])
    m["tractor.aw"] = float(result["truck.tractor.aw"][-1])
    m["trailer.aw"] = float(result["truck.semitrailer.aw"][-1])
    for corner in CORNERS:
        if f"damper_{corner}.demand_unrealized" in names:
            # Issue 15: how much of the demand the device delivers, over the metrics window:
            # the fraction of communication points whose demand is out of the device's
            # reach (its own flag: wrong sign or saturated, lag not counted) and
            # mean|force| / mean|demand| (lag, saturation and hysteresis together).
            m[f"{corner}.unrealized"] = float(np.mean(np.asarray(result[f"damper_{corner}.demand_unrealized"])[window]))
            demand = np.abs(np.asarray(result[f"ctrl_{corner}.force_demand"])[window])
            force = np.abs(np.asarray(result[f"damper_{corner}.force"])[window])
            m[f"{corner}.force_ratio"] = float(np.mean(force) / np.mean(demand))
            # ... and of those, at the device's floor (0 A / c_min: it cannot go softer)
            unrealized = np.asarray(result[f"damper_{corner}.demand_unrealized"])[window] > 0.5
            for command, floor in ((f"damper_{corner}.current_command", 0.0), (f"damper_{corner}.damping_command", f"damper_{corner}.c_min")):
                if command in names:
                    x = np.asarray(result[command])[window]
                    floor = floor if isinstance(floor, float) else float(result[floor][0])
                    m[f"{corner}.unrealized_floor"] = float(np.mean(unrealized & (x <= floor * (1.0 + 1e-12))))
        if f"ctrl_{corner}.force_demand" in names and f"ctrl_{corner}.c_crit" in names:
            n = switches(result, corner)
            if n is not None:
                m[f"{corner}.switches"] = float(n)
    if "road_steer.bump.start" in names:
        start = float(result["road_steer.bump.start"][0])
        trailer_entry = (start + float(result["road_trailer.offset"][0])) / float(result["road_trailer.speed"][0])
        for corner in CORNERS:
            t0 = _exit_time(result, corner)
            # The drive axle's window ends where the trailer axle reaches the bump.
            t1 = t0 + AFTER_BUMP if corner == "trailer" else min(t0 + AFTER_BUMP, trailer_entry)
            after = (t > t0) & (t <= t1)
            f = np.asarray(result[f"truck.{corner}.f_tyre_dyn"])[after]
            m[f"{corner}.after_rms"] = runs.rms(f)
            m[f"{corner}.after_max"] = float(np.max(np.abs(f)))
    return m


# ---------------------------------------------------------------------------------------
# The comparison with the study.

# What the study says (its figures are lost in the extracted text: no numbers survive).
PAPER_SAYS = {
    5: "semi-active lowers RMS and max dynamic tyre forces (drive, trailer) and road damage, "
    "smooth and gravel, 5-25 m/s (Figs. 7.44, 7.46; 'ineffective above 25 m/s' on gravel)",
    6: "passive MR (0 A) degrades: excessive axle loads, 'very low damping' (Figs. 7.44, 7.46)",
    7: "trailer heave and pitch RMS reduced 'significantly'; tractor heave/pitch not improved, "
    "worse at high speed (Fig. 7.43)",
    8: "tau 5 -> 20 ms: max dynamic tyre force grows, more sensitive than the RMS (Fig. 7.55)",
    9: "noise: more switching (Fig. 7.52), RMS tyre forces almost unaffected (Fig. 7.51)",
    10: "bump/pothole 10 m/s: peaks slightly reduced, fewer free oscillations (Figs. 7.47-7.48)",
}


# Issue 15: the devices the reference compares (an MR damper with 3x the current-dependent
# force as well: does more force authority make the MR damper feel the lag?).
REFERENCE_DEVICES = ("mr", "ideal", "ideal_wide", "mr_x3")
DEVICE_TEXT = {
    "mr": "MRDamper (lag on the current)",
    "ideal": "IdealVariableDamper c 4.6-191 kN.s/m (lag on c)",
    "ideal_wide": "IdealVariableDamper c 4.6 kN.s/m-m_u/h (520/340 kN.s/m, lag on c)",
    "mr_x3": "MRDamper, current-dependent coefficients x3",
}


def tau_ratios(get, road, speeds, device="mr"):
    """Per speed: metrics at tau 20 ms divided by those at 5 ms (same road, same device)."""
    out = []
    for v in speeds:
        fast = get(Case("hb", road, v, tau=TAUS[0], device=device))
        slow = get(Case("hb", road, v, tau=TAUS[-1], device=device))
        out.append({k: slow[k] / fast[k] for k in fast if k in slow and fast[k] != 0.0})
    return out


def device_claims(get, device, speeds=SPEEDS):
    """Claims 5-10 with the hybrid balance driving `device`: (item, text, holds, detail)."""
    grid = [(road, v) for road in RANDOM_ROADS for v in speeds]
    P = {g: get(Case("passive", *g)) for g in grid}
    H = {g: get(Case("hb", *g, device=device)) for g in grid}
    M0 = {g: get(Case("mr0", *g, device=device)) for g in grid}
    floor = "MR 0 A" if device == "mr" else "c_min"
    claims = []
    worst = max(H[g][f"{a}.{k}"] / P[g][f"{a}.{k}"] for g in grid for a in CORNERS for k in ("rms", "max", "damage"))
    claims.append((5, "hb100 < passive: RMS, max, damage, drive+trailer, all roads/speeds", worst < 1.0, f"worst ratio {worst:.3f}"))
    best = min(M0[g][f"{a}.{k}"] / P[g][f"{a}.{k}"] for g in grid for a in CORNERS for k in ("rms", "max"))
    claims.append((6, f"{floor} > passive: RMS and max, drive+trailer, all roads/speeds", best > 1.0, f"smallest ratio {best:.3f}"))
    th = max(H[g]["trailer.heave"] / P[g]["trailer.heave"] for g in grid)
    claims.append((7, "trailer heave falls everywhere", th < 1.0, f"worst ratio {th:.3f}"))
    tp = [H[g]["trailer.pitch"] / P[g]["trailer.pitch"] for g in grid]
    claims.append((7, "trailer pitch falls everywhere", max(tp) < 1.0, "ratios " + " ".join(f"{x:.2f}" for x in tp)))
    tr = [H[g]["tractor.heave"] / P[g]["tractor.heave"] for g in grid]
    claims.append((7, "tractor heave does not improve (none < 0.99, mean > 1)", min(tr) > 0.99 and np.mean(tr) > 1.0,
                   f"ratios {min(tr):.3f}..{max(tr):.3f}"))
    ratios = [r for road in RANDOM_ROADS for r in tau_ratios(get, road, speeds, device)]
    rr = [r[f"{a}.rms"] for r in ratios for a in CORNERS]
    mr = [r[f"{a}.max"] for r in ratios for a in CORNERS]
    claims.append((8, "tau 5 -> 20 ms: RMS rises everywhere, max on average", min(rr) > 1.0 and np.mean(mr) > 1.0,
                   f"RMS x{min(rr):.3f}..{max(rr):.3f}, max mean x{np.mean(mr):.3f}"))
    claims.append((8, "... max rises more than RMS (mean)", np.mean(mr) > np.mean(rr), f"max x{np.mean(mr):.3f} vs RMS x{np.mean(rr):.3f}"))
    sw = min(get(Case("hb", *g, noise=True, device=device))[f"{a}.switches"] / get(Case("hb", *g, device=device))[f"{a}.switches"] for g in grid for a in CORNERS)
    dr = max(abs(get(Case("hb", *g, noise=True, device=device))[f"{a}.rms"] / get(Case("hb", *g, device=device))[f"{a}.rms"] - 1.0)
             for g in grid for a in CORNERS)
    claims.append((9, "noise: switches up, RMS within 3 %", sw > 1.0 and dr < 0.03, f"switches x{sw:.2f} or more, RMS change <= {dr * 100:.1f} %"))
    for b_label, b in (("Table 7.6 b_2 0.5", (None, None)), ("b_2 = b_3 = 0.2", B_ROAD)):
        ratios = [get(Case("hb", road, IMPULSE_SPEED, b_2=b[0], b_3=b[1], device=device))[f"{a}.{k}"]
                  / get(Case("passive", road, IMPULSE_SPEED))[f"{a}.{k}"]
                  for road in ("bump", "pothole") for a in CORNERS for k in ("max", "after_rms")]
        claims.append((10, f"bump/pothole, {b_label}: peak and after-RMS lower", max(ratios) < 1.0,
                       f"ratios {min(ratios):.2f}..{max(ratios):.2f}"))
    return claims


def reference_cases():
    """Every case `reference` asks for, so that a parallel runner starts them all at once (a
    case missing here still runs, one at a time, and `_Runner.serial` counts it)."""
    cases = []
    for road in RANDOM_ROADS:
        for v in SPEEDS:
            cases.append(Case("passive", road, v))
            cases += [Case("hb", road, v, b_r=b) for b in CANCELLATIONS]
            for d in REFERENCE_DEVICES:
                cases += [Case("mr0", road, v, device=d), Case("hb", road, v, device=d), Case("hb", road, v, noise=True, device=d)]
                cases += [Case("hb", road, v, tau=t, device=d) for t in TAUS]
    for road in ("bump", "pothole"):
        cases.append(Case("passive", road, IMPULSE_SPEED))
        for d in REFERENCE_DEVICES:
            cases += [Case("hb", road, IMPULSE_SPEED, device=d), Case("hb", road, IMPULSE_SPEED, b_2=B_ROAD[0], b_3=B_ROAD[1], device=d)]
    cases += [Case("passive", "sine", SINE_SPEED), Case("hb", "sine", SINE_SPEED)]
    return list(dict.fromkeys(cases))


class _Runner:
    """Runs cases once, keeps their metrics (and the full record of the few it plots)."""

    def __init__(self, run, fmu_dir, out, keep, log=sys.stderr):
        self.run, self.fmu_dir, self.out, self.keep, self.log = run, fmu_dir, out, set(keep), log
        self.metrics, self.results, self.wall = {}, {}, {}
        self.serial = 0  # cases run one at a time, outside `prefetch`

    def prefetch(self, cases):
        """Run every case not run yet at once where `run` has a pool (cosim.sweep.SystemPool):
        the metrics are computed on the workers, only the kept records come back."""
        pool = getattr(self.run, "pool", None)
        todo = [c for c in dict.fromkeys(cases) if c not in self.metrics]
        if pool is None or not todo:
            return
        systems = [build(self.fmu_dir, c) for c in todo]
        jobs = [(s, record(s) + record_realization(s), f"{__name__}:metrics", c in self.keep) for c, s in zip(todo, systems)]
        for case, (m, r, wall) in zip(todo, pool.map(jobs, label="truck")):
            self.metrics[case], self.wall[case] = m, wall
            if r is not None:
                self.results[case] = r
                runs.write_csv(r, self.out / f"{case.name}.csv")

    def __call__(self, case):
        if case not in self.metrics:
            self.serial += 1
            started = time.time()
            system = build(self.fmu_dir, case)
            r = self.run(system, record=record(system) + record_realization(system))
            self.wall[case] = time.time() - started
            self.metrics[case] = metrics(r)
            if case in self.keep:
                self.results[case] = r
                runs.write_csv(r, self.out / f"{case.name}.csv")
            if self.log is not None:
                print(f"  {case.name}: {self.wall[case]:.2f} s", file=self.log, flush=True)
        return self.metrics[case]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _plot_time(results, cases, path, title, signals, t_range=None):
    plt = _plt()
    fig, axes = plt.subplots(len(signals), 1, figsize=(8, 2.4 * len(signals)), sharex=True)
    for ax, (sig, label) in zip(np.atleast_1d(axes), signals):
        for (case, text, style) in cases:
            r = results[case]
            t = r["time"]
            i = slice(None) if t_range is None else (t >= t_range[0]) & (t <= t_range[1])
            ax.plot(t[i], np.asarray(r[sig])[i] / 1000.0, style, lw=0.9, label=text)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    np.atleast_1d(axes)[0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _plot_vs_speed(get, path, title, series, keys):
    plt = _plt()
    fig, axes = plt.subplots(len(RANDOM_ROADS), len(keys), figsize=(3.2 * len(keys), 5.2), sharex=True)
    for row, road in enumerate(RANDOM_ROADS):
        for col, (key, label) in enumerate(keys):
            ax = axes[row][col]
            for make, text, style in series:
                ax.plot(SPEEDS, [get(make(road, v))[key] / (1000.0 if "damage" not in key else 1.0) for v in SPEEDS], style, lw=1, ms=3, label=text)
            ax.set_title(f"{road}: {label}", fontsize=8)
            ax.grid(True, lw=0.3)
            if row == len(RANDOM_ROADS) - 1:
                ax.set_xlabel("speed [m/s]", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _plot_devices(get, path):
    """Issue 15: tyre-force metrics at tau relative to tau 5 ms per device (mean over 5-25
    m/s, bars = min..max), and the demand realization (unrealized fraction, mean|force| /
    mean|demand|; mean over speeds and both roads)."""
    plt = _plt()
    keys = [("drive.rms", "drive RMS"), ("drive.max", "drive max"), ("trailer.rms", "trailer RMS"), ("trailer.max", "trailer max")]
    fig, axes = plt.subplots(len(RANDOM_ROADS) + 1, len(keys), figsize=(13, 8.4), sharex=True)
    taus_ms = [t * 1e3 for t in TAUS]
    styles = dict(zip(REFERENCE_DEVICES, ("C3o-", "C0s-", "C2^-", "C1v--")))
    for row, road in enumerate(RANDOM_ROADS):
        for col, (key, label) in enumerate(keys):
            ax = axes[row][col]
            for d in REFERENCE_DEVICES:
                ratio = np.array([[get(Case("hb", road, v, tau=t, device=d))[key] / get(Case("hb", road, v, tau=TAUS[0], device=d))[key]
                                   for v in SPEEDS] for t in TAUS])
                mean = ratio.mean(axis=1)
                ax.errorbar(taus_ms, mean, yerr=[mean - ratio.min(axis=1), ratio.max(axis=1) - mean], fmt=styles[d], lw=1, ms=3,
                            capsize=2, label=d)
            if key.startswith("trailer"):
                ax.set_yscale("log")  # the wide device's lock-up reaches x47
            ax.set_title(f"{road}: {label} / (tau 5 ms)", fontsize=8)
            ax.grid(True, lw=0.3)
            ax.tick_params(labelsize=7)
    realization = [("drive.unrealized", "drive: demand unrealized"), ("trailer.unrealized", "trailer: demand unrealized"),
                   ("drive.force_ratio", "drive: mean|F| / mean|demand|"), ("trailer.force_ratio", "trailer: mean|F| / mean|demand|")]
    for col, (key, label) in enumerate(realization):
        ax = axes[-1][col]
        for d in REFERENCE_DEVICES:
            ax.plot(taus_ms, [np.mean([get(Case("hb", road, v, tau=t, device=d))[key] for road in RANDOM_ROADS for v in SPEEDS]) for t in TAUS],
                    styles[d], lw=1, ms=3, label=d)
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("tau [ms]", fontsize=8)
        ax.grid(True, lw=0.3)
        ax.tick_params(labelsize=7)
        if "force_ratio" in key:
            ax.set_yscale("log")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Hybrid balance, damper .fmu swapped: tau sensitivity per device (Guglielmino et al. 2008 Fig. 7.55; issue 15)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _yes(flag):
    return "yes" if flag else "NO"


def reference(run, out, fmu_dir=runs.DIST):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    impulse = [Case(d, road, IMPULSE_SPEED, b_2=b2, b_3=b3) for road in ("bump", "pothole")
               for d, b2, b3 in (("passive", None, None), ("hb", None, None), ("hb", *B_ROAD))]
    keep = [Case("passive", "sine", SINE_SPEED), Case("hb", "sine", SINE_SPEED)] + impulse
    keep += [Case(d, road, 15.0) for road in RANDOM_ROADS for d in ("passive", "mr0", "hb")]
    get = _Runner(run, fmu_dir, out, keep)
    get.prefetch(reference_cases() + keep)
    lines = []
    w = lines.append

    # --- Roads: passive viscous / passive MR / semi-active, 5-25 m/s (Figs. 7.43, 7.44, 7.46)
    w("Truck ([Guglielmino 2008] section 7.6): Table 7.4 half truck (trailer k_s 1.558 MN/m, see truck.md),")
    w("drive + trailer axles: viscous benchmark (zeta 0.15/0.35) | MR at 0 A | MR + hybrid balance")
    w(f"(100 %, b_2 = b_3 = 0.2, tau 11 ms). Wong roads, {MEASURE:g} s of metrics after the trailer axle has")
    w("passed the fade-in; same road realization for every variant. The study's figures are lost, so")
    w("its side of the comparison is what its text says; ours are the numbers.")
    w("Units: RMS/max |dynamic tyre force| [kN], damage = mean ((static+dyn)/static)^4 (eq. 7.10),")
    w("heave [m/s2], pitch [rad/s2] = RMS accelerations.")
    for road in RANDOM_ROADS:
        w("")
        w(f"{road} road ({ROADS[road]['wong.Csp']:.2g} n^-{ROADS[road]['wong.N']:g})")
        w(f"{'v':>4s} {'damper':8s} | {'drive rms':>9s} {'max':>6s} {'dmg':>6s} | {'trail rms':>9s} {'max':>6s} {'dmg':>6s} | "
          f"{'tot dmg':>7s} | {'tract hv':>8s} {'pitch':>6s} | {'trail hv':>8s} {'pitch':>6s}")
        for v in SPEEDS:
            for d in ("passive", "mr0", "hb"):
                m = get(Case(d, road, v))
                w(f"{v:4.0f} {d:8s} | {m['drive.rms'] / 1e3:9.2f} {m['drive.max'] / 1e3:6.1f} {m['drive.damage']:6.3f} | "
                  f"{m['trailer.rms'] / 1e3:9.2f} {m['trailer.max'] / 1e3:6.1f} {m['trailer.damage']:6.3f} | {m['total.damage']:7.3f} | "
                  f"{m['tractor.heave']:8.3f} {m['tractor.pitch']:6.3f} | {m['trailer.heave']:8.3f} {m['trailer.pitch']:6.3f}")

    # --- partial cancellation (Fig. 7.45)
    w("")
    w("Partial cancellation (Fig. 7.45; study: 100 % best for road damage at moderate speed, 75 % at")
    w("low/high speed): RMS / max |dynamic tyre force| [kN], drive | trailer")
    for road in RANDOM_ROADS:
        w(f"  {road}: {'v':>4s} " + " ".join(f"{'b_r ' + format(b, 'g'):>19s}" for b in CANCELLATIONS) + f" {'passive':>19s}")
        for v in SPEEDS:
            cells = []
            for b in CANCELLATIONS:
                m = get(Case("hb", road, v, b_r=b))
                cells.append(f"{m['drive.rms'] / 1e3:4.1f}/{m['drive.max'] / 1e3:4.1f}|{m['trailer.rms'] / 1e3:4.1f}/{m['trailer.max'] / 1e3:4.1f}")
            m = get(Case("passive", road, v))
            cells.append(f"{m['drive.rms'] / 1e3:4.1f}/{m['drive.max'] / 1e3:4.1f}|{m['trailer.rms'] / 1e3:4.1f}/{m['trailer.max'] / 1e3:4.1f}")
            w(f"  {'':{len(road)}s}  {v:4.0f} " + " ".join(f"{c:>19s}" for c in cells))

    # --- MR time constant (Fig. 7.55)
    w("")
    w("MR time constant (Fig. 7.55): max | RMS |dynamic tyre force| [kN], drive ; trailer")
    for road in RANDOM_ROADS:
        w(f"  {road}: {'v':>4s} " + " ".join(f"{format(t * 1e3, 'g') + ' ms':>23s}" for t in TAUS))
        for v in SPEEDS:
            cells = []
            for tau in TAUS:
                m = get(Case("hb", road, v, tau=tau))
                cells.append(f"{m['drive.max'] / 1e3:5.1f}|{m['drive.rms'] / 1e3:4.2f} ; {m['trailer.max'] / 1e3:5.1f}|{m['trailer.rms'] / 1e3:4.2f}")
            w(f"  {'':{len(road)}s}  {v:4.0f} " + " ".join(f"{c:>23s}" for c in cells))

    # --- noise (Figs. 7.50-7.52)
    w("")
    w(f"Measurement noise (section 7.6.8; std v_rel {NOISE['noise_std.v_rel']:g} m/s, a_wheel {NOISE['noise_std.a_wheel']:g} m/s2):")
    w(f"  {'road':6s} {'v':>4s} | {'switches drive':>15s} {'trailer':>15s} | {'drive rms':>15s} {'trailer rms':>15s} | {'drive max':>15s} {'trailer max':>15s}")
    for road in RANDOM_ROADS:
        for v in SPEEDS:
            c, n = get(Case("hb", road, v)), get(Case("hb", road, v, noise=True))
            w(f"  {road:6s} {v:4.0f} | {c['drive.switches']:6.0f} -> {n['drive.switches']:5.0f} {c['trailer.switches']:6.0f} -> {n['trailer.switches']:5.0f} | "
              f"{c['drive.rms'] / 1e3:5.2f} -> {n['drive.rms'] / 1e3:5.2f} {c['trailer.rms'] / 1e3:5.2f} -> {n['trailer.rms'] / 1e3:5.2f} | "
              f"{c['drive.max'] / 1e3:5.1f} -> {n['drive.max'] / 1e3:5.1f} {c['trailer.max'] / 1e3:5.1f} -> {n['trailer.max'] / 1e3:5.1f}")

    # --- bump and pothole (Table 7.6, Figs. 7.47-7.48)
    w("")
    w(f"Bump / pothole (Table 7.6: 8 mm x 1 m, {IMPULSE_SPEED:g} m/s): peak |dyn. tyre force| and RMS over the "
      f"{AFTER_BUMP:g} s after the axle leaves it [kN]")
    w(f"  {'road':8s} {'variant':26s} | {'drive peak':>10s} {'after':>6s} | {'trailer peak':>12s} {'after':>6s}")
    for case in impulse:
        m = get(case)
        label = {"passive": "passive"}.get(case.damper, f"hb100 b_2 {case.b[0]:g}, b_3 {case.b[1]:g}")
        w(f"  {case.road:8s} {label:26s} | {m['drive.max'] / 1e3:10.2f} {m['drive.after_rms'] / 1e3:6.3f} | "
          f"{m['trailer.max'] / 1e3:12.2f} {m['trailer.after_rms'] / 1e3:6.3f}")

    # --- sine (Figs. 7.40-7.42)
    ps, hs = get(Case("passive", "sine", SINE_SPEED)), get(Case("hb", "sine", SINE_SPEED))
    w("")
    w(f"5 mm 2 Hz sine at {SINE_SPEED:g} m/s, whole record (Figs. 7.40-7.42; study: tyre forces and trailer acceleration "
      "down, tractor acceleration up):")
    for key in ("drive.rms", "trailer.rms", "tractor.heave", "tractor.pitch", "trailer.heave", "trailer.pitch"):
        w(f"  {key:14s} passive {ps[key]:10.4g}   hb100 {hs[key]:10.4g}   ratio {hs[key] / ps[key]:.3f}")

    # --- issue 15: the damper .fmu swapped (same controller FMU), tau 5-20 ms
    w("")
    w("Damper swapped under the same hybrid balance (issue 15): " + "; ".join(f"{d}: {DEVICE_TEXT[d]}" for d in REFERENCE_DEVICES))
    w("per tau: RMS | max |dynamic tyre force| [kN], drive ; trailer, then the fraction of communication points whose")
    w("demand is out of the device's reach (demand_unrealized; in brackets: with the command at the device's floor, 0 A or")
    w("c_min, i.e. it cannot go softer; the rest is at its ceiling) and mean|force| / mean|demand|, drive/trailer")
    for road in RANDOM_ROADS:
        for d in REFERENCE_DEVICES:
            w(f"  {road} {d}:")
            for v in SPEEDS:
                cells = []
                for tau in TAUS:
                    m = get(Case("hb", road, v, tau=tau, device=d))
                    cells.append(f"{m['drive.rms'] / 1e3:5.2f}|{m['drive.max'] / 1e3:5.1f} ; {m['trailer.rms'] / 1e3:5.2f}|{m['trailer.max'] / 1e3:5.1f}"
                                 f" u {m['drive.unrealized']:.2f}/{m['trailer.unrealized']:.2f} (floor {m['drive.unrealized_floor']:.2f}/{m['trailer.unrealized_floor']:.2f})"
                                 f" F/D {m['drive.force_ratio']:.2f}/{m['trailer.force_ratio']:.2f}")
                w(f"    {v:4.0f} " + " | ".join(f"{format(t * 1e3, 'g')} ms {c}" for t, c in zip(TAUS, cells)))
    w("")
    w("tau 20 ms / 5 ms per device (min..max over 5-25 m/s; issue 15's monolithic ideal model: drive/trailer RMS")
    w("x1.12-1.15 / x1.67-1.73, max x1.05-1.27 / x1.48-1.79):")
    w(f"  {'device':10s} {'road':6s} | {'drive RMS':>13s} {'drive max':>13s} | {'trailer RMS':>13s} {'trailer max':>13s} | "
      f"{'unrealized d/t (5 ms)':>21s} {'at floor':>9s} | {'F/D d/t 5 ms':>12s} {'20 ms':>9s}")
    for d in REFERENCE_DEVICES:
        for road in RANDOM_ROADS:
            r = tau_ratios(get, road, SPEEDS, d)
            fast = [get(Case("hb", road, v, tau=TAUS[0], device=d)) for v in SPEEDS]
            slow = [get(Case("hb", road, v, tau=TAUS[-1], device=d)) for v in SPEEDS]

            def span(key):
                x = [q[key] for q in r]
                return f"x{min(x):.2f}-{max(x):.2f}"

            def mean(ms, key):
                return np.mean([q[key] for q in ms])

            w(f"  {d:10s} {road:6s} | {span('drive.rms'):>13s} {span('drive.max'):>13s} | {span('trailer.rms'):>13s} {span('trailer.max'):>13s} | "
              f"{mean(fast, 'drive.unrealized'):10.2f}/{mean(fast, 'trailer.unrealized'):.2f}      "
              f"{mean(fast, 'drive.unrealized_floor'):4.2f}/{mean(fast, 'trailer.unrealized_floor'):.2f} | "
              f"{mean(fast, 'drive.force_ratio'):7.2f}/{mean(fast, 'trailer.force_ratio'):.2f} {mean(slow, 'drive.force_ratio'):4.2f}/{mean(slow, 'trailer.force_ratio'):.2f}")

    # --- claims
    claims = [c + ("mr",) for c in device_claims(get, "mr")]
    for d in REFERENCE_DEVICES[1:]:
        claims += [c + (d,) for c in device_claims(get, d)]
    w("")
    w("Claims (issue 6, truck items 5-10): study says | ours, per damper device (issue 15)")
    for item in sorted(PAPER_SAYS):
        w(f"  {item}. study: {PAPER_SAYS[item]}")
        for n, text, ok, detail, d in claims:
            if n == item:
                w(f"     [{_yes(ok):>3s}] {d:10s} {text:62s} {detail}")

    # --- plots
    results = get.results
    sig = [(f"truck.{a}.f_tyre_dyn", f"{a} dyn. tyre force [kN]") for a in CORNERS]
    _plot_time(results, [(Case("passive", "sine", SINE_SPEED), "passive viscous", "C0-"), (Case("hb", "sine", SINE_SPEED), "MR + hybrid balance", "C3--")],
               out / "fig7_40_sine_tyre_forces.png", "[Guglielmino 2008] Fig. 7.40: 5 mm 2 Hz sine, dynamic tyre forces", sig)
    for road in ("bump", "pothole"):
        _plot_time(results, [(impulse[0 if road == "bump" else 3], "passive viscous", "C0-"),
                             (Case("hb", road, IMPULSE_SPEED), "hb100, Table 7.6 (b_2 0.5)", "C3--"),
                             (Case("hb", road, IMPULSE_SPEED, b_2=B_ROAD[0], b_3=B_ROAD[1]), "hb100, b_2 = b_3 = 0.2", "C2-")],
                   out / f"fig7_47_48_{road}_tyre_forces.png", f"[Guglielmino 2008] Figs. 7.47-7.48: {road} at 10 m/s, dynamic tyre forces", sig)
    for road in RANDOM_ROADS:
        start = Case("passive", road, 15.0).timing(fmu_dir)[0]
        _plot_time(results, [(Case("passive", road, 15.0), "passive viscous", "C0-"), (Case("mr0", road, 15.0), "passive MR 0 A", "C1-"),
                             (Case("hb", road, 15.0), "MR + hybrid balance", "C3-")],
                   out / f"tyre_forces_{road}15.png", f"{road} road at 15 m/s, dynamic tyre forces (3 s)", sig, (start, start + 3.0))
    series = [(lambda r, v: Case("passive", r, v), "passive viscous", "C0o-"), (lambda r, v: Case("mr0", r, v), "passive MR 0 A", "C1s-"),
              (lambda r, v: Case("hb", r, v), "MR + hybrid balance", "C3^--")]
    _plot_vs_speed(get, out / "fig7_46_tyre_forces_vs_speed.png", "[Guglielmino 2008] Figs. 7.44/7.46: dynamic tyre forces [kN] and damage",
                   series, [("drive.rms", "drive RMS"), ("drive.max", "drive max"), ("trailer.rms", "trailer RMS"), ("trailer.max", "trailer max"),
                            ("total.damage", "total damage")])
    tau_series = [(lambda r, v, t=t: Case("hb", r, v, tau=t), f"tau {t * 1e3:g} ms", s) for t, s in zip(TAUS, ("C3o-", "C1s-", "C2^-", "C4v-"))]
    tau_series.append((lambda r, v: Case("passive", r, v), "passive", "C0--"))
    _plot_vs_speed(get, out / "fig7_55_tau.png", "[Guglielmino 2008] Fig. 7.55: max dynamic tyre force [kN] vs MR time constant", tau_series,
                   [("drive.max", "drive max"), ("trailer.max", "trailer max"), ("drive.rms", "drive RMS"), ("trailer.rms", "trailer RMS")])

    _plot_devices(get, out / "tau_sensitivity_devices.png")

    with open(out / "truck_metrics.csv", "w") as f:
        keys = sorted({k for m in get.metrics.values() for k in m})
        f.write("variant,wall_s," + ",".join(keys) + "\n")
        for case, m in get.metrics.items():
            f.write(f"{case.name},{get.wall[case]:.3f}," + ",".join(repr(m[k]) if k in m else "" for k in keys) + "\n")
    total = sum(get.wall.values())
    w("")
    w(f"{len(get.metrics)} runs, {total:.0f} s of FMPy wall time (per run: truck_metrics.csv)"
      + (f"; {get.serial} outside reference_cases(), one at a time." if getattr(run, "pool", None) else "."))
    return "\n".join(lines)
