#!/usr/bin/env bash
# Issue 27: a second opinion on every walk. Walks nominal and optimal on even.json, ladder.json (rise 0.02 and
# 0.04 m) and talos-even.json, with the problem's three gain sets, on our simulator and on MuJoCo 3.17 (the
# exported robot with the same controller in the loop, `simulate --engine mujoco`; its open contact mass at the
# default and at CONTACT_MASSES), and writes out/compare-engines/comparison.csv: one row per walk (problem,
# posture, gain_z, engine, contact_mass, steps_completed, steps_planned, fell, drmsi_surface_mean,
# head_sag_surface_mean, …), comparison_checks.csv (per case: both 8/8, the relative differences, the verdict and
# the sign of the k_z change), comparison_tally.csv (their counts per contact mass) and engines.png (DRMSI(t),
# head height and contact states of even.json nominal, k_z 1050, in both engines).
#
# Installs what it needs (.ci/mujoco_env.sh): a venv under target/pyenv-mujoco with PyPI's mujoco==3.17.0
# (pinned), whose libmujoco.so.3.17.0 the `mujoco` cargo feature links dynamically (MUJOCO_DYNAMIC_LINK_DIR at
# build time, LD_LIBRARY_PATH at run time). The binary is the release test build's (`cargo test --release
# --features mujoco --no-run`, the build .ci/run's release tests make, so there it costs nothing); it leaves
# target/release/posture-opt built with the feature (it then needs LD_LIBRARY_PATH to start; `cargo build
# --release` restores the default build).
#
#   bash .ci/compare_engines.sh            # CONTACT_MASSES="8 128" (kg): MuJoCo's solref mass, besides the default
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-1}"
source .ci/mujoco_env.sh
PY=$MUJOCO_PY
if ! "$PY" -c 'import matplotlib' 2>/dev/null; then
    "$PY" -m pip install --quiet --disable-pip-version-check matplotlib==3.10.0
fi
MJ=$MUJOCO_DYNAMIC_LINK_DIR
start=$SECONDS
cargo test --release --locked --quiet --features mujoco --test mujoco_engine --no-run
built=$SECONDS
BIN=target/release/posture-opt
OUT=out/compare-engines
rm -rf "$OUT"
mkdir -p "$OUT/runs"
# case: NAME PROBLEM [--set …]
cases=(
    "even problems/even.json"
    "ladder-0.02 problems/ladder.json --set terrain.rise=0.02"
    "ladder-0.04 problems/ladder.json --set terrain.rise=0.04"
    # TALOS at the step length these comparisons were first measured at (talos-even.json's own is derived).
    "talos-even problems/talos-even.json --set gait.step_length=0.2"
)
walk() { # NAME FILE EXTRA POSTURE ENGINE MASS (kg, `default` or empty)
    local dir="$OUT/runs/$1~$4~$5~$6"
    local envs=("LD_LIBRARY_PATH=$MJ")
    local mass=()
    if [ -n "$6" ] && [ "$6" != default ]; then mass=(--set "simulation.contact.mujoco_mass=$6"); fi
    # shellcheck disable=SC2086
    if ! env "${envs[@]}" "$BIN" simulate "$2" $3 "${mass[@]}" --posture "$4" --engine "$5" --out "$dir" --quiet >"$dir.txt" 2>&1
    then
        echo "FAILED: $1 $4 $5 $6 (see $dir.txt)" >&2
        cat "$dir.txt" >&2
    fi
}
# The contact mass MuJoCo's solref maps k = 1e6 N/m and c = 2000 N·s/m with is a parameter the paper (and our
# model) leave open: the default is half the robot; CONTACT_MASSES (kg) adds MuJoCo walks at other values.
# Two walks at a time (one per core); each walk is single-threaded and writes its own folder.
spawn() {
    walk "$@" &
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n || true; done
}
for c in "${cases[@]}"; do
    read -r name file extra <<<"$c"
    for posture in nominal optimal; do
        spawn "$name" "$file" "$extra" "$posture" posture-opt ""
        spawn "$name" "$file" "$extra" "$posture" mujoco default
        for m in ${CONTACT_MASSES:-8 128}; do
            spawn "$name" "$file" "$extra" "$posture" mujoco "$m"
        done
    done
done
wait
echo "compare engines: the mujoco build took $((built - start)) s, the walks $((SECONDS - built)) s"
python3 .ci/compare_engines.py "$OUT"
"$PY" .ci/compare_engines_figure.py "$OUT"
