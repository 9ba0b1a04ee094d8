//! Studies in shards: the slices partition the grid, Slurm's variables map to shards, and the gain study merged
//! from three shards writes exactly the files of a single run.

use posture_opt::study::shard::Shard;
use std::path::Path;
use std::process::Command;

#[test]
fn shards_partition_the_runs_in_order() {
    for total in [0, 1, 5, 6, 17] {
        for count in 1..=7 {
            let mut next = 0;
            for index in 1..=count {
                let r = Shard { index, count }.range(total);
                assert_eq!(r.start, next, "{index}/{count} of {total}");
                assert!(r.len() <= total / count + 1);
                next = r.end;
            }
            assert_eq!(next, total);
        }
    }
    assert_eq!(Shard::parse("2/3", "t").unwrap(), Shard { index: 2, count: 3 });
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        assert!(Shard::parse(bad, "--shard").is_err(), "{bad}");
    }
}

#[test]
fn slurm_array_variables_give_the_shard() {
    let env = |id: &'static str, count: &'static str, min: Option<&'static str>| {
        move |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some(count.to_string()),
            "SLURM_ARRAY_TASK_MIN" => min.map(str::to_string),
            _ => None,
        }
    };
    // --array=0-2 (0-based ids) and --array=1-3 give the same shards.
    assert_eq!(
        Shard::from_env(env("0", "3", Some("0"))).unwrap(),
        Some(Shard { index: 1, count: 3 })
    );
    assert_eq!(
        Shard::from_env(env("2", "3", None)).unwrap(),
        Some(Shard { index: 3, count: 3 })
    );
    assert_eq!(
        Shard::from_env(env("1", "3", Some("1"))).unwrap(),
        Some(Shard { index: 1, count: 3 })
    );
    assert!(Shard::from_env(env("3", "3", Some("0"))).is_err());
    assert!(Shard::from_env(env("x", "3", None)).is_err());
    assert_eq!(Shard::from_env(|_| None).unwrap(), None);
}

fn run(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn gain_study_merged_from_three_shards_equals_the_single_run() {
    let dir = std::env::temp_dir().join(format!("posture-opt-shards-{}", std::process::id()));
    let d = |s: &str| dir.join(s).display().to_string();
    run(&["study", "problems/gain-study.json", "--quiet", "--out", &d("single")]);
    for i in 1..=3 {
        let shard = format!("{i}/3");
        run(&[
            "study",
            "problems/gain-study.json",
            "--quiet",
            "--shard",
            &shard,
            "--out",
            &d(&format!("s{i}")),
        ]);
    }
    run(&["study", "merge", &d("s2"), &d("s3"), &d("s1"), "--out", &d("merged")]);
    let mut names: Vec<String> = std::fs::read_dir(dir.join("single"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.contains(&"study.csv".to_string()) && names.contains(&"run_005.json".to_string()));
    assert!(names.iter().any(|n| n.ends_with(".png")), "{names:?}");
    let merged = std::fs::read_dir(dir.join("merged")).unwrap().count();
    assert_eq!(merged, names.len());
    for n in &names {
        let a = std::fs::read(dir.join("single").join(n)).unwrap();
        let b = std::fs::read(Path::new(&dir).join("merged").join(n)).unwrap();
        assert!(a == b, "{n} differs between the single run and the merge");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A walk without surface contact has NaN surface means; shard.json holds them as `null`, and `study merge` used
/// to refuse the shard ("records[0].metrics.value.drmsi_surface_mean: invalid type: null, expected f64").
#[test]
fn a_nan_metric_written_as_null_in_a_shard_reads_back_as_nan() {
    use posture_opt::simulate::metrics::WalkMetrics;
    let m = WalkMetrics {
        drmsi_mean: 903.77,
        drmsi_surface_mean: f64::NAN,
        drmsi_window_surface_mean: f64::NAN,
        head_sag_surface_mean: f64::NAN,
        waist_height_surface_mean: f64::NAN,
        head_error_rms: 1.3e-4,
        zmp_margin_min: 0.097,
    };
    let text = serde_json::to_string(&m).unwrap();
    assert!(text.contains("\"drmsi_surface_mean\":null"), "{text}");
    let back: WalkMetrics = serde_json::from_str(&text).unwrap();
    assert_eq!(back.drmsi_mean, 903.77);
    assert_eq!(back.zmp_margin_min, 0.097);
    assert!(back.drmsi_surface_mean.is_nan() && back.waist_height_surface_mean.is_nan());
}
