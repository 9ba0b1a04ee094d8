//! URDF import by exact sagittal reduction: a 3-D humanoid restricted to motion in its sagittal
//! (x–z) plane is a planar model of our kind.
//!
//! **The reduction.** The reference posture has every joint at 0, except the joints locked at a given value. At
//! it, a joint whose axis in the world is ±y (within `tilt_tolerance`) is a *pitch joint* and is kept; every
//! other movable joint is *locked* (at its `--lock` value, default 0) and, like the fixed joints, folded into a
//! fixed transform. The kept joints and the planar base (x, z translation and pitch of the root link) span the
//! motions that keep every pitch axis along ±y, i.e. sagittal motion: with S the columns of the full 3-D
//! model's velocity space that belong to these joints, the reduced model is M_r = Sᵀ M S and
//! h_r = Sᵀ h (gravity lies in the plane), which is exactly what Pinocchio's `buildReducedModel` with a planar
//! base computes, and what our planar model computes from:
//!
//! * one body per kept joint (plus the base), made of every URDF link rigidly attached to the joint's child
//!   through fixed and locked joints;
//! * its mass m = Σ m_k; its CoM c = Σ m_k c_k / m projected on the plane (the lateral coordinate y drops out:
//!   a rotation about y moves the x and z of a point independently of its y);
//! * its rotational inertia about the pitch axis through c, in world orientation:
//!   I_yy = Σ [(R_k I_k R_kᵀ)_yy + m_k ((c_k,x − c_x)² + (c_k,z − c_z)²)], with R_k the world orientation of
//!   link k's inertial frame at the reference posture. With ω = (0, ω, 0) the kinetic energy of a rigid body
//!   is ½ m |v_c|² + ½ I_yy ω², so nothing else of the 3-D tensor enters.
//!
//! Body frames are aligned with the world at the reference posture (our convention) with their origin at the
//! kept joint's point (x, z); a joint whose world axis is −y gets sign −1 (our angle = −URDF angle, limits
//! swapped), so a positive angle still turns +z towards +x. Real URDFs carry axes tilted by ~1e-6 rad from
//! exporting: a tilt up to the tolerance (default 1e-3 rad) is projected away and reported; the reduced model
//! is then exact up to terms of the order of the tilt.
//!
//! **Joint types.** `revolute`, `continuous`: kept if pitch, else locked (a continuous joint kept gets limits
//! ±2π). `prismatic`: locked. `fixed`: folded. `floating` or `planar`: accepted only between a massless root
//! link (e.g. `world`) and the robot, where it is dropped (our planar base replaces it); anywhere else an error
//! naming the joint. `mimic`: locked at multiplier·value + offset of its master, which must be locked too (a
//! mimic of a kept joint would couple two of our joints: an error naming both).
//!
//! **Orientation.** The robot's forward and up axes in the URDF's root frame are detected from the feet (or
//! stated), and the model is the URDF turned so that they are our +x and +z (the `orient` submodule).
//!
//! **Feet and head** are found as the `feet` submodule describes (sole from the collision geometry, head link).

mod assemble;
mod axis;
mod bodies;
mod feet;
mod names;
mod orient;
mod points;
mod scan;
mod sole;
mod tree;
mod xml;

use super::spec::*;
use crate::error::{Error, Result};
use std::path::Path;
pub(crate) use tree::{origin_iso, Tree};

pub use assemble::{CONTINUOUS_LIMIT, DEFAULT_EFFORT, MIN_BODY_LENGTH, STANDARD_GRAVITY};

pub use bodies::{POINT_MASS_INERTIA, POINT_MASS_ROUNDOFF};
pub use orient::Axis;
pub use sole::{SoleOption, SOLE_LENGTH_PER_LEG};

/// Default largest angle between a kept joint's axis and ±y, rad (real URDFs carry ~1e-6 rad from exporting).
pub const DEFAULT_TILT_TOLERANCE: f64 = 1e-3;
/// The tilt tolerance must be below this, rad (beyond, "pitch" loses its meaning).
pub const MAX_TILT_TOLERANCE: f64 = 0.5;

