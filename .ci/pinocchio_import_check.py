#!/usr/bin/env python3
"""Cross-check of an imported robot against Pinocchio's locked-joint reduction of the ORIGINAL URDF.

    python3 .ci/pinocchio_import_check.py [--rel-tol TOL] ROBOT.urdf MODEL.json [MODEL.json ...]

TOL (default 1e-9) is for imports that keep joints whose axis is tilted from ±y (`import.max_tilt`): the reduction
of the original URDF is then exact only up to terms of the tilt's order (Unitree G1's 2e-4 rad elbows,
example-robot-data's iCub's 7e-6 rad legs). Such an import is also checked at 1e-9 against Pinocchio's reduction of
the URDF with the same axes projected to ±y (step 2b), which separates the tilt from the reduction; the exported
URDF, which is the model itself, is checked at 1e-9 too.

MODEL.json is the output of `posture-opt import urdf ROBOT.urdf -o MODEL.json`; its `import` section names the
kept joints with their signs and the locked joints with their values.

1. `cargo run --release --quiet --example dump_dynamics MODEL.json` -> our M (CRBA), bias h + g (RNEA, q̈ = 0),
   q̈ (ABA) and CoM at 20 deterministic random states, in our q order [base_x, base_z, base_pitch, kept joints].
2. Pinocchio: `buildModelFromUrdf(ROBOT.urdf, root)` with the planar base as the root joint, a composite
   PX · PZ · RY at the URDF's root link (the same three motions as our base_x, base_z, base_pitch), then
   `buildReducedModel` locking every joint of the `import.locked` list at its value (mimic joints are ordinary
   joints for Pinocchio here: they are locked at multiplier·master + offset as we do).
2b. With a tilt: the same on a copy of the URDF whose kept axes are turned to exactly ±y of the world at the
   reference posture, and whose point-mass bodies (I_yy = 0) carry our POINT_MASS_INERTIA (1e-9 kg·m²).
3. Our joint k = sign_k × Pinocchio's joint of the same name, so M_ours = D M_pin D, h_ours = D h_pin with
   D = diag(1, 1, 1, signs); the CoM's x and z compare directly. The errors are infinity-norm relative errors
   of the whole quantity (max |ours − pin| / max |pin|); the check fails above 1e-9.
4. The exported URDF (`posture-opt export urdf MODEL.json`) in the robot's own joint convention: Pinocchio's model
   of it (fixed root; the planar base is its base_x, base_z, base_pitch joints) compared in the same way, with
   the same signs. A joint the import gave sign −1 is exported with axis 0 -1 0 and the original limits, so that
   a URDF angle means the same motion as on the robot; its limits must equal the original URDF's.
"""

import json
import re
import xml.etree.ElementTree as ET
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

REL_TOL = 1e-9
# I_yy our import gives a point-mass body, kg·m² (src/model/import/bodies.rs, POINT_MASS_INERTIA).
POINT_MASS_INERTIA = 1e-9
ROOT = Path(__file__).resolve().parent.parent


def cargo(*args):
    cmd = ["cargo", "run", "--release", "--quiet", *args]
    res = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    if res.returncode != 0:
        sys.exit(f"`{' '.join(cmd)}` failed with exit status {res.returncode}")
    return res.stdout


def planar_root():
    root = pin.JointModelComposite()
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPZ())
    root.addJoint(pin.JointModelRY())
    return root


AXES = {f"{s}{a}": sg * np.eye(3)[i] for i, a in enumerate("xyz") for s, sg in (("+", 1.0), ("-", -1.0))}


