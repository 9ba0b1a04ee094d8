//! [`Model::from_spec`]: validation of a [`ModelSpec`] (the checks are in [`super::validate`]) and construction
//! of the indexed tree, one step per function in the order the checks run (the first failing check is the error
//! reported).

use super::plausible;
use super::validate::{
    check_all_in_tree, check_scalars, finite2, floating_root, index_bodies, link_joints, topological_order, Index,
    Links, BASE_JOINT_NAMES,
};
use super::{BaseKind, BodySpec, Foot, JointKind, JointType, Model, ModelSpec, Point, NONE};
use crate::error::Result;
use std::collections::HashSet;

impl Model {
    /// Validates a spec (structure, values and the size bounds of [`plausible::check_spec`]) and builds the
    /// indexed tree; `file` names the source in error messages (kept as [`Model::source`]). The geometric check
    /// at the neutral posture is `dynamics::configuration::check_standing`, which the loaders call next.
    pub fn from_spec(file: &str, spec: ModelSpec) -> Result<Model> {
        plausible::check_spec(file, &spec)?;
        check_scalars(file, &spec)?;
        let mut ix = Index {
            file,
            spec: &spec,
            body: index_bodies(file, &spec)?,
            joint_names: HashSet::new(),
            dof_of_body: vec![NONE; spec.bodies.len()],
        };
        let root = floating_root(&ix)?;
        let links = link_joints(&mut ix, root)?;
        check_all_in_tree(&ix, &links, root)?;
        let order = topological_order(&ix, &links, root)?;
        let mut m = Model::with_capacity(file, &spec);
        if let Some(r) = root {
            push_floating_base(&mut m, &spec.bodies[r]);
            ix.dof_of_body[r] = 2;
        }
        for &k in &order {
            push_joint(&mut m, &mut ix, &links, k);
        }
        derive_tree(&mut m);
        add_points(&mut m, &ix)?;
        resolve_feet(&mut m, &ix)?;
        resolve_head(&mut m, &ix)?;
        Ok(m)
    }

    /// An empty model (no dofs yet) carrying the spec's name, gravity and base kind.
    fn with_capacity(file: &str, spec: &ModelSpec) -> Model {
        let floating = spec.base.kind == BaseKind::Floating;
        let nv = if floating { 3 } else { 0 } + spec.joints.len();
        Model {
            name: spec.name.clone(),
            source: file.to_string(),
            nv,
            gravity: spec.gravity,
            floating_base: floating,
            parent: Vec::with_capacity(nv),
            joint_kind: Vec::with_capacity(nv),
            joint_origin: Vec::with_capacity(nv),
            joint_name: Vec::with_capacity(nv),
            paper_number: Vec::with_capacity(nv),
            damping: Vec::with_capacity(nv),
            lower: Vec::with_capacity(nv),
            upper: Vec::with_capacity(nv),
            effort: Vec::with_capacity(nv),
            actuated: Vec::with_capacity(nv),
            body_name: Vec::with_capacity(nv),
            length: Vec::with_capacity(nv),
            mass: Vec::with_capacity(nv),
            com: Vec::with_capacity(nv),
            inertia: Vec::with_capacity(nv),
            tip: Vec::with_capacity(nv),
            real_body: Vec::with_capacity(nv),
            points: Vec::new(),
            feet: None,
            head: None,
            children: Vec::new(),
            ancestors: Vec::new(),
            ancestor_start: Vec::new(),
            spec: spec.clone(),
        }
    }
}

/// Appends one tree body's mass properties; `real` is false for the massless base links.
fn push_body(m: &mut Model, b: &BodySpec, real: bool) {
    m.body_name.push(b.name.clone());
    m.length.push(b.length);
    m.mass.push(b.mass);
    m.com.push(b.com);
    m.inertia.push(b.inertia);
    m.tip.push(b.tip);
    m.real_body.push(real);
}

/// The three planar base dofs (`base_x`, `base_z`, `base_pitch`; unactuated, unlimited), the first two on
/// massless links, the third moving the root body.
fn push_floating_base(m: &mut Model, root: &BodySpec) {
    for (i, name) in BASE_JOINT_NAMES.iter().enumerate() {
        m.parent.push(if i == 0 { NONE } else { i - 1 });
        m.joint_kind.push(match i {
            0 => JointKind::Prismatic([1.0, 0.0]),
            1 => JointKind::Prismatic([0.0, 1.0]),
            _ => JointKind::Revolute,
        });
        m.joint_origin.push([0.0, 0.0]);
        m.joint_name.push(name.to_string());
        m.paper_number.push(None);
        m.damping.push(0.0);
        m.lower.push(f64::NEG_INFINITY);
        m.upper.push(f64::INFINITY);
        m.effort.push(f64::INFINITY);
        m.actuated.push(false);
        if i < 2 {
            let link = BodySpec {
                name: format!("{name}_link"),
                length: 1.0,
                mass: 0.0,
                com: [0.0, 0.0],
                inertia: 0.0,
                tip: [0.0, 0.0],
                note: String::new(),
            };
            push_body(m, &link, false);
        } else {
            push_body(m, root, true);
        }
    }
}

