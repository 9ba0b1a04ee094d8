#!/usr/bin/env python3
"""The figure of .ci/compare_engines.sh: one walk in both engines, DRMSI(t), head height and both feet's contact
states (MuJoCo at its default contact mass).

    python3 .ci/compare_engines_figure.py OUT [CASE POSTURE LABEL]   # default: even nominal kp_20_290_1050

Needs numpy and matplotlib (the script's venv installs them); writes OUT/engines.png.
"""

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STATES = ["none", "heel", "toe", "surface", "slip"]


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    col = lambda k: [float(r[k]) if r[k] not in ("", "NaN") else float("nan") for r in rows]
    state = lambda k: [STATES.index(r[k]) if r[k] in STATES else -1 for r in rows]
    return col("t"), col("drmsi"), col("head_z"), state("state_right"), state("state_left")


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/compare-engines")
    case, posture, label = sys.argv[2:5] if len(sys.argv) > 4 else ("even", "nominal", "kp_20_290_1050")
    runs = {"posture-opt": f"{case}~{posture}~posture-opt~", "mujoco": f"{case}~{posture}~mujoco~default"}
    fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    for (engine, d), style in zip(runs.items(), ["-", "--"]):
        t, drmsi, head, right, left = load(out / "runs" / d / f"timeseries_{posture}_{label}.csv")
        ax[0].plot(t, drmsi, style, label=engine, lw=0.9)
        ax[1].plot(t, head, style, label=engine, lw=0.9)
        ax[2].step(t, right, style, label=engine, lw=0.9, where="post")
        ax[3].step(t, left, style, label=engine, lw=0.9, where="post")
    ax[0].set_ylabel("DRMSI")
    ax[0].set_yscale("log")
    ax[1].set_ylabel("head z (m)")
    for a, side in zip(ax[2:], ["right", "left"]):
        a.set_yticks(range(len(STATES)), STATES)
        a.set_ylabel(f"{side} foot")
    ax[3].set_xlabel("t (s)")
    ax[0].legend()
    gain = ", ".join(label.split("_")[1:])
    ax[0].set_title(f"{case}: {posture} posture, K_p = diag[{gain}] N/m; our simulator vs MuJoCo 3.17 "
                    "(default contact mass)")
    fig.tight_layout()
    fig.savefig(out / "engines.png", dpi=110)
    print(out / "engines.png")


if __name__ == "__main__":
    main()
