//! Terrain geometry for contact and planning: surface heights and riser faces, precomputed from a
//! [`TerrainSpec`] so that queries allocate nothing. The solid is `z < h(x)`; x and z in metres, world frame.

use super::{TerrainKind, TerrainSpec};

/// Half-width (m) of the interval around a riser's x at which the levels left and right of it are sampled.
const EDGE_PROBE: f64 = 1e-9;

/// A riser of the terrain: vertical face at `x` between the levels left and right of it.
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// x of the face, m.
    x: f64,
    /// Surface height left (x < face) and right of the face, m.
    h_left: f64,
    h_right: f64,
}

/// Terrain geometry for contact: heights and riser faces, precomputed (no allocation per query).
#[derive(Clone, Debug)]
pub struct TerrainGeometry {
    /// The validated terrain section it was built from.
    pub spec: TerrainSpec,
    edges: Vec<Edge>,
}

impl TerrainGeometry {
    /// Precomputes the risers of `spec` (none for flat ground; steps of zero rise are skipped).
    pub fn new(spec: &TerrainSpec) -> Self {
        let edges = if spec.kind == TerrainKind::Flat {
            Vec::new()
        } else {
            spec.edges()
                .into_iter()
                .map(|x| Edge {
                    x,
                    h_left: spec.height(x - EDGE_PROBE),
                    h_right: spec.height(x + EDGE_PROBE),
                })
                .filter(|e| e.h_left != e.h_right)
                .collect()
        };
        TerrainGeometry {
            spec: spec.clone(),
            edges,
        }
    }

    /// Surface height at x, m.
    #[inline]
    pub fn height(&self, x: f64) -> f64 {
        self.spec.height(x)
    }

    /// Maximum terrain height over [x0, x1], m.
    pub fn max_height(&self, x0: f64, x1: f64) -> f64 {
        let (a, b) = if x0 <= x1 { (x0, x1) } else { (x1, x0) };
        let mut h = self.height(a).max(self.height(b));
        for e in &self.edges {
            if e.x >= a && e.x <= b {
                h = h.max(e.h_left).max(e.h_right);
            }
        }
        h
    }

    /// x of every riser, m.
    pub fn edge_positions(&self) -> impl Iterator<Item = f64> + '_ {
        self.edges.iter().map(|e| e.x)
    }

    /// Penetration depth of point `p` = `[x, z]` (m; > 0 inside the terrain, the distance to the nearest surface:
    /// the tread above or a riser face) and the outward unit normal of that surface (`[0, 1]` on a tread,
    /// `[±1, 0]` on a riser face).
    pub fn penetration(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let h = self.height(p[0]);
        let mut depth = h - p[1];
        let mut normal = [0.0, 1.0];
        if depth <= 0.0 {
            return (depth, normal);
        }
        for e in &self.edges {
            // The point is inside the high side of this riser, above the low side's level: the riser face may
            // be nearer than the tread above.
            let (high_right, h_low) = (e.h_right > e.h_left, e.h_left.min(e.h_right));
            let on_high_side = if high_right { p[0] >= e.x } else { p[0] < e.x };
            if on_high_side && p[1] > h_low {
                let lateral = (p[0] - e.x).abs();
                if lateral < depth {
                    depth = lateral;
                    normal = if high_right { [-1.0, 0.0] } else { [1.0, 0.0] };
                }
            }
        }
        (depth, normal)
    }
}
