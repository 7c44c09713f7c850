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
step "Python environment" source scripts/python-env.sh
step "cross toolchains" bash scripts/cross-toolchains.sh
step "chromium" chromium_package

step "cargo fmt" cargo fmt --all --check
step "cargo clippy" cargo clippy --workspace --all-targets --release -- -D warnings
step "cargo test" cargo test --workspace --release
# darwin64 (two more std builds, checked only: it cannot run here) is left to release.sh to
# keep CI well under 20 minutes; every other platform must build.
step "packaging" env FMU_PLATFORMS=linux64,win64,aarch64-linux \
  cargo run --release -p packaging -- --all-platforms
# rust-fmi's model-description reader on every shipped description (built by cargo test).
step "fmi-schema" cargo test --release -q -p packaging --test fmi_schema -- --ignored
# The SSPs exactly as the release writes them (tests/test_ssp_dist.py reads every one).
write_ssps() { "$COSIM" --dist dist ssp >/dev/null; }
step "SSPs" write_ssps
step "foreign binaries" bash scripts/test-foreign.sh
step "pytest" env FMU_CROSS_TESTS=1 "$PYTHON" -m pytest tests -q --durations=15
