"""The six plant FMUs as FMPy sees them: validation, simulation, and physics checks
through the packaged binaries (static loads, transmissibility, symmetry, refusals)."""

import math

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import fmu_path

PLANTS = ["QuarterCar", "HalfCar", "Motorcycle", "FullCar", "HalfTruck", "Seat"]
G = 9.80665


@pytest.mark.parametrize("name", PLANTS)
def test_validates_and_simulates(name):
    path = fmu_path(name)
    assert validate_fmu(path) == []
    res = fmpy.simulate_fmu(path, stop_time=0.5, output_interval=1e-3)
    assert len(res) >= 500
    # starts at rest in static equilibrium on a flat road: nothing moves
    for col in res.dtype.names:
        if col.endswith((".deflection", ".a_body", ".f_tyre_dyn")):
            assert np.all(res[col] == 0.0), col


def sine_input(names, f, amp, t_end, h=1e-3, delay=None):
    t = np.arange(0.0, t_end + h, h)
    cols = [("time", np.float64)]
    for n in names:
        cols += [(f"{n}.z_road", np.float64), (f"{n}.dz_road", np.float64)]
    sig = np.zeros(len(t), dtype=cols)
    sig["time"] = t
    w = 2 * math.pi * f
    for n in names:
        d = (delay or {}).get(n, 0.0)
        sig[f"{n}.z_road"] = amp * np.sin(w * (t - d))
        sig[f"{n}.dz_road"] = amp * w * np.cos(w * (t - d))
    return sig


def quarter_car_h(ms, mu, ks, kt, c, f):
    s = 2j * math.pi * f
    num = kt * (c * s + ks)
    den = (ms * s**2 + c * s + ks) * (mu * s**2 + c * s + ks + kt) - (c * s + ks) ** 2
    return abs(num / den)


def test_quarter_car_transmissibility_through_fmpy():
    # [Zamahsari 2010] Table 5.1 set, passive damper 980 N.s/m; body acceleration amplitude
    # = w^2 |H| * road amplitude at steady state.
    p = dict(m_s=375.0, m_u=40.0, k_s=17000.0, k_t=170000.0, c_bound=980.0, c_rebound=980.0)
    for f in [1.0, 4.0]:
        amp = 0.005
        res = fmpy.simulate_fmu(
            fmu_path("QuarterCar"),
            stop_time=20.0,
            output_interval=1e-3,
            start_values=dict(p, lift_off=False),
            input=sine_input(["front"], f, amp, 20.0),
            output=["body.a"],
        )
        tail = res[res["time"] >= 15.0]
        a_amp = math.sqrt(2.0) * np.sqrt(np.mean(tail["body.a"] ** 2))
        w = 2 * math.pi * f
        expected = w * w * amp * quarter_car_h(375.0, 40.0, 17000.0, 170000.0, 980.0, f)
        assert abs(a_amp - expected) < 0.01 * expected, (f, a_amp, expected)


def test_half_truck_static_loads_sum_to_weight():
    md = fmpy.read_model_description(fmu_path("HalfTruck"))
    names = ["steer.static_load", "drive.static_load", "trailer.static_load"]
    res = fmpy.simulate_fmu(
        fmu_path("HalfTruck"), stop_time=0.01, output_interval=1e-3, output=names
    )
    total = sum(res[n][0] for n in names)
    starts = {
        v.name: float(v.start)
        for v in md.modelVariables
        if v.start is not None and v.type == "Real"
    }
    mass = sum(starts[k] for k in ["m_c", "m_t", "steer.m_u", "drive.m_u", "trailer.m_u"])
    assert abs(total - mass * G) < 1e-6 * mass * G


def test_full_car_symmetric_road_gives_no_roll():
    f, amp = 1.5, 0.01
    res = fmpy.simulate_fmu(
        fmu_path("FullCar"),
        stop_time=3.0,
        output_interval=1e-3,
        start_values={"front.c_bound": 900.0, "front.c_rebound": 1400.0},
        input=sine_input(["fl", "fr", "rl", "rr"], f, amp, 3.0, delay={"rl": 0.3, "rr": 0.3}),
        output=["cg.a", "cg.a_roll", "cg.a_pitch"],
    )
    assert np.max(np.abs(res["cg.a"])) > 0.1
    assert np.max(np.abs(res["cg.a_pitch"])) > 0.01
    assert np.max(np.abs(res["cg.a_roll"])) == 0.0


