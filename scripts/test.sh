#!/usr/bin/env bash
# All the tests: format and lint, Rust (unit, closed-form physics, FMI conformance through
# the C ABI), packaging of dist/*.fmu (linux64, win64, aarch64-linux), the conformance suite on the
# shipped win64 DLLs under Wine and the aarch64-linux libraries under qemu-user, and the
# FMPy-driven Python tests (reference systems against the publications, libcosim interoperability,
# win64 metrics under Wine against linux64).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step prints its wall time, so a CI log shows where the budget (20 minutes) goes.
step() {
  local name=$1 started=$SECONDS
  shift
  "$@"
  echo "test.sh: $name took $(( SECONDS - started )) s ($SECONDS s so far)"
}
chromium_package() {
  # Headless Chromium loads the trade-off report in tests/test_sweep.py (Debian's package).
  if ! command -v chromium >/dev/null; then
    apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >/dev/null
  fi
}
# The installs (Debian packages, the Python packages) mostly download and unpack, the Rust
# steps below mostly compute: on a fresh machine they run side by side, and packaging waits
# for the toolchains it needs. Each install writes a log, printed once it has finished.
mkdir -p target
installs() {
  bash scripts/cross-toolchains.sh
  chromium_package
}
installs >target/installs.log 2>&1 &
installs_pid=$!
bash scripts/python-env.sh >target/python-env.log 2>&1 &
python_env_pid=$!
finished() {  # finished <pid> <log>: wait for a background install, show its log
  local status=0
  wait "$1" || status=$?
  cat "$2"
  return "$status"
}

step "cargo fmt" cargo fmt --all --check
step "cargo clippy" cargo clippy --workspace --all-targets --release -- -D warnings
# Examples (the benches, cosim_driver) are compiled by clippy above and built where used.
step "cargo test" cargo test --workspace --profile release-test --lib --bins --tests
# The plain-Rust road of tests/test_fmu_road.py, on the libraries cargo test has just built
# (built inside pytest it cost a worker 40-60 s of compiling with the release profile).
step "road_reference" cargo build -q --profile release-test -p fmu-road --example road_reference
step "cross toolchains and chromium (installed meanwhile)" finished "$installs_pid" target/installs.log
step "Python environment (installed meanwhile)" finished "$python_env_pid" target/python-env.log
source scripts/python-env.sh
# darwin64 (two more std builds, checked only: it cannot run here) is left to release.sh to
# keep CI well under 20 minutes; every other platform must build.
step "packaging" env FMU_PLATFORMS=linux64,win64,aarch64-linux \
  cargo run --release -p packaging -- --all-platforms
# rust-fmi's model-description reader on every shipped description: the test program cargo test
# built, selected by name with cargo test's own target selection (the `-p packaging --test
# fmi_schema` form took 21 s in a fresh clone, this one 13 s). It still recompiles fmu-road and
# fmi-cs-testing: the workspace holds two postcard units, hence two fmi-cs units, and cargo -v
# says fmu-road's library is dirty because "info of dependency fmi-cs changed" after the
# narrower builds before it (road_reference); the cause of the split is not found yet.
step "fmi-schema" cargo test --workspace --profile release-test --lib --bins --tests -q -- \
  --ignored --exact fmi_schema_reads_every_shipped_description_and_both_standards_declare_the_same_variables
# The SSPs exactly as the release writes them (tests/test_ssp_dist.py reads every one).
write_ssps() { "$COSIM" --dist dist ssp >/dev/null; }
step "SSPs" write_ssps
step "foreign binaries" bash scripts/test-foreign.sh
# One pytest worker per core, each taking whole files (module fixtures computed once).
step "pytest" env FMU_CROSS_TESTS=1 "$PYTHON" -m pytest tests -q --durations=15 -n auto --dist loadfile
