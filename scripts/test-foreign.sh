#!/usr/bin/env bash
# The binaries of other platforms, run here. The C-ABI conformance suite of every FMU crate,
# compiled for Windows and run under Wine against the win64 DLLs packaging shipped, and
# compiled for aarch64 Linux and run under qemu-user against the aarch64-linux libraries
# (target/shipped/<platform>/: the checked bytes that went into the archives). Then the
# co-simulation driver of tests/test_windows_binaries.py, for Linux and for Windows.
# Needs scripts/cross-toolchains.sh and a packaging run first.
set -euo pipefail
cd "$(dirname "$0")/.."
crates=(fmu-road fmu-plant fmu-damper fmu-controller)
packaging() { nice cargo run --release -q -p packaging -- "$@"; }
library_dir() {  # where the platform's test programs open the shipped libraries
  local dir="$PWD/target/shipped/$1"
  if [ "$1" = win64 ]; then
    dir="Z:$(echo "$dir" | tr / '\\')"   # the Windows test program opens it through Wine
  fi
  echo "$dir"
}
# aarch64-linux's programs are built first, then run in the background: its plants' suite runs
# ~50 s in one qemu process while the other core would idle, so the win64 build and run, and
# the drivers, go beside it. Its output is shown once it has finished.
packaging conformance --build-only aarch64-linux "${crates[@]}"
aarch64_log=target/conformance-aarch64-linux.log
FMI_CS_TEST_LIBRARY_DIR="$(library_dir aarch64-linux)" \
  packaging conformance aarch64-linux "${crates[@]}" >"$aarch64_log" 2>&1 &
aarch64_pid=$!
FMI_CS_TEST_LIBRARY_DIR="$(library_dir win64)" packaging conformance win64 "${crates[@]}"
driver=(-p fmi-cs-testing --example cosim_driver)
nice cargo build --profile release-test -q "${driver[@]}"   # beside the Rust tests' libraries
# The Windows driver unoptimized (its own unit only, as the conformance programs above): it is
# a master loop around the shipped DLLs, which do the work. It reuses the shipped build's std
# and fmi-cs thanks to fmi-cs-testing's dev-dependency on fmu-road (see its Cargo.toml): 4 s.
packaging cargo win64 rustc -q "${driver[@]}" -- -C opt-level=0
status=0
wait "$aarch64_pid" || status=$?
cat "$aarch64_log"
exit "$status"
