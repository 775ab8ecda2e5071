#!/usr/bin/env bash
# Runs the Python package's tests in a venv: the pinned test requirements, `pip install
# ./crates/aerofdi-py` (maturin builds the extension with cargo), then pytest. Arguments go to
# pytest. `cargo test --workspace` runs this through crates/aerofdi-cli/tests/cli/python.rs.
#
# Environment: AEROFDI_CLI, the `aerofdi` binary the tests compare with (required); PYTHON,
# the interpreter (python3); AEROFDI_PY_VENV, the venv's folder (target/py-venv); AEROFDI_PY_PROFILE,
# the cargo profile of the extension (dev: the one `cargo test` has just built its dependencies
# with, so they are not built again in release).
#
# The venv with the pinned requirements and maturin is kept between runs while those pins and the
# interpreter are the same (a stamp in the venv records them; anything else recreates it), and the
# package itself is built and reinstalled every run, without build isolation (the venv's maturin,
# the version pyproject.toml pins), so that a run repeats neither the downloads nor the installs.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
: "${AEROFDI_CLI:?set AEROFDI_CLI to the aerofdi binary (e.g. target/debug/aerofdi)}"
python="${PYTHON:-python3}"
venv="${AEROFDI_PY_VENV:-$root/target/py-venv}"
profile="${AEROFDI_PY_PROFILE:-dev}"

# pyproject.toml is the one home of the maturin pin.
maturin="$(grep -o 'maturin==[0-9.]*' "$here/pyproject.toml")"
want="$(cat "$here/requirements-test.txt"; echo "$maturin"; "$python" -c 'import sys; print(sys.version)')"
stamp="$venv/aerofdi-requirements.txt"
pip=("$venv/bin/python" -m pip --disable-pip-version-check --quiet)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  started=$(date +%s)
  rm -rf "$venv"
  "$python" -m venv "$venv"
  "${pip[@]}" install -r "$here/requirements-test.txt" "$maturin"
  printf '%s\n' "$want" >"$stamp"
  echo "run-tests.sh: venv with the test requirements and $maturin made in $(($(date +%s) - started)) s"
else
  echo "run-tests.sh: reusing the venv $venv (same requirements, $maturin and interpreter)"
fi
started=$(date +%s)
# Without build isolation, maturin's PEP 517 hooks run the `maturin` command: the venv's.
PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}" \
  MATURIN_PEP517_ARGS="--profile $profile" \
  "${pip[@]}" install --no-build-isolation --force-reinstall --no-deps "$here"
# The package's own dependencies (pyproject.toml) are met by the venv: checked, not assumed.
"${pip[@]}" check
echo "run-tests.sh: pip install ./crates/aerofdi-py (profile $profile) took $(( $(date +%s) - started )) s"
cd "$here/tests"
# The fleet tests start a Dask cluster of worker processes: in a pytest process of their own
# and bounded in time, so that a stalled cluster fails instead of hanging CI. They once stalled
# after the API tests in the same process; that did not happen again in three runs of both files
# in one process (16 Dec 2026, 90-150 s each, see docs/python.md), and no cause was
# found: Dask starts its workers by spawn (fork + exec), so the rayon threads the API tests leave
# in this process are not inherited, every heavy call releases the GIL, and a worker's exception
# reaches the client. Kept apart until the stall is understood.
"$venv/bin/python" -m pytest -p no:cacheprovider "$@" test_api.py
timeout 900 "$venv/bin/python" -m pytest -p no:cacheprovider "$@" test_fleet.py
