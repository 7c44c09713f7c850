#!/usr/bin/env bash
# The main job: build every FMU into dist/, then run the reference systems with FMPy as the
# master and print their results beside the seeds' numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python-env.sh

cargo run --release -p packaging
"$COSIM" reference --out out "$@"
