#!/usr/bin/env bash
# Issue 22's chain on real robots, and the README's robot table generated from it: for every humanoid URDF of
# example-robot-data 6.0.0 and icub-models 3.2.0, `import urdf` (at most --left-foot/--right-foot/--head; --sole
# only where no sole frame or primitive geometry exists), `init` (a problem with contacts only: the posture is
# derived), then `solve`: both postures walked with the three gain sets and compared. .ci/robot_table.py turns
# the summaries into the table between the README's `robot-table` markers.
#
#   bash .ci/robot_table.sh           # check: fails when the README's table differs from this build's (stale)
#   bash .ci/robot_table.sh --write   # rewrite the README's table
#
# Needs network access to PyPI the first time (pin, example-robot-data, icub-models; venv under target/).
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=${1:---check}
source .ci/robots_env.sh
cargo build --release --locked --quiet --bins
BIN=target/release/posture-opt
OUT=target/robot-table
rm -rf "$OUT"
mkdir -p "$OUT"

# chain NAME LABEL URDF [IMPORT OPTIONS...]: import, init, solve; a failing step is recorded, not fatal.
chain() {
    local name=$1 label=$2 urdf=$3
    shift 3
    echo "== $label"
    echo "$label" > "$OUT/$name.label"
    echo "$*" > "$OUT/$name.options"
    "$BIN" import urdf --quiet "$urdf" "$@" -o "$OUT/$name.json" 2> "$OUT/$name.import.log" || return 0
    "$BIN" init "$OUT/$name.json" -o "$OUT/$name-flat.json" 2> "$OUT/$name.init.log" || return 0
    "$BIN" solve --quiet "$OUT/$name-flat.json" --out "$OUT/out-$name" > "$OUT/$name.solve.log" 2>&1 || true
}

chain talos_reduced "TALOS \`talos_reduced\`" "$ERD/talos_data/robots/talos_reduced.urdf"
chain talos_full_v2 "TALOS \`talos_full_v2\`" "$ERD/talos_data/robots/talos_full_v2.urdf"
chain romeo "Romeo small" "$ERD/romeo_description/urdf/romeo_small.urdf"
chain g1 "Unitree G1 29-dof" "$ERD/g1_description/urdf/g1_29dof_rev_1_0.urdf"
chain g1_1e-9 "Unitree G1 29-dof (\`--tilt-tolerance 1e-9\`)" "$ERD/g1_description/urdf/g1_29dof_rev_1_0.urdf" --tilt-tolerance 1e-9
chain simple_humanoid "simple_humanoid (\`--sole=-0.1,0.15,-0.1\`)" "$ERD/simple_humanoid_description/urdf/simple_humanoid.urdf" --sole=-0.1,0.15,-0.1
chain icub_erd "iCub, example-robot-data \`icub.urdf\`" "$ERD/icub_description/robots/icub.urdf"
chain icub_gazebo "iCub, icub-models iCubGazeboV2_5" "$ICUB"

"$PY" .ci/robot_table.py "$OUT" README.md "$MODE" talos_reduced talos_full_v2 romeo g1 g1_1e-9 simple_humanoid icub_erd icub_gazebo
