//! DRM / DRMSI against hand derivations, identities and an independently built fixed-base model.

mod common;
use common::*;
use nalgebra::{DMatrix, Matrix2, Vector2, Vector3};
use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::dynamics::{crba, jacobian, kinematics, Data};
use posture_opt::manipulability::{DrmWorkspace, IndexSettings, PriorTask, RankMode, TaskComponent};
use posture_opt::posture::place_on_ground;
use posture_opt::Model;

const S: f64 = 100.0;

/// Upward serial arm on the floor: link k of length l[k], mass m[k], CoM at mid-length, rod inertia.
fn arm_json(l: &[f64], m: &[f64]) -> String {
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for k in 0..l.len() {
        bodies.push(format!(
            r#"{{"name": "link{}", "length": {}, "mass": {}, "com": [0, {}], "inertia": {}, "tip": [0, {}]}}"#,
            k + 1,
            l[k],
            m[k],
            l[k] / 2.0,
            m[k] * l[k] * l[k] / 12.0,
            l[k]
        ));
        let parent = if k == 0 { "world".into() } else { format!("link{k}") };
        let origin = if k == 0 { 0.0 } else { l[k - 1] };
        joints.push(format!(
            r#"{{"name": "q{}", "parent": "{parent}", "child": "link{}", "origin": [0, {origin}], "lower": -3, "upper": 3, "effort": 10}}"#,
            k + 1,
            k + 1
        ));
    }
    format!(
        r#"{{"name": "arm", "base": {{"type": "fixed"}}, "bodies": [{}], "joints": [{}]}}"#,
        bodies.join(","),
        joints.join(",")
    )
}

fn task(link: &str, comps: &[TaskComponent]) -> IndexSettings {
    IndexSettings {
        prior_task: PriorTask {
            link: Some(link.into()),
            point: None,
            components: comps.to_vec(),
        },
        ..IndexSettings::default()
    }
}

/// 2-link arm, prior task = tip height only (m = 1): P = n nᵀ with n ⟂ a = (J₂)_z M⁻¹, so Λ₁ = (J₁M⁻¹n) nᵀ is a
/// line segment of half-length σ = ‖J₁ M⁻¹ n‖ and DRMSI = a₁ · c₁ · s σ = 2 s σ.
#[test]
fn two_link_arm_matches_hand_derivation() {
    let (l1, l2, m1, m2) = (0.5, 0.4, 2.0, 1.2);
    let model = Model::from_json("arm2", &arm_json(&[l1, l2], &[m1, m2])).unwrap();
    let mut ws = DrmWorkspace::new(&model, &task("link2", &[TaskComponent::Z]), &[], "arm2").unwrap();
    for &(q1, q2) in &[(0.3, 0.9), (-0.7, 1.4), (1.1, -0.5)] {
        let drmsi = ws.evaluate(&model, &[q1, q2]).unwrap();
        // Hand derivation.
        let (c1, c2) = (l1 / 2.0, l2 / 2.0);
        let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos());
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos());
        let m22 = i2 + m2 * c2 * c2;
        let minv = Matrix2::new(m11, m12, m12, m22).try_inverse().unwrap();
        // Tips of upward links: p1 = l1 (sin q1, cos q1), p2 = p1 + l2 (sin q12, cos q12).
        let (s1, co1, s12) = (q1.sin(), q1.cos(), (q1 + q2).sin());
        let j1 = Matrix2::new(l1 * co1, 0.0, -l1 * s1, 0.0);
        let j2z = nalgebra::RowVector2::new(-l1 * s1 - l2 * s12, -l2 * s12);
        let a = j2z * minv;
        let n = Vector2::new(-a[1], a[0]).normalize();
        let lam = j1 * minv * n * n.transpose();
        let sigma = (j1 * minv * n).norm();
        assert!((ws.lambda(0) - lam).amax() < 1e-12 * lam.amax(), "Λ₁");
        let got = ws.links[0];
        assert!((got.sigma[0] - sigma).abs() < 1e-12 * sigma && got.sigma[1] < 1e-12 * sigma);
        assert_eq!((got.rank, got.numeric_rank), (1, 1));
        assert!(
            (drmsi - 2.0 * S * sigma).abs() < 1e-10 * drmsi,
            "DRMSI {drmsi} vs {}",
            2.0 * S * sigma
        );
    }
}

