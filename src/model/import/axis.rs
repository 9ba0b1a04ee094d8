//! A signed axis of a URDF frame (`--forward`, `--up`).

use nalgebra::Vector3;

/// A signed axis of the URDF's root frame: `+x`, `-y`, ….
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// 0, 1, 2 for x, y, z.
    pub index: usize,
    /// +1 or −1.
    pub sign: f64,
}

impl Axis {
    /// `+x` (forward by URDF's convention).
    pub const X: Axis = Axis { index: 0, sign: 1.0 };
    /// `+z` (up by URDF's convention).
    pub const Z: Axis = Axis { index: 2, sign: 1.0 };

    /// Parses `x`, `+x`, `-x`, … (case-insensitive).
    pub fn parse(s: &str) -> Option<Axis> {
        let t = s.trim().to_ascii_lowercase();
        let (sign, rest) = match t.strip_prefix('-') {
            Some(r) => (-1.0, r),
            None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
        };
        let index = ["x", "y", "z"].iter().position(|a| *a == rest)?;
        Some(Axis { index, sign })
    }

    /// The unit vector.
    pub fn vector(self) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        v[self.index] = self.sign;
        v
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}{}",
            if self.sign < 0.0 { '-' } else { '+' },
            ["x", "y", "z"][self.index]
        )
    }
}
