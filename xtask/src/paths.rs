//! Where the project's files are: relative paths are resolved against the workspace root, so
//! commands behave the same from any directory.

use anyhow::{Result, bail};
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

/// The default hyperparameter file of a condition: `experiments/hyperparams/<base>.toml`, where
/// `<base>` is the paper condition the name starts with (`nao4-alt` and `nao4-right` use `nao4`).
pub fn default_hyperparams(condition: &str) -> Result<PathBuf> {
    const BASES: [&str; 5] = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"];
    match BASES.iter().find(|b| condition.starts_with(*b)) {
        Some(base) => Ok(root()
            .join("experiments/hyperparams")
            .join(format!("{base}.toml"))),
        None => bail!("no default hyperparameters for condition `{condition}`"),
    }
}

/// Loads `explicit` or the condition's default hyperparameter file.
pub fn load_hyperparams(condition: &str, explicit: Option<&Path>) -> Result<Hyperparams> {
    let path = match explicit {
        Some(p) => resolve(p),
        None => default_hyperparams(condition)?,
    };
    Ok(Hyperparams::load(&path)?)
}
