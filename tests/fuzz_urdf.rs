//! Fuzzing the URDF importer (issue 24): the stored TALOS URDF with one number replaced by a hostile value (NaN,
//! infinities, 1e308, negatives, garbage), truncated at a random byte, or with a random element duplicated, is
//! imported as the CLI does (`import_urdf_str`, then the standing check). The only acceptable outcomes are a model or
//! an input error (exit 2) on one line naming the file; a panic or another class fails the test. The case count is
//! bounded (default 256 per property; `PROPTEST_CASES` raises it).

use posture_opt::model::import::{import_urdf_str, ImportOptions};
use proptest::prelude::*;
use std::path::PathBuf;

const FILE: &str = "talos.urdf";

fn talos() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/talos/talos_reduced_box.urdf");
    std::fs::read_to_string(p).unwrap()
}

/// Byte ranges of every number inside a quoted attribute value.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut in_quote = false;
    let mut start = None;
    for (i, &c) in b.iter().enumerate() {
        if c == b'"' {
            in_quote = !in_quote;
        }
        let numeric = in_quote && (c.is_ascii_digit() || b".-+eE".contains(&c));
        match (numeric, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if b[s..i].iter().any(|d| d.is_ascii_digit()) {
                    out.push((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Imports as `posture-opt import urdf` does; checks the outcome's class.
fn import_cleanly(text: &str) -> Result<(), TestCaseError> {
    let r = import_urdf_str(FILE, text, &ImportOptions::default())
        .and_then(|imp| posture_opt::dynamics::check_standing(&imp.model).map(|_| imp));
    if let Err(e) = r {
        let msg = e.to_string();
        prop_assert_eq!(e.exit_code(), 2, "{}", msg);
        prop_assert!(
            msg.contains(FILE) || msg.contains("urdf"),
            "names neither the file nor the URDF: {}",
            msg
        );
        prop_assert_eq!(msg.lines().count(), 1, "{}", msg);
    }
    Ok(())
}

fn hostile() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "nan", "inf", "-inf", "1e308", "-1e308", "1e-308", "0", "-1", "-0", "1e19", "abc", "", "1 2", "--1",
    ])
}

proptest! {
    #[test]
    fn a_urdf_with_one_hostile_number_imports_or_fails_as_input(k in any::<prop::sample::Index>(), v in hostile()) {
        let text = talos();
        let spots = numbers(&text);
        let (s, e) = spots[k.index(spots.len())];
        import_cleanly(&format!("{}{v}{}", &text[..s], &text[e..]))?;
    }

    #[test]
    fn a_truncated_urdf_fails_as_input(cut in any::<prop::sample::Index>()) {
        let text = talos();
        let mut at = cut.index(text.len());
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        import_cleanly(&text[..at])?;
    }

    #[test]
    fn a_urdf_with_a_duplicated_element_imports_or_fails_as_input(k in any::<prop::sample::Index>()) {
        let text = talos();
        let starts: Vec<usize> = text.match_indices("\n  <").map(|(i, _)| i).collect();
        let i = k.index(starts.len() - 1);
        let (a, b) = (starts[i], starts[i + 1]);
        import_cleanly(&format!("{}{}{}", &text[..b], &text[a..b], &text[b..]))?;
    }
}