def oriented_urdf(urdf, imp, tmp):
    """The URDF as our world sees it: for a robot whose forward or up axis is not +x / +z of its root frame
    (`import.forward`, `import.up`), a new massless root link above the URDF's root with a fixed joint turning it
    by R (world <- root: rows forward, up x forward, up), so that Pinocchio's planar root moves the world-aligned
    frame as our base does. Otherwise the file itself."""
    f, u = AXES[imp.get("forward", "+x")], AXES[imp.get("up", "+z")]
    R = np.array([f, np.cross(u, f), u])
    if np.allclose(R, np.eye(3)):
        return urdf
    text = Path(urdf).read_text()
    root = imp["base_link"]
    r, p, y = (float(v) for v in pin.rpy.matrixToRpy(R))
    extra = (f'<link name="posture_opt_world_aligned"/><joint name="posture_opt_orientation" type="fixed">'
             f'<parent link="posture_opt_world_aligned"/><child link="{root}"/>'
             f'<origin xyz="0 0 0" rpy="{r!r} {p!r} {y!r}"/></joint>')
    m = re.search(r"<robot\b[^>]*>", text)
    out = Path(tmp) / "oriented.urdf"
    out.write_text(text[:m.end()] + extra + text[m.end():])
    print(f"  (root frame turned: forward {imp.get('forward')}, up {imp.get('up')}, rpy {r:.6f} {p:.6f} {y:.6f})")
    return out


def projected_urdf(urdf, imp, kept, point_mass_bodies, tmp):
    """The (oriented) URDF with every kept joint's axis turned to exactly ±y of the world at the reference posture
    (kept joints at 0, locked ones at their values): what the import's tilt tolerance does to an axis the URDF
    writes tilted, and POINT_MASS_INERTIA on the bodies in `point_mass_bodies` (lists of their URDF links).
    Pinocchio's reduction of this file is then the model we compute, to rounding; the original's differs from it
    by the tilt."""
    base = oriented_urdf(urdf, imp, tmp)
    full = pin.buildModelFromUrdf(str(base), planar_root())
    data = full.createData()
    pin.forwardKinematics(full, data, reference_q(full, imp))
    tree = ET.parse(base)
    for j in tree.getroot().iter("joint"):
        if j.get("name") not in kept or j.find("axis") is None:
            continue
        axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
        R = data.oMi[full.getJointId(j.get("name"))].rotation
        world = R @ (axis / np.linalg.norm(axis))
        j.find("axis").set("xyz", " ".join(repr(float(v)) for v in R.T @ [0.0, np.sign(world[1]), 0.0]))
    # A point-mass body (merged I_yy = 0 in the URDF) gets POINT_MASS_INERTIA in our model: the same here, on its
    # heaviest link, isotropic so that the world I_yy gains exactly that whatever the link's orientation.
    for body in point_mass_bodies:
        links = {l.get("name"): l for l in tree.getroot().iter("link") if l.get("name") in body}
        heavy = max(links.values(), key=lambda l: float(l.find("inertial/mass").get("value"))
                    if l.find("inertial/mass") is not None else -1.0)
        inertia = heavy.find("inertial/inertia")
        for k in ("ixx", "iyy", "izz"):
            inertia.set(k, repr(float(inertia.get(k)) + POINT_MASS_INERTIA))
    out = Path(tmp) / "projected.urdf"
    tree.write(out)
    return out


def reference_q(full, imp):
    """Pinocchio's neutral q with every locked joint at its value (a continuous one as (cos, sin))."""
    q_ref = pin.neutral(full)
    for lj in imp["locked"]:
        jid = full.getJointId(lj["name"])
        if jid >= full.njoints:
            sys.exit(f"locked joint {lj['name']!r} is not in Pinocchio's model")
        j = full.joints[jid]
        if j.nq == 1:
            q_ref[j.idx_q] = lj["value"]
        elif j.nq == 2:  # continuous: (cos, sin)
            q_ref[j.idx_q] = np.cos(lj["value"])
            q_ref[j.idx_q + 1] = np.sin(lj["value"])
        else:
            sys.exit(f"locked joint {lj['name']!r} has nq = {j.nq}")
    return q_ref


