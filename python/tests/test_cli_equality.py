"""The bindings give the CLI's numbers: `analyze --json` on every bundled problem (DRMSI to 1e-12 relative,
every link's σ, ranks and volumes), `--set` overrides, `solve`'s optimum and the files of `simulate`,
`solve` (report) and `study`."""

import csv
import json
import os
from pathlib import Path

import numpy as np
import pytest

import posture_opt as po

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = sorted(p.name for p in (ROOT / "problems").glob("*.json"))


def close(a, b, rel):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.all(np.abs(a - b) <= rel * np.maximum(1.0, np.abs(b)))


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize("name", PROBLEMS)
def test_analyze_equals_cli(name, cli_json):
    ref = cli_json("analyze", f"problems/{name}", "--json")
    a = po.Problem.load(f"problems/{name}").analyze()
    assert abs(a.drmsi - ref["drmsi"]) <= 1e-12 * abs(ref["drmsi"]), (a.drmsi, ref["drmsi"])
    links = ref["links"]
    assert a.links == [l["link"] for l in links]
    assert np.array_equal(a.q, ref["q"])
    assert close(a.sigma, [l["sigma"] for l in links], 1e-12)
    assert close(a.volumes, [l["volume"] for l in links], 1e-12)
    assert close(a.weighted_volumes, [l["weighted_volume"] for l in links], 1e-12)
    assert a.ranks == [l["rank"] for l in links]
    assert a.numeric_ranks == [l["numeric_rank"] for l in links]
    assert a.structural_ranks == [l["structural_rank"] for l in links]
    assert a.in_index == [l["in_index"] for l in links]
    for e, l in zip(a.ellipses, links):
        assert close(e["centre"], l["ellipse"]["centre"], 1e-12)
        assert close(e["semi_axes"], l["ellipse"]["semi_axes_unscaled"], 1e-12)
        assert abs(e["angle"] - l["ellipse"]["angle_rad"]) <= 1e-12
    assert a.task_frame == ref["prior_task"]["frame"] and a.task_rank == ref["prior_task"]["rank"]


@pytest.mark.parametrize("posture", ["file", "optimal"])
def test_analyze_posture_choices_equal_cli(posture, cli_json):
    ref = cli_json("analyze", "problems/ladder.json", "--json", "--posture", posture)
    pb = po.Problem.load("problems/ladder.json")
    a = pb.analyze(posture)
    assert abs(a.drmsi - ref["drmsi"]) <= 1e-12 * ref["drmsi"], (a.drmsi, ref["drmsi"])
    assert np.array_equal(a.q, ref["q"])
    # "file" is the section as written, the default nominal is it projected onto the constraints.
    if posture == "file":
        assert np.array_equal(pb.file_q, ref["q"]) and not np.array_equal(pb.nominal_q, pb.file_q)


def test_joint_names_in_q_order(cli_json):
    ref = cli_json("analyze", "problems/ladder.json", "--json")
    pb = po.Problem.load("problems/ladder.json")
    assert pb.model.joint_names == [j["joint"] for j in ref["q_named"]]
    assert pb.model.nq == len(ref["q"]) == 21


def test_overrides_equal_cli_set(cli_json):
    ref = cli_json("analyze", "problems/ladder.json", "--json", "--set", "terrain.rise=0.02",
                   "--set", "posture.joints.r_knee=0.45")
    pb = po.Problem.load("problems/ladder.json", overrides={"terrain.rise": 0.02, "posture.joints.r_knee": 0.45})
    assert pb.overrides == ref["overrides"] == ["terrain.rise=0.02", "posture.joints.r_knee=0.45"]
    a = pb.analyze()
    assert abs(a.drmsi - ref["drmsi"]) <= 1e-12 * ref["drmsi"]
    # The override changed the posture, so the index differs from the file's.
    assert abs(a.drmsi - po.Problem.load("problems/ladder.json").analyze().drmsi) > 1.0


def test_from_dict_equals_load():
    d = json.loads((ROOT / "problems/standing.json").read_text())
    a = po.Problem.from_dict(d).analyze()
    b = po.Problem.load("problems/standing.json").analyze()
    assert a.drmsi == b.drmsi
    assert po.Problem.from_dict(d).file == "(dict)"


def test_posture_file_and_q_equal_cli(cli_json, tmp_path):
    pb = po.Problem.load("problems/ladder.json")
    posture = {"contacts": [{"side": "right", "kind": "surface"}], "joints": {"r_knee": 0.6, "l_hip": -0.3}}
    f = tmp_path / "p.json"
    f.write_text(json.dumps(posture))
    ref = cli_json("analyze", "problems/ladder.json", "--json", "--posture", f)
    for arg in (posture, str(f)):
        a = pb.analyze(arg)
        assert abs(a.drmsi - ref["drmsi"]) <= 1e-12 * ref["drmsi"]
    # A q array keeps the nominal (double-support) contacts: a different index at the same joints.
    a_q = pb.analyze(np.array(ref["q"]))
    assert a_q.contacts == [("right", "surface"), ("left", "surface")]
    assert abs(a_q.drmsi - ref["drmsi"]) > 1e-3 * ref["drmsi"]


