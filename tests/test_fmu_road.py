"""The Road FMU through FMPy: validation, every profile simulates, closed forms, delayed copy."""

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import fmu_path

PROFILES = ["flat", "iso8608", "iso8608_filter", "wong", "bump", "pothole", "double_bump",
            "sine", "step", "sweep", "pulse", "noise"]
V40 = 40.0 / 3.6


def start_values(start):
    """FMPy start values: the selectors `profile` and `iso8608.class` are Integers, so an
    item name given here becomes its number (from the items the description lists)."""
    from cosim import ssp

    variables = {v.name: v for v in fmpy.read_model_description(fmu_path("Road")).modelVariables}
    return {k: ssp.parameter_value(variables[k], v) if isinstance(v, str) else v for k, v in start.items()}


def sim(stop_time=1.0, dt=1e-3, **start):
    return fmpy.simulate_fmu(
        fmu_path("Road"),
        stop_time=stop_time,
        output_interval=dt,
        start_values=start_values(start),
        output=["z_road", "dz_road", "x"],
    )


def test_selectors_list_their_items_for_fmpy_users():
    """What an FMPy user sees: Integer parameters whose description lists the items."""
    from cosim import ssp

    variables = {v.name: v for v in fmpy.read_model_description(fmu_path("Road")).modelVariables}
    profile, klass = variables["profile"], variables["iso8608.class"]
    assert (profile.type, profile.start, profile.min, profile.max) == ("Integer", "1", "1", "12")
    assert list(ssp.selector_items(profile)) == PROFILES
    assert ssp.selector_items(profile)["iso8608"] == 2
    assert ssp.selector_items(klass) == {c: i + 1 for i, c in enumerate("ABCDEFGH")}
    assert klass.start == "2"  # class B
    with pytest.raises(ValueError, match="1 = flat"):
        ssp.parameter_value(profile, "gravel")


def test_validates_without_problems():
    assert validate_fmu(fmu_path("Road")) == []


@pytest.mark.parametrize("profile", PROFILES)
def test_every_profile_simulates(profile):
    r = sim(stop_time=2.0, profile=profile)
    assert len(r) >= 2000
    for name in ("z_road", "dz_road", "x"):
        assert np.all(np.isfinite(r[name])), name
    if profile != "flat":
        assert np.max(np.abs(r["z_road"])) > 1e-4, "road never left zero"
    np.testing.assert_allclose(r["x"], 20.0 * r["time"], atol=1e-9)


def test_double_bump_at_40_kmh_is_riazian_zarkandy_eq_12():
    r = sim(stop_time=4.0, profile="double_bump", speed=V40)
    t = r["time"]
    amp = np.where((t >= 0.5) & (t <= 0.75), 0.035, np.where((t >= 3.0) & (t <= 3.25), 0.025, 0.0))
    np.testing.assert_allclose(r["z_road"], amp * (1 - np.cos(8 * np.pi * t)), atol=1e-12)
    np.testing.assert_allclose(r["dz_road"], amp * 8 * np.pi * np.sin(8 * np.pi * t), atol=1e-9)


def test_rear_wheel_gets_the_same_iso_road_delayed():
    # offsets differ by L = 1.5 m = 75 steps at 20 m/s
    front = sim(stop_time=3.0, profile="iso8608", seed=9, offset=0.0)
    rear = sim(stop_time=3.0, profile="iso8608", seed=9, offset=1.5)
    np.testing.assert_allclose(rear["z_road"][75:], front["z_road"][:-75], atol=1e-12)
    np.testing.assert_allclose(rear["dz_road"][75:], front["dz_road"][:-75], atol=1e-9)
    assert np.max(np.abs(rear["z_road"] - front["z_road"])) > 1e-4


def test_dz_road_integrates_to_z_road():
    r = sim(stop_time=3.0, dt=2e-4, profile="iso8608", seed=3)
    z_int = np.concatenate([[0.0], np.cumsum(0.5 * (r["dz_road"][1:] + r["dz_road"][:-1]) * 2e-4)])
    scale = np.max(np.abs(r["z_road"]))
    assert np.max(np.abs(z_int + r["z_road"][0] - r["z_road"])) < 1e-3 * scale


def test_sine_closed_form():
    r = sim(stop_time=1.0, profile="sine", **{"sine.amplitude": 0.005, "sine.frequency": 2.0})
    t = r["time"]
    np.testing.assert_allclose(r["z_road"], 0.005 * np.sin(4 * np.pi * t), atol=1e-15)
    np.testing.assert_allclose(r["dz_road"], 0.005 * 4 * np.pi * np.cos(4 * np.pi * t), atol=1e-13)


def test_same_seed_same_road_other_seed_other_road():
    a = sim(profile="noise", seed=4)
    b = sim(profile="noise", seed=4)
    c = sim(profile="noise", seed=5)
    assert np.array_equal(a["z_road"], b["z_road"])
    assert not np.allclose(a["z_road"], c["z_road"])


@pytest.mark.parametrize(
    "start",
    [{"profile": 0}, {"profile": 13}, {"profile": "iso8608", "iso8608.class": 9},
     {"profile": "bump", "bump.width": 0.0}],
)
def test_bad_parameters_are_refused(start):
    with pytest.raises(Exception):
        sim(stop_time=0.1, **start)


def test_fmpy_output_matches_the_rust_reference_values():
    """The packaged FMU, run by FMPy, gives the numbers the plain Rust model computes."""
    import subprocess

    from conftest import ROOT

    args = ["iso8608", "C", "20.0", "7", "1.5", "1.0", "0.001"]
    # scripts/test.sh builds it beside the Rust tests (the same profile: only the example is
    # compiled); run alone, this test builds it itself.
    exe = ROOT / "target" / "release-test" / "examples" / "road_reference"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--profile", "release-test", "-p", "fmu-road",
                        "--example", "road_reference"], cwd=ROOT, check=True)
    out = subprocess.run([str(exe), *args], capture_output=True, text=True, check=True).stdout
    ref = np.loadtxt(out.splitlines()[1:], delimiter=",")
    r = sim(1.0, 0.001, **{"profile": "iso8608", "iso8608.class": "C", "speed": 20.0, "seed": 7, "offset": 1.5})
    # FMPy accumulates its communication points, the reference uses k*h: the times differ in
    # the last bit, so the values agree to round-off, not bit for bit.
    np.testing.assert_allclose(r["time"][1:], ref[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["z_road"][1:], ref[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r["dz_road"][1:], ref[:, 2], rtol=0, atol=1e-10)
    assert np.ptp(ref[:, 1]) > 0.001