def reduced_model(urdf, imp, kept=None, point_mass_bodies=()):
    """Pinocchio's locked-joint reduction of `urdf`; with `kept` (joint names), of its projected copy."""
    with tempfile.TemporaryDirectory() as tmp:
        if kept is None:
            source = oriented_urdf(urdf, imp, tmp)
        else:
            source = projected_urdf(urdf, imp, kept, point_mass_bodies, tmp)
        full = pin.buildModelFromUrdf(str(source), planar_root())
    q_ref = reference_q(full, imp)
    lock_ids = [full.getJointId(lj["name"]) for lj in imp["locked"]]
    return pin.buildReducedModel(full, lock_ids, q_ref)


def compare(model, dump, sign_of, planar_root=False):
    """Max relative and absolute errors of M, bias, M*qdd and CoM: ours vs Pinocchio's `model`, our joint k =
    sign_of[name] × Pinocchio's joint of the same name; with `planar_root` our base_x, base_z, base_pitch are the
    three dofs of Pinocchio's root joint, else its joints of those names (the exported URDF's)."""
    data = model.createData()
    names = dump["joint_names"]
    nv = len(names)
    if model.nv != nv:
        sys.exit(f"size mismatch: ours nv = {nv}, Pinocchio's model nv = {model.nv} ({list(model.names)})")
    iq, iv, sg, kind = [], [], [], []
    for k, n in enumerate(names):
        if planar_root and k < 3:
            root = model.joints[1]
            iq.append(root.idx_q + k)
            iv.append(root.idx_v + k)
            sg.append(1.0)
            kind.append(1)
            continue
        jid = model.getJointId(n)
        if jid >= model.njoints:
            sys.exit(f"our joint {n!r} is not in Pinocchio's model")
        j = model.joints[jid]
        iq.append(j.idx_q)
        iv.append(j.idx_v)
        sg.append(sign_of.get(n, 1.0))
        kind.append(j.nq)
    iv = np.array(iv)
    sg = np.array(sg)

    def to_pin_q(q):
        out = pin.neutral(model)
        for k in range(nv):
            if kind[k] == 2:
                out[iq[k]] = np.cos(sg[k] * q[k])
                out[iq[k] + 1] = np.sin(sg[k] * q[k])
            else:
                out[iq[k]] = sg[k] * q[k]
        return out

    def to_pin_v(v):
        out = np.zeros(model.nv)
        out[iv] = sg * np.asarray(v, dtype=float)
        return out

    worst = {"M": 0.0, "bias": 0.0, "CoM": 0.0, "M*qdd": 0.0}
    scale = {"M": 0.0, "bias": 0.0, "CoM": 0.0, "M*qdd": 0.0}
    D = np.diag(sg)
    for st in dump["states"]:
        q, qd, tau = to_pin_q(st["q"]), to_pin_v(st["qd"]), to_pin_v(st["tau"])
        m_pin = np.array(pin.crba(model, data, q), copy=True)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        m_ref = D @ m_pin[np.ix_(iv, iv)] @ D
        b_ref = sg * np.array(pin.rnea(model, data, q, qd, np.zeros(model.nv)))[iv]
        a_pin = np.array(pin.aba(model, data, q, qd, tau))
        c_ref = np.array(pin.centerOfMass(model, data, q))[[0, 2]]
        ours_mqdd = m_ref @ np.asarray(st["qdd"])
        ref_mqdd = m_ref @ (sg * a_pin[iv])
        for key, ours, ref in [("M", st["M"], m_ref), ("bias", st["bias"], b_ref), ("CoM", st["com"], c_ref),
                               ("M*qdd", ours_mqdd, ref_mqdd)]:
            ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
            a = float(np.max(np.abs(ours - ref)))
            r = a / max(float(np.max(np.abs(ref))), 1e-300)
            worst[key] = max(worst[key], r)
            scale[key] = max(scale[key], a)
    return worst, scale


def report(worst, scale, tol=REL_TOL):
    ok = True
    for key in ["M", "bias", "M*qdd", "CoM"]:
        flag = "ok" if worst[key] <= tol else "FAIL"
        ok &= worst[key] <= tol
        print(f"  {key:<6} max rel err {worst[key]:.3e}  max abs err {scale[key]:.3e}  {flag}")
    return ok


