//! Our bodies from the URDF links: one per kept joint plus the base, each the links rigidly attached to it, with
//! merged mass properties (mass, CoM, I_yy about the merged CoM in world orientation; see the module docs of
//! [`super`]).

use super::tree::{origin_iso, Role, Tree};
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Point3, Vector3};

/// A merged I_yy in [−this, 0] kg·m² is a point mass's zero up to the URDF's round-off (example-robot-data's
/// iCub gives inertia entries of ±1e-20 and a 1.264 kg link I_yy = −4.0e-25).
pub const POINT_MASS_ROUNDOFF: f64 = 1e-12;
/// I_yy given to a point-mass body (I_yy = 0 within [`POINT_MASS_ROUNDOFF`]), kg·m²: a model needs I > 0; this
/// is below what any dynamics comparison resolves (M's entries are ≥ 1e-2 for a humanoid).
pub const POINT_MASS_INERTIA: f64 = 1e-9;

/// One of our bodies during the import.
pub(crate) struct Body {
    /// The kept joint's child link name (the base link's for the base).
    pub name: String,
    /// Kept joint that moves it (`None` for the base).
    pub joint: Option<usize>,
    /// Parent body (`None` for the base).
    pub parent: Option<usize>,
    /// Body frame origin in the world at the reference posture (3-D; only x, z are used), m.
    pub origin: Vector3<f64>,
    /// URDF links merged into it.
    pub links: Vec<usize>,
    /// Merged mass, kg.
    pub mass: f64,
    /// Merged CoM in the world at the reference posture, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the pitch axis through `com`, kg·m².
    pub inertia_yy: f64,
    /// The URDF's merged I_yy where it was a point mass's zero (replaced by [`POINT_MASS_INERTIA`]).
    pub point_mass: Option<f64>,
}

/// The bodies (base first, then one per kept joint in depth-first order); fills `tree.body_of_link`. Every
/// body needs a positive mass and I_yy.
pub(crate) fn build_bodies(file: &str, tree: &mut Tree) -> Result<Vec<Body>> {
    let mut bodies = assign_links(tree);
    for b in &mut bodies {
        mass_properties(file, tree, b)?;
    }
    check_masses(file, tree, &mut bodies)?;
    Ok(bodies)
}

/// One body per kept joint (plus the base), each link in the body of its nearest kept ancestor joint.
fn assign_links(tree: &mut Tree) -> Vec<Body> {
    let robot = tree.robot;
    let mut bodies: Vec<Body> = vec![Body {
        name: robot.links[tree.base].name.clone(),
        joint: None,
        parent: None,
        origin: Vector3::zeros(),
        links: Vec::new(),
        mass: 0.0,
        com: Vector3::zeros(),
        inertia_yy: 0.0,
        point_mass: None,
    }];
    tree.body_of_link[tree.base] = Some(0);
    for &k in &tree.order {
        let j = &robot.joints[k];
        let p = tree.link_index[j.parent.link.as_str()];
        let c = tree.link_index[j.child.link.as_str()];
        let pb = tree.body_of_link[p].expect("parent assigned first");
        tree.body_of_link[c] = Some(if let Role::Kept { .. } = tree.role[k] {
            let frame = tree.pose[p].unwrap() * origin_iso(&j.origin);
            bodies.push(Body {
                name: j.child.link.clone(),
                joint: Some(k),
                parent: Some(pb),
                origin: frame.translation.vector,
                links: Vec::new(),
                mass: 0.0,
                com: Vector3::zeros(),
                inertia_yy: 0.0,
                point_mass: None,
            });
            bodies.len() - 1
        } else {
            pb
        });
    }
    for l in 0..robot.links.len() {
        if let Some(b) = tree.body_of_link[l] {
            bodies[b].links.push(l);
        }
    }
    bodies
}

