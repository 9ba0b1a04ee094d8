//! The sole of an imported foot: its height and the heel and toe tip along x (world, reference posture), in this
//! order of precedence:
//!
//! 1. `--sole HEEL_X,TOE_X,Z` (m, world-aligned, from the ankle joint) when given: it is what the user said.
//! 2. The foot's (and toe's) collision geometry: boxes (8 corners), spheres (the lowest point and ± radius along
//!    x), cylinders and capsules (points on the rims and caps); meshes are not read. The sole height is the lowest
//!    point; heel and toe tip are the rearmost and foremost points within 5 mm of it (all points if those span
//!    less than 2 cm), if they span 2 cm.
//! 3. Marker links of the foot more than 1 cm below the ankle: links named `*sole*` (whatever their mass, e.g.
//!    TALOS's 10 g `right_sole_link`) and massless links without collision geometry (sole, contact and
//!    force-sensor frames, e.g. Romeo's, iCub's `*_sole_skin_*`). Their origins within 5 mm of the lowest give the
//!    sole if they span 2 cm; a single `*sole*` frame gives the sole's height and centre, and its length is then
//!    [`SOLE_LENGTH_PER_LEG`] × the leg length (hip joint above the sole), centred on the frame, stated in the
//!    model's assumptions.
//! 4. Otherwise an error that asks for `--sole`.

use super::feet::Geometry;
use super::tree::Tree;
use crate::error::{Error, Result};
use nalgebra::Vector3;

/// Sole points: collision points within this height of the lowest one, m.
const SOLE_BAND: f64 = 0.005;
/// Shortest heel-to-toe span accepted as a sole, m.
const MIN_SOLE_SPAN: f64 = 0.02;
/// Marker frames count when at least this far below the ankle, m.
const MARKER_BELOW_ANKLE: f64 = 0.01;
/// Sole length taken from a single sole frame, as a fraction of the leg length (hip joint height above the
/// sole): TALOS's box feet are 0.21 m long on a 0.812 m leg (0.26), a human's about 0.27.
pub const SOLE_LENGTH_PER_LEG: f64 = 0.25;

/// `--sole HEEL_X,TOE_X,Z`: m, world-aligned, from the ankle (the foot body's joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleOption {
    /// Heel x from the ankle, m.
    pub heel_x: f64,
    /// Toe-tip x from the ankle, m.
    pub toe_x: f64,
    /// Sole z relative to the ankle, m.
    pub z: f64,
}

/// The sole of one foot, world coordinates at the reference posture.
pub(crate) struct Sole {
    pub heel_x: f64,
    pub toe_x: f64,
    pub z: f64,
    /// Where it came from (for the report).
    pub source: String,
    /// What was assumed, for the model's assumptions.
    pub assumed: Option<String>,
}

/// One foot as the sole search sees it.
pub(crate) struct FootFrame<'a> {
    /// `right` or `left`.
    pub side: &'a str,
    /// The field errors name: `--right-foot` when the foot was given, else `right foot`.
    pub field: String,
    /// URDF links of the foot body (and of its toe segment).
    pub links: Vec<usize>,
    /// The ankle joint's world position (the foot body's origin).
    pub ankle: Vector3<f64>,
    /// World height of the leg's hip joint (its topmost kept joint), m.
    pub hip_z: f64,
}

/// The sole of `foot` (see the module docs for the order).
pub(crate) fn sole(file: &str, geo: &Geometry, tree: &Tree, foot: &FootFrame, opt: Option<SoleOption>) -> Result<Sole> {
    if let Some(s) = opt {
        if !(s.heel_x < s.toe_x && [s.heel_x, s.toe_x, s.z].iter().all(|v| v.is_finite())) {
            return Err(Error::invalid(file, "--sole", "needs HEEL_X < TOE_X, finite, in m"));
        }
        return Ok(Sole {
            heel_x: foot.ankle[0] + s.heel_x,
            toe_x: foot.ankle[0] + s.toe_x,
            z: foot.ankle[2] + s.z,
            source: "--sole".into(),
            assumed: None,
        });
    }
    if let Some(s) = from_geometry(geo, tree, &foot.links) {
        return Ok(s);
    }
    if let Some(s) = from_markers(tree, foot) {
        return Ok(s);
    }
    let names: Vec<&str> = foot.links.iter().map(|&l| tree.link_name(l)).collect();
    Err(Error::invalid(
        file,
        &foot.field,
        format!(
            "the {} foot (links {}) has no box, sphere, cylinder or capsule collision geometry spanning 2 cm (meshes are not read) and no sole or force-sensor frame below the ankle; give the sole with --sole HEEL_X,TOE_X,Z (m from the ankle joint, e.g. --sole -0.08,0.15,-0.10)",
            foot.side,
            names.join(", ")
        ),
    ))
}