def check_exported(urdf, model_json, dump, sign):
    """Step 4: the exported URDF, in the original's joint convention, against our model."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "exported.urdf"
        cargo("--", "export", "urdf", str(Path(model_json).resolve()), "-o", str(out))
        exported = pin.buildModelFromUrdf(str(out))
    original = pin.buildModelFromUrdf(str(urdf))
    ok = True
    for n in dump["joint_names"][3:]:
        e, o = exported.getJointId(n), original.getJointId(n)
        lo_e, hi_e = exported.lowerPositionLimit[exported.joints[e].idx_q], exported.upperPositionLimit[exported.joints[e].idx_q]
        j = original.joints[o]
        if j.nq != 1:  # continuous: exported with ±2π
            continue
        lo_o, hi_o = original.lowerPositionLimit[j.idx_q], original.upperPositionLimit[j.idx_q]
        if abs(lo_e - lo_o) > 1e-12 or abs(hi_e - hi_o) > 1e-12:
            print(f"  FAIL: joint {n}: exported limits [{lo_e}, {hi_e}], original [{lo_o}, {hi_o}]")
            ok = False
    worst, scale = compare(exported, dump, sign)
    print(f"  exported URDF (axes and limits in the robot's convention, {len(sign)} joints, "
          f"{sum(1 for s in sign.values() if s < 0)} with axis -y):")
    return report(worst, scale) and ok


def check(urdf, model_json, tol=REL_TOL):
    spec = json.loads(Path(model_json).read_text())
    imp = spec.get("import")
    if imp is None:
        sys.exit(f"{model_json}: no `import` section (not made by `posture-opt import urdf`)")
    dump = json.loads(cargo("--example", "dump_dynamics", str(Path(model_json).resolve())))
    names = dump["joint_names"]
    nv = len(names)
    model = reduced_model(urdf, imp)
    if not np.allclose(model.gravity.linear, [0.0, 0.0, -dump["gravity"]], rtol=0, atol=1e-12):
        sys.exit(f"gravity differs: pinocchio {model.gravity.linear}, ours (0, 0, -{dump['gravity']})")
    sign = {j["name"]: j["sign"] for j in imp["joints"]}
    worst, scale = compare(model, dump, sign, planar_root=True)
    print(f"{spec['name']} ({urdf}): Pinocchio {pin.__version__}, reduced model nv = {model.nv} "
          f"({len(imp['locked'])} joints locked), {len(dump['states'])} random states")
    if tol != REL_TOL:
        print(f"  (tolerance {tol:g}: kept axes tilted by up to {imp['max_tilt']:.2e} rad were projected)")
    ok = report(worst, scale, tol)
    if imp.get("max_tilt", 0.0) > 0.0:
        # The reduction itself, apart from the tilt: Pinocchio on the URDF with the same axes projected.
        points = [b["links"] for b in imp["bodies"]
                  if any(m["name"] == b["body"] and m["inertia"] == POINT_MASS_INERTIA for m in spec["bodies"])]
        worst, scale = compare(reduced_model(urdf, imp, set(sign), points), dump, sign, planar_root=True)
        print(f"  the URDF with its {len(sign)} kept axes projected to ±y as the import does (tilt removed):")
        ok = report(worst, scale) and ok
    return check_exported(urdf, model_json, dump, sign) and ok


def main():
    args = sys.argv[1:]
    tol = REL_TOL
    if args[:1] == ["--rel-tol"]:
        tol, args = float(args[1]), args[2:]
    if len(args) < 2:
        sys.exit(__doc__)
    urdf = Path(args[0]).resolve()
    ok = all([check(urdf, m, tol) for m in args[1:]])
    if not ok:
        sys.exit(1)
    print("OK: the imported model equals Pinocchio's locked-joint reduction.")


if __name__ == "__main__":
    main()
