//! Studies: deterministic regardless of the thread count, and the README's paper table is regenerated from the
//! studies' CSV output (fails when the README is stale).

use posture_opt::problem::Problem;
use posture_opt::study;
use std::path::Path;

fn study_csv(file: &str, threads: usize) -> String {
    study_csv_with(file, threads, &[])
}

fn study_csv_with(file: &str, threads: usize, set: &[String]) -> String {
    let path = Path::new(file);
    let pb = Problem::load_with(path, set).unwrap();
    let runs = study::expand(&pb.spec.study, &pb.spec.simulation.gains);
    let results = study::run_all(&runs, threads, &|| {}, &|ov, which| {
        Problem::study_point(path, set, ov, which)
    })
    .unwrap();
    study::csv(&results)
}

/// The same grid on one and on two threads gives byte-identical CSV, and every run walked its 8 steps.
#[test]
fn gain_study_is_identical_on_one_and_two_threads() {
    let one = study_csv("problems/gain-study.json", 1);
    let two = study_csv("problems/gain-study.json", 2);
    assert_eq!(one, two);
    let rows = study::parse_csv(&one);
    assert_eq!(rows.len(), 6, "3 gain sets × 2 postures");
    for r in &rows {
        // The study runs at the defaults (visual_lifting mode, issue 21: the designed posture walks all 8 steps).
        assert!(r.ok && !r.fell && r.steps_completed == 8, "{r:?}");
        let (v, n) = (r.walk.value, r.walk.noise);
        assert!(v.drmsi_mean.is_finite() && v.drmsi_mean > 0.0);
        // The dt-vs-dt/2 noise is measured (finite, not zero) and small against the value.
        assert!(n.drmsi_mean > 0.0 && n.drmsi_mean < 5e-2 * v.drmsi_mean, "{r:?}");
        assert!(
            n.waist_height_surface_mean.is_finite() && n.waist_height_surface_mean < 1e-3,
            "{r:?}"
        );
    }
}

/// The README table is exactly what the two studies' CSVs produce, at the defaults and over the servo sweep
/// (`study::SERVO_SWEEP`). Ignored in `cargo test` (4 × 9 walks with their dt/2 reruns: minutes unoptimised);
/// `.ci/run` runs it in release.
#[test]
#[ignore]
fn readme_paper_table_matches_the_studies() {
    let table = study::paper_table_from(&|file, set| study_csv_with(file, 0, set));
    let readme = std::fs::read_to_string("README.md").unwrap();
    let current = study::marked(&readme).expect("README.md has the paper-table markers");
    assert_eq!(
        current,
        table.trim(),
        "README.md is stale; regenerate with `cargo run --release --example paper_studies -- --write-readme`"
    );
}

#[test]
fn grid_expands_in_a_fixed_order() {
    let spec = study::StudySpec {
        gains: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
        rises: vec![0.0, 0.02],
        postures: vec!["nominal".into(), "optimal".into()],
        fields: [("gait.step_length".to_string(), vec![0.2, 0.3])].into_iter().collect(),
    };
    let runs = study::expand(&spec, &[]);
    assert_eq!(runs.len(), 2 * 2 * 2 * 2);
    assert_eq!(runs[0].overrides(), ["terrain.rise=0", "gait.step_length=0.2"]);
    assert_eq!((runs[1].posture.as_str(), runs[1].gain), ("nominal", [4.0, 5.0, 6.0]));
    assert_eq!(runs[2].posture, "optimal");
    assert_eq!(runs[4].overrides(), ["terrain.rise=0", "gait.step_length=0.3"]);
    assert_eq!(runs[15].overrides(), ["terrain.rise=0.02", "gait.step_length=0.3"]);
    assert!(runs.iter().enumerate().all(|(i, r)| r.index == i));
}
