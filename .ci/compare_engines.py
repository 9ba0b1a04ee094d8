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
import math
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
                "wall_time": r["wall_time"], "timeseries": summary.parent / r["files"]["timeseries"],
            })
    return found


def surface_samples(path):
    """t → (DRMSI, head z, q…) of a walk's samples whose contact state is surface contact only (`contacts` a
    non-empty list of `side:surface`), from its time series."""
    keep = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            states = r["contacts"].split("+") if r["contacts"] else []
            if states and all(x.endswith(":surface") for x in states) and r["drmsi"]:
                q = [float(v) for k, v in r.items() if k.startswith("q_")]
                keep[(r["t"], r["contacts"])] = (float(r["drmsi"]), float(r["head_z"]), q)
    return keep


def paired(ours, theirs):
    """Our walk and MuJoCo's (rows of the table) over the samples both engines have in the same surface-contact
    state: the share of such samples (of ours), the relative difference of their DRMSI means, the mean head-height
    difference (m, MuJoCo − ours: the same plan, so the head sags' difference with the sign flipped) and the
    largest RMS joint-angle difference (rad). Separates what the engines do from which samples each counts as
    surface contact."""
    a, b = surface_samples(ours["timeseries"]), surface_samples(theirs["timeseries"])
    common = sorted(set(a) & set(b))
    if not common:
        return None
    da = sum(a[k][0] for k in common) / len(common)
    db = sum(b[k][0] for k in common) / len(common)
    dz = sum(b[k][1] - a[k][1] for k in common) / len(common)
    nq = len(a[common[0]][2])
    rms = max(math.sqrt(sum((a[k][2][j] - b[k][2][j]) ** 2 for k in common) / len(common)) for j in range(nq))
    return {"share": len(common) / len(a), "drmsi_rel": abs(db - da) / da, "head_dz": dz, "joint_rms": rms}


def num(x):
    return float("nan") if x is None else float(x)


def rel(a, b):
    a, b = num(a), num(b)
    return abs(b - a) / abs(a) if a != 0 else float("inf")


def checks(table):
    """Per MuJoCo contact mass, against our engine: per case and gain both walk 8/8 without a fall, the relative
    differences of the surface-contact means (head sag: also the absolute difference, m, since it crosses zero);
    per problem and gain the verdict (optimal has the higher DRMSI) and per problem and posture the sign of the
    k_z lowest → highest change, in both engines; the `paired` comparison of their time series."""
    ours = {(r["problem"], r["posture"], r["gain_z"]): r for r in table if r["engine"] == ENGINES[0]}
    out = []
    for mass in sorted({r["contact_mass"] for r in table if r["engine"] == ENGINES[1]}):
        mj = {(r["problem"], r["posture"], r["gain_z"]): r for r in table
              if r["engine"] == ENGINES[1] and r["contact_mass"] == mass}
        for k in sorted(set(ours) & set(mj)):
            a, b = ours[k], mj[k]
            walks = all(r["steps_completed"] == r["steps_planned"] and not r["fell"] for r in (a, b))
            sa, sb = num(a["head_sag_surface_mean"]), num(b["head_sag_surface_mean"])
            pr = paired(a, b)
            pair_text = "; paired (%.0f %% of samples): DRMSI rel diff %.3f, head %+.2f mm, joints RMS <= %.1f mrad" % (
                100 * pr["share"], pr["drmsi_rel"], 1e3 * pr["head_dz"], 1e3 * pr["joint_rms"]) if pr else ""
            out.append({"contact_mass": mass, "problem": k[0], "check": f"{k[1]} k_z {k[2]:g}",
                        "agree": walks and rel(a["drmsi_surface_mean"], b["drmsi_surface_mean"]) <= 0.1
                        and rel(sa, sb) <= 0.1,
                        "value": "8/8 both: %s; DRMSI rel diff %.3f; head sag %.2f vs %.2f mm (rel %.2f)%s" % (
                            walks, rel(a["drmsi_surface_mean"], b["drmsi_surface_mean"]), 1e3 * sa, 1e3 * sb,
                            rel(sa, sb), pair_text)})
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
        pr = [p for p in (paired(ours[k], mj[k]) for k in keys) if p]
        res.append({"contact_mass": mass, "pairs": len(keys), "both_8_of_8": sum(ok),
                    "drmsi_within_10pct": sum(x <= 0.1 for x in dr), "drmsi_max_rel_diff": max(dr),
                    "sag_within_10pct": sum(x <= 0.1 for x in sg), "sag_abs_diff_min_mm": 1e3 * min(sa),
                    "sag_abs_diff_max_mm": 1e3 * max(sa),
                    "paired_min_share": min(p["share"] for p in pr),
                    "paired_drmsi_within_10pct": sum(p["drmsi_rel"] <= 0.1 for p in pr),
                    "paired_drmsi_max_rel_diff": max(p["drmsi_rel"] for p in pr),
                    "paired_head_abs_diff_max_mm": 1e3 * max(abs(p["head_dz"]) for p in pr),
                    "paired_joint_rms_max_mrad": 1e3 * max(p["joint_rms"] for p in pr)})
    if res:
        write(out / "comparison_tally.csv", res, list(res[0].keys()))


def write(path, table, cols):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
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
    # CI gates on what must hold whatever the contact mass: every walk paired, both engines 8 of 8 without a
    # fall, the verdicts and the signs of the k_z change the same (the 10 % lines are reported, not gated).
    ours = sum(r["engine"] == ENGINES[0] for r in table)
    masses = {r["contact_mass"] for r in table if r["engine"] == ENGINES[1]}
    bad = [x for x in c if not x["agree"] and not x["check"].startswith(("nominal k_z", "optimal k_z"))]
    bad += [x for x in c if x["check"].startswith(("nominal k_z", "optimal k_z")) and "8/8 both: False" in x["value"]]
    missing = len(table) != ours * (1 + len(masses))
    if bad or missing or not ours:
        sys.exit(f"compare engines: {len(bad)} failed checks{', walks missing' if missing else ''}: {bad[:3]}")
    print(f"compare engines: {ours} walks per engine and mass, all 8 of 8 without a fall; verdicts and signs agree "
          f"at contact masses {', '.join(sorted(masses))}")


if __name__ == "__main__":
    main()
