"""The win64 binaries of dist/ run as a Windows importer runs them: FMPy's remoting loads
each FMU's `binaries/win64/<id>.dll` in FMPy's own Windows server under Wine, and our master
drives the Motorcycle and Truck reference systems through it. Their metrics must equal the
Linux binaries' within 1e-12 relative (the same Rust source, but msvcrt's libm instead of
glibc's). Needs wine64 (scripts/cross-toolchains.sh); with FMU_CROSS_TESTS=1 (scripts/test.sh)
a missing Wine or win64 binary is a failure, not a skip."""

import math
import os
import pathlib
import zipfile

import pytest

from conftest import ROOT, all_fmus
from cosim import runs
from cosim.systems import motorcycle as mc
from cosim.systems import truck

RELATIVE = 1e-12
# One passive and one controlled variant of each system (a remoted run costs one TCP round
# trip per FMI call, about 20x a native run).
MOTORCYCLE = ("Motorcycle_passive", "Motorcycle_balance_delay20_chatter")
TRUCK = ("Truck_passive_gravel15", "Truck_hb100_gravel15")


def _missing(why):
    if os.environ.get("FMU_CROSS_TESTS") == "1":
        pytest.fail(why)
    pytest.skip(why)


@pytest.fixture(scope="module")
def wine(dist):
    """Wine's environment for the remoting server (the same as packaging's GUID check)."""
    bin_dir = ROOT / "target" / "cross" / "bin"
    shim = ROOT / "target" / "cross" / "runners" / "win64" / "bcryptprimitives.dll"
    if not (bin_dir / "wine64").exists() or not shim.exists():
        _missing("no wine64 or ProcessPrng shim: run scripts/cross-toolchains.sh and packaging")
    for fmu in all_fmus():
        with zipfile.ZipFile(fmu) as z:
            if f"binaries/win64/{fmu.stem}.dll" not in z.namelist():
                _missing(f"{fmu.name} carries no win64 binary (packaging skipped win64)")
    saved = dict(os.environ)
    os.environ.update({
        "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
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
    linux = runs.fmpy_runner(dist)
    windows = runs.fmpy_runner(dist, platform="win64")
    rows = []
    for name in names:
        system = variants[name]
        m_linux = module.metrics(linux(system, record=module.record(system)))
        m_windows = module.metrics(windows(system, record=module.record(system)))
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
