"""`Problem.controller` (issue 27): the walk's controller as an object for a loop the caller runs. It follows the
same gait plan as `Problem.simulate` (the walk starts at the plan's first sample), its PD rate gain is the
problem's k_d, and it refuses states of the wrong size."""

from pathlib import Path

import numpy as np
import pytest

import posture_opt as po

ROOT = Path(__file__).resolve().parents[2]
EVEN = ROOT / "problems" / "even.json"


def test_controller_follows_the_walks_plan():
    pb = po.Problem.load(EVEN)
    c = pb.controller("nominal", gain=(20, 290, 1050))
    sim = pb.simulate("nominal", gain=(20, 290, 1050))
    names = pb.model.joint_names
    plan = c.plan
    n = len(names)
    assert plan["q"].shape == (len(plan["t"]), n) and plan["duration"] > 5.0
    # The plan's reference at a sample instant is that sample.
    k = len(plan["t"]) // 3
    q_ref, v_ref = c.reference(plan["t"][k])
    assert np.allclose(q_ref, plan["q"][k], atol=1e-12) and np.allclose(v_ref, plan["v"][k], atol=1e-12)
    # Our walk starts at the plan's first sample: the controller and the walk follow one plan.
    q0 = np.array([sim.timeseries[f"q_{j}"][0] for j in names])
    assert np.abs(q0 - plan["q"][0]).max() < 1e-9
    tau = c.torques(0.0, plan["q"][0], plan["v"][0])
    assert tau.shape == (n,) and np.isfinite(tau).all()
    assert np.all(tau[:3] == 0.0), "no torque on the planar base"
    assert c.last["support"] in ("right", "left") and c.last["sample"] == 0


def test_controller_rate_gain_is_the_problems_kd():
    """In the `tracking` mode τ = τ_ff + k_p (q_ref − q) + k_d (q̇_ref − q̇), with the feed-forward and the lifting
    term depending on t and q only, so ∂τ/∂q̇ is −k_d on every leg joint: set k_d = 123 N·m·s/rad through the
    overrides and read it back from two calls. (In `visual_lifting` the stance-leg squat servo adds a rate term.)"""
    pb = po.Problem.load(EVEN, overrides={"simulation.control.leg": [5000.0, 123.0],
                                          "simulation.control.mode": "tracking"})
    c = pb.controller("nominal", gain=(20, 290, 1050))
    names = pb.model.joint_names
    t = 0.5 * c.plan["duration"]
    q, v = c.reference(t)
    base = c.torques(t, q, v)
    for j in ("r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle"):
        i = names.index(j)
        dv = np.zeros(len(names))
        dv[i] = 1e-3
        kd = -(c.torques(t, q, v + dv)[i] - base[i]) / 1e-3
        assert abs(kd - 123.0) < 1e-6, (j, kd)


def test_controller_refuses_a_state_of_the_wrong_size():
    c = po.Problem.load(EVEN).controller("nominal")
    with pytest.raises(ValueError, match="q"):
        c.torques(0.0, np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        n = len(c.plan["q"][0])
        c.torques(0.0, np.full(n, np.nan), np.zeros(n))


def test_simulate_engine_is_an_argument():
    """`engine="posture-opt"` is the default walk; an unknown engine is a ValueError naming the argument; the
    package CI builds has no `mujoco` feature, so `engine="mujoco"` raises NotImplementedError saying how to
    build it (the CLI's exit 5)."""
    pb = po.Problem.load(EVEN, overrides={"simulation.duration": 1.0})
    a, b = pb.simulate("nominal", engine="posture-opt"), pb.simulate("nominal")
    assert a.summary["drmsi"]["all"]["mean"] == b.summary["drmsi"]["all"]["mean"]
    assert len(a.timeseries["t"]) == len(b.timeseries["t"]) > 100
    with pytest.raises(ValueError, match="engine"):
        pb.simulate("nominal", engine="bullet")
    with pytest.raises(NotImplementedError, match="features mujoco"):
        pb.simulate("nominal", engine="mujoco")
