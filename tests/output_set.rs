//! The output-set writer (issue 24, `scenario::staging`): it replaces only a folder it can prove it wrote, deletes
//! only its own leftovers, holds an OS lock, and a failed write leaves the folder as it was.

use posture_opt::scenario::staging::{manifest, write_set, OutputSet, MANIFEST};
use posture_opt::Error;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-output-set-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `files` (name, text) as a set into `out`.
fn set(out: &Path, files: &[(&str, &str)]) -> posture_opt::Result<Vec<PathBuf>> {
    write_set(out, |stage| {
        for (n, t) in files {
            std::fs::write(stage.join(n), t).unwrap();
        }
        Ok(files.iter().map(|(n, _)| stage.join(n)).collect())
    })
}

/// Every entry of `dir` (recursively) with its contents ("<dir>" for a folder), sorted.
fn snapshot(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().display().to_string();
            if p.is_dir() {
                stack.push(p);
                out.push((rel, "<dir>".into()));
            } else {
                out.push((rel, std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

fn assert_refused(e: Error, needle: &str) {
    assert_eq!(e.exit_code(), 1, "{e}");
    assert!(e.to_string().contains(needle), "{needle:?} not in {e}");
}

#[test]
fn a_folder_of_user_files_with_a_summary_json_is_refused_and_left_untouched() {
    let d = tmp("user");
    let proj = d.join("proj");
    std::fs::create_dir_all(proj.join("src")).unwrap();
    std::fs::write(proj.join("summary.json"), "{}").unwrap();
    std::fs::write(proj.join("thesis.tex"), "draft").unwrap();
    let before = snapshot(&d);
    let e = set(&proj, &[("summary.json", "new")]).unwrap_err();
    assert_refused(
        e,
        "did not write (src/, summary.json, thesis.tex; no manifest of posture-opt)",
    );
    assert_eq!(snapshot(&d), before);
}

#[test]
fn user_folders_named_like_old_leftovers_are_neither_deleted_nor_renamed() {
    let d = tmp("lookalike");
    for n in [
        ".res.staging-notes",
        ".res.old-2025-backup",
        ".res.posture-opt-stage.123",
    ] {
        std::fs::create_dir_all(d.join(n)).unwrap();
        std::fs::write(d.join(n).join("notes.txt"), n).unwrap();
    }
    let before = snapshot(&d);
    set(&d.join("res"), &[("a.csv", "1")]).unwrap();
    let mut after = snapshot(&d);
    after.retain(|(n, _)| !n.starts_with("res"));
    assert_eq!(after, before);
    assert_eq!(names(&d.join("res")), [MANIFEST, "a.csv"]);
}

#[test]
fn an_own_set_is_replaced_whole_without_stale_files_or_leftovers() {
    let d = tmp("replace");
    let out = d.join("out");
    set(&out, &[("a.csv", "1"), ("b.csv", "2")]).unwrap();
    assert_eq!(names(&out), [MANIFEST, "a.csv", "b.csv"]);
    let files = set(&out, &[("c.csv", "3")]).unwrap();
    assert_eq!(files, [out.join("c.csv")]);
    assert_eq!(names(&out), [MANIFEST, "c.csv"]);
    let m = std::fs::read_to_string(out.join(MANIFEST)).unwrap();
    assert_eq!(manifest(&out).unwrap(), m);
    assert_eq!(m.lines().count(), 2, "{m}");
    assert!(m.lines().nth(1).unwrap().starts_with("c.csv\t1\t"), "{m}");
    assert_eq!(names(&d), ["out"], "leftovers beside the folder");
}

#[test]
fn an_own_set_with_an_edited_file_is_refused() {
    let d = tmp("edited");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    std::fs::write(out.join("a.csv"), "my edit").unwrap();
    let e = set(&out, &[("a.csv", "2")]).unwrap_err();
    assert_refused(e, "changed since posture-opt wrote them (a.csv");
    assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "my edit");
}

#[test]
fn an_own_set_with_an_added_file_or_folder_is_refused() {
    let d = tmp("added");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    std::fs::create_dir(out.join("src")).unwrap();
    let e = set(&out, &[("a.csv", "2")]).unwrap_err();
    assert_refused(e, "did not write (src/)");
    assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "1");
}

#[test]
fn a_failed_write_leaves_the_old_set_and_nothing_beside_it() {
    let d = tmp("fail");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    let before = snapshot(&d);
    let e = write_set(&out, |stage| {
        std::fs::write(stage.join("half.csv"), "x").unwrap();
        Err(Error::Numerical("disk full".into()))
    })
    .unwrap_err();
    assert_eq!(e.exit_code(), 4);
    assert_eq!(snapshot(&d), before);
}

#[test]
fn leftovers_of_killed_runs_are_deleted_and_a_parked_set_put_back() {
    let d = tmp("leftovers");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    // A run killed while writing: its staging folder says "being written".
    let stage = d.join(".out.posture-opt-stage.999999");
    std::fs::create_dir(&stage).unwrap();
    std::fs::write(stage.join(MANIFEST), "# posture-opt output set, being written\n").unwrap();
    std::fs::write(stage.join("half.csv"), "x").unwrap();
    // A run killed between the two renames of the fallback swap: the old set parked, no folder.
    std::fs::rename(&out, d.join(".out.posture-opt-old.999998")).unwrap();
    let lock = OutputSet::acquire(&out).unwrap();
    assert_eq!(names(&out), [MANIFEST, "a.csv"]);
    assert!(!stage.exists());
    drop(lock);
    assert_eq!(names(&d), ["out"]);
}

#[test]
fn a_second_writer_is_refused_while_the_lock_is_held_and_a_stale_lock_file_blocks_nothing() {
    let d = tmp("lock");
    let out = d.join("o");
    // A lock file left by a killed run (or any text): the kernel lock, not its content, decides.
    std::fs::write(d.join(".o.posture-opt.lock"), "1").unwrap();
    let held = OutputSet::acquire(&out).unwrap();
    let e = OutputSet::acquire(&out).unwrap_err();
    assert_refused(e, "another posture-opt run");
    held.write(|_| Ok(Vec::new())).unwrap();
    drop(held);
    assert!(!d.join(".o.posture-opt.lock").exists());
    set(&out, &[("a.csv", "1")]).unwrap();
}

#[test]
fn a_symlink_out_is_followed_and_stays_a_symlink() {
    let d = tmp("symlink");
    let real = d.join("real");
    set(&real, &[("a.csv", "1")]).unwrap();
    std::os::unix::fs::symlink(&real, d.join("link")).unwrap();
    set(&d.join("link"), &[("b.csv", "2")]).unwrap();
    assert!(std::fs::symlink_metadata(d.join("link"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(names(&real), [MANIFEST, "b.csv"]);
}

#[test]
fn dot_dot_after_a_missing_folder_is_refused_without_creating_it() {
    let d = tmp("dotdot");
    let e = set(&d.join("nothere/../x1"), &[("a.csv", "1")]).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    assert!(e.to_string().contains("does not exist"), "{e}");
    assert!(names(&d).is_empty(), "{:?}", names(&d));
}

#[test]
fn a_file_at_the_output_path_is_refused() {
    let d = tmp("file");
    std::fs::write(d.join("out"), "mine").unwrap();
    let e = set(&d.join("out"), &[("a.csv", "1")]).unwrap_err();
    assert_refused(e, "not a folder");
    assert_eq!(std::fs::read_to_string(d.join("out")).unwrap(), "mine");
}

#[test]
fn a_manifest_naming_files_outside_its_folder_deletes_nothing_outside() {
    let d = tmp("escape");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    std::fs::write(d.join("victim.txt"), "keep").unwrap();
    let m = std::fs::read_to_string(out.join(MANIFEST)).unwrap();
    std::fs::write(out.join(MANIFEST), format!("{m}../victim.txt\t4\t0\n")).unwrap();
    set(&out, &[("b.csv", "2")]).unwrap();
    assert_eq!(std::fs::read_to_string(d.join("victim.txt")).unwrap(), "keep");
    assert_eq!(names(&out), [MANIFEST, "b.csv"]);
}

#[test]
fn a_user_folder_deeper_than_path_max_is_refused_naming_its_files_without_walking_it() {
    let d = tmp("deep");
    let proj = d.join("proj");
    std::fs::create_dir_all(&proj).unwrap();
    std::fs::write(proj.join("thesis.tex"), "draft").unwrap();
    // 301 nested folders of 24 characters (7,500 bytes of path, beyond PATH_MAX): two chains of 150, each
    // within PATH_MAX, the second moved into the first. Walking it by absolute paths failed with "File name too
    // long" instead of the refusal.
    let chain: PathBuf = std::iter::repeat_n("dddddddddddddddddddddddd", 150).collect();
    std::fs::create_dir_all(proj.join(&chain)).unwrap();
    std::fs::create_dir_all(d.join("y").join(&chain)).unwrap();
    std::fs::rename(d.join("y"), proj.join(&chain).join("y")).unwrap();
    let before = names(&proj);
    let e = set(&proj, &[("summary.json", "new")]).unwrap_err();
    let msg = e.to_string();
    assert_refused(
        e,
        "did not write (dddddddddddddddddddddddd/, thesis.tex; no manifest of posture-opt)",
    );
    assert!(msg.len() < 600 && !msg.contains('\n'), "{msg}");
    assert_eq!(names(&proj), before);
    assert!(proj.join("dddddddddddddddddddddddd/dddddddddddddddddddddddd").is_dir());
}

#[test]
fn a_file_name_with_a_newline_is_named_on_one_line() {
    let d = tmp("newline");
    let proj = d.join("proj");
    std::fs::create_dir_all(&proj).unwrap();
    std::fs::write(proj.join("notes\nfinal.txt"), "mine").unwrap();
    let e = set(&proj, &[("summary.json", "new")]).unwrap_err();
    assert!(!e.to_string().contains('\n'), "{e}");
    assert_refused(e, "did not write (notes\\nfinal.txt;");
    assert_eq!(std::fs::read_to_string(proj.join("notes\nfinal.txt")).unwrap(), "mine");
}

#[test]
fn a_private_output_folder_stays_private_when_its_set_is_replaced() {
    use std::os::unix::fs::PermissionsExt;
    let d = tmp("mode");
    let out = d.join("out");
    set(&out, &[("a.csv", "1")]).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o700)).unwrap();
    set(&out, &[("a.csv", "2")]).unwrap();
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o700, "the replaced folder's mode was {mode:o}");
    assert_eq!(std::fs::read_to_string(out.join("a.csv")).unwrap(), "2");
}

#[test]
fn an_output_under_a_regular_file_is_refused_saying_it_is_not_a_folder() {
    let d = tmp("under-file");
    std::fs::write(d.join("f"), "mine").unwrap();
    let e = set(&d.join("f/x/res"), &[("a.csv", "1")]).unwrap_err();
    assert_refused(e, "f: is not a folder, so ");
    assert_eq!(std::fs::read_to_string(d.join("f")).unwrap(), "mine");
    assert_eq!(names(&d), ["f"]);
}
