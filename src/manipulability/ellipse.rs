//! Ellipse geometry for drawing a DRME or DME: centre, semi-axes and orientation in the x–z plane.

use super::drm::LinkDrm;
use serde::Serialize;

/// An ellipse in world coordinates (m): `centre + a cos t · e₁ + b sin t · e₂`, e₁ at `angle` from +x toward +z.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Ellipse {
    /// Centre (the link tip), world [x, z], m.
    pub centre: [f64; 2],
    /// Semi-axes a ≥ b, in the drawing's length unit (scaled singular values).
    pub semi_axes: [f64; 2],
    /// Major-axis angle from +x towards +z, rad.
    pub angle: f64,
}

impl Ellipse {
    /// The DRME of a link with singular values multiplied by `scale` (m per unit of σ) for drawing.
    pub fn drme(l: &LinkDrm, scale: f64) -> Ellipse {
        Ellipse {
            centre: l.tip,
            semi_axes: [scale * l.sigma[0], scale * l.sigma[1]],
            angle: l.angle,
        }
    }

    /// The DME (no prior task) of a link.
    pub fn dme(l: &LinkDrm, scale: f64) -> Ellipse {
        Ellipse {
            centre: l.tip,
            semi_axes: [scale * l.dme_sigma[0], scale * l.dme_sigma[1]],
            angle: l.dme_angle,
        }
    }

    /// `n` points on the outline, closed (first = last).
    pub fn outline(&self, n: usize) -> Vec<[f64; 2]> {
        let (c, s) = (self.angle.cos(), self.angle.sin());
        (0..=n)
            .map(|k| {
                let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                let (x, z) = (self.semi_axes[0] * t.cos(), self.semi_axes[1] * t.sin());
                [self.centre[0] + c * x - s * z, self.centre[1] + s * x + c * z]
            })
            .collect()
    }
}
