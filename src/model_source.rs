//! The model text a branch file carries ([`ModelSource`]): embedded with its SHA-256 when
//! a branch is computed from a model file, checked against its hash when read back, and
//! compared line by line with a `--model` file given beside it.

use anyhow::{bail, Result};
use continuation::branch::ModelSource;
use registry::model_sha256;

/// Checks that the embedded text still has its recorded hash; `origin` (the branch
/// file) names it in the error.
pub fn check_hash(source: &ModelSource, origin: &str) -> Result<()> {
    let actual = model_sha256(&source.text);
    if actual != source.sha256 {
        bail!(
            "{origin}: the embedded model text does not match its sha256 ({} recorded, {actual} \
             computed): the branch file was edited",
            source.sha256
        );
    }
    Ok(())
}

/// The first line where `given` differs from `embedded`, described for an error message;
/// `None` when the two texts are equal.
pub fn first_difference(embedded: &str, given: &str) -> Option<String> {
    let (mut a, mut b) = (embedded.split('\n'), given.split('\n'));
    let mut line = 0;
    loop {
        line += 1;
        let difference = match (a.next(), b.next()) {
            (None, None) => return None,
            (Some(x), Some(y)) if x == y => continue,
            (Some(x), Some(y)) => format!(
                "line {line}: the embedded model has `{}`, the file has `{}`",
                x.trim_end_matches('\r'),
                y.trim_end_matches('\r')
            ),
            (Some(_), None) => {
                format!("line {line}: the file ends there, the embedded model goes on")
            }
            (None, Some(_)) => {
                format!("line {line}: the embedded model ends there, the file goes on")
            }
        };
        return Some(difference);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_sha256_and_an_edited_text_is_caught() {
        // sha256("abc"), FIPS 180-2 appendix B.1.
        let source = registry::embed_model("abc".into());
        assert_eq!(
            source.sha256,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert!(check_hash(&source, "b.json").is_ok());
        let edited = ModelSource {
            text: "abd".into(),
            ..source
        };
        let err = check_hash(&edited, "b.json").unwrap_err().to_string();
        assert!(err.starts_with("b.json: the embedded model text does not match its sha256"));
    }

    #[test]
    fn the_first_differing_line_is_named() {
        assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
        assert_eq!(
            first_difference("a = 1\nb = 2\n", "a = 1\nb = 3\n").unwrap(),
            "line 2: the embedded model has `b = 2`, the file has `b = 3`"
        );
        assert_eq!(
            first_difference("a\nb", "a").unwrap(),
            "line 2: the file ends there, the embedded model goes on"
        );
        assert_eq!(
            first_difference("a", "a\nb").unwrap(),
            "line 2: the embedded model ends there, the file goes on"
        );
        // Only a final newline differs: the last line.
        assert_eq!(
            first_difference("a\n", "a").unwrap(),
            "line 2: the file ends there, the embedded model goes on"
        );
    }
}
