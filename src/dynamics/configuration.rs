//! Reference configurations of a model and what follows from them (Pinocchio's joint-configuration helpers:
//! `neutral`), computed by forward kinematics, plus the geometric plausibility of a biped that needs them.
//!
//! q order is the model's (`[base_x, base_z, base_pitch, actuated joints…]` for a floating base); positions are
//! world-frame `[x, z]` in metres, z up.

use super::{kinematics, Data};
use crate::error::{Error, Result};
use crate::model::Model;

/// The neutral configuration (nv entries): every joint at zero (at the nearer limit where zero is outside its
/// limits: [`Model::rest_angle`]) and, for a floating biped, the base raised
/// (q index 1, `base_z`, m) so that the lowest foot contact point touches z = 0, i.e. standing straight on flat
/// ground. Otherwise all zeros. Allocates one [`Data`]; not for hot paths.
pub fn neutral(model: &Model) -> Vec<f64> {
    let mut q: Vec<f64> = (0..model.nv).map(|i| model.rest_angle(i)).collect();
    if model.floating_base {
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, &q);
        let lowest = model
            .contact_point_indices()
            .map(|p| d.point_position(model, p)[1])
            .fold(f64::INFINITY, f64::min);
        if lowest.is_finite() {
            q[1] = -lowest;
        }
    }
    q
}

/// Height of the standing robot at the [`neutral`] configuration, m: the head tip above the lowest foot contact
/// point, or the vertical extent of all named points when the model has no head or no feet.
pub fn standing_height(model: &Model) -> f64 {
    let q = neutral(model);
    let mut d = Data::new(model);
    kinematics::forward_kinematics(model, &mut d, &q);
    let zs: Vec<f64> = (0..model.points.len()).map(|p| d.point_position(model, p)[1]).collect();
    let lo = model
        .contact_point_indices()
        .map(|p| zs[p])
        .fold(f64::INFINITY, f64::min)
        .min(if model.feet.is_none() {
            zs.iter().cloned().fold(f64::INFINITY, f64::min)
        } else {
            f64::INFINITY
        });
    let hi = match model.head {
        Some((_, p)) => zs[p],
        None => zs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    };
    hi - lo
}

/// The geometric plausibility of a floating biped, checked at the [`neutral`] configuration after the
/// structural checks of [`Model::from_spec`] (the layers that load a model file call both): every foot contact
/// point lies below its hip joint (the leg joint whose parent is the base body), and the [`standing_height`] is
/// positive. Models without feet or with a fixed base pass. Errors are [`Error::Invalid`] naming
/// `model.source` (the file) and the field `feet.<side>` or `head` (exit 2).
pub fn check_standing(model: &Model) -> Result<()> {
    let file = model.source.as_str();
    let Some(feet) = model.feet else { return Ok(()) };
    if !model.floating_base {
        return Ok(());
    }
    let q = neutral(model);
    let mut d = Data::new(model);
    kinematics::forward_kinematics(model, &mut d, &q);
    let root = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
    for (side, ft) in ["right", "left"].iter().zip(feet.iter()) {
        let chain: Vec<usize> = std::iter::once(ft.foot)
            .chain(model.ancestors_of(ft.foot).iter().copied())
            .collect();
        let Some(&hip) = chain.iter().find(|&&i| model.parent[i] == root) else {
            continue;
        };
        let hip_z = d.origin[hip][1];
        for p in [ft.heel, ft.ball, ft.toe_tip] {
            let z = d.point_position(model, p)[1];
            if !z.is_finite() || z >= hip_z {
                return Err(Error::invalid(
                    file,
                    format!("feet.{side}"),
                    format!(
                        "contact point {:?} is at z = {z:.3} m, not below the hip joint {:?} (z = {hip_z:.3} m) in \
                         the neutral posture; a foot must hang below its hip",
                        model.points[p].name, model.joint_name[hip]
                    ),
                ));
            }
        }
    }
    let h = standing_height(model);
    if !(h.is_finite() && h > 0.0) {
        return Err(Error::invalid(
            file,
            "head",
            format!("the standing height (head tip above the lowest foot point) must be > 0 m (got {h:.3})"),
        ));
    }
    Ok(())
}