/// Appends file joint `k` as the next dof, with its child body.
fn push_joint(m: &mut Model, ix: &mut Index, links: &Links, k: usize) {
    let j = &ix.spec.joints[k];
    let child = ix.body[j.child.as_str()];
    let p = links.parent_body[k];
    m.parent.push(if p == NONE { NONE } else { ix.dof_of_body[p] });
    m.joint_kind.push(match j.kind {
        JointType::Revolute => JointKind::Revolute,
        JointType::Prismatic => JointKind::Prismatic(j.axis.unwrap_or([1.0, 0.0])),
    });
    m.joint_origin.push(j.origin);
    m.joint_name.push(j.name.clone());
    m.paper_number.push(j.paper_number);
    m.damping.push(j.damping);
    m.lower.push(j.lower);
    m.upper.push(j.upper);
    m.effort.push(j.effort);
    m.actuated.push(true);
    ix.dof_of_body[child] = m.parent.len() - 1;
    push_body(m, &ix.spec.bodies[child], true);
}

/// Children lists and the flattened strict-ancestor lists, from `parent`.
fn derive_tree(m: &mut Model) {
    let nv = m.nv;
    m.children = vec![Vec::new(); nv];
    m.ancestor_start = Vec::with_capacity(nv + 1);
    for i in 0..nv {
        if m.parent[i] != NONE {
            let p = m.parent[i];
            m.children[p].push(i);
        }
        m.ancestor_start.push(m.ancestors.len());
        let mut j = m.parent[i];
        while j != NONE {
            m.ancestors.push(j);
            j = m.parent[j];
        }
    }
    m.ancestor_start.push(m.ancestors.len());
}

/// The named points: every real body's tip `<body>_tip`, then the file's points (unique names, on known bodies).
fn add_points(m: &mut Model, ix: &Index) -> Result<()> {
    let mut point_names: HashSet<String> = HashSet::new();
    for i in 0..m.nv {
        if m.real_body[i] {
            let name = format!("{}_tip", m.body_name[i]);
            point_names.insert(name.clone());
            m.points.push(Point {
                name,
                body: i,
                local: m.tip[i],
            });
        }
    }
    for (k, p) in ix.spec.points.iter().enumerate() {
        let f = |name: &str| format!("points[{k}].{name}");
        if p.name.is_empty() || ix.joint_names.contains(p.name.as_str()) || ix.body.contains_key(p.name.as_str()) {
            return Err(ix.bad(
                f("name"),
                format!("{:?} is empty or already names a body or joint", p.name),
            ));
        }
        if !point_names.insert(p.name.clone()) {
            return Err(ix.bad(
                f("name"),
                format!("duplicate point name {:?} (body tips are named `<body>_tip`)", p.name),
            ));
        }
        let body = ix.dof_of(f("body"), &p.body)?;
        finite2(ix.file, &f("position"), p.position)?;
        m.points.push(Point {
            name: p.name.clone(),
            body,
            local: p.position,
        });
    }
    Ok(())
}

/// Index of the named point `name`, or an error on `field` listing the points.
fn point_of(m: &Model, ix: &Index, field: String, name: &str) -> Result<usize> {
    m.points.iter().position(|p| p.name == name).ok_or_else(|| {
        let all: Vec<&str> = m.points.iter().map(|p| p.name.as_str()).collect();
        ix.bad(
            field,
            format!("unknown point {name:?}; expected one of {}", all.join(", ")),
        )
    })
}

/// The `feet` section in index form: each foot's body, toe segment (a child of the foot) and contact points on
/// the right bodies.
fn resolve_feet(m: &mut Model, ix: &Index) -> Result<()> {
    let Some(feet) = &ix.spec.feet else { return Ok(()) };
    let mut out = [Foot {
        foot: 0,
        toe: 0,
        heel: 0,
        ball: 0,
        toe_tip: 0,
    }; 2];
    for (s, (side, fs)) in [("right", &feet.right), ("left", &feet.left)].into_iter().enumerate() {
        let f = |name: &str| format!("feet.{side}.{name}");
        let foot = ix.dof_of(f("foot"), &fs.foot)?;
        let toe = match &fs.toe {
            Some(t) => {
                let toe = ix.dof_of(f("toe"), t)?;
                if m.parent[toe] != foot {
                    return Err(ix.bad(
                        f("toe"),
                        format!("the toe segment {t:?} must be a child of the foot {:?}", fs.foot),
                    ));
                }
                toe
            }
            None => foot,
        };
        let heel = point_of(m, ix, f("heel"), &fs.heel)?;
        let ball = point_of(m, ix, f("ball"), &fs.ball)?;
        let toe_tip = point_of(m, ix, f("toe_tip"), &fs.toe_tip)?;
        for (name, p, body) in [("heel", heel, foot), ("ball", ball, foot), ("toe_tip", toe_tip, toe)] {
            if m.points[p].body != body {
                return Err(ix.bad(
                    f(name),
                    format!("point {:?} must be on body {:?}", m.points[p].name, m.body_name[body]),
                ));
            }
        }
        out[s] = Foot {
            foot,
            toe,
            heel,
            ball,
            toe_tip,
        };
    }
    m.feet = Some(out);
    Ok(())
}

/// The `head` section in index form: the head body and its task point, which must be on it.
fn resolve_head(m: &mut Model, ix: &Index) -> Result<()> {
    let Some(h) = &ix.spec.head else { return Ok(()) };
    let body = ix.dof_of("head.body".into(), &h.body)?;
    let p = point_of(m, ix, "head.point".into(), &h.point)?;
    if m.points[p].body != body {
        return Err(ix.bad(
            "head.point",
            format!("point {:?} must be on body {:?}", h.point, h.body),
        ));
    }
    m.head = Some((body, p));
    Ok(())
}
