//! Which learner trained a run. The grid's own learner is the paper's CACLA+Var
//! (`feedfreq-cacla`) and is named by nothing, so that every record, run hash and spec hash of
//! it stays as it was. A run trained by another learner (a Python agent through
//! `feedfreq.Study`) carries a [`LearnerId`] in its record, its run hash and its folder's spec
//! hash and manifest, so records of different learners never mix: a results folder holds one
//! learner's runs, and neither the archive nor `shared-runs/` gives a CACLA run to a study of
//! another learner (their run hashes differ).

use serde::{Deserialize, Serialize};

/// A learner's name and version, as its author gives them (`numpy-cacla`, `0.1`;
/// `sb3-td3`, `2.9.0`).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerId {
    /// What it is.
    pub name: String,
    /// Which release or revision of it.
    pub version: String,
}

impl LearnerId {
    /// A learner of `name` and `version`, each 1 to 64 characters of ASCII letters, digits
    /// and `.`, `_`, `+`, `-` (they name files and appear in tables); otherwise an error
    /// naming the field and what is allowed.
    pub fn new(name: &str, version: &str) -> Result<LearnerId, String> {
        for (field, value) in [("name", name), ("version", version)] {
            let allowed = |c: char| c.is_ascii_alphanumeric() || ".-_+".contains(c);
            if value.is_empty() || value.len() > 64 || !value.chars().all(allowed) {
                return Err(format!(
                    "learner {field} `{value}`: allowed are 1 to 64 ASCII letters, digits, \
                     `.`, `_`, `+` and `-`"
                ));
            }
        }
        Ok(LearnerId {
            name: name.to_owned(),
            version: version.to_owned(),
        })
    }

    /// `name version`.
    pub fn label(&self) -> String {
        format!("{} {}", self.name, self.version)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_versions_are_checked() {
        assert_eq!(
            LearnerId::new("sb3-td3", "2.9.0").unwrap().label(),
            "sb3-td3 2.9.0"
        );
        for (name, version) in [("", "1"), ("a b", "1"), ("numpy", ""), ("x", "1/2")] {
            let e = LearnerId::new(name, version).unwrap_err();
            assert!(e.contains("allowed are"), "{e}");
        }
        assert!(LearnerId::new(&"x".repeat(65), "1").is_err());
    }
}
