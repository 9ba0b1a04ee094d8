//! The study layer's inputs from a problem file: one [`StudyPoint`] per distinct (overrides, posture) pair.

use super::Problem;
use crate::posture::posture_from_q;
use crate::study::StudyPoint;
use std::path::Path;

impl Problem {
    /// Loads `path` with `base` then `run` overrides and computes the walked posture `which` (`nominal`: the
    /// file's posture projected onto the constraints, as `simulate --posture nominal`; `optimal`: the optimiser's
    /// optimum) with its static DRMSI. Errors as text (a failed point is a row of the study, not an error).
    pub fn study_point(
        path: &Path,
        base: &[String],
        run: &[String],
        which: &str,
    ) -> std::result::Result<StudyPoint, String> {
        let mut overrides = base.to_vec();
        overrides.extend(run.iter().cloned());
        let pb = Problem::load_with(path, &overrides).map_err(|e| e.to_string())?;
        let (posture, posture_drmsi) = if which == "optimal" {
            let (o, _) = pb.optimize_walkable(None).map_err(|e| e.to_string())?;
            (
                posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts),
                o.optimal.drmsi,
            )
        } else {
            let (posture, point) = crate::optimize::nominal(&pb.optimize_inputs()).map_err(|e| e.to_string())?;
            (posture, point.drmsi)
        };
        let drm = crate::simulate::walk_cache(&pb.model, &pb.spec.index, &pb.file);
        Ok(StudyPoint {
            drm,
            model: pb.model,
            terrain: pb.spec.terrain,
            index: pb.spec.index,
            gait: pb.spec.gait,
            simulation: pb.spec.simulation,
            file: pb.file,
            posture,
            posture_drmsi,
        })
    }
}
