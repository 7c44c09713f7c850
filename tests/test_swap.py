"""Issue 6, "Swapping": replacing only the controller .fmu inside a system runs with no other
change.

One semi-active Motorcycle SSP (Road x2, Motorcycle, FrictionDamper x2, Balance x2; 10 ms
drive delay) is written with `ssp.write_ssp`; then, inside the archive, only the controller
FMU is exchanged, Balance -> SkyhookOnOff -> PassiveController: the `resources/<X>.fmu`
entry and the components' `source` attribute. Component names, connectors, connections and
parameter bindings stay byte for byte. The shipped variant binds no law-specific parameter
on its controllers (Balance's b, mu, z1, z2, k_spring keep their defaults), so nothing has
to be dropped; each law then runs with its own defaults.
"""

import zipfile

import numpy as np
import pytest

from cosim import master, ssp
from cosim.systems import motorcycle as mc

VARIANT = "Motorcycle_balance_delay10"
CHAIN = ("Balance", "SkyhookOnOff", "PassiveController")


def swap_controller(src, dst, old, new, fmu_dir):
    """Copy the .ssp `src` to `dst` with resources/<old>.fmu replaced by resources/<new>.fmu
    (the file and every component source that points at it); nothing else changes."""
    old_ref, new_ref = f'source="resources/{old}.fmu"', f'source="resources/{new}.fmu"'
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            if info.filename == f"resources/{old}.fmu":
                entry = zipfile.ZipInfo(f"resources/{new}.fmu", date_time=info.date_time)
                entry.compress_type = zipfile.ZIP_DEFLATED
                entry.external_attr = info.external_attr
                zout.writestr(entry, (fmu_dir / f"{new}.fmu").read_bytes())
            elif info.filename == "SystemStructure.ssd":
                text = zin.read(info).decode("utf-8")
                assert text.count(old_ref) == 2  # ctrl_front, ctrl_rear
                zout.writestr(info, text.replace(old_ref, new_ref).encode("utf-8"))
            else:
                zout.writestr(info, zin.read(info))
    return dst


def _ssd(path):
    with zipfile.ZipFile(path) as z:
        return z.read("SystemStructure.ssd").decode("utf-8"), sorted(z.namelist())


@pytest.fixture(scope="module")
def swapped(dist, tmp_path_factory):
    d = tmp_path_factory.mktemp("swap")
    system = mc.systems(dist)[VARIANT]
    assert {c.fmu for c in system.components if c.name.startswith("ctrl_")} == {"Balance.fmu"}
    assert all(not system.component(f"ctrl_{c}").parameters for c in mc.CORNERS)
    paths = {CHAIN[0]: ssp.write_ssp(system, dist, d / f"{CHAIN[0]}.ssp")}
    for old, new in zip(CHAIN, CHAIN[1:]):
        paths[new] = swap_controller(paths[old], d / f"{new}.ssp", old, new, dist)
    results = {law: master.simulate_ssp(path, record=mc.record(system)) for law, path in paths.items()}
    return system, paths, results


def test_only_the_controller_fmu_and_its_source_change(swapped):
    system, paths, _ = swapped
    text0, names0 = _ssd(paths[CHAIN[0]])
    for law in CHAIN[1:]:
        text, names = _ssd(paths[law])
        assert text == text0.replace("resources/Balance.fmu", f"resources/{law}.fmu")
        assert names == sorted(n if n != "resources/Balance.fmu" else f"resources/{law}.fmu" for n in names0)
        back = ssp.read_ssp(paths[law])
        assert [c.name for c in back.components] == [c.name for c in system.components]
        assert back.connections == system.connections
        # As written: a selector's item name (profile "double_bump") is stored as its number.
        written = ssp.resolve_parameters(paths[law], back, {c.name: c.parameters for c in system.components})
        assert [c.parameters for c in back.components] == [written[c.name] for c in system.components]
        assert {c.fmu for c in back.components if c.name.startswith("ctrl_")} == {f"{law}.fmu"}


def test_every_swapped_system_runs_and_gives_different_finite_results(swapped):
    _, _, results = swapped
    metrics = {}
    for law, r in results.items():
        assert len(r) == int(round(mc.STOP_TIME / mc.STEP)) + 1, law
        for name in r.dtype.names:
            assert np.all(np.isfinite(r[name])), f"{law}: {name}"
        # the friction damper only ever dissipates, whatever the law asks
        for corner in mc.CORNERS:
            assert np.all(r[f"damper_{corner}.force"] * r[f"bike.{corner}.v_rel"] <= 1e-9), law
        metrics[law] = mc.metrics(r)
        print(law, {k: round(v, 4) for k, v in metrics[law].items()})
    for a in CHAIN:
        for b in CHAIN:
            if a < b:
                # the demands differ, and so does the ride
                assert not np.array_equal(results[a]["ctrl_front.force_demand"], results[b]["ctrl_front.force_demand"])
                rel = abs(metrics[a]["aw"] - metrics[b]["aw"]) / metrics[a]["aw"]
                assert rel > 0.01, f"{a} vs {b}: aw {metrics[a]['aw']:.4f} vs {metrics[b]['aw']:.4f}"
