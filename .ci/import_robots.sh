#!/usr/bin/env bash
# Issue 22's real robots, from PyPI: import each humanoid URDF of example-robot-data 6.0.0 and icub-models
# (iCubGazeboV2_5) with at most --left-foot/--right-foot/--head (--sole only where no sole frame or primitive
# collision geometry exists), then check every import against Pinocchio's locked-joint reduction of the ORIGINAL
# URDF and the exported URDF in the robot's own joint convention (.ci/pinocchio_import_check.py, ≤ 1e-9), and the
# orientation check: the y-up human.urdf is refused naming the axis (and imports when stated), iCub's backward
# root x is detected.
#
#   bash .ci/import_robots.sh            # venv under target/pyenv-import (reused), release build
#
# Needs network access to PyPI the first time (pin, example-robot-data, icub-models).
set -euo pipefail
cd "$(dirname "$0")/.."
source .ci/robots_env.sh
cargo build --release --locked --quiet --bins --examples
BIN=target/release/posture-opt
OUT=target/import-robots
rm -rf "$OUT"
mkdir -p "$OUT"

passed=0
failed=0
run() {
    echo "== $*"
    if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $*"; fi
}
# import NAME URDF [OPTIONS...]: import, then the Pinocchio check of the import and of its URDF export (at TOL, default
# 1e-9; a larger one only where kept axes are tilted in the URDF, the reduction then exact up to the tilt's order).
import() {
    local name=$1 urdf=$2
    shift 2
    if "$BIN" import urdf "$urdf" "$@" -o "$OUT/$name.json" 2>"$OUT/$name.log"; then
        grep -E "^(orientation|right foot|left foot|head|  note|model)" "$OUT/$name.log" || true
        run "$PY" .ci/pinocchio_import_check.py --rel-tol "${TOL:-1e-9}" "$urdf" "$OUT/$name.json"
    else
        cat "$OUT/$name.log"
        echo "FAILED: import of $name"
        failed=$((failed + 1))
    fi
}
# refuse NAME URDF PATTERN [OPTIONS...]: the import fails with exit 2 and a message matching PATTERN.
refuse() {
    local name=$1 urdf=$2 pattern=$3
    shift 3
    set +e
    "$BIN" import urdf "$urdf" "$@" -o "$OUT/$name.json" 2>"$OUT/$name.log"
    local code=$?
    set -e
    echo "== $name refused (exit $code): $(cat "$OUT/$name.log")"
    if [ "$code" -eq 2 ] && grep -qE "$pattern" "$OUT/$name.log"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $name"; fi
}

import talos_box tests/data/talos/talos_reduced_box.urdf
import talos_reduced "$ERD/talos_data/robots/talos_reduced.urdf"
import talos_full_v2 "$ERD/talos_data/robots/talos_full_v2.urdf"
TOL=1e-6 import romeo "$ERD/romeo_description/urdf/romeo_small.urdf"  # wrists tilted by 5.7e-7 rad
import romeo_1e-9 "$ERD/romeo_description/urdf/romeo_small.urdf" --tilt-tolerance 1e-9
TOL=1e-4 import g1 "$ERD/g1_description/urdf/g1_29dof_rev_1_0.urdf"  # elbows and wrists tilted by 2.0e-4 rad
import g1_1e-9 "$ERD/g1_description/urdf/g1_29dof_rev_1_0.urdf" --tilt-tolerance 1e-9
import simple_humanoid "$ERD/simple_humanoid_description/urdf/simple_humanoid.urdf" --sole=-0.1,0.15,-0.1
TOL=1e-5 import icub_erd "$ERD/icub_description/robots/icub.urdf"  # legs and arms tilted by up to 7.3e-6 rad
import icub_gazebo_v2_5 "$ICUB"
refuse human_y_up "$ERD/human_description/robots/human.urdf" "stands along \+y of the URDF's root frame.*--up \+y --forward \+x"
import human_y_up_stated "$ERD/human_description/robots/human.urdf" --up y --forward x --sole=-0.05,0.2,-0.07
grep -q '"forward": "-x"' "$OUT/icub_gazebo_v2_5.json" && passed=$((passed + 1)) || { failed=$((failed + 1)); echo "FAILED: iCub's forward -x"; }

echo "import robots: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
