#!/usr/bin/env python3
"""Independent cross-check of posture-opt's planar dynamics against Pinocchio, on the URDF we export.

Optional developer check (CI does not install Pinocchio). Run from anywhere:

    pip install pin
    python3 .ci/pinocchio_check.py

What it does:

1. `cargo run --release --quiet --example dump_dynamics` -> JSON with 20 deterministic states of the default
   humanoid: q, q̇, τ, M (CRBA), bias = h + g (RNEA with q̈ = 0), q̈ = ABA(q, q̇, τ), named point positions [x, z]
   and the CoM [x, z], all in our q order.
2. `cargo run --release --quiet -- export urdf default -o <tmp>/humanoid18.urdf`, then
   `pinocchio.buildModelFromUrdf` with a fixed root (the planar base is the URDF's own base_x / base_z /
   base_pitch joints).
3. Maps our q order to Pinocchio's by joint name (`getJointId`, `joints[id].idx_q` / `idx_v`; every joint has
   one dof) and compares M (`crba`, upper triangle symmetrised), bias (`rnea` with zero acceleration), q̈
   (`aba`), frame positions (`framesForwardKinematics`; frame name = our point name; y must be 0) and the CoM
   (`centerOfMass`). Joint damping is in the URDF but neither side includes it in these quantities.

Errors per quantity and state: abs = max |ours - pinocchio|, rel = abs / max |pinocchio| (infinity-norm
relative error of the whole quantity, so structural zeros do not blow up). `M*qdd` compares M·q̈ (Pinocchio's M
for both), i.e. the q̈ error in torque space, where the huge accelerations of the light toe and hand links do not
hide errors in the other components. The table shows the maximum of each over all states. Exit status 1 if any relative error exceeds 1e-9 (or |y| of any frame exceeds 1e-9 m).
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

REL_TOL = 1e-9
Y_TOL = 1e-9
ROOT = Path(__file__).resolve().parent.parent


def cargo(*args):
    cmd = ["cargo", "run", "--release", "--quiet", *args]
    res = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    if res.returncode != 0:
        sys.exit(f"`{' '.join(cmd)}` failed with exit status {res.returncode} (see cargo's output above)")
    return res.stdout


def main():
    dump = json.loads(cargo("--example", "dump_dynamics"))
    names = dump["joint_names"]
    nv = len(names)

    with tempfile.TemporaryDirectory() as tmp:
        urdf = Path(tmp) / "humanoid18.urdf"
        cargo("--", "export", "urdf", "default", "-o", str(urdf))
        model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()

    # --- Structure and q-order mapping ---------------------------------------------------------------------
    problems = []
    if model.nq != nv or model.nv != nv or model.njoints - 1 != nv:
        sys.exit(f"size mismatch: ours nv={nv}, pinocchio nq={model.nq} nv={model.nv} njoints-1={model.njoints - 1}")
    pin_names = list(model.names)[1:]
    if sorted(pin_names) != sorted(names):
        sys.exit(f"joint names differ:\n  ours:      {names}\n  pinocchio: {pin_names}")
    iq = np.empty(nv, dtype=int)
    iv = np.empty(nv, dtype=int)
    for k, name in enumerate(names):
        jid = model.getJointId(name)
        j = model.joints[jid]
        if j.nq != 1 or j.nv != 1:
            sys.exit(f"joint {name} has nq={j.nq}, nv={j.nv}; expected 1-dof joints only")
        iq[k], iv[k] = j.idx_q, j.idx_v
    if sorted(iq) != list(range(nv)) or sorted(iv) != list(range(nv)):
        sys.exit(f"joint index mapping is not a permutation: idx_q={iq}, idx_v={iv}")
    if not np.allclose(model.gravity.linear, [0.0, 0.0, -dump["gravity"]], rtol=0, atol=1e-15):
        sys.exit(f"gravity differs: pinocchio {model.gravity.linear}, ours (0, 0, -{dump['gravity']})")
    if hasattr(model, "armature") and np.any(np.asarray(model.armature) != 0.0):
        sys.exit(f"unexpected non-zero armature in the URDF model: {model.armature}")
    identity = bool(np.all(iq == np.arange(nv)))
    print(f"Pinocchio {pin.__version__}; model {model.name!r}: nq = nv = {nv}, {model.nframes} frames; "
          f"q order {'identical to ours' if identity else 'permuted'}; damping in URDF: "
          f"{'yes' if np.any(np.asarray(model.damping) != 0) else 'no'}")

    def to_pin_q(x):
        out = np.empty(nv)
        out[iq] = np.asarray(x, dtype=float)
        return out

    def to_pin_v(x):
        out = np.empty(nv)
        out[iv] = np.asarray(x, dtype=float)
        return out

    point_names = [p["name"] for p in dump["states"][0]["points"]]
    frame_ids = []
    for name in point_names:
        if not model.existFrame(name, pin.FrameType.BODY):
            sys.exit(f"no BODY frame named {name!r} in the Pinocchio model")
        frame_ids.append(model.getFrameId(name, pin.FrameType.BODY))

    # --- Comparison ----------------------------------------------------------------------------------------
    quantities = ["M (crba)", "bias (rnea)", "qdd (aba)", "M*qdd (aba)", "points [x,z]", "CoM [x,z]"]
    worst = {k: (0.0, 0.0, -1, -1) for k in quantities}  # abs, rel, state of max abs, state of max rel
    max_y = (0.0, -1, "")

    def record(key, s, ours, ref):
        ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
        a = float(np.max(np.abs(ours - ref)))
        r = a / max(float(np.max(np.abs(ref))), 1e-300)
        wa, wr, sa, sr = worst[key]
        if a > wa or sa < 0:
            wa, sa = a, s
        if r > wr or sr < 0:
            wr, sr = r, s
        worst[key] = (wa, wr, sa, sr)
        if r > REL_TOL:
            k = np.unravel_index(int(np.argmax(np.abs(ours - ref))), ours.shape)
            problems.append(f"{key}, state {s}: rel {r:.3e}, abs {a:.3e} at {where(key, k)} "
                            f"(ours {float(ours[k])!r}, pinocchio {float(ref[k])!r})")

    def where(key, k):
        if key.startswith("points"):
            return f"{point_names[k[0]]}.{'xz'[k[1]]}"
        if key.startswith("CoM"):
            return "xz"[k[0]]
        return "[" + ", ".join(names[i] for i in k) + "]"

    for s, st in enumerate(dump["states"]):
        q, qd, tau = to_pin_q(st["q"]), to_pin_v(st["qd"]), to_pin_v(st["tau"])

        m_pin = np.array(pin.crba(model, data, q), copy=True)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        record("M (crba)", s, np.asarray(st["M"]), m_pin[np.ix_(iv, iv)])

        b_pin = np.array(pin.rnea(model, data, q, qd, np.zeros(nv)), copy=True)
        record("bias (rnea)", s, st["bias"], b_pin[iv])

        a_pin = np.array(pin.aba(model, data, q, qd, tau), copy=True)
        record("qdd (aba)", s, st["qdd"], a_pin[iv])
        # The light toe / hand links give q̈ of 1e5 rad/s², which dominate the max-norm above; M·q̈ = τ − h − g
        # weighs every component by its inertia instead (ours mapped into Pinocchio's order).
        record("M*qdd (aba)", s, (m_pin @ to_pin_v(st["qdd"]))[iv], (m_pin @ a_pin)[iv])

        pin.framesForwardKinematics(model, data, q)
        if [p["name"] for p in st["points"]] != point_names:
            sys.exit(f"state {s}: point list differs from state 0")
        ours_p = np.array([p["position"] for p in st["points"]], dtype=float)
        pin_p = np.array([data.oMf[f].translation for f in frame_ids])
        record("points [x,z]", s, ours_p, pin_p[:, [0, 2]])
        ky = int(np.argmax(np.abs(pin_p[:, 1])))
        if abs(pin_p[ky, 1]) > max_y[0] or max_y[1] < 0:
            max_y = (abs(float(pin_p[ky, 1])), s, point_names[ky])

        c_pin = np.array(pin.centerOfMass(model, data, q), copy=True)
        record("CoM [x,z]", s, st["com"], c_pin[[0, 2]])

    # --- Report --------------------------------------------------------------------------------------------
    n_states = len(dump["states"])
    print(f"{n_states} states, tolerance rel <= {REL_TOL:g}\n")
    print(f"{'quantity':<14} {'max abs err':>12} {'(state)':>7} {'max rel err':>12} {'(state)':>7}")
    for k in quantities:
        wa, wr, sa, sr = worst[k]
        print(f"{k:<14} {wa:12.3e} {sa:7d} {wr:12.3e} {sr:7d}")
    print(f"{'frames |y|':<14} {max_y[0]:12.3e} {max_y[1]:7d} {'':>12} {'':>7}  ({max_y[2]})")
    if max_y[0] > Y_TOL:
        problems.append(f"frame {max_y[2]!r} in state {max_y[1]} has y = {max_y[0]:.3e} m (should be 0)")

    if problems:
        print("\nFAIL:")
        for p in problems:
            print("  " + p)
        sys.exit(1)
    print("\nOK: all quantities agree with Pinocchio.")


if __name__ == "__main__":
    main()
