#!/usr/bin/env bash
# All the tests: format and lint, Rust (unit, closed-form physics, FMI conformance through
# the C ABI), packaging of dist/*.fmu, and the FMPy-driven Python tests (reference systems
# against the publications, libcosim interoperability included).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh
# Headless Chromium loads the trade-off report in tests/test_sweep.py (Debian's package).
if ! command -v chromium >/dev/null; then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y chromium
fi

cargo fmt --all --check
cargo clippy --workspace --all-targets --release -- -D warnings
cargo test --workspace --release
cargo run --release -p packaging
"$PYTHON" -m pytest tests -q