/// 3-link arm with the hand position as the prior task: the null space of A = J₃M⁻¹ (2×3) is spanned by the
/// cross product of A's rows, so every Λ_j = (J_j M⁻¹ n) nᵀ has rank 1 and DRMSI = 2 s (σ₁ + σ₂).
/// M is assembled by hand as Σ_k m_k J_{c,k}ᵀ J_{c,k} + I_k J_{ω,k}ᵀ J_{ω,k}.
#[test]
fn three_link_arm_matches_hand_derivation() {
    let l = [0.45, 0.35, 0.3];
    let m = [2.5, 1.5, 0.8];
    let model = Model::from_json("arm3", &arm_json(&l, &m)).unwrap();
    let mut ws = DrmWorkspace::new(
        &model,
        &task("link3", &[TaskComponent::X, TaskComponent::Z]),
        &[],
        "arm3",
    )
    .unwrap();
    let mut rng = Rng::new(9);
    for _ in 0..10 {
        let q = rng.vec(3, -1.5, 1.5);
        let drmsi = ws.evaluate(&model, &q).unwrap();
        let th = [q[0], q[0] + q[1], q[0] + q[1] + q[2]];
        // Jacobian (x, z rows) of the point at distance d along link k: Σ_{i≤k} ∂/∂q_i.
        let point_j = |k: usize, d: f64| {
            let mut j = DMatrix::zeros(2, 3);
            for col in 0..=k {
                for seg in col..=k {
                    let len = if seg == k { d } else { l[seg] };
                    j[(0, col)] += len * th[seg].cos();
                    j[(1, col)] -= len * th[seg].sin();
                }
            }
            j
        };
        let mut mm = DMatrix::zeros(3, 3);
        for k in 0..3 {
            let jc = point_j(k, l[k] / 2.0);
            let mut jw = DMatrix::zeros(1, 3);
            for c in 0..=k {
                jw[(0, c)] = 1.0;
            }
            mm += m[k] * jc.transpose() * &jc + (m[k] * l[k] * l[k] / 12.0) * jw.transpose() * &jw;
        }
        let minv = mm.try_inverse().unwrap();
        let a = point_j(2, l[2]) * &minv;
        let n = Vector3::new(a[(0, 0)], a[(0, 1)], a[(0, 2)])
            .cross(&Vector3::new(a[(1, 0)], a[(1, 1)], a[(1, 2)]))
            .normalize();
        let mut total = 0.0;
        for k in 0..2 {
            let bn = point_j(k, l[k]) * &minv * n;
            let lam = &bn * n.transpose();
            assert!(
                (ws.lambda(k) - &lam).amax() < 1e-11 * lam.amax().max(1e-12),
                "Λ_{}",
                k + 1
            );
            let sigma = bn.norm();
            assert!((ws.links[k].sigma[0] - sigma).abs() < 1e-11 * sigma);
            assert!(ws.links[k].sigma[1] < 1e-10 * sigma);
            assert_eq!(ws.links[k].rank, 1);
            total += 2.0 * S * sigma;
        }
        assert!((drmsi - total).abs() < 1e-10 * total, "DRMSI {drmsi} vs hand {total}");
    }
}

fn contact(side: Side, kind: ContactKind) -> Contact {
    Contact { side, kind }
}

fn contact_states() -> Vec<Vec<Contact>> {
    use ContactKind::*;
    use Side::*;
    vec![
        vec![contact(Right, Surface)],
        vec![contact(Right, Toe)],
        vec![contact(Left, Heel)],
        vec![contact(Left, ToeTip)],
        vec![contact(Right, Surface), contact(Left, Toe)],
        vec![contact(Left, Surface), contact(Right, Heel)],
    ]
}

/// The prior task is untouched by reconfiguration: A Λ_jᵀ = A P B_jᵀ = 0, for every contact state.
#[test]
fn reconfiguration_is_in_the_task_null_space() {
    let model = Model::default_humanoid();
    let mut rng = Rng::new(13);
    let states = contact_states();
    let mut worst: f64 = 0.0;
    for trial in 0..100 {
        let contacts = &states[trial % states.len()];
        let mut ws = DrmWorkspace::new(&model, &IndexSettings::default(), contacts, "t").unwrap();
        let q = random_q(&model, &mut rng);
        ws.evaluate(&model, &q).unwrap();
        let a = ws.task_a();
        assert_eq!(ws.task_rank(), 2);
        for k in 0..ws.links.len() - 1 {
            let lam = ws.lambda(k);
            let scale = a.norm() * ws.link_b(k).norm();
            let e = (&a * lam.transpose()).amax() / scale;
            worst = worst.max(e);
            assert!(e < 1e-10, "A Λᵀ = {e:e} (relative), trial {trial}, link {k}");
        }
    }
    eprintln!("worst |A Λ_jᵀ| / (|A| |B_j|) = {worst:.2e}");
}

