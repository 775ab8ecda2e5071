#!/usr/bin/env bash
# Runs the Python package's tests in a fresh venv: `pip install ./crates/aerofdi-py` (maturin
# builds the extension with cargo), the pinned test requirements, then pytest. Arguments go to
# pytest. `cargo test --workspace` runs this through crates/aerofdi-cli/tests/python.rs.
#
# Environment: AEROFDI_CLI, the `aerofdi` binary the tests compare with (required); PYTHON,
# the interpreter (python3); AEROFDI_PY_VENV, the venv's folder (target/py-venv, recreated);
# AEROFDI_PY_PROFILE, the cargo profile of the extension (dev: the one `cargo test` has just
# built its dependencies with, so they are not built again in release).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
: "${AEROFDI_CLI:?set AEROFDI_CLI to the aerofdi binary (e.g. target/debug/aerofdi)}"
python="${PYTHON:-python3}"
venv="${AEROFDI_PY_VENV:-$root/target/py-venv}"
profile="${AEROFDI_PY_PROFILE:-dev}"

rm -rf "$venv"
"$python" -m venv "$venv"
pip=("$venv/bin/python" -m pip --disable-pip-version-check --quiet)
"${pip[@]}" install -r "$here/requirements-test.txt"
started=$(date +%s)
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}" \
  MATURIN_PEP517_ARGS="--profile $profile" \
  "${pip[@]}" install "$here"
echo "run-tests.sh: pip install ./crates/aerofdi-py (profile $profile) took $(( $(date +%s) - started )) s"
cd "$here/tests"
# The fleet tests start a Dask cluster of worker processes: in a pytest process of their own
# and bounded in time, so that a stalled cluster fails instead of hanging CI. They once stalled
# after the API tests in the same process; that did not happen again in three runs of both files
# in one process (16 Dec 2026, 90-150 s each, see the README's Python section), and no cause was
# found: Dask starts its workers by spawn (fork + exec), so the rayon threads the API tests leave
# in this process are not inherited, every heavy call releases the GIL, and a worker's exception
# reaches the client. Kept apart until the stall is understood.
"$venv/bin/python" -m pytest -p no:cacheprovider "$@" test_api.py
timeout 900 "$venv/bin/python" -m pytest -p no:cacheprovider "$@" test_fleet.py
