"""Model dynamics equal Pinocchio's on the exported URDF (`posture-opt export urdf`) at random states: M (CRBA),
bias (RNEA, q̈ = 0), q̈ (ABA), CoM, every named frame's position and Jacobian (LOCAL_WORLD_ALIGNED rows x, z
and rotation about y)."""

import numpy as np
import pytest

import posture_opt as po

pin = pytest.importorskip("pinocchio")

N_STATES = 25
REL = 1e-9


@pytest.fixture(scope="module")
def models(run_cli, tmp_path_factory):
    urdf = tmp_path_factory.mktemp("urdf") / "humanoid18.urdf"
    code, _, err = run_cli("export", "urdf", "default", "-o", urdf)
    assert code == 0, err
    pm = pin.buildModelFromUrdf(str(urdf))
    ours = po.Model.load("default")
    # Our q order → Pinocchio's by joint name (every joint has one dof).
    iq = np.array([pm.joints[pm.getJointId(n)].idx_q for n in ours.joint_names])
    iv = np.array([pm.joints[pm.getJointId(n)].idx_v for n in ours.joint_names])
    assert sorted(iq) == list(range(ours.nq)) and sorted(iv) == list(range(ours.nv))
    return ours, pm, iq, iv


def states(m, seed=7):
    rng = np.random.default_rng(seed)
    lo, hi = m.lower.copy(), m.upper.copy()
    neutral = m.neutral()
    for k in range(3):  # the base near the neutral stance
        lo[k], hi[k] = neutral[k] - 0.3, neutral[k] + 0.3
    for _ in range(N_STATES):
        yield rng.uniform(lo, hi), rng.uniform(-2, 2, m.nv), rng.uniform(-30, 30, m.nv)


def rel_err(ours, ref):
    return np.max(np.abs(ours - ref)) / max(np.max(np.abs(ref)), 1e-300)


def test_model_sizes(models):
    ours, pm, _, _ = models
    assert ours.nq == pm.nq == 21 and pm.njoints - 1 == 21
    # The exported URDF gives the two planar-base links 1e-10 kg each (MuJoCo refuses massless moving bodies).
    assert abs(ours.total_mass - sum(i.mass for i in pm.inertias)) < 3e-10


def test_dynamics_equal_pinocchio(models):
    ours, pm, iq, iv = models
    data = pm.createData()
    worst = {k: 0.0 for k in ("M", "bias", "aba", "com")}
    for q, v, tau in states(ours):
        qp, vp, tp = np.empty(ours.nq), np.empty(ours.nv), np.empty(ours.nv)
        qp[iq], vp[iv], tp[iv] = q, v, tau
        m_pin = pin.crba(pm, data, qp).copy()
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        worst["M"] = max(worst["M"], rel_err(ours.mass_matrix(q), m_pin[np.ix_(iv, iv)]))
        worst["bias"] = max(worst["bias"], rel_err(ours.bias(q, v), pin.rnea(pm, data, qp, vp, np.zeros(ours.nv))[iv]))
        # q̈ compared in torque space (M q̈): the light toe links' huge accelerations would hide other errors.
        a_pin = pin.aba(pm, data, qp, vp, tp)
        a_ours = np.empty(ours.nv)
        a_ours[iv] = ours.aba(q, v, tau)
        worst["aba"] = max(worst["aba"], rel_err(m_pin @ a_ours, m_pin @ a_pin))
        worst["com"] = max(worst["com"], rel_err(ours.com(q), pin.centerOfMass(pm, data, qp)[[0, 2]]))
    assert all(e < REL for e in worst.values()), worst


def test_frames_and_jacobians_equal_pinocchio(models):
    ours, pm, iq, iv = models
    data = pm.createData()
    names = ours.frame_names
    assert len(names) > 10
    for q, _, _ in list(states(ours, seed=11))[:8]:
        qp = np.empty(ours.nq)
        qp[iq] = q
        pin.computeJointJacobians(pm, data, qp)
        pin.framesForwardKinematics(pm, data, qp)
        for name in names:
            fid = pm.getFrameId(name, pin.FrameType.BODY)
            p = data.oMf[fid].translation
            assert abs(p[1]) < 1e-12
            assert rel_err(ours.frame_position(q, name), p[[0, 2]]) < REL, name
            j_pin = pin.getFrameJacobian(pm, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            assert rel_err(ours.jacobian(q, name), j_pin[[0, 2, 4]][:, iv]) < REL, name
