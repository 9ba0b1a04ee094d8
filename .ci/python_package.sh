#!/usr/bin/env bash
# The Python package (python/): fmt and clippy on its crate, then a release build into a fresh virtual environment
# under target/, the example notebook run as a script, and the pytest suite (which compares against the release
# CLI and against Pinocchio). Called by .ci/run after `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
(cd python && cargo fmt --check && cargo clippy --locked --all-targets -- -D warnings)
# One target folder for the CLI and the extension: the dependencies they share are built once.
export CARGO_TARGET_DIR="$PWD/target"
cargo build --locked --release --quiet --bin posture-opt
export POSTURE_OPT_CLI="$CARGO_TARGET_DIR/release/posture-opt"
venv=target/python-ci-venv
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet pytest pin numpy matplotlib
# The wheel's build time (README, "Python"): the dependencies it shares with the CLI are already built here.
wheel_start=$SECONDS
"$venv/bin/pip" install --quiet ./python
echo "python package: pip install ./python took $((SECONDS - wheel_start)) s"
"$venv/bin/python" examples/notebook.py --out target/notebook
test -s target/notebook/drmsi_over_time.png
"$venv/bin/pytest" -q python/tests