def test_metrics_outputs_are_reported():
    res = fmpy.simulate_fmu(
        fmu_path("Motorcycle"),
        stop_time=5.0,
        output_interval=1e-3,
        start_values={"metrics_start": 1.0, "front.c_bound": 550.0, "front.c_rebound": 550.0},
        input=sine_input(["front"], 4.0, 0.003, 5.0),
        output=["cg.aw", "front.aw", "front.f_tyre_rms", "front.f_tyre_max", "front.damage"],
    )
    last = res[-1]
    assert last["cg.aw"] > 0.0 and last["front.aw"] > 0.0
    assert last["front.f_tyre_max"] >= last["front.f_tyre_rms"] > 0.0
    assert last["front.damage"] > 1.0
    assert np.all(res["cg.aw"][res["time"] < 1.0] == 0.0)


@pytest.mark.parametrize(
    "name,param,value",
    [
        ("QuarterCar", "m_s", 0.0),
        ("HalfCar", "a", -0.2),
        ("Motorcycle", "I_pitch", 0.0),
        ("FullCar", "track_f", 0.0),
        ("HalfTruck", "l5", -1.0),
        ("Seat", "K2", 0.0),
    ],
)
def test_bad_parameter_is_refused_at_initialization(name, param, value, capfd):
    # FMPy's default logger prints the FMU's messages. (A custom `logger=` must not be used
    # here: FMPy 0.3.32 keeps a single global in its native logger proxy, so the callback of
    # a run that raised is freed while the default callbacks still forward to it, and the
    # next FMU that logs crashes the interpreter.)
    with pytest.raises(Exception):
        fmpy.simulate_fmu(
            fmu_path(name),
            stop_time=0.01,
            output_interval=1e-3,
            start_values={param: value},
            debug_logging=True,
        )
    out = capfd.readouterr()
    assert f"'{param}'" in out.out + out.err, out


def test_road_to_motorcycle_cosimulation():
    """Road FMU (double bump, [Riazian & Zarkandy]) at both wheels, rear delayed by the wheelbase,
    through the fixed-step master: the plant responds, front before rear, and comes back
    to rest with zero dynamic tyre force."""
    from cosim import master, ssp

    v = 40.0 / 3.6
    road = {"profile": "double_bump", "speed": v}
    system = ssp.System(
        name="MotorcycleDoubleBump",
        components=[
            ssp.Component("road_front", "Road.fmu", dict(road, offset=0.0)),
            ssp.Component("road_rear", "Road.fmu", dict(road, offset=1.539)),
            ssp.Component(
                "bike",
                "Motorcycle.fmu",
                {"front.c_bound": 550.0, "front.c_rebound": 550.0, "rear.c_bound": 1100.0,
                 "rear.c_rebound": 1100.0, "metrics_start": 0.0},
            ),
        ],
        connections=[
            ssp.Connection("road_front.z_road", "bike.front.z_road"),
            ssp.Connection("road_front.dz_road", "bike.front.dz_road"),
            ssp.Connection("road_rear.z_road", "bike.rear.z_road"),
            ssp.Connection("road_rear.dz_road", "bike.rear.dz_road"),
        ],
        stop_time=6.0,
    )
    fmus = {"Road.fmu": fmu_path("Road"), "Motorcycle.fmu": fmu_path("Motorcycle")}
    rec = ["bike.cg.a", "bike.front.f_tyre_dyn", "bike.rear.f_tyre_dyn", "bike.cg.aw",
           "bike.energy.stored"]
    r = master.simulate(system, fmus, record=rec)
    t = r["time"]
    front, rear = np.abs(r["bike.front.f_tyre_dyn"]), np.abs(r["bike.rear.f_tyre_dyn"])
    assert front.max() > 10.0 and rear.max() > 10.0
    t_front = t[np.argmax(front > 1.0)]
    t_rear = t[np.argmax(rear > 1.0)]
    assert abs((t_rear - t_front) - 1.539 / v) < 5e-3
    assert np.all(np.isfinite(r["bike.cg.a"]))
    assert r["bike.cg.aw"][-1] > 0.0
    # back at rest: the stored energy has decayed to a small fraction of its peak
    assert r["bike.energy.stored"][-1] < 1e-3 * r["bike.energy.stored"].max()
