//! The manifest of an output set (`.manifest`: a header line, then each file's relative name, size and FNV-1a
//! hash) and the proof of ownership built on it: a folder may be replaced only when it is empty or its manifest
//! accounts for everything in it, unchanged.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The manifest's file name inside an output folder.
pub const MANIFEST: &str = ".manifest";
/// First line of a complete manifest.
pub const HEADER: &str = "# posture-opt output set";
/// First line of the manifest of a set still being written (a staging folder).
pub const HEADER_PARTIAL: &str = "# posture-opt output set, being written";

/// One entry of a folder, recursively, by its relative name (`/`-separated).
#[derive(Clone, Debug, PartialEq)]
enum Entry {
    File(u64),
    Dir,
    /// A symbolic link, device, FIFO or socket: never written by posture-opt.
    Other,
}

fn scan(dir: &Path) -> Result<BTreeMap<String, (PathBuf, Entry)>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).map_err(|e| Error::io(&d, e))? {
            let entry = entry.map_err(|e| Error::io(&d, e))?;
            let p = entry.path();
            let rel = p.strip_prefix(dir).unwrap_or(&p).to_string_lossy().to_string();
            let t = entry.file_type().map_err(|e| Error::io(&p, e))?;
            let kind = if t.is_dir() {
                stack.push(p.clone());
                Entry::Dir
            } else if t.is_file() {
                Entry::File(entry.metadata().map_err(|e| Error::io(&p, e))?.len())
            } else {
                Entry::Other
            };
            out.insert(rel, (p, kind));
        }
    }
    Ok(out)
}

fn fnv1a(path: &Path) -> Result<u64> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut buf = vec![0u8; 1 << 16];
    let mut h: u64 = 0xcbf29ce484222325;
    loop {
        let n = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            return Ok(h);
        }
        for b in &buf[..n] {
            h = (h ^ *b as u64).wrapping_mul(0x100000001b3);
        }
    }
}

/// The complete manifest of `dir`: the header, then every regular file (recursively, the manifest excepted) as
/// `name\tbytes\tfnv1a64`, sorted by name.
pub fn manifest(dir: &Path) -> Result<String> {
    let mut text = format!("{HEADER}\n");
    for (rel, (p, kind)) in scan(dir)? {
        if let (Entry::File(len), false) = (&kind, rel == MANIFEST) {
            text.push_str(&format!("{rel}\t{len}\t{:016x}\n", fnv1a(&p)?));
        }
    }
    Ok(text)
}

/// What a folder is to the output writer.
#[derive(Clone, Debug, PartialEq)]
pub enum Ownership {
    /// Nothing in it.
    Empty,
    /// A complete set it wrote, unchanged (files it listed may have been deleted since).
    Ours,
    /// A set still being written (a killed run's staging folder).
    Partial,
    /// Anything else; the reason names the first offending files.
    Foreign(String),
}

/// Up to three names of a list, then "and N more".
/// Control characters (a newline in a file name) are escaped, so that the message stays one line.
fn some(names: &[String]) -> String {
    let shown = |n: &String| -> String {
        n.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect()
    };
    let mut s = names.iter().take(3).map(shown).collect::<Vec<_>>().join(", ");
    if names.len() > 3 {
        s.push_str(&format!(" and {} more", names.len() - 3));
    }
    s
}

/// Largest `.manifest` read, bytes: a larger file of that name is not one of posture-opt's.
const MAX_MANIFEST_BYTES: u64 = 16 << 20;

/// The entries of `dir` itself (not recursively) by name, and the text of its `.manifest` when that is a regular
/// file of at most [`MAX_MANIFEST_BYTES`] (else empty: not a manifest of posture-opt).
fn top_level(dir: &Path) -> Result<(Vec<(String, Entry)>, String)> {
    let mut entries = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let t = entry.file_type().map_err(|e| Error::io(&entry.path(), e))?;
        let kind = match (t.is_dir(), t.is_file()) {
            (true, _) => Entry::Dir,
            (_, true) => Entry::File(entry.metadata().map_err(|e| Error::io(&entry.path(), e))?.len()),
            _ => Entry::Other,
        };
        entries.push((entry.file_name().to_string_lossy().to_string(), kind));
    }
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let text = match entries.iter().find(|(n, _)| n == MANIFEST) {
        Some((_, Entry::File(len))) if *len <= MAX_MANIFEST_BYTES => {
            std::fs::read_to_string(dir.join(MANIFEST)).unwrap_or_default()
        }
        _ => String::new(),
    };
    Ok((entries, text))
}

