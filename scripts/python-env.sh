# Sourced: creates .venv with the pinned Python packages if needed and sets $PYTHON.
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, numpy, pytest" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
fi
# Cheap when everything is installed already; keeps the venv in step with the pins. The
# co-simulation package is installed editable: `cosim` (the command) runs the sources in cosim/.
.venv/bin/pip install --quiet -r tests/requirements.txt -e ./cosim
PYTHON="$PWD/.venv/bin/python"
COSIM="$PWD/.venv/bin/cosim"
export PYTHON COSIM