/// M, M_c⁻¹ and every B_j scale as k, 1/k, 1/k when every mass and inertia is multiplied by k; P is unchanged.
#[test]
fn scaling_masses_scales_sigma_inversely() {
    let base = Model::default_humanoid();
    let k = 3.7;
    let mut spec = base.spec.clone();
    for b in &mut spec.bodies {
        b.mass *= k;
        b.inertia *= k;
    }
    let scaled = Model::from_spec("scaled", spec).unwrap();
    let contacts = vec![contact(Side::Right, ContactKind::Toe)];
    let mut w1 = DrmWorkspace::new(&base, &IndexSettings::default(), &contacts, "t").unwrap();
    let mut w2 = DrmWorkspace::new(&scaled, &IndexSettings::default(), &contacts, "t").unwrap();
    let mut rng = Rng::new(17);
    for _ in 0..10 {
        let q = random_q(&base, &mut rng);
        w1.evaluate(&base, &q).unwrap();
        w2.evaluate(&scaled, &q).unwrap();
        for (a, b) in w1.links.iter().zip(&w2.links).take(w1.links.len() - 1) {
            for i in 0..a.rank {
                assert!(
                    (b.sigma[i] * k - a.sigma[i]).abs() < 1e-10 * a.sigma[0],
                    "σ {} vs {}/k",
                    b.sigma[i],
                    a.sigma[i]
                );
            }
        }
    }
}

/// With the toe segment fixed (the paper's Fig. 4b), link 1 (the foot, turning about the toe joint) and link n−1
/// (the upper body, whose tip circles the fixed head tip) are line segments; the others are ellipses.
#[test]
fn toe_fixed_gives_line_segments_at_both_ends() {
    let model = Model::default_humanoid();
    let contacts = vec![contact(Side::Right, ContactKind::Toe)];
    let settings = IndexSettings {
        rank: RankMode::Numeric,
        ..IndexSettings::default()
    };
    let mut ws = DrmWorkspace::new(&model, &settings, &contacts, "t").unwrap();
    let names: Vec<&str> = ws
        .chain
        .links
        .iter()
        .map(|l| model.body_name[l.body].as_str())
        .collect();
    assert_eq!(
        names,
        [
            "r_foot",
            "r_lower_leg",
            "r_upper_leg",
            "lower_body",
            "middle_body",
            "upper_body",
            "head"
        ]
    );
    assert_eq!(ws.structural_rank, [1, 2, 2, 2, 2, 1, 0]);
    let mut rng = Rng::new(19);
    for _ in 0..20 {
        let q = random_q(&model, &mut rng);
        ws.evaluate(&model, &q).unwrap();
        let ranks: Vec<usize> = ws.links.iter().map(|l| l.numeric_rank).collect();
        assert_eq!(
            ranks,
            [1, 2, 2, 2, 2, 1, 0],
            "σ = {:?}",
            ws.links.iter().map(|l| l.sigma).collect::<Vec<_>>()
        );
        // a_1 = a_{n−1} = 1 m⁻¹ (segments, c = 2), the rest 1 m⁻² (ellipses, c = π).
        let l0 = ws.links[0];
        assert!((l0.volume - 2.0 * S * l0.sigma[0]).abs() < 1e-9 * l0.volume);
        let l1 = ws.links[1];
        assert!((l1.volume - std::f64::consts::PI * S * S * l1.sigma[0] * l1.sigma[1]).abs() < 1e-9 * l1.volume);
    }
}