/// Whether `dir` (a real folder) is empty, a set posture-opt wrote (its manifest accounts for every entry, each
/// file's size and hash unchanged), one being written, or anything else. Only the folder itself is read when it
/// has no manifest of posture-opt, and only the sub-folders its manifest lists files in otherwise: a folder of the
/// user's (a home folder, a deep tree) is refused at once, whatever lies below it.
pub fn ownership(dir: &Path) -> Result<Ownership> {
    let (top, text) = top_level(dir)?;
    if top.is_empty() {
        return Ok(Ownership::Empty);
    }
    let mut lines = text.lines();
    match lines.next() {
        Some(HEADER_PARTIAL) => return Ok(Ownership::Partial),
        Some(HEADER) => {}
        _ => {
            let names: Vec<String> = top
                .iter()
                .map(|(n, k)| if *k == Entry::Dir { format!("{n}/") } else { n.clone() })
                .collect();
            return Ok(Ownership::Foreign(format!(
                "holds files posture-opt did not write ({}; no manifest of posture-opt)",
                some(&names)
            )));
        }
    }
    let mut listed: BTreeMap<&str, (u64, &str)> = BTreeMap::new();
    for l in lines {
        let f: Vec<&str> = l.split('\t').collect();
        if let [name, len, hash] = f[..] {
            listed.insert(name, (len.parse().unwrap_or(u64::MAX), hash));
        }
    }
    let is_parent = |rel: &str| listed.keys().any(|n| n.starts_with(&format!("{rel}/")));
    let (mut foreign, mut changed) = (Vec::new(), Vec::new());
    let mut stack = vec![(String::new(), top)];
    while let Some((prefix, entries)) = stack.pop() {
        for (name, kind) in entries {
            let rel = format!("{prefix}{name}");
            match kind {
                Entry::File(_) if rel == MANIFEST => {}
                Entry::File(len) => match listed.get(rel.as_str()) {
                    None => foreign.push(rel),
                    Some((l, h)) => {
                        if *l != len || format!("{:016x}", fnv1a(&dir.join(&rel))?) != *h {
                            changed.push(rel);
                        }
                    }
                },
                // Only a folder holding listed files is read; any other is foreign, unread.
                Entry::Dir if is_parent(&rel) => {
                    stack.push((format!("{rel}/"), top_level(&dir.join(&rel))?.0));
                }
                Entry::Dir => foreign.push(format!("{rel}/")),
                Entry::Other => foreign.push(rel),
            }
        }
    }
    foreign.sort();
    changed.sort();
    Ok(if !foreign.is_empty() {
        Ownership::Foreign(format!("holds files posture-opt did not write ({})", some(&foreign)))
    } else if !changed.is_empty() {
        Ownership::Foreign(format!(
            "holds files changed since posture-opt wrote them ({}: they differ from its .manifest)",
            some(&changed)
        ))
    } else {
        Ownership::Ours
    })
}

/// Deletes a complete set posture-opt wrote: only the files its manifest lists, the manifest, then the folders
/// left empty. Anything else stays (with its folder).
pub fn remove_listed(dir: &Path) -> Result<()> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).map_err(|e| Error::io(dir, e))?;
    let mut dirs = vec![dir.to_path_buf()];
    for l in text.lines().skip(1) {
        let name = Path::new(l.split('\t').next().unwrap_or(""));
        // Only names inside the folder (a manifest is a file anyone can edit).
        let inside = name.components().all(|c| matches!(c, std::path::Component::Normal(_)));
        if inside && !name.as_os_str().is_empty() {
            let p = dir.join(name);
            if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
                std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
            }
            let mut up = p.parent();
            while let Some(d) = up.filter(|d| *d != dir) {
                dirs.push(d.to_path_buf());
                up = d.parent();
            }
        }
    }
    std::fs::remove_file(dir.join(MANIFEST)).map_err(|e| Error::io(dir, e))?;
    dirs.sort_by_key(|d| std::cmp::Reverse(d.components().count()));
    dirs.dedup();
    for d in dirs {
        let _ = std::fs::remove_dir(&d);
    }
    Ok(())
}
