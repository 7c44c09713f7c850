#!/usr/bin/env bash
# The binaries of other platforms, run here. The C-ABI conformance suite of every FMU crate,
# compiled for Windows and run under Wine against the win64 DLLs packaging shipped, and
# compiled for aarch64 Linux and run under qemu-user against the aarch64-linux libraries
# (target/shipped/<platform>/: the checked bytes that went into the archives). Then the
# co-simulation driver of tests/test_windows_binaries.py, for Linux and for Windows.
# Needs scripts/cross-toolchains.sh and a packaging run first.
set -euo pipefail
cd "$(dirname "$0")/.."
crates=(-p fmu-road -p fmu-plant -p fmu-damper -p fmu-controller)
cross() { nice cargo run --release -q -p packaging -- cargo "$@"; }
for platform in win64 aarch64-linux; do
  dir="$PWD/target/shipped/$platform"
  if [ "$platform" = win64 ]; then
    dir="Z:$(echo "$dir" | tr / '\\')"   # the Windows test program opens it through Wine
  fi
  started=$(date +%s)
  FMI_CS_TEST_LIBRARY_DIR="$dir" cross "$platform" test "${crates[@]}" --test conformance
  echo "conformance suite on the shipped $platform binaries: passed in $(( $(date +%s) - started )) s"
done
driver=(-p fmi-cs-testing --example cosim_driver)
nice cargo build --profile release-test -q "${driver[@]}"   # beside the Rust tests' libraries
cross win64 build -q "${driver[@]}"
