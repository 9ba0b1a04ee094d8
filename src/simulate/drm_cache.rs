//! DRMSI workspaces for every contact state of the walk, built up front so the walk loop does not allocate.

use crate::dynamics::contact::{Contact, ContactKind, Side};
use crate::manipulability::{DrmWorkspace, IndexSettings};
use crate::model::Model;

/// DRMSI workspaces for every contact state (support side × support kind × other foot's kind or none).
pub(crate) struct DrmCache {
    ws: Vec<Option<DrmWorkspace>>,
}

const KINDS: [ContactKind; 4] = [
    ContactKind::Surface,
    ContactKind::Toe,
    ContactKind::ToeTip,
    ContactKind::Heel,
];

fn kind_index(k: ContactKind) -> usize {
    KINDS.iter().position(|x| *x == k).unwrap_or(0)
}

impl DrmCache {
    /// Builds every workspace; a contact state the model cannot stand in is left out (its DRMSI is NaN).
    pub(crate) fn new(model: &Model, index: &IndexSettings, file: &str) -> Self {
        let mut ws = Vec::with_capacity(40);
        for side in [Side::Right, Side::Left] {
            for k0 in KINDS {
                for k1 in [None, Some(KINDS[0]), Some(KINDS[1]), Some(KINDS[2]), Some(KINDS[3])] {
                    let mut c = vec![Contact { side, kind: k0 }];
                    if let Some(k) = k1 {
                        c.push(Contact {
                            side: side.other(),
                            kind: k,
                        });
                    }
                    ws.push(DrmWorkspace::new(model, index, &c, file).ok());
                }
            }
        }
        DrmCache { ws }
    }

    fn key(c: &[Option<Contact>; 2]) -> Option<usize> {
        let c0 = c[0]?;
        let side = if c0.side == Side::Right { 0 } else { 1 };
        let other = c[1].map(|k| kind_index(k.kind) + 1).unwrap_or(0);
        Some(side * 20 + kind_index(c0.kind) * 5 + other)
    }

    /// DRMSI of configuration `q` on contact state `c` (support first); NaN without a workspace or on failure.
    pub(crate) fn evaluate(&mut self, model: &Model, c: &[Option<Contact>; 2], q: &[f64]) -> f64 {
        match Self::key(c).and_then(|k| self.ws[k].as_mut()) {
            Some(ws) => ws.evaluate(model, q).unwrap_or(f64::NAN),
            None => f64::NAN,
        }
    }
}
