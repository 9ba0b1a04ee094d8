#!/usr/bin/env bash
# Cross-checks against Pinocchio and MuJoCo (README "Cross-checks with Pinocchio and MuJoCo"). Run from .ci/run
# after `cargo test`, or by hand: `bash .ci/python_checks.sh`.
#
# 1. A Python environment under target/pyenv (python3 -m venv) with pin, mujoco and example-robot-data from PyPI
#    (pinned versions; reused when present).
# 2. Dynamics vs Pinocchio on the default model (.ci/pinocchio_check.py, the exported URDF).
# 3. Imported robots vs Pinocchio's locked-joint reduction of the ORIGINAL URDF and their URDF export
#    (.ci/import_robots.sh: TALOS ×3, Romeo, G1, simple_humanoid, iCub ×2 from example-robot-data and icub-models,
#    human.urdf's y-up refusal), in the same venv.
#    Then .ci/robot_table.sh: import → init → solve on each, the README's robot table checked (not stale).
# 4. MuJoCo: exported URDF and MJCF load unchanged; the MJCF stands 1 s (.ci/mujoco_check.py) for the default
#    humanoid, TALOS, G1, Romeo and iCub (iCubGazeboV2_5, from step 3).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=target/pyenv
PY=$VENV/bin/python
if [ ! -x "$PY" ]; then
    python3 -m venv "$VENV"
fi
"$PY" -m pip install --quiet --disable-pip-version-check pin==4.1.0 mujoco==4.1.0 example-robot-data==6.0.0
ERD=$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots | head -1)
cargo build --release --locked --quiet --bins --examples
BIN=target/release/posture-opt
OUT=target/python-checks
rm -rf "$OUT"
mkdir -p "$OUT"

passed=0
failed=0
run() {
    echo "== $*"
    if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
}

run "$PY" .ci/pinocchio_check.py

"$BIN" import urdf --quiet tests/data/talos/talos_reduced_box.urdf -o "$OUT/talos.json"
"$BIN" import urdf --quiet "$ERD/g1_description/urdf/g1_29dof_rev_1_0.urdf" --tilt-tolerance 1e-9 -o "$OUT/g1.json"
"$BIN" import urdf --quiet "$ERD/romeo_description/urdf/romeo_small.urdf" --tilt-tolerance 1e-9 -o "$OUT/romeo.json"
run env VENV="$VENV" bash .ci/import_robots.sh
# Import → init → solve on every humanoid above, and the README's robot table checked against it.
run env VENV="$VENV" bash .ci/robot_table.sh --check

run "$PY" .ci/mujoco_check.py default "$OUT/talos.json" "$OUT/g1.json" "$OUT/romeo.json" target/import-robots/icub_gazebo_v2_5.json

echo "python checks: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
