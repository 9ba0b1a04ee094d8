//! Keeps the crate's layering true (docs/architecture.md): every `crate::<module>` reference in the library's code
//! goes from a top-level module to one in a lower layer (or beside it), the module graph has no cycle, no two files
//! of one folder import each other around a circle, and no file in `src/` is over 400 lines. Reads the sources with
//! std::fs only.
//!
//! What counts: `crate::<top-level module>` in code, per file of the library (`src/main.rs` and `src/cli/` are the
//! binary, outside it). Comments (doc links included) and `#[cfg(test)]` code (from that line to the end of the file)
//! do not count, nor `use super::…`. `crate::Error`, `crate::Result` and `crate::Model` are the root re-exports of
//! `error` and `model`.
//!

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, bottom to top; modules in one entry sit beside each other (an edge between them is allowed, a cycle
/// is not).
const LAYERS: &[&[&str]] = &[
    &["error", "json_keys"],
    &["model"],
    &["terrain"],
    &["dynamics"],
    &["posture"],
    &["manipulability"],
    &["optimize"],
    &["gait"],
    &["simulate"],
    &["study"],
    &["report"],
    &["problem", "schema"],
    &["scenario"],
];

/// Longest file in `src/`, lines.
const MAX_LINES: usize = 400;

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The top-level module a library file belongs to (`src/report/stick.rs` → `report`); `None` for the crate root
/// and the binary.
fn module_of(rel: &Path) -> Option<String> {
    let first = rel.components().next()?.as_os_str().to_str()?.to_string();
    let m = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (!["lib", "main", "cli"].contains(&m.as_str())).then_some(m)
}

/// The line without its `//` comment (a `//` inside a string literal is kept).
fn code_of(line: &str) -> &str {
    let mut in_str = false;
    let b = line.as_bytes();
    for i in 0..b.len() {
        match b[i] {
            b'"' if i == 0 || b[i - 1] != b'\\' => in_str = !in_str,
            b'/' if !in_str && b.get(i + 1) == Some(&b'/') => return &line[..i],
            _ => {}
        }
    }
    line
}

/// The top-level module each `crate::` path on a line of code names.
fn targets(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // `my_crate::`, not the crate root
        }
        let ident: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let m = match ident.as_str() {
            "Error" | "Result" => "error".to_string(),
            "Model" => "model".to_string(),
            _ => ident,
        };
        if !m.is_empty() {
            out.push(m);
        }
    }
    out
}

/// An edge of the module graph and where it is: (from, to) → [(file, line number, line)].
type Edges = BTreeMap<(String, String), Vec<(String, usize, String)>>;

fn edges() -> Edges {
    let root = src();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let top: BTreeSet<String> = files
        .iter()
        .filter_map(|p| module_of(p.strip_prefix(&root).unwrap()))
        .collect();
    let mut edges = Edges::new();
    for p in &files {
        let rel = p.strip_prefix(&root).unwrap();
        let Some(from) = module_of(rel) else { continue };
        let text = std::fs::read_to_string(p).unwrap();
        for (n, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("#[cfg(test)]") {
                break;
            }
            for to in targets(code_of(line)) {
                if to != from && top.contains(&to) {
                    let at = (format!("src/{}", rel.display()), n + 1, line.trim().to_string());
                    edges.entry((from.clone(), to)).or_default().push(at);
                }
            }
        }
    }
    edges
}

fn show(at: &[(String, usize, String)]) -> String {
    at.iter()
        .map(|(f, n, l)| format!("    {f}:{n}: {l}"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_module_has_a_layer() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let unplaced: BTreeSet<String> = files
        .iter()
        .filter_map(|p| module_of(p.strip_prefix(src()).unwrap()))
        .filter(|m| rank(m).is_none())
        .collect();
    assert!(
        unplaced.is_empty(),
        "top-level modules missing from LAYERS: {unplaced:?}"
    );
}

#[test]
fn the_module_graph_has_no_cycle() {
    let edges = edges();
    let mut graph: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        graph.entry(a).or_default().insert(b);
    }
    let reaches = |from: &str, to: &str| {
        let (mut seen, mut stack) = (BTreeSet::new(), vec![from]);
        while let Some(x) = stack.pop() {
            if x == to {
                return true;
            }
            if seen.insert(x) {
                stack.extend(graph.get(x).into_iter().flatten().copied());
            }
        }
        false
    };
    let cycles: Vec<String> = edges
        .iter()
        .filter(|((a, b), _)| reaches(b, a))
        .map(|((a, b), at)| format!("{a} -> {b} (and back) at\n{}", show(at)))
        .collect();
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

#[test]
fn every_import_goes_down_the_layers() {
    let upward: Vec<String> = edges()
        .iter()
        .filter(|((a, b), _)| match (rank(a), rank(b)) {
            (Some(ra), Some(rb)) => rb > ra,
            _ => true,
        })
        .map(|((a, b), at)| format!("{a} -> {b} goes up at\n{}", show(at)))
        .collect();
    assert!(
        upward.is_empty(),
        "imports against the layer order (docs/architecture.md):\n{}",
        upward.join("\n")
    );
}

#[test]
fn no_source_file_is_over_400_lines() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).unwrap().lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", p.strip_prefix(src()).unwrap().display()))
        })
        .collect();
    assert!(long.is_empty(), "files over {MAX_LINES} lines: {long:?}");
}

