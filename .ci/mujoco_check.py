#!/usr/bin/env python3
"""MuJoCo checks of the exported models.

    python3 .ci/mujoco_check.py [MODEL ...]        # MODEL: `default` or a model JSON path (default: default)

For each model:

1. `posture-opt export urdf MODEL` loads in MuJoCo unchanged (`mujoco.MjModel.from_xml_path`): bodies, dofs and
   the total mass (the model's plus the two 1e-10 kg base links) are printed and checked; every named point
   (foot contact points, tips) is still a body (`fusestatic="false"` keeps the frames).
2. `posture-opt export mjcf MODEL` loads unchanged, has one motor per actuated joint and a contact sphere per
   foot point, and stands for 1 s from a bent-knee stance (knees 0.3 rad, hips and ankles −0.15 rad, feet level
   on the floor; the keyframe `stand` has straight legs) under gravity-compensated joint PD:
   τ = K_p (q₀ − q) − K_d q̇ + τ_g, τ_g the static joint torques that hold q₀ with the weight on the contact
   spheres (least-norm solution of g(q₀) = Sᵀτ + J_cᵀf, g = MuJoCo's bias force), clamped to the motors'
   ctrlrange; K_p = 3000 s, K_d = 100 s N·m(·s)/rad with s = total mass / 64.2 kg (the simulator's leg gains,
   scaled by mass); the K_d q̇ term is added to the joints' damping (integrated implicitly by MuJoCo), K_p
   capped at I/dt² (I: the joint's diagonal of MuJoCo's mass matrix, armature included) where explicit
   stiffness would turn unstable on a light link. Checks: no NaN, the CoM moves less than 2 cm.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
COM_TOL = 0.02


def cargo(*args):
    cmd = ["cargo", "run", "--release", "--quiet", "--", *args]
    res = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, text=True)
    if res.returncode != 0:
        sys.exit(f"`{' '.join(cmd)}` failed with exit status {res.returncode}")
    return res.stdout


def crouch(m, d, show, a=0.15):
    """Standing posture with bent knees: on each leg (the joints from the base to a foot) the first joint at −a,
    the second at +2a, the third at −a (so the foot stays level), the base lowered until the lowest contact
    sphere touches the floor. Straight legs would put knees on their joint limits."""
    mujoco.mj_resetDataKeyframe(m, d, 0)
    parent = {j["child"]: j for j in show["joints"]}
    for foot in {p["body"] for p in show["points"] if p["name"].endswith(("heel", "ball"))}:
        chain, b = [], foot
        while b in parent and parent[b]["actuated"]:
            chain.append(parent[b]["name"])
            b = parent[b]["parent"]
        chain.reverse()
        for name, v in zip(chain, [-a, 2 * a, -a]):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
            d.qpos[m.jnt_qposadr[jid]] = v
    mujoco.mj_forward(m, d)
    spheres = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
    low = min(d.geom_xpos[g][2] - m.geom_size[g][0] for g in spheres)
    d.qpos[1] -= low
    mujoco.mj_forward(m, d)
    return d.qpos.copy()


def static_torques(m, d, act_dof):
    """Gravity compensation standing on the floor: the joint torques τ of the least-norm solution of
    g(q₀) = Sᵀ τ + J_cᵀ f (static equilibrium with forces f (x, z) at the contact spheres' lowest points),
    g = MuJoCo's bias force at q̇ = 0. A fixed-base compensation (qfrc_bias alone) would hold the legs as if
    hanging from the pelvis instead of carrying the body."""
    g = d.qfrc_bias.copy()
    cols = []
    for a, dof in enumerate(act_dof):
        e = np.zeros(m.nv)
        e[dof] = 1.0
        cols.append(e)
    jp = np.zeros((3, m.nv))
    for gid in range(m.ngeom):
        if m.geom_type[gid] != mujoco.mjtGeom.mjGEOM_SPHERE:
            continue
        pt = d.geom_xpos[gid] - np.array([0.0, 0.0, m.geom_size[gid][0]])
        mujoco.mj_jac(m, d, jp, None, pt, m.geom_bodyid[gid])
        cols.extend([jp[0].copy(), jp[2].copy()])
    a = np.array(cols).T
    x = np.linalg.lstsq(a, g, rcond=None)[0]
    return x[: len(act_dof)]


def check(model_arg, tmp):
    import json
    show = json.loads(cargo("model", "show", model_arg, "--json"))
    name = show["name"]
    mass = show["total_mass_kg"]
    ok = True
    # --- URDF --------------------------------------------------------------------------------------------
    urdf = Path(tmp) / f"{name}.urdf"
    cargo("export", "urdf", model_arg, "-o", str(urdf))
    m = mujoco.MjModel.from_xml_path(str(urdf))
    urdf_mass = float(np.sum(m.body_mass))
    names = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(m.nbody)}
    missing = [p["name"] for p in show["points"] if p["name"] not in names]
    good = m.nv == show["nv"] and abs(urdf_mass - mass) < 1e-6 and not missing
    ok &= good
    print(f"{name}: export urdf loads in MuJoCo {mujoco.__version__}: {m.nbody} bodies, nv = {m.nv} "
          f"(ours {show['nv']}), mass {urdf_mass:.9f} kg (ours {mass:.9f}), point frames "
          f"{len(show['points']) - len(missing)}/{len(show['points'])}  {'ok' if good else 'FAIL'}")
    # --- MJCF --------------------------------------------------------------------------------------------
    mjcf = Path(tmp) / f"{name}.xml"
    cargo("export", "mjcf", model_arg, "-o", str(mjcf))
    m = mujoco.MjModel.from_xml_path(str(mjcf))
    d = mujoco.MjData(m)
    q0 = crouch(m, d, show)
    act_dof = np.array([m.jnt_dofadr[m.actuator_trnid[a, 0]] for a in range(m.nu)])
    act_q = np.array([m.jnt_qposadr[m.actuator_trnid[a, 0]] for a in range(m.nu)])
    lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
    s = mass / 64.2
    # Explicit PD at the MuJoCo time step is stable only below k_d < 2 I/dt and k_p < 4 I/dt² (I: the joint's
    # diagonal of MuJoCo's mass matrix, armature included): light links (toes, hands) get the largest gains
    # within half of those bounds.
    dt = m.opt.timestep
    qm = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, qm)
    inertia = np.diag(qm)[act_dof]
    kp = np.minimum(3000.0 * s, 1.0 * inertia / dt**2)
    kd = 100.0 * s
    # The derivative term goes into the joints' viscous damping, which MuJoCo's implicitfast integrator treats
    # implicitly (explicit velocity feedback is unstable on light links between heavy ones, e.g. a trunk
    # segment of 2 kg, at any useful gain).
    m.dof_damping[act_dof] += kd
    root = 1  # the first body under the world
    com0 = d.subtree_com[root].copy()
    z0 = d.qpos[1] if m.nq > 1 else 0.0
    n = int(round(1.0 / m.opt.timestep))
    worst = 0.0
    finite = True
    tau_g = static_torques(m, d, act_dof)
    for _ in range(n):
        tau = kp * (q0[act_q] - d.qpos[act_q]) + tau_g
        d.ctrl[:] = np.clip(tau, lo, hi)
        mujoco.mj_step(m, d)
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            finite = False
            break
        worst = max(worst, float(np.linalg.norm((d.subtree_com[root] - com0)[[0, 2]])))
    ncontact_geoms = int(np.sum(m.geom_type == mujoco.mjtGeom.mjGEOM_SPHERE))
    good = finite and worst < COM_TOL and m.nu == show["actuated"] and ncontact_geoms == 6
    ok &= good
    print(f"{name}: export mjcf loads ({m.nbody} bodies, nv = {m.nv}, {m.nu} motors, {ncontact_geoms} contact "
          f"spheres, floor); stands {n * m.opt.timestep:.1f} s under gravity-compensated PD: "
          f"{'no NaN' if finite else 'NaN'}, max CoM displacement {worst * 1000:.2f} mm (limit {COM_TOL * 1000:.0f}), "
          f"base z {z0:.4f} -> {d.qpos[1]:.4f} m, {d.ncon} contacts  {'ok' if good else 'FAIL'}")
    return ok


def main():
    models = sys.argv[1:] or ["default"]
    with tempfile.TemporaryDirectory() as tmp:
        ok = all([check(a, tmp) for a in models])
    if not ok:
        sys.exit(1)
    print("OK: the exported URDF and MJCF load in MuJoCo; the MJCF stands.")


if __name__ == "__main__":
    main()
