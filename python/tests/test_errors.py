"""Errors raise the documented exceptions with the CLI's one-line message."""

import json
from pathlib import Path

import numpy as np
import pytest

import posture_opt as po

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def cli_message(run_cli, *args):
    code, _, err = run_cli(*args)
    lines = [l for l in err.splitlines() if l.startswith("error: ")]
    assert lines, err
    return code, lines[0][len("error: "):]


def test_invalid_override_value_error_same_message(run_cli):
    code, msg = cli_message(run_cli, "analyze", "problems/ladder.json", "--set", "posture.joints.r_knee=3.5")
    assert code == 2
    with pytest.raises(ValueError) as e:
        po.Problem.load("problems/ladder.json", overrides={"posture.joints.r_knee": 3.5})
    assert str(e.value) == msg
    assert "posture.joints.r_knee" in msg and "\n" not in msg


def test_unknown_field_value_error_same_message(run_cli, tmp_path):
    d = json.loads((ROOT / "problems/standing.json").read_text())
    d["posture"]["joints"]["r_kneee"] = 0.1
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(d))
    code, msg = cli_message(run_cli, "analyze", f)
    with pytest.raises(ValueError) as e:
        po.Problem.load(f)
    assert code == 2 and str(e.value) == msg and "r_kneee" in msg
    with pytest.raises(ValueError, match=r"^\(dict\): posture.joints.r_kneee: unknown joint"):
        po.Problem.from_dict(d)


def test_infeasible_error_same_message(run_cli):
    code, msg = cli_message(run_cli, "solve", "problems/ladder.json", "--quiet", "--set", "optimize.zmp.margin=0.5",
                            "--out", "/nonexistent-never-written")
    assert code == 3
    pb = po.Problem.load("problems/ladder.json", overrides={"optimize.zmp.margin": 0.5})
    with pytest.raises(po.InfeasibleError) as e:
        pb.solve()
    assert str(e.value) == msg and "infeasible" in msg
    with pytest.raises(po.InfeasibleError):
        pb.simulate("optimal")


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="problems/nope.json"):
        po.Problem.load("problems/nope.json")
    with pytest.raises(FileNotFoundError):
        po.Model.load("nope-model.json")


def test_bad_arguments_value_error():
    m = po.Model.load("default")
    with pytest.raises(ValueError, match="q: expected 21 values in q order, got 3"):
        m.mass_matrix([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="v: element 4 is NaN, a finite number is required"):
        q = m.neutral()
        v = np.zeros(21)
        v[4] = np.nan
        m.bias(q, v)
    with pytest.raises(ValueError, match='unknown frame "nose"; expected a point'):
        m.frame_position(m.neutral(), "nose")
    pb = po.Problem.load("problems/ladder.json")
    with pytest.raises(ValueError, match='method: unknown method "newton"'):
        pb.solve(method="newton")
    with pytest.raises(ValueError, match="NaN and infinity are not allowed"):
        po.Problem.load("problems/ladder.json", overrides={"terrain.rise": float("nan")})
    with pytest.raises(ValueError, match='^posture: expected "nominal", "file", "optimal", a posture dict or a posture file path$'):
        pb.simulate(np.zeros(21))


def test_numerical_failure_runtime_error(run_cli):
    # A preview controller whose Riccati iteration does not converge (a 10 ms sample with an input weight of 1e-10).
    sets = {"gait.preview.sample_time": 0.01, "gait.preview.r_input": 1e-10}
    code, msg = cli_message(run_cli, "simulate", "problems/even.json", "--quiet", "--out", "/nonexistent-never-written",
                            *[a for k, v in sets.items() for a in ("--set", f"{k}={v}")])
    assert code == 4 and "Riccati" in msg
    with pytest.raises(RuntimeError) as e:
        po.Problem.load("problems/even.json", overrides=sets).simulate("nominal")
    assert str(e.value) == msg


def test_state_vectors_of_1e308_or_complex_dtype_raise_value_error_instead_of_nan_or_a_silent_cast():
    # Issue 24: mass_matrix at q = 1e308 returned all NaN; a complex q was cast to real with only a numpy warning.
    m = po.Model.load("default")
    with pytest.raises(ValueError, match=r"^q: element 0 is 1e308; at most 1e6 in magnitude is allowed"):
        m.mass_matrix(np.full(21, 1e308))
    with pytest.raises(ValueError, match=r"^q: expected real numbers \(got an array of dtype kind \"c\"\)"):
        m.mass_matrix(np.zeros(21, dtype=complex))
    with pytest.raises(ValueError, match="posture: element 3 is 1e300"):
        po.Problem.load("problems/ladder.json").analyze(np.r_[np.zeros(3), 1e300, np.zeros(17)])
    assert np.isfinite(m.mass_matrix(np.full(21, 1e5))).all()


def test_from_dict_of_a_20000_deep_list_or_a_dict_containing_itself_raises_value_error():
    # Issue 24: both segfaulted (unbounded recursion in the conversion to JSON).
    deep = []
    for _ in range(20000):
        deep = [deep]
    with pytest.raises(ValueError, match="nested more than 128 levels"):
        po.Problem.from_dict({"name": "deep", "posture": {"joints": deep}})
    d = {"name": "loop"}
    d["self"] = d
    with pytest.raises(ValueError, match="contains itself"):
        po.Problem.from_dict(d)