/// The library's code of a file: comments removed, up to its `#[cfg(test)]` line.
fn code_text(p: &Path) -> String {
    let text = std::fs::read_to_string(p).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        out.push_str(code_of(line));
        out.push('\n');
    }
    out
}

fn ident_at(s: &str) -> String {
    s.trim_start()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The first identifier of each item of a `use` group, `a::X, b::{Y, Z}}` → [a, b] (`s` starts after the `{`).
fn group_heads(s: &str) -> Vec<String> {
    let (mut depth, mut heads, mut at_item) = (0usize, Vec::new(), true);
    for (i, c) in s.char_indices() {
        if at_item && !c.is_whitespace() {
            heads.push(ident_at(&s[i..]));
            at_item = false;
        }
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            ',' if depth == 0 => at_item = true,
            _ => {}
        }
    }
    heads
}

/// The names that follow `prefix::` in `code` (`super::walk::run` → walk; `super::{a::X, b}` → a, b).
fn names_after(code: &str, prefix: &str) -> Vec<String> {
    let pat = format!("{prefix}::");
    let mut out = Vec::new();
    for (i, _) in code.match_indices(&pat) {
        let before = code[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &code[i + pat.len()..];
        match rest.strip_prefix('{') {
            Some(group) => out.extend(group_heads(group)),
            None => out.push(ident_at(rest)),
        }
    }
    out
}

/// The file-to-file edges inside one folder `dir` (`src/simulate`): a file naming a sibling through `super::` or
/// the folder's `crate::` path, or an item its mod.rs re-exports from that sibling. mod.rs itself is not a node.
fn folder_edges(dir: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).collect();
    let stem = |p: &Path| p.file_stem().unwrap().to_string_lossy().to_string();
    let files: Vec<&PathBuf> = entries
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "rs") && !p.ends_with("mod.rs"))
        .collect();
    let names: BTreeSet<String> = entries
        .iter()
        .filter(|p| p.is_dir() || files.contains(p))
        .map(|p| stem(p))
        .collect();
    let mut reexported = BTreeMap::new();
    if let Ok(text) = std::fs::read_to_string(dir.join("mod.rs")) {
        for line in text.lines().map(code_of) {
            let Some(path) = line.trim().strip_prefix("pub use ") else {
                continue;
            };
            let path = path.strip_prefix("self::").unwrap_or(path);
            let head = ident_at(path);
            if names.contains(&head) {
                for item in path[head.len()..].split(|c: char| !(c.is_alphanumeric() || c == '_')) {
                    reexported.entry(item.to_string()).or_insert_with(|| head.clone());
                }
            }
        }
    }
    let crate_path = format!("crate::{}", dir.strip_prefix(src()).unwrap().display()).replace('/', "::");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let (from, code) = (stem(f), code_text(f));
        let mut named = names_after(&code, "super");
        named.extend(names_after(&code, &crate_path));
        for n in named {
            let to = if names.contains(&n) {
                Some(&n)
            } else {
                reexported.get(&n)
            };
            if let Some(to) = to.filter(|t| **t != from) {
                graph.entry(from.clone()).or_default().insert(to.clone());
            }
        }
    }
    graph
}

/// No two files of one folder import each other, directly or around a circle (`walk.rs → walk_loop.rs →
/// walk.rs` hid from the module test, which sees only top-level modules): within a folder, too, the files form
/// layers.
#[test]
fn no_circle_between_the_files_of_a_folder() {
    let mut dirs = Vec::new();
    let mut stack = vec![src()];
    while let Some(d) = stack.pop() {
        for p in std::fs::read_dir(&d).unwrap().flatten().map(|e| e.path()) {
            if p.is_dir() {
                stack.push(p.clone());
                dirs.push(p);
            }
        }
    }
    let mut circles = Vec::new();
    for d in &dirs {
        let g = folder_edges(d);
        let reaches = |from: &str, to: &str| {
            let (mut seen, mut stack) = (BTreeSet::new(), vec![from.to_string()]);
            while let Some(x) = stack.pop() {
                if x == to {
                    return true;
                }
                if seen.insert(x.clone()) {
                    stack.extend(g.get(&x).into_iter().flatten().cloned());
                }
            }
            false
        };
        for (a, tos) in &g {
            for b in tos.iter().filter(|b| reaches(b, a)) {
                let rel = d.strip_prefix(src()).unwrap().display();
                circles.push(format!("src/{rel}: {a}.rs -> {b}.rs -> … -> {a}.rs"));
            }
        }
    }
    assert!(
        circles.is_empty(),
        "circles between the files of a folder:\n{}",
        circles.join("\n")
    );
}
