//! One DRM workspace per contact state, built once.
//!
//! Building a [`DrmWorkspace`] resolves the index chain and evaluates the structural ranks at a generic posture
//! (one full DRMSI evaluation plus the allocations); evaluating it afterwards allocates nothing. A [`DrmCache`]
//! holds the workspaces of one model and one [`IndexSettings`], keyed by contact state (the ordered contact list,
//! support foot first), so that each contact state is built once however many optimiser starts, walk samples or
//! figures use it.
//!
//! How to use it:
//!
//! * in place, single-threaded (a walk evaluating DRMSI per sample, a figure per GIF frame): keep one cache for
//!   the whole run — `let mut cache = DrmCache::new(&index)` — and per sample call
//!   `cache.evaluate(model, &contacts, q, file)` (NaN when the contact state cannot take the index), or
//!   `cache.get_mut(model, &contacts, file)` for the workspace itself (its links, ranks and tips for drawing; set
//!   `geometry = true` on it for the DME axes and angles). Only the first use of a contact state allocates;
//!   to keep a loop allocation-free, call [`DrmCache::prepare`] with the contact states it can meet first.
//! * in parallel (optimiser starts): build the state once with [`DrmCache::workspace`] or
//!   [`DrmCache::checkout`], then give each thread a clone of [`DrmCache::get`]'s workspace — it evaluates
//!   exactly like a freshly built one (an evaluation overwrites every result of the last one).

use super::drm::DrmWorkspace;
use super::settings::IndexSettings;
use crate::dynamics::contact::Contact;
use crate::error::Result;
use crate::model::Model;

/// The DRM workspaces of one model and one set of index settings, one per contact state, each built on first
/// use (see the module documentation for how walks, figures and optimiser starts share it).
#[derive(Clone, Debug)]
pub struct DrmCache {
    settings: IndexSettings,
    /// (contact state, its workspace or `None` when the state cannot take the index), in order of first use.
    entries: Vec<(Vec<Contact>, Option<DrmWorkspace>)>,
}

impl DrmCache {
    /// An empty cache for `settings` (already validated, see [`IndexSettings::validate`]).
    pub fn new(settings: &IndexSettings) -> DrmCache {
        DrmCache {
            settings: settings.clone(),
            entries: Vec::new(),
        }
    }

    /// The settings every workspace of this cache is built with.
    pub fn settings(&self) -> &IndexSettings {
        &self.settings
    }

    /// Number of contact states built (or found unusable) so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True before the first contact state is built.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn position(&self, contacts: &[Contact]) -> Option<usize> {
        self.entries.iter().position(|(c, _)| c.as_slice() == contacts)
    }

    /// Index of the entry of `contacts`, building it on first use (a failed build is remembered as `None`).
    fn entry(&mut self, model: &Model, contacts: &[Contact], file: &str) -> (usize, Option<crate::Error>) {
        if let Some(i) = self.position(contacts) {
            return (i, None);
        }
        let (ws, err) = match DrmWorkspace::new(model, &self.settings, contacts, file) {
            Ok(ws) => (Some(ws), None),
            Err(e) => (None, Some(e)),
        };
        self.entries.push((contacts.to_vec(), ws));
        (self.entries.len() - 1, err)
    }

    /// Builds the workspaces of the given contact states now (those that cannot take the index are remembered
    /// as such), so that later lookups allocate nothing.
    pub fn prepare<'c>(&mut self, model: &Model, states: impl IntoIterator<Item = &'c [Contact]>, file: &str) {
        for c in states {
            self.entry(model, c, file);
        }
    }

    /// The workspace of contact state `contacts` (support foot first), built on first use; `file` names the
    /// problem file in errors. The error is [`DrmWorkspace::new`]'s (an unknown link, a contact the model cannot
    /// take, …).
    pub fn workspace(&mut self, model: &Model, contacts: &[Contact], file: &str) -> Result<&mut DrmWorkspace> {
        let (i, err) = self.entry(model, contacts, file);
        if self.entries[i].1.is_none() {
            // Remembered as unusable: rebuild once more for the error itself (an error path only).
            return Err(err.unwrap_or_else(|| {
                DrmWorkspace::new(model, &self.settings, contacts, file).expect_err("failed before")
            }));
        }
        Ok(self.entries[i].1.as_mut().expect("checked above"))
    }

    /// The workspace of `contacts` if it was built (shared access, e.g. for cloning on several threads).
    pub fn get(&self, contacts: &[Contact]) -> Option<&DrmWorkspace> {
        self.position(contacts).and_then(|i| self.entries[i].1.as_ref())
    }

    /// [`DrmCache::workspace`] without the error: `None` when the contact state cannot take the index.
    pub fn get_mut(&mut self, model: &Model, contacts: &[Contact], file: &str) -> Option<&mut DrmWorkspace> {
        let (i, _) = self.entry(model, contacts, file);
        self.entries[i].1.as_mut()
    }

    /// An owned copy of the workspace of `contacts` (built once), for a user that evaluates on its own thread.
    pub fn checkout(&mut self, model: &Model, contacts: &[Contact], file: &str) -> Result<DrmWorkspace> {
        self.workspace(model, contacts, file).map(|ws| ws.clone())
    }

    /// DRMSI (Eq. 25) at configuration `q` (q order) in contact state `contacts`; NaN when the state cannot take
    /// the index or the evaluation fails numerically. Allocates only on a contact state's first use.
    pub fn evaluate(&mut self, model: &Model, contacts: &[Contact], q: &[f64], file: &str) -> f64 {
        match self.get_mut(model, contacts, file) {
            Some(ws) => ws.evaluate(model, q).unwrap_or(f64::NAN),
            None => f64::NAN,
        }
    }
}
