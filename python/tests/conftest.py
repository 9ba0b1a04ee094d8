"""Shared fixtures: the repository root, the `posture-opt` command line (the reference the bindings must match)
and a runner for it.

The CLI is `$POSTURE_OPT_CLI` when set, else `cargo build --release --bin posture-opt` at the repository root
(a no-op when it is up to date)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("POSTURE_OPT_CLI")
    if exe:
        return Path(exe)
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bin", "posture-opt"], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "posture-opt"


@pytest.fixture(scope="session")
def run_cli(cli):
    """Runs the CLI in the repository root; returns (exit code, stdout, stderr)."""

    def run(*args):
        r = subprocess.run([str(cli), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        return r.returncode, r.stdout, r.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(run_cli):
    def run(*args):
        code, out, err = run_cli(*args)
        assert code == 0, err
        return json.loads(out)

    return run
