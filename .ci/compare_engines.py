#!/usr/bin/env python3
"""Issue 27's comparison table from the walks of .ci/compare_engines.sh.

    python3 .ci/compare_engines.py OUT          # OUT/runs/<case>-<posture>-<engine>/summary.json

Writes OUT/comparison.csv (one row per walk), OUT/comparison_tally.csv (per contact mass) and OUT/comparison_checks.csv (per case and gain: both engines
8 of 8 without a fall, the relative differences of the surface-contact DRMSI and head-sag means; per case: the
verdict "optimal has the higher DRMSI" and the sign of the k_z 1000 → 1100 change in each engine) and prints both.
Standard library only.
"""

import csv
import json
import sys
from pathlib import Path

COLUMNS = ["problem", "posture", "gain_z", "engine", "contact_mass", "steps_completed", "steps_planned", "fell",
           "drmsi_surface_mean", "head_sag_surface_mean", "drmsi_mean", "head_error_rms", "zmp_margin_min",
           "slip_distance", "wall_time"]
ENGINES = ["posture-opt", "mujoco"]


def rows(out):
    found = []
    for summary in sorted((out / "runs").glob("*/summary.json")):
        case, posture, engine, mass = summary.parent.name.split("~")
        doc = json.loads(summary.read_text())
        for r in doc["runs"]:
            found.append({
                "problem": case, "posture": posture, "gain_z": r["gain"][2], "engine": engine,
                "contact_mass": mass,
                "steps_completed": r["steps_completed"], "steps_planned": r["steps_planned"], "fell": r["fell"],
                "drmsi_surface_mean": r["drmsi"]["surface_contact"]["mean"],
                "head_sag_surface_mean": r["surface_contact"]["head_below_design"],
                "drmsi_mean": r["drmsi"]["all"]["mean"], "head_error_rms": r["head_error_rms"],
                "zmp_margin_min": r["zmp_margin_min"], "slip_distance": r["slip_distance"],
                "wall_time": r["wall_time"],
            })
    return found


def num(x):
    return float("nan") if x is None else float(x)


def rel(a, b):
    a, b = num(a), num(b)
    return abs(b - a) / abs(a) if a != 0 else float("inf")


def checks(table):
    """Per MuJoCo contact mass, against our engine: per case and gain both walk 8/8 without a fall, the relative
    differences of the surface-contact means (head sag: also the absolute difference, m, since it crosses zero);
    per problem and gain the verdict (optimal has the higher DRMSI) and per problem and posture the sign of the
    k_z lowest → highest change, in both engines."""
    ours = {(r["problem"], r["posture"], r["gain_z"]): r for r in table if r["engine"] == ENGINES[0]}
    out = []
    for mass in sorted({r["contact_mass"] for r in table if r["engine"] == ENGINES[1]}):
        mj = {(r["problem"], r["posture"], r["gain_z"]): r for r in table
              if r["engine"] == ENGINES[1] and r["contact_mass"] == mass}
        for k in sorted(set(ours) & set(mj)):
            a, b = ours[k], mj[k]
            walks = all(r["steps_completed"] == r["steps_planned"] and not r["fell"] for r in (a, b))
            sa, sb = num(a["head_sag_surface_mean"]), num(b["head_sag_surface_mean"])
            out.append({"contact_mass": mass, "problem": k[0], "check": f"{k[1]} k_z {k[2]:g}",
                        "agree": walks and rel(a["drmsi_surface_mean"], b["drmsi_surface_mean"]) <= 0.1
                        and rel(sa, sb) <= 0.1,
                        "value": "8/8 both: %s; DRMSI rel diff %.3f; head sag %.2f vs %.2f mm (rel %.2f)" % (
                            walks, rel(a["drmsi_surface_mean"], b["drmsi_surface_mean"]), 1e3 * sa, 1e3 * sb,
                            rel(sa, sb))})
        for p in sorted({k[0] for k in mj}):
            gains = sorted({k[2] for k in mj if k[0] == p})
            d = lambda e, posture, g: num(e.get((p, posture, g), {}).get("drmsi_surface_mean"))
            for g in gains:
                va, vb = d(ours, "optimal", g) > d(ours, "nominal", g), d(mj, "optimal", g) > d(mj, "nominal", g)
                out.append({"contact_mass": mass, "problem": p, "check": f"verdict optimal > nominal, k_z {g:g}",
                            "agree": va == vb, "value": f"posture-opt {va}, mujoco {vb}"})
            for posture in ["nominal", "optimal"]:
                ca = d(ours, posture, gains[-1]) - d(ours, posture, gains[0])
                cb = d(mj, posture, gains[-1]) - d(mj, posture, gains[0])
                out.append({"contact_mass": mass, "problem": p,
                            "check": f"sign of DRMSI change k_z {gains[0]:g} -> {gains[-1]:g}, {posture}",
                            "agree": (ca > 0) == (cb > 0), "value": f"posture-opt {ca:+.4g}, mujoco {cb:+.4g}"})
    return out


def tally(table, out):
    """Per MuJoCo contact mass, over the walk pairs: both 8/8 without a fall, DRMSI within 10 % (and the largest
    relative difference), head sag within 10 % (and the range of absolute differences, mm); written to
    OUT/comparison_tally.csv."""
    ours = {(r["problem"], r["posture"], r["gain_z"]): r for r in table if r["engine"] == ENGINES[0]}
    res = []
    for mass in sorted({r["contact_mass"] for r in table if r["engine"] == ENGINES[1]}):
        mj = {(r["problem"], r["posture"], r["gain_z"]): r for r in table
              if r["engine"] == ENGINES[1] and r["contact_mass"] == mass}
        keys = sorted(set(ours) & set(mj))
        dr = [rel(ours[k]["drmsi_surface_mean"], mj[k]["drmsi_surface_mean"]) for k in keys]
        sg = [rel(ours[k]["head_sag_surface_mean"], mj[k]["head_sag_surface_mean"]) for k in keys]
        sa = [abs(num(ours[k]["head_sag_surface_mean"]) - num(mj[k]["head_sag_surface_mean"])) for k in keys]
        ok = [all(r["steps_completed"] == r["steps_planned"] and not r["fell"] for r in (ours[k], mj[k])) for k in keys]
        res.append({"contact_mass": mass, "pairs": len(keys), "both_8_of_8": sum(ok),
                    "drmsi_within_10pct": sum(x <= 0.1 for x in dr), "drmsi_max_rel_diff": max(dr),
                    "sag_within_10pct": sum(x <= 0.1 for x in sg), "sag_abs_diff_min_mm": 1e3 * min(sa),
                    "sag_abs_diff_max_mm": 1e3 * max(sa)})
    if res:
        write(out / "comparison_tally.csv", res, list(res[0].keys()))


def write(path, table, cols):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(table)
    print(path.read_text())


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/compare-engines")
    table = rows(out)
    if not table:
        sys.exit(f"no walks under {out}/runs")
    write(out / "comparison.csv", table, COLUMNS)
    c = checks(table)
    write(out / "comparison_checks.csv", c, list(c[0].keys()) if c else ["problem"])
    tally(table, out)


if __name__ == "__main__":
    main()