@pytest.fixture(scope="module")
def ladder_report(run_cli, tmp_path_factory):
    """`posture-opt solve problems/ladder.json` and `posture_opt.report` into two folders."""
    base = tmp_path_factory.mktemp("report")
    code, out, err = run_cli("solve", "problems/ladder.json", "--quiet", "--out", base / "cli")
    assert code == 0, err
    r = po.report("problems/ladder.json", out=base / "py")
    return base, r


def test_solve_optimum_equals_cli(ladder_report):
    base, _ = ladder_report
    ref = json.loads((base / "cli/summary.json").read_text())
    s = po.Problem.load("problems/ladder.json").solve(method="sqp")
    assert s.status == ref["solver"]["status"]["status"] == "converged"
    assert abs(s.drmsi - ref["optimal"]["drmsi"]) <= 1e-9 * ref["optimal"]["drmsi"]
    assert round(s.drmsi, 2) == round(ref["optimal"]["drmsi"], 2)
    assert close(s.optimal_q, ref["optimal"]["q"], 1e-9)
    assert abs(s.nominal["drmsi"] - ref["nominal"]["drmsi"]) <= 1e-9 * ref["nominal"]["drmsi"]
    assert s.optimal["joints"]["base_z"] == s.optimal_q[1] == s.optimal["waist_height"]
    assert len(s.history["objective"]) == len(ref["solver"]["history"]) > 0


def test_report_writes_the_cli_files(ladder_report):
    base, r = ladder_report
    # Dot files (.manifest, .lock) belong to the CLI's atomic output-set machinery, not to the report.
    def listed(d):
        return sorted(p.relative_to(d) for p in d.rglob("*") if p.is_file() and not p.name.startswith("."))

    cli_files, py_files = listed(base / "cli"), listed(base / "py")
    assert py_files == cli_files and len(cli_files) > 5
    assert sorted(Path(f).relative_to(base / "py") for f in r["files"]) == py_files
    for f in cli_files:
        if f.suffix == ".csv":  # the walks are deterministic: identical bytes
            assert (base / "py" / f).read_bytes() == (base / "cli" / f).read_bytes(), f
    a = json.loads((base / "cli/summary.json").read_text())
    assert r["summary"]["optimal"]["drmsi"] == a["optimal"]["drmsi"]
    assert r["summary"]["verdict"] == a["verdict"]


def test_simulate_equals_cli(run_cli, tmp_path):
    code, _, err = run_cli("simulate", "problems/even.json", "--posture", "nominal", "--gain", "20,290,1050",
                           "--quiet", "--out", tmp_path / "cli")
    assert code == 0, err
    sim = po.Problem.load("problems/even.json").simulate("nominal", gain=(20, 290, 1050))
    ref = json.loads((tmp_path / "cli/summary.json").read_text())["runs"][0]
    s = sim.summary
    assert s["steps_completed"] == ref["steps_completed"] and s["fell"] == ref["fell"]
    assert s["drmsi"]["all"]["mean"] == ref["drmsi"]["all"]["mean"]
    assert s["head_error_rms"] == ref["head_error_rms"]
    ts_file = tmp_path / "cli" / ref["files"]["timeseries"]
    with open(ts_file) as fh:
        rows = list(csv.DictReader(fh))
    ts = sim.timeseries
    assert len(ts["t"]) == len(rows) > 100
    for col in ("t", "q_base_x", "q_r_knee", "tau_r_knee", "zmp_x", "com_z", "drmsi"):
        ref_col = np.array([float(r[col]) if r[col] else np.nan for r in rows])
        assert np.allclose(ts[col], ref_col, rtol=1e-6, atol=1e-12, equal_nan=True), col
    assert ts["phase"] == [r["phase"] for r in rows]
    assert ts["step"] == [int(r["step"]) for r in rows]
    # write() gives the CLI's bytes for the time series and events.
    files = sim.write(tmp_path / "py")
    for f in files[:2]:
        assert Path(f).read_bytes() == (tmp_path / "cli" / Path(f).name).read_bytes()


@pytest.mark.parametrize("csv_only", [True, False])
def test_study_equals_cli(run_cli, tmp_path, csv_only):
    # A small grid (two gains, nominal posture, 1 s walks) keeps this quick.
    set_ = ["study.gains=[[20,290,1000],[20,290,1050]]", "study.postures=[\"nominal\"]", "simulation.duration=1.0"]
    args = [a for s in set_ for a in ("--set", s)] + (["--csv-only"] if csv_only else [])
    code, _, err = run_cli("study", "problems/gain-study.json", *args, "--quiet", "--out", tmp_path / "cli")
    assert code == 0, err
    ov = {s.split("=", 1)[0]: json.loads(s.split("=", 1)[1]) for s in set_}
    r = po.study("problems/gain-study.json", out=tmp_path / "py", overrides=ov, csv_only=csv_only)
    assert (tmp_path / "py/study.csv").read_text() == (tmp_path / "cli/study.csv").read_text() == r["csv"]
    assert len(r["runs"]) == len(r["csv"].splitlines()) - 1 == 2
    names = lambda d: sorted(p.name for p in d.iterdir())
    assert names(tmp_path / "py") == names(tmp_path / "cli")
    if csv_only:
        # The CSV and the output-set writer's manifest (which lets a later run replace the folder).
        assert names(tmp_path / "py") == [".manifest", "study.csv"]
    else:
        assert {"study.csv", "run_000.json", "run_001.json", "report.html"} <= set(names(tmp_path / "py"))
