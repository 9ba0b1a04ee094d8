//! DRMSI workspaces for every contact state of the walk, taken before the loop starts so the loop does not
//! allocate. The workspaces come from a [`manipulability::DrmCache`](crate::manipulability::DrmCache): one built
//! by [`walk_cache`] and shared by every walk of a problem (each walk clones its workspaces, which skips the
//! structural-rank evaluation of a fresh build), or a private one when the walk is given none.

use crate::dynamics::contact::{Contact, ContactKind, Side};
use crate::manipulability::{DrmCache, DrmWorkspace, IndexSettings};
use crate::model::Model;

/// Support kinds a foot can be in during a walk, in key order.
const KINDS: [ContactKind; 4] = [
    ContactKind::Surface,
    ContactKind::Toe,
    ContactKind::ToeTip,
    ContactKind::Heel,
];

/// Number of contact states of a walk: support side (2) × support kind (4) × other foot's kind or none (5).
const STATES: usize = 2 * KINDS.len() * (KINDS.len() + 1);

fn kind_index(k: ContactKind) -> usize {
    KINDS.iter().position(|x| *x == k).unwrap_or(0)
}

/// The contact states a walk can meet, in key order (support foot first).
fn states() -> impl Iterator<Item = Vec<Contact>> {
    [Side::Right, Side::Left].into_iter().flat_map(|side| {
        KINDS.into_iter().flat_map(move |k0| {
            [None, Some(KINDS[0]), Some(KINDS[1]), Some(KINDS[2]), Some(KINDS[3])]
                .into_iter()
                .map(move |k1| {
                    let mut c = vec![Contact { side, kind: k0 }];
                    if let Some(k) = k1 {
                        c.push(Contact {
                            side: side.other(),
                            kind: k,
                        });
                    }
                    c
                })
        })
    })
}

/// A [`DrmCache`] holding every contact state a walk of `model` can meet, built once; pass it as
/// [`WalkInputs::drm`](super::WalkInputs::drm) to every walk of the problem.
pub fn walk_cache(model: &Model, index: &IndexSettings, file: &str) -> DrmCache {
    let mut cache = DrmCache::new(index);
    let all: Vec<Vec<Contact>> = states().collect();
    cache.prepare(model, all.iter().map(Vec::as_slice), file);
    cache
}

/// The walk's own workspaces, indexed by contact state.
pub(crate) struct WalkDrm {
    ws: Vec<Option<DrmWorkspace>>,
}

impl WalkDrm {
    /// Takes every contact state's workspace from `shared` (cloned), or from a cache built here when `shared` is
    /// `None`; a contact state the model cannot stand in has none (its DRMSI is NaN).
    pub(crate) fn new(model: &Model, index: &IndexSettings, file: &str, shared: Option<&DrmCache>) -> Self {
        let own;
        let cache = match shared {
            Some(c) => c,
            None => {
                own = walk_cache(model, index, file);
                &own
            }
        };
        let mut ws = Vec::with_capacity(STATES);
        ws.extend(states().map(|c| cache.get(&c).cloned()));
        WalkDrm { ws }
    }

    fn key(c: &[Option<Contact>; 2]) -> Option<usize> {
        let c0 = c[0]?;
        let side = if c0.side == Side::Right { 0 } else { 1 };
        let other = c[1].map(|k| kind_index(k.kind) + 1).unwrap_or(0);
        Some(side * KINDS.len() * (KINDS.len() + 1) + kind_index(c0.kind) * (KINDS.len() + 1) + other)
    }

    /// DRMSI of configuration `q` on contact state `c` (support first); NaN without a workspace or on failure.
    pub(crate) fn evaluate(&mut self, model: &Model, c: &[Option<Contact>; 2], q: &[f64]) -> f64 {
        match Self::key(c).and_then(|k| self.ws[k].as_mut()) {
            Some(ws) => ws.evaluate(model, q).unwrap_or(f64::NAN),
            None => f64::NAN,
        }
    }
}
