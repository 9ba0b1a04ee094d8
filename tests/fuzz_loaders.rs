//! Fuzzing (issue 14): random mutations of the bundled problem and model files, and random bytes, fed to the
//! problem and model loaders and, for problems that load, to the analyze pipeline (nominal projection, DRM,
//! DRMSI). The only acceptable outcomes are a value or a typed error; a panic fails the test. The case count is
//! bounded (default 256 per property); `PROPTEST_CASES=100000 cargo test --release --test fuzz_loaders` runs a
//! long campaign.

use posture_opt::manipulability::DrmWorkspace;
use posture_opt::model::Model;
use posture_opt::problem::Problem;
use proptest::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(root().join(rel)).unwrap()).unwrap()
}

/// Values that break things: zero, negatives, huge, tiny, wrong types.
fn nasty() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<f64>()
            .prop_filter("JSON numbers are finite", |v| v.is_finite())
            .prop_map(|v| serde_json::json!(v)),
        prop::sample::select(vec![0.0, -1.0, 1e300, -1e300, 1e-300, 1e6, 1e9, 1e19, 0.5, 2.0, 1e-9])
            .prop_map(|v| serde_json::json!(v)),
        any::<i64>().prop_map(|v| serde_json::json!(v)),
        any::<u32>().prop_map(|v| serde_json::json!(v)),
        ".{0,12}".prop_map(Value::String),
        any::<bool>().prop_map(Value::Bool),
        Just(Value::Null),
        Just(serde_json::json!([])),
        Just(serde_json::json!({})),
        Just(serde_json::json!([1.0, 2.0])),
    ]
}

/// Paths to every leaf and container of a document.
fn paths(v: &Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    out.push(prefix.clone());
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                prefix.push(k.clone());
                paths(c, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                prefix.push(i.to_string());
                paths(c, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn slot<'a>(v: &'a mut Value, path: &[String]) -> Option<&'a mut Value> {
    let mut cur = v;
    for k in path {
        cur = match cur {
            Value::Object(m) => m.get_mut(k)?,
            Value::Array(a) => a.get_mut(k.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Applies `mutations` (path selector, kind, value) to `doc`.
fn mutate(mut doc: Value, mutations: &[(prop::sample::Index, u8, Value)]) -> Value {
    for (ix, kind, val) in mutations {
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), &mut all);
        let p = ix.get(&all).clone();
        match kind % 3 {
            0 => {
                if let Some(s) = slot(&mut doc, &p) {
                    *s = val.clone();
                }
            }
            1 => {
                if let (Some((last, parent)), true) = (p.split_last(), !p.is_empty()) {
                    match slot(&mut doc, parent) {
                        Some(Value::Object(m)) => {
                            m.remove(last);
                        }
                        Some(Value::Array(a)) if !a.is_empty() => {
                            a.pop();
                        }
                        _ => {}
                    }
                }
            }
            _ => {
                if let Some(Value::Array(a)) = slot(&mut doc, &p) {
                    if let Some(first) = a.first().cloned() {
                        a.push(first);
                    }
                }
            }
        }
    }
    doc
}

fn mutations() -> impl Strategy<Value = Vec<(prop::sample::Index, u8, Value)>> {
    prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), nasty()), 1..4)
}

/// A loader's error is input (exit 2) or, for a model path a mutation broke, I/O (exit 1), on one line, and names
/// where: an input error starts with its file (`file`, or the model file it names) and a field, `FILE: FIELD: …`.
fn assert_clean_load_error(e: &posture_opt::Error, file: &str) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(!msg.contains('\n'), "not one line: {msg}");
    match e.exit_code() {
        1 => prop_assert!(matches!(e, posture_opt::Error::Io { .. }), "{msg}"),
        2 => {
            let parts: Vec<&str> = msg.splitn(3, ": ").collect();
            prop_assert!(parts.len() == 3 && !parts[1].is_empty(), "no FILE: FIELD: in {msg}");
            prop_assert!(parts[0] == file || parts[0].ends_with(".json"), "names no file: {msg}");
        }
        c => prop_assert!(false, "exit {c} from a loader: {msg}"),
    }
    Ok(())
}

/// Loads a problem and, if it loads, runs analyze's computation on its nominal: the nominal fails as input (2),
/// infeasible (3) or numerical (4), and a DRMSI is finite and ≥ 0 (a sum of volumes) or a numerical error.
fn load_and_analyze(text: &str, dir: &Path) -> Result<(), TestCaseError> {
    let pb = match Problem::from_json("fuzz.json", text, Some(dir)) {
        Ok(pb) => pb,
        Err(e) => return assert_clean_load_error(&e, "fuzz.json"),
    };
    let spec = match posture_opt::optimize::nominal(&pb.optimize_inputs()) {
        Ok((spec, _)) => spec,
        Err(e) => {
            prop_assert!(matches!(e.exit_code(), 2..=4), "{e}");
            return Ok(());
        }
    };
    let q = spec.to_q(&pb.model);
    if let Ok(mut ws) = DrmWorkspace::new(&pb.model, &pb.spec.index, &spec.contacts, &pb.file) {
        if let Ok(v) = ws.evaluate(&pb.model, &q) {
            prop_assert!(v.is_finite() && v >= 0.0, "DRMSI {v}");
        }
    }
    Ok(())
}

const PROBLEMS: [&str; 4] = [
    "problems/ladder.json",
    "problems/even.json",
    "problems/standing.json",
    "problems/arm4.json",
];

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_problems_load_or_fail_cleanly(which in 0..PROBLEMS.len(), m in mutations()) {
        let doc = mutate(read(PROBLEMS[which]), &m);
        load_and_analyze(&serde_json::to_string_pretty(&doc).unwrap(), &root().join("problems"))?;
    }

    #[test]
    fn mutated_models_load_or_fail_cleanly(m in mutations()) {
        let doc = mutate(read("problems/models/humanoid18.json"), &m);
        if let Err(e) = Model::from_json("fuzz_model.json", &doc.to_string()) {
            assert_clean_load_error(&e, "fuzz_model.json")?;
        }
    }

    #[test]
    fn random_text_fails_cleanly(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes);
        // Random text is never a problem or a model: both refuse it as input, naming the file.
        let e = Problem::from_json("fuzz.json", &text, None).err();
        prop_assert!(e.as_ref().is_some_and(|e| e.exit_code() == 2), "{e:?}");
        assert_clean_load_error(&e.unwrap(), "fuzz.json")?;
        let e = Model::from_json("fuzz_model.json", &text).err();
        prop_assert!(e.as_ref().is_some_and(|e| e.exit_code() == 2), "{e:?}");
        assert_clean_load_error(&e.unwrap(), "fuzz_model.json")?;
    }

    #[test]
    fn truncated_problems_fail_cleanly(cut in any::<prop::sample::Index>()) {
        let text = std::fs::read_to_string(root().join("problems/ladder.json")).unwrap();
        let n = cut.index(text.len() + 1);
        if let Some(t) = text.get(..n) {
            // A cut before the closing brace is malformed JSON; the whole file loads.
            match Problem::from_json("fuzz.json", t, None) {
                Ok(_) => prop_assert!(t.trim_end().ends_with('}'), "a truncated file loaded"),
                Err(e) => assert_clean_load_error(&e, "fuzz.json")?,
            }
        }
    }
}