/// Fig. 2(b): a straight trunk (waist to head) is singular under the head task. Numerically the links whose tips
/// lie on the straight line (hip, lower- and middle-body tips) lose a rank; in structural mode their volumes go
/// continuously to 0 as the trunk straightens.
#[test]
fn straight_trunk_is_singular_and_structural_volume_vanishes_continuously() {
    let model = Model::default_humanoid();
    let contacts = vec![contact(Side::Right, ContactKind::Surface)];
    let posture = |eps: f64| {
        let mut q = posture_opt::dynamics::neutral(&model);
        for (name, v) in [
            ("r_hip", -0.3),
            ("r_knee", 0.6),
            ("r_ankle", -0.3),
            ("l_hip", -0.5),
            ("l_knee", 0.8),
        ] {
            q[model.joint_index(name).unwrap()] = v;
        }
        for name in ["trunk_lower", "trunk_middle", "trunk_upper", "neck"] {
            q[model.joint_index(name).unwrap()] = eps;
        }
        place_on_ground(&model, &mut q, contacts.first());
        q
    };
    let numeric = IndexSettings {
        rank: RankMode::Numeric,
        ..IndexSettings::default()
    };
    let mut wn = DrmWorkspace::new(&model, &numeric, &contacts, "t").unwrap();
    let mut ws = DrmWorkspace::new(&model, &IndexSettings::default(), &contacts, "t").unwrap();
    let names: Vec<&str> = ws
        .chain
        .links
        .iter()
        .map(|l| model.body_name[l.body].as_str())
        .collect();
    assert_eq!(
        names,
        [
            "r_lower_leg",
            "r_upper_leg",
            "lower_body",
            "middle_body",
            "upper_body",
            "head"
        ]
    );
    let bent = wn.evaluate(&model, &posture(0.2)).unwrap();
    let ranks_bent: Vec<usize> = wn.links.iter().map(|l| l.numeric_rank).collect();
    assert_eq!(ranks_bent, [1, 2, 2, 2, 1, 0]);
    wn.evaluate(&model, &posture(0.0)).unwrap();
    let ranks_straight: Vec<usize> = wn.links.iter().map(|l| l.numeric_rank).collect();
    assert_eq!(
        ranks_straight,
        [1, 1, 1, 1, 1, 0],
        "σ = {:?}",
        wn.links.iter().map(|l| l.sigma).collect::<Vec<_>>()
    );
    assert!(bent > 0.0);
    // Structural: trunk volumes shrink with ε, roughly linearly (σ₂ ∝ ε), and are 0 at the singularity.
    let mut prev = [f64::INFINITY; 3];
    let v_at = |ws: &mut DrmWorkspace, eps: f64| {
        ws.evaluate(&model, &posture(eps)).unwrap();
        [ws.links[1].volume, ws.links[2].volume, ws.links[3].volume]
    };
    let v01 = v_at(&mut ws, 0.1);
    for eps in [0.1, 0.05, 0.02, 0.01, 0.001, 1e-5] {
        let v = v_at(&mut ws, eps);
        for j in 0..3 {
            assert!(
                v[j] < prev[j],
                "volume must decrease as the trunk straightens: {v:?} after {prev:?}"
            );
            // Linear in ε to within a factor of 2 over four decades.
            let ratio = v[j] / v01[j] / (eps / 0.1);
            assert!(
                (0.5..2.0).contains(&ratio),
                "link {j}: V(ε)/V(0.1) = {} at ε = {eps}",
                v[j] / v01[j]
            );
        }
        prev = v;
    }
    let v0 = v_at(&mut ws, 0.0);
    for j in 0..3 {
        assert!(v0[j] < 1e-9 * v01[j], "volume at the singularity {:?}", v0);
    }
}