/// Merged rigid body: m = Σ m_k, c = Σ m_k c_k / m, I_yy = Σ [(R_k I_k R_kᵀ)_yy + m_k ((c_k,x − c_x)² +
/// (c_k,z − c_z)²)].
fn mass_properties(file: &str, tree: &Tree, b: &mut Body) -> Result<()> {
    let robot = tree.robot;
    let mut m = 0.0;
    let mut mc = Vector3::zeros();
    for &l in &b.links {
        let inr = &robot.links[l].inertial;
        let ml = inr.mass.value;
        if !(ml.is_finite() && ml >= 0.0) {
            return Err(Error::invalid(
                file,
                format!("link {}", robot.links[l].name),
                format!("mass must be finite and ≥ 0 (got {ml})"),
            ));
        }
        let c = tree.pose[l].unwrap() * Point3::from(Vector3::from(inr.origin.xyz.0));
        m += ml;
        mc += ml * c.coords;
    }
    b.mass = m;
    b.com = if m > 0.0 { mc / m } else { b.origin };
    let mut iyy = 0.0;
    for &l in &b.links {
        let inr = &robot.links[l].inertial;
        let ml = inr.mass.value;
        let iso = tree.pose[l].unwrap() * origin_iso(&inr.origin);
        let i = &inr.inertia;
        let local = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
        let r = iso.rotation.to_rotation_matrix();
        let world = r.matrix() * local * r.matrix().transpose();
        let d = iso.translation.vector - b.com;
        iyy += world[(1, 1)] + ml * (d[0] * d[0] + d[2] * d[2]);
    }
    b.inertia_yy = iyy;
    Ok(())
}

/// Every body has a positive mass and a positive I_yy (a point mass's zero I_yy, within round-off, becomes
/// [`POINT_MASS_INERTIA`]), else an error naming its links and the fix.
fn check_masses(file: &str, tree: &Tree, bodies: &mut [Body]) -> Result<()> {
    let robot = tree.robot;
    let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
    for b in bodies.iter_mut() {
        let links: Vec<&str> = b.links.iter().map(|&l| robot.links[l].name.as_str()).collect();
        let what = match b.joint {
            Some(k) => format!("moved by joint {:?}", robot.joints[k].name),
            None => "the floating base".to_string(),
        };
        if !(b.mass.is_finite() && b.mass > 0.0) {
            let fix = match b.joint {
                Some(k) => format!(
                    "; lock joint {:?} (--lock {}=0) or give one of its links an <inertial>",
                    robot.joints[k].name, robot.joints[k].name
                ),
                None => String::new(),
            };
            return Err(bad(
                &format!("link {}", b.name),
                format!(
                    "body {:?} ({what}; links {}) has no mass{fix}",
                    b.name,
                    links.join(", ")
                ),
            ));
        }
        if b.inertia_yy.is_finite() && (-POINT_MASS_ROUNDOFF..=0.0).contains(&b.inertia_yy) {
            b.point_mass = Some(b.inertia_yy);
            b.inertia_yy = POINT_MASS_INERTIA;
        }
        if !(b.inertia_yy.is_finite() && b.inertia_yy > 0.0) {
            return Err(bad(
                &format!("link {}", b.name),
                format!(
                    "body {:?} ({what}) has no rotational inertia about the pitch axis (I_yy = {})",
                    b.name, b.inertia_yy
                ),
            ));
        }
    }
    Ok(())
}

/// Body `b` and every body below it (breadth-first).
pub(crate) fn subtree_bodies(bodies: &[Body], b: usize) -> Vec<usize> {
    let mut out = vec![b];
    let mut k = 0;
    while k < out.len() {
        let x = out[k];
        out.extend((0..bodies.len()).filter(|&c| bodies[c].parent == Some(x)));
        k += 1;
    }
    out
}

/// The URDF links of body `b`'s subtree.
pub(crate) fn subtree_links(bodies: &[Body], b: usize) -> Vec<usize> {
    subtree_bodies(bodies, b)
        .iter()
        .flat_map(|&x| bodies[x].links.clone())
        .collect()
}

/// The bodies whose parent is `b`.
pub(crate) fn kept_children(bodies: &[Body], b: usize) -> Vec<usize> {
    (0..bodies.len()).filter(|&c| bodies[c].parent == Some(b)).collect()
}
