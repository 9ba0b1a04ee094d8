//! The shipped schemas (`schemas/*.schema.json`) are the ones `posture-opt schema` prints (kept in sync), every
//! bundled problem and model validates against them, a `"$schema"` key is accepted, and the schema rejects what
//! the loader rejects structurally (an unknown field, a wrong type).

use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn schema(kind: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(root().join(format!("schemas/{kind}.schema.json"))).unwrap()).unwrap()
}

#[test]
fn shipped_schemas_match_the_generated_ones() {
    for kind in ["problem", "model"] {
        let shipped = std::fs::read_to_string(root().join(format!("schemas/{kind}.schema.json"))).unwrap();
        let generated = posture_opt::schema::schema_json(kind).unwrap();
        assert!(
            shipped == generated,
            "schemas/{kind}.schema.json is stale: run `posture-opt schema {kind} > schemas/{kind}.schema.json`"
        );
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["schema", "problem"])
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        posture_opt::schema::schema_json("problem").unwrap()
    );
}

#[test]
fn every_bundled_problem_and_model_validates() {
    let problem = jsonschema::validator_for(&schema("problem")).unwrap();
    let model = jsonschema::validator_for(&schema("model")).unwrap();
    let mut n = 0;
    for (dir, v) in [("problems", &problem), ("problems/models", &model)] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json") {
                let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
                let errors: Vec<String> = v.iter_errors(&doc).map(|e| e.to_string()).collect();
                assert!(errors.is_empty(), "{}: {errors:?}", p.display());
                n += 1;
            }
        }
    }
    assert!(n >= 8, "only {n} files checked");
}

#[test]
fn schema_rejects_unknown_fields_and_wrong_types_and_accepts_dollar_schema() {
    let problem = jsonschema::validator_for(&schema("problem")).unwrap();
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("problems/ladder.json")).unwrap()).unwrap();
    doc["$schema"] = "../schemas/problem.schema.json".into();
    assert!(problem.is_valid(&doc));
    let text = serde_json::to_string(&doc).unwrap();
    let pb = posture_opt::problem::Problem::from_json("ladder.json", &text, Some(&root().join("problems")));
    assert!(pb.is_ok(), "{:?}", pb.err());
    let mut bad = doc.clone();
    bad["terrain"]["rise_typo"] = 0.02.into();
    assert!(!problem.is_valid(&bad));
    let mut bad = doc.clone();
    bad["gait"]["steps"] = "eight".into();
    assert!(!problem.is_valid(&bad));
}
