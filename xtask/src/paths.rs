//! Where the project's files are: relative paths are resolved against the workspace root, so
//! commands behave the same from any directory.

use anyhow::Result;
use feedfreq_cacla::Hyperparams;
use std::path::{Path, PathBuf};

/// The workspace root (the folder holding `experiments/`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

/// `path` if absolute, else `root()/path`.
pub fn resolve(path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        root().join(path)
    }
}

/// The default hyperparameter file of a condition (`experiments/hyperparams/<base>.toml`).
pub fn default_hyperparams(condition: &str) -> PathBuf {
    feedfreq_bench_harness::spec::default_hyperparams_path(&root(), condition)
}

/// Loads `explicit` or the condition's default hyperparameter file.
pub fn load_hyperparams(condition: &str, explicit: Option<&Path>) -> Result<Hyperparams> {
    let path = match explicit {
        Some(p) => resolve(p),
        None => default_hyperparams(condition),
    };
    Ok(Hyperparams::load(&path)?)
}
