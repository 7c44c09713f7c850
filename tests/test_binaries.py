"""The shipped binaries as a loader sees them: exactly the FMI 2.0 Co-Simulation functions
and the FMI 3.0 functions (one binary serves both standards, as the Reference FMUs do), and
nothing beyond the C runtime is needed (readelf from binutils, which comes with gcc)."""

import re
import subprocess
import zipfile

import fmpy
import pytest

from conftest import ROOT, all_fmus, all_fmus3

FMI2_CS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}
# fmi3Functions.h of the FMI 3.0 standard: every function an FMU exports, whichever
# interfaces it offers.
FMI3 = {
    "fmi3" + name for name in """
    GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation
    InstantiateScheduledExecution FreeInstance EnterInitializationMode ExitInitializationMode
    EnterEventMode Terminate Reset
    GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32 GetUInt32 GetInt64
    GetUInt64 GetBoolean GetString GetBinary GetClock
    SetFloat32 SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 SetInt64
    SetUInt64 SetBoolean SetString SetBinary SetClock
    GetNumberOfVariableDependencies GetVariableDependencies
    GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState
    DeserializeFMUState GetDirectionalDerivative GetAdjointDerivative
    EnterConfigurationMode ExitConfigurationMode
    GetIntervalDecimal GetIntervalFraction GetShiftDecimal GetShiftFraction
    SetIntervalDecimal SetIntervalFraction SetShiftDecimal SetShiftFraction
    EvaluateDiscreteStates UpdateDiscreteStates
    EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates
    GetContinuousStateDerivatives GetEventIndicators GetContinuousStates
    GetNominalsOfContinuousStates GetNumberOfEventIndicators GetNumberOfContinuousStates
    EnterStepMode GetOutputDerivatives DoStep ActivateModelPartition
    """.split()
}
EXPORTS = FMI2_CS | FMI3
C_RUNTIME = {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2"}

FMUS = all_fmus()
FMUS3 = all_fmus3()
PLATFORM = {2: "linux64", 3: "x86_64-linux"}


@pytest.fixture(scope="module")
def binaries(tmp_path_factory):
    out = {}
    directory = tmp_path_factory.mktemp("binaries")
    for version, fmus in ((2, FMUS), (3, FMUS3)):
        for fmu in fmus:
            with zipfile.ZipFile(fmu) as z:
                path = directory / f"{fmu.stem}.{version}.so"
                path.write_bytes(z.read(f"binaries/{PLATFORM[version]}/{fmu.stem}.so"))
                out[(version, fmu.stem)] = path
    return out


NAMES = [(2, f.stem) for f in FMUS] + [(3, f.stem) for f in FMUS3]


def test_fmi3_function_list_is_complete():
    assert len(FMI3) == 75


@pytest.mark.parametrize("name", NAMES, ids=[f"fmi{v}-{n}" for v, n in NAMES])
def test_exports_exactly_the_fmi2_cs_and_fmi3_functions(binaries, name):
    table = subprocess.run(["readelf", "--wide", "--dyn-syms", str(binaries[name])],
                           capture_output=True, text=True, check=True).stdout
    defined = set()
    for line in table.splitlines():
        fields = line.split()
        # Num: Value Size Type Bind Vis Ndx Name; defined global symbols have a section index.
        if len(fields) >= 8 and fields[4] in ("GLOBAL", "WEAK") and fields[6] != "UND":
            defined.add(fields[7].split("@")[0])
    assert defined == EXPORTS, f"extra {sorted(defined - EXPORTS)}, missing {sorted(EXPORTS - defined)}"


@pytest.mark.parametrize("name", NAMES, ids=[f"fmi{v}-{n}" for v, n in NAMES])
def test_needs_nothing_beyond_the_c_runtime(binaries, name):
    dynamic = subprocess.run(["readelf", "--dynamic", str(binaries[name])],
                             capture_output=True, text=True, check=True).stdout
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dynamic))
    assert needed and needed <= C_RUNTIME, needed


# How far from the start of a library's executable segment the first instantiation after a
# load may run code: the 64 KiB window around .init, which the loader pages in, and at most
# one more. Linked in input order, that code lay across ~12 such windows of the text, one
# page fault each (packaging/link/first-instantiate.ld says why it is laid out together).
FIRST_INSTANTIATE_CODE_SPAN = 96 * 1024


@pytest.fixture(scope="module")
def first_touch(tmp_path_factory):
    exe = tmp_path_factory.mktemp("first_touch") / "first_touch"
    subprocess.run(["gcc", "-O2", "-Wall", "-o", str(exe), str(ROOT / "tests" / "first_touch.c"),
                    "-ldl"], check=True)
    return exe


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_first_instantiate_runs_code_laid_out_together(binaries, first_touch, fmu):
    """The pages the first fmi2Instantiate + fmi2FreeInstance and fmi3InstantiateCoSimulation
    + fmi3FreeInstance after a load touch, found page by page (tests/first_touch.c)."""
    guid = fmpy.read_model_description(str(fmu)).guid
    token = fmpy.read_model_description(str(fmu.parent / "3.0" / fmu.name)).instantiationToken
    report = subprocess.run([str(first_touch), str(binaries[(2, fmu.stem)]), guid, token],
                            capture_output=True, text=True, check=True).stdout.split("\n")
    code_start = min(int(line.split()[2], 16) for line in report if line.startswith("segment x"))
    code = sorted(int(line.split()[2], 16) for line in report if line.startswith("touched x"))
    beyond = [hex(page) for page in code if page - code_start >= FIRST_INSTANTIATE_CODE_SPAN]
    assert code and not beyond, (
        f"{len(code)} code pages touched, {len(beyond)} of them {FIRST_INSTANTIATE_CODE_SPAN // 1024}"
        f" KiB or more past the executable segment's start {hex(code_start)}: {beyond}. A"
        " function the path calls that packaging/link/first-instantiate.ld does not name?")
