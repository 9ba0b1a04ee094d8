"""Issue 24: the sixth entry point of the exit-code table. Every row of tests/data/exit_code_table.json (the table
tests/exit_codes.rs runs through analyze, solve, simulate, sweep and study) raises, from `Problem.load` or
`Problem.analyze`, the exception its exit code maps to, with the CLI's own one-line message."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import posture_opt as po

ROOT = Path(__file__).resolve().parents[2]
TABLE = json.loads((ROOT / "tests/data/exit_code_table.json").read_text())["rows"]
# The exit codes' classes (README, Exit codes): 1 I/O, 2 input, 3 infeasible, 4 numerical.
EXCEPTION = {1: OSError, 2: ValueError, 3: po.InfeasibleError, 4: RuntimeError}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The table's fixture files, made as tests/exit_codes.rs makes them."""
    d = tmp_path_factory.mktemp("exit-codes")
    even = json.loads((ROOT / "problems/even.json").read_text())
    fifo = d / "fifo.json"
    os.mkfifo(fifo)
    (d / "latin1.json").write_bytes(b'{"name": "caf\xe9"}')
    (d / "dup.json").write_text('{"name": "a", "name": "b"}')
    (d / "zero.json").write_text(json.dumps({**even, "model": "/dev/zero"}))
    gains = [[20.0, 290.0, 1000.0 + k] for k in range(101)]
    (d / "gains.json").write_text(json.dumps({**even, "simulation": {"gains": gains}}))
    names = ["fifo", "latin1", "dup", "zero", "gains", "missing"]
    return {"even": ROOT / "problems/even.json", **{n: d / f"{n}.json" for n in names}}


def overrides(sets):
    """`--set PATH=VALUE` strings → the `overrides` dict (VALUE as JSON, else the string, as the CLI reads it)."""
    out = {}
    for s in sets:
        key, value = s.split("=", 1)
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def test_the_table_has_at_least_15_rows_over_three_exit_codes():
    assert len(TABLE) >= 15
    assert {r["exit"] for r in TABLE} == {1, 2, 3}


@pytest.mark.parametrize("row", TABLE, ids=lambda r: f'{r["file"]}:{",".join(r["set"]) or "-"}')
def test_python_raises_the_exception_of_the_cli_exit_code_with_its_message(row, files, cli):
    f = files[row["file"]]
    cmd = [str(cli), "analyze", str(f), *[a for s in row["set"] for a in ("--set", s)]]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == row["exit"], r.stderr
    message = r.stderr.strip().removeprefix("error: ")
    with pytest.raises(Exception) as e:
        po.Problem.load(f, overrides=overrides(row["set"])).analyze()
    assert isinstance(e.value, EXCEPTION[row["exit"]]), (type(e.value), e.value)
    assert row["names"] in str(e.value) and "\n" not in str(e.value)
    assert str(e.value) == message
