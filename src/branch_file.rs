//! Branch files as the commands read and write them: read with one clear error per cause
//! and checked for consistency, written through [`crate::output`].

use std::path::Path;

use anyhow::{bail, Result};
use continuation::Branch;

use crate::output::Destination;

/// Reads the branch file at `path` and checks that its points agree with its header
/// ([`Branch::check_consistency`]); every error names the file.
pub fn read(path: &Path) -> Result<Branch> {
    let shown = path.display();
    if path.is_dir() {
        bail!("{shown}: is a folder, not a branch file");
    }
    let branch = Branch::read(path)?;
    branch
        .check_consistency()
        .map_err(|e| anyhow::anyhow!("{shown}: {e}"))?;
    Ok(branch)
}

/// Writes `branch` as JSON to `destination`; a number JSON cannot hold is refused before
/// anything is written. A file gets exactly the bytes of [`Branch::write`]; standard
/// output ends the text with a newline.
pub fn write(branch: &Branch, destination: &Destination) -> Result<()> {
    branch.check_finite(&destination.describe())?;
    let mut text = branch.to_json();
    if *destination == Destination::Stdout {
        text.push('\n');
    }
    crate::output::write(destination, text.as_bytes())
}

/// Fuzz target for the branch-file reader, as a property test inside `cargo test`: a real
/// branch file (Duffing's folds, with eigenvalues and normal forms) mutated as text and as
/// JSON is either refused with an error naming the file or read, checked and then
/// exported and summarised, never a panic. By default a few thousand cases (seconds);
/// longer with, e.g., `PROPTEST_CASES=100000 cargo test --bin bifurcar branch_file`.
#[cfg(test)]
mod fuzz {
    use std::sync::OnceLock;

    use continuation::Equilibria;
    use proptest::prelude::*;
    use serde_json::Value;

    use crate::output::Destination;

    /// Cases per target: `PROPTEST_CASES`, else `default`.
    fn cases(default: u32) -> u32 {
        std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    }

    /// A short Duffing branch over both folds, as branch JSON.
    fn sample() -> &'static str {
        static TEXT: OnceLock<String> = OnceLock::new();
        TEXT.get_or_init(|| {
            let problem = crate::registry::find("duffing").unwrap();
            let branch = Equilibria::new(problem.as_ref(), "sigma")
                .bounds(-1.0, 3.0)
                .ds_max(0.2)
                .run()
                .unwrap();
            assert!(branch.special_points.len() >= 2);
            branch.to_json()
        })
    }

    /// Reads `text` as [`super::read`] does after the file is read, then uses the branch
    /// as `export` and `continue`'s summary do.
    fn exercise(text: &str) -> Result<(), TestCaseError> {
        let branch = match continuation::Branch::from_json(text, "fuzz.json") {
            Ok(branch) => branch,
            Err(e) => {
                prop_assert!(e.to_string().starts_with("fuzz.json: "), "{e}");
                return Ok(());
            }
        };
        if branch.check_consistency().is_ok() {
            let _ = crate::commands::export::to_csv(&branch);
            let _ = crate::summary::summary(&branch, &Destination::Stdout);
        }
        Ok(())
    }

    /// A JSON value to put in place of another.
    fn replacement() -> impl Strategy<Value = Value> {
        prop_oneof![
            Just(Value::Null),
            Just(serde_json::json!(1e308)),
            Just(serde_json::json!(-1)),
            Just(serde_json::json!(0)),
            Just(serde_json::json!(u64::MAX)),
            Just(serde_json::json!("x")),
            Just(serde_json::json!([])),
            Just(serde_json::json!({})),
            Just(serde_json::json!([1.0, 2.0])),
            any::<f64>().prop_map(|v| serde_json::json!(v)),
        ]
    }

    /// Applies `change` to the `k`-th node of `value` in depth-first order (the root is
    /// node 0); returns whether there was one.
    fn change_node(value: &mut Value, k: &mut usize, change: &mut dyn FnMut(&mut Value)) -> bool {
        if *k == 0 {
            change(value);
            return true;
        }
        *k -= 1;
        match value {
            Value::Array(items) => items.iter_mut().any(|v| change_node(v, k, change)),
            Value::Object(map) => map.values_mut().any(|v| change_node(v, k, change)),
            _ => false,
        }
    }

    /// Removes the last item of an array or the first key of an object, or replaces
    /// anything else by `value`.
    fn remove_or_replace(target: &mut Value, value: Value) {
        match target {
            Value::Array(items) if !items.is_empty() => {
                items.pop();
            }
            Value::Object(map) if !map.is_empty() => {
                if let Some(key) = map.keys().next().cloned() {
                    map.remove(&key);
                }
            }
            other => *other = value,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(cases(2000)))]

        #[test]
        fn text_mutations_never_panic(at in any::<usize>(), len in 0usize..40, insert in "[\\[\\]{}\",:0-9eE.+-]{0,4}") {
            let text = sample();
            let mut start = at % (text.len() + 1);
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            let end = (start + len).min(text.len());
            let mutated = format!("{}{insert}{}", &text[..start], &text[end..]);
            exercise(&mutated)?;
        }

        #[test]
        fn json_mutations_never_panic(picks in proptest::collection::vec((any::<usize>(), replacement(), any::<bool>()), 1..4)) {
            let mut json: Value = serde_json::from_str(sample()).unwrap();
            for (pick, value, remove) in picks {
                let mut k = pick % count_nodes(&json);
                let mut value = Some(value);
                change_node(&mut json, &mut k, &mut |target| {
                    let value = value.take().unwrap_or(Value::Null);
                    if remove {
                        remove_or_replace(target, value);
                    } else {
                        *target = value;
                    }
                });
            }
            exercise(&serde_json::to_string(&json).unwrap())?;
        }
    }

    fn count_nodes(value: &Value) -> usize {
        1 + match value {
            Value::Array(items) => items.iter().map(count_nodes).sum(),
            Value::Object(map) => map.values().map(count_nodes).sum(),
            _ => 0,
        }
    }

    #[test]
    fn the_sample_reads_and_mutations_reach_the_checks() {
        exercise(sample()).unwrap();
        let branch = continuation::Branch::from_json(sample(), "fuzz.json").unwrap();
        branch.check_consistency().unwrap();
        // A point whose state lost a component is refused by the consistency check.
        let mut json: Value = serde_json::from_str(sample()).unwrap();
        json["points"][0]["x"].as_array_mut().unwrap().pop();
        let edited = continuation::Branch::from_json(&json.to_string(), "fuzz.json").unwrap();
        assert!(edited.check_consistency().is_err());
    }
}
