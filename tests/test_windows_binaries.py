"""The win64 binaries of dist/ against the linux64 ones on the Motorcycle and Truck reference
systems: `fmi-cs`'s `cosim_driver` (a fixed-step master on the C ABI), built for Windows and
run under Wine on each FMU's `binaries/win64/<id>.dll`, and built for Linux on
`binaries/linux64/<id>.so`, runs the same plan (the Python master's schedule,
cosim/src/cosim/driver.py). The metrics must agree within 1e-12 relative (same Rust source;
msvcrt's libm instead of glibc's). The Linux driver must also reproduce our FMPy master
exactly, so the comparison is of the reference systems as the runner computes them.

FMPy's own win64-on-Linux remoting cannot run these systems: its Windows server always
listens on one fixed TCP port, so only one remoted FMU can be live per machine.

Needs Wine and the Windows driver (scripts/test-foreign.sh builds it); with FMU_CROSS_TESTS=1
(scripts/test.sh) a missing prerequisite is a failure, not a skip."""

import math
import os
import pathlib
import shutil
import zipfile

import pytest

from conftest import ROOT, all_fmus
from cosim import driver, runs
from cosim.systems import motorcycle as mc
from cosim.systems import truck

RELATIVE = 1e-12
# One passive and one controlled variant of each system.
MOTORCYCLE = ("Motorcycle_passive", "Motorcycle_balance_delay20_chatter")
TRUCK = ("Truck_passive_gravel15", "Truck_hb100_gravel15")


def _missing(why):
    if os.environ.get("FMU_CROSS_TESTS") == "1":
        pytest.fail(why)
    pytest.skip(why)


@pytest.fixture(scope="module")
def wine(dist):
    """Wine's environment (the same as packaging's GUID check: the ProcessPrng shim)."""
    shim = ROOT / "target" / "cross" / "runners" / "win64" / "bcryptprimitives.dll"
    exe = pathlib.Path(driver.driver_command("win64")[-1])
    if shutil.which("wine") is None or not shim.exists() or not exe.exists():
        _missing("no wine, ProcessPrng shim or Windows cosim_driver: run scripts/test-foreign.sh")
    if not pathlib.Path(driver.driver_command("linux64")[0]).exists():
        _missing("no Linux cosim_driver: cargo build --profile release-test -p fmi-cs-testing --example cosim_driver")
    for fmu in all_fmus():
        with zipfile.ZipFile(fmu) as z:
            if f"binaries/win64/{fmu.stem}.dll" not in z.namelist():
                _missing(f"{fmu.name} carries no win64 binary (packaging skipped win64)")
    saved = dict(os.environ)
    os.environ.update({
        "WINEPREFIX": str(ROOT / "target" / "wine-prefix"),
        "WINEDEBUG": "-all",
        "WINEDLLOVERRIDES": "mscoree,mshtml=;bcryptprimitives=n,b",
        "WINEPATH": "Z:" + str(shim.parent).replace("/", "\\"),
    })
    yield
    os.environ.clear()
    os.environ.update(saved)


def _close(a, b):
    return a == b or abs(a - b) <= RELATIVE * max(abs(a), abs(b))


def _compare(module, names, dist):
    variants = module.systems(dist)
    fmus = runs.fmus(dist)
    fmpy_master = runs.fmpy_runner(dist)
    rows = []
    for name in names:
        system = variants[name]
        record = module.record(system)
        linux = driver.simulate(system, fmus, record=record, platform="linux64")
        reference = fmpy_master(system, record=record)
        for signal in reference.dtype.names:
            assert (linux[signal] == reference[signal]).all(), f"{name}: driver != FMPy master on {signal}"
        windows = driver.simulate(system, fmus, record=record, platform="win64")
        m_linux = module.metrics(linux)
        m_windows = module.metrics(windows)
        assert m_linux.keys() == m_windows.keys()
        for key, a in m_linux.items():
            b = m_windows[key]
            rel = 0.0 if a == b else abs(a - b) / max(abs(a), abs(b))
            rows.append((name, key, a, b, rel))
    print(f"\n{'variant':<38} {'metric':<28} {'linux64':>22} {'win64':>22} {'rel. diff':>9}")
    for name, key, a, b, rel in rows:
        print(f"{name:<38} {key:<28} {a:>22.15g} {b:>22.15g} {rel:>9.1e}")
    bad = [(n, k, a, b) for n, k, a, b, _ in rows if not (math.isfinite(a) and _close(a, b))]
    assert not bad, f"win64 metrics differ from linux64 beyond {RELATIVE}: {bad}"
    assert len(rows) > 2 * len(names)


def test_motorcycle_metrics_of_win64_binaries_equal_linux64(wine, dist):
    _compare(mc, MOTORCYCLE, dist)


def test_truck_metrics_of_win64_binaries_equal_linux64(wine, dist):
    _compare(truck, TRUCK, dist)
