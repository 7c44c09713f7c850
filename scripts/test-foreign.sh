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
for platform in win64 aarch64-linux; do
  dir="$PWD/target/shipped/$platform"
  if [ "$platform" = win64 ]; then
    dir="Z:$(echo "$dir" | tr / '\\')"   # the Windows test program opens it through Wine
  fi
  FMI_CS_TEST_LIBRARY_DIR="$dir" packaging conformance "$platform" "${crates[@]}"
done
driver=(-p fmi-cs-testing --example cosim_driver)
nice cargo build --profile release-test -q "${driver[@]}"   # beside the Rust tests' libraries
# The Windows driver unoptimized (its own unit only, as the conformance programs above): it is
# a master loop around the shipped DLLs, which do the work. It reuses the shipped build's std
# and fmi-cs thanks to fmi-cs-testing's dev-dependency on fmu-road (see its Cargo.toml): 4 s.
packaging cargo win64 rustc -q "${driver[@]}" -- -C opt-level=0