/// Options of `posture-opt import urdf`.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Joints locked at a value (rad, or m for prismatic), whatever their axis.
    pub locks: Vec<(String, f64)>,
    /// Head link and an optional offset `[x, y, z]` in the link's frame, m (default: the top of its collision
    /// geometry, else its CoM). Default link: the highest link whose name contains `head`.
    pub head: Option<(String, Option<[f64; 3]>)>,
    /// Left foot link (default: the lowest link left of the base, y > 0).
    pub left_foot: Option<String>,
    /// Right foot link (default: the lowest link right of the base, y < 0).
    pub right_foot: Option<String>,
    /// Sole of both feet where the collision geometry gives none.
    pub sole: Option<SoleOption>,
    /// Largest accepted angle between a kept joint's axis and ±y, rad. Default [`DEFAULT_TILT_TOLERANCE`].
    pub tilt_tolerance: f64,
    /// Model name (default: the URDF's robot name).
    pub name: Option<String>,
    /// The robot's forward axis in the URDF's root frame (default: detected from the feet, else +x).
    pub forward: Option<Axis>,
    /// The robot's up axis in the URDF's root frame (default: detected from the feet; other than +z refused
    /// unless stated).
    pub up: Option<Axis>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            locks: Vec::new(),
            head: None,
            left_foot: None,
            right_foot: None,
            sole: None,
            tilt_tolerance: DEFAULT_TILT_TOLERANCE,
            name: None,
            forward: None,
            up: None,
        }
    }
}

/// An imported model and a human-readable account of the reduction.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The model file to write.
    pub spec: ModelSpec,
    /// Lines for the terminal: kept and locked joints, merged bodies, feet, head.
    pub report: Vec<String>,
    /// `spec` built and structurally validated ([`super::Model::from_spec`]); the caller runs the geometric
    /// check at the neutral posture (`dynamics::check_standing`) and may end the report with
    /// [`Imported::summary`].
    pub model: super::Model,
}

impl Imported {
    /// The report's closing line: name, dof, total mass (kg) and `standing_height` (m, from
    /// `dynamics::standing_height`).
    pub fn summary(&self, standing_height: f64) -> String {
        format!(
            "model {:?}: {} dof ({} actuated), {:.3} kg, standing height {:.3} m",
            self.spec.name,
            self.model.nv,
            self.model.n_actuated(),
            self.model.total_mass(),
            standing_height
        )
    }
}

/// Reads and reduces a URDF file. `file` is used in messages and recorded in the model.
pub fn import_urdf(path: &Path, opts: &ImportOptions) -> Result<Imported> {
    let text = crate::error::read_text(path, "a URDF (XML) file")?;
    import_urdf_str(&path.display().to_string(), &text, opts)
}

/// Reduces URDF text (see the module docs): the link tree at the reference posture, our bodies, the feet, head
/// and tips, then the model spec, built and validated structurally.
pub fn import_urdf_str(file: &str, text: &str, opts: &ImportOptions) -> Result<Imported> {
    scan::check_counts(file, text)?;
    let robot = xml::read_robot(file, text)?;
    scan::check_values(file, text, &robot)?;
    if !(opts.tilt_tolerance.is_finite() && opts.tilt_tolerance >= 0.0 && opts.tilt_tolerance < MAX_TILT_TOLERANCE) {
        return Err(Error::invalid(
            file,
            "--tilt-tolerance",
            format!(
                "must be in [0, 0.5) rad (got {})",
                crate::error::num(opts.tilt_tolerance)
            ),
        ));
    }
    let mut tree = Tree::new(file, &robot, opts)?;
    let orientation = orient::orientation(file, &tree, &feet::Geometry::new(&tree), opts)?;
    if orientation.forward != Axis::X || orientation.up != Axis::Z {
        tree.turn(file, orientation.rotation, opts)?;
    }
    let bodies = bodies::build_bodies(file, &mut tree)?;
    let points = points::find_points(file, &tree, &bodies, opts)?;
    let (spec, report) = assemble::model_spec(file, &tree, &bodies, points, &orientation, opts);
    // The result must be a valid model.
    let model = super::Model::from_spec(file, spec.clone())?;
    Ok(Imported { spec, report, model })
}