/// Smallest and largest x of `pts`.
fn x_span<'a>(pts: impl Iterator<Item = &'a Vector3<f64>>) -> (f64, f64) {
    pts.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p[0]), b.max(p[0]))
    })
}

/// The sole from the primitive collision shapes of `links`, if they span 2 cm.
fn from_geometry(geo: &Geometry, tree: &Tree, links: &[usize]) -> Option<Sole> {
    let pts: Vec<&Vector3<f64>> = links.iter().flat_map(|&l| geo.points[l].iter()).collect();
    let z = pts.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    let (mut h, mut t) = x_span(pts.iter().copied().filter(|p| p[2] <= z + SOLE_BAND));
    if t - h < MIN_SOLE_SPAN {
        (h, t) = x_span(pts.iter().copied());
    }
    let shapes: usize = links
        .iter()
        .map(|&l| {
            tree.robot.links[l]
                .collision
                .iter()
                .filter(|c| !matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }))
                .count()
        })
        .sum();
    (t - h >= MIN_SOLE_SPAN).then(|| Sole {
        heel_x: h,
        toe_x: t,
        z,
        source: format!("collision geometry ({shapes} primitive shapes)"),
        assumed: None,
    })
}

/// The sole from marker frames below the ankle (see the module docs), if any.
fn from_markers(tree: &Tree, foot: &FootFrame) -> Option<Sole> {
    let is_sole = |l: usize| tree.link_name(l).to_lowercase().contains("sole");
    let markers: Vec<usize> = foot
        .links
        .iter()
        .copied()
        .filter(|&l| {
            let link = &tree.robot.links[l];
            let marker = is_sole(l) || (link.inertial.mass.value == 0.0 && link.collision.is_empty());
            marker && tree.pose[l].unwrap().translation.vector[2] < foot.ankle[2] - MARKER_BELOW_ANKLE
        })
        .collect();
    let at = |l: usize| tree.pose[l].unwrap().translation.vector;
    let z = markers.iter().map(|&l| at(l)[2]).fold(f64::INFINITY, f64::min);
    let bottom: Vec<usize> = markers.iter().copied().filter(|&l| at(l)[2] <= z + SOLE_BAND).collect();
    let pts: Vec<Vector3<f64>> = bottom.iter().map(|&l| at(l)).collect();
    let (h, t) = x_span(pts.iter());
    let names = |v: &[usize]| v.iter().map(|&l| tree.link_name(l)).collect::<Vec<_>>().join(", ");
    if t - h >= MIN_SOLE_SPAN {
        return Some(Sole {
            heel_x: h,
            toe_x: t,
            z,
            source: format!("the frames of marker links {}", names(&bottom)),
            assumed: None,
        });
    }
    let soles: Vec<usize> = bottom.iter().copied().filter(|&l| is_sole(l)).collect();
    if soles.is_empty() {
        return None;
    }
    let centre = soles.iter().map(|&l| at(l)[0]).sum::<f64>() / soles.len() as f64;
    let leg = foot.hip_z - z;
    let length = SOLE_LENGTH_PER_LEG * leg;
    let assumed = format!(
        "The {} sole is at the frame of {} (its height and centre); its length is assumed {SOLE_LENGTH_PER_LEG} × the leg length {leg:.3} m = {length:.3} m, centred on the frame (give --sole HEEL_X,TOE_X,Z to set it).",
        foot.side,
        names(&soles)
    );
    Some(Sole {
        heel_x: centre - 0.5 * length,
        toe_x: centre + 0.5 * length,
        z,
        source: format!(
            "the frame of {} (length {length:.3} m = {SOLE_LENGTH_PER_LEG} × leg length, assumed)",
            names(&soles)
        ),
        assumed: Some(assumed),
    })
}