/// Builds, from the humanoid at configuration `q`, a fixed-base model rooted at `root` (welded to the world),
/// all other bodies re-parented towards the root, frames world-aligned at the given posture (so its q = 0 is
/// this posture). Independent of the contact machinery: only the JSON format and world poses are shared.
fn rerooted_json(model: &Model, q: &[f64], root: usize) -> String {
    let mut d = Data::new(model);
    kinematics::forward_kinematics(model, &mut d, q);
    let real: Vec<usize> = (0..model.nv).filter(|&b| model.real_body[b]).collect();
    let neighbours = |b: usize| -> Vec<usize> {
        let mut v: Vec<usize> = model.children[b].clone();
        if model.parent[b] != usize::MAX && model.real_body[model.parent[b]] {
            v.push(model.parent[b]);
        }
        v
    };
    // BFS from the root; the joint between p and b sits at the original child's origin.
    let mut new_parent = vec![usize::MAX; model.nv];
    let mut joint_of = vec![usize::MAX; model.nv];
    let mut seen = vec![false; model.nv];
    let mut queue = std::collections::VecDeque::from([root]);
    seen[root] = true;
    let mut order = Vec::new();
    while let Some(p) = queue.pop_front() {
        for b in neighbours(p) {
            if !seen[b] {
                seen[b] = true;
                new_parent[b] = p;
                joint_of[b] = if model.parent[b] == p { b } else { p };
                order.push(b);
                queue.push_back(b);
            }
        }
    }
    let frame = |b: usize| d.origin[joint_of[b]];
    let rel = |x: [f64; 2], o: [f64; 2]| [x[0] - o[0], x[1] - o[1]];
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for &b in &order {
        let o = frame(b);
        let c = rel(d.body_point(b, model.com[b]), o);
        let t = rel(d.body_point(b, model.tip[b]), o);
        bodies.push(format!(
            r#"{{"name": "{}", "length": {}, "mass": {}, "com": [{}, {}], "inertia": {}, "tip": [{}, {}]}}"#,
            model.body_name[b], model.length[b], model.mass[b], c[0], c[1], model.inertia[b], t[0], t[1]
        ));
        let (parent, jo) = if new_parent[b] == root {
            ("world".to_string(), o)
        } else {
            (model.body_name[new_parent[b]].clone(), rel(o, frame(new_parent[b])))
        };
        joints.push(format!(
            r#"{{"name": "{}", "parent": "{parent}", "child": "{}", "origin": [{}, {}], "lower": -10, "upper": 10, "effort": 100}}"#,
            model.joint_name[joint_of[b]], model.body_name[b], jo[0], jo[1]
        ));
    }
    assert_eq!(order.len() + 1, real.len());
    format!(
        r#"{{"name": "rerooted", "base": {{"type": "fixed"}}, "bodies": [{}], "joints": [{}]}}"#,
        bodies.join(","),
        joints.join(",")
    )
}

/// The paper's fixed-base form Λ_j = J_j M⁻¹ [I − (J_n M⁻¹)⁺ J_n M⁻¹] on a model rooted at the support foot
/// equals the contact-constrained computation, for the toe-fixed and the surface-contact states.
#[test]
fn fixed_base_and_contact_constrained_forms_agree() {
    let model = Model::default_humanoid();
    let mut rng = Rng::new(23);
    for (kind, root_name) in [(ContactKind::Toe, "r_toe"), (ContactKind::Surface, "r_foot")] {
        let contacts = vec![contact(Side::Right, kind)];
        let mut ws = DrmWorkspace::new(&model, &IndexSettings::default(), &contacts, "t").unwrap();
        for _ in 0..10 {
            let mut q = random_q(&model, &mut rng);
            place_on_ground(&model, &mut q, contacts.first());
            ws.evaluate(&model, &q).unwrap();
            let root = model.body_index(root_name).unwrap();
            let fixed = Model::from_json("rerooted", &rerooted_json(&model, &q, root)).unwrap();
            let mut fd = Data::new(&fixed);
            let q0 = vec![0.0; fixed.nv];
            let m = crba::crba(&fixed, &mut fd, &q0).clone();
            let minv = m.clone().try_inverse().unwrap();
            let n = fixed.nv;
            let jac_at = |body: usize, world: [f64; 2]| {
                let o = fd.origin[body];
                let mut j = DMatrix::zeros(2, n);
                jacobian::point_jacobian(&fixed, &fd, body, [world[0] - o[0], world[1] - o[1]], false, 0, &mut j);
                j
            };
            let links = ws.links.clone();
            let head = fixed.body_index("head").unwrap();
            let jn = jac_at(head, links.last().unwrap().tip) * &minv;
            let p = DMatrix::identity(n, n) - jn.clone().pseudo_inverse(1e-14).unwrap() * &jn;
            for (k, l) in ws.chain.links.iter().enumerate().take(links.len() - 1) {
                let body = fixed.body_index(&model.body_name[l.body]).unwrap();
                let lam = jac_at(body, links[k].tip) * &minv * &p;
                let sv = lam.singular_values();
                let (s1, s2) = (sv.max(), sv.min());
                let got = links[k].sigma;
                assert!(
                    (got[0] - s1).abs() < 1e-9 * s1,
                    "{kind:?} {}: σ₁ {} vs fixed-base {s1}",
                    model.body_name[l.body],
                    got[0]
                );
                assert!(
                    (got[1] - s2).abs() < 1e-9 * s1,
                    "{kind:?} {}: σ₂ {} vs fixed-base {s2}",
                    model.body_name[l.body],
                    got[1]
                );
            }
        }
    }
}
