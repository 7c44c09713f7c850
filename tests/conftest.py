"""Shared fixtures: where the packaged FMUs are, and a small FMPy driver."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"


def all_fmus():
    return sorted(DIST.glob("*.fmu"))


def all_fmus3():
    """The FMI 3.0 archives (dist/3.0/, one folder per standard)."""
    return sorted((DIST / "3.0").glob("*.fmu"))


@pytest.fixture(scope="session")
def dist():
    if not all_fmus():
        pytest.fail("no FMUs in dist/: run `cargo run --release -p packaging` first")
    return DIST


def fmu_path(name):
    path = DIST / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} missing: run `cargo run --release -p packaging` first")
    return str(path)
