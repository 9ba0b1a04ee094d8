"""The README's robot table from .ci/robot_table.sh's outputs: one row per robot, from its import, its starter
problem and its solve summary. `--check` fails when the README's table (between the robot-table markers) differs;
`--write` rewrites it. A robot that does not walk both postures 8/8 is a row saying so (and is named at the end).

    python .ci/robot_table.py OUT README.md --check|--write NAME...
"""
import json
import pathlib
import subprocess
import sys

BEGIN, END = "<!-- robot-table:begin -->", "<!-- robot-table:end -->"


def reason(log):
    lines = [l for l in log.read_text().splitlines() if l.startswith("error:")] if log.exists() else []
    return lines[-1][len("error: "):].split(": ", 1)[-1][:160] if lines else "failed"


def row(out, name):
    label = (out / f"{name}.label").read_text().strip()
    model = out / f"{name}.json"
    if not model.exists():
        return f"| {label} | import failed: {reason(out / f'{name}.import.log')} |||||||", False
    m = json.loads(subprocess.check_output(["target/release/posture-opt", "model", "show", str(model), "--json"]))
    head = f"| {label} | {m['actuated']} | {m['total_mass_kg']:.3f} kg "
    summary = out / f"out-{name}" / "summary.json"
    if not summary.exists():
        log = out / f"{name}.init.log" if not (out / f"{name}-flat.json").exists() else out / f"{name}.solve.log"
        return head + f"| not solved: {reason(log)} ||||||", False
    s = json.loads(summary.read_text())
    walks = s["walks"]
    ran = [w for w in walks if "summary" in w]
    if not ran:
        init = (out / f"{name}.init.log").read_text()
        why = init.split("; warning: ", 1)[1].split(", so ")[0] if "; warning: " in init else walks[0].get("error", "?")
        return head + f"| {s['nominal']['drmsi']:.0f} → {s['optimal']['drmsi']:.0f} | not walked: {why[:200]} |||||", False
    ok = len(ran) == len(walks) == 6 and all(
        w["summary"]["steps_completed"] == w["summary"]["steps_planned"] and not w["summary"]["fell"] for w in ran
    )
    steps = min((w["summary"]["steps_completed"] for w in ran), default=0)
    planned = max((w["summary"]["steps_planned"] for w in ran), default=0)
    walk = {w["posture"]: w["metrics"]["drmsi_surface_mean"] for w in ran if w["gain"][2] == 1050.0}
    rms = max((w["summary"]["head_error_rms"] for w in ran), default=float("nan"))
    zmp = min((w["summary"]["zmp_margin_min"] for w in ran), default=float("nan"))
    fmt = lambda k: f"{walk[k]:.0f}" if k in walk else "–"
    return (
        head
        + f"| {s['nominal']['drmsi']:.0f} → {s['optimal']['drmsi']:.0f} | {fmt('nominal')} → {fmt('optimal')} "
        + f"| {steps}/{planned} ({len(ran)} of {len(walks)} walks) | {'none' if ok else 'yes' if any(w['summary']['fell'] for w in ran) else '–'} "
        + f"| {rms * 1e3:.1f} mm | {zmp * 1e3:.1f} mm |"
    ), ok


def main():
    out, readme, mode, names = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), sys.argv[3], sys.argv[4:]
    rows, failures = [], []
    for n in names:
        r, ok = row(out, n)
        rows.append(r)
        if not ok:
            failures.append(n)
    table = "\n".join(
        [
            "| robot (import options) | kept joints | mass | DRMSI, static: nominal → optimal | walk DRMSI at surface contact, K_p diag[20, 290, 1050]: nominal → optimal | steps (min over the walks) | falls | head error RMS (max) | min ZMP margin |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        + rows
    )
    print(table)
    text = readme.read_text()
    a, b = text.index(BEGIN) + len(BEGIN), text.index(END)
    if mode == "--write":
        readme.write_text(text[:a] + "\n" + table + "\n" + text[b:])
    elif text[a:b].strip() != table.strip():
        print(f"robot table: the README's table is stale; run `bash .ci/robot_table.sh --write`", file=sys.stderr)
        sys.exit(1)
    print(f"robot table: {len(names) - len(failures)} of {len(names)} robots walk both postures 8/8 without a fall"
          + (f"; not: {', '.join(failures)}" if failures else ""))


if __name__ == "__main__":
    main()
