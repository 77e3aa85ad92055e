//! The result store: `results/<spec>/<scale>/`, one JSON file per finished run, plus a manifest
//! naming the spec hash. Files are written to a temporary name and renamed, so a crash never
//! leaves half a file; a store made by a different spec is refused unless started afresh (the
//! old folder is then kept under a new name, never deleted).
//!
//! Runs shared between specs: every saved run is also kept as `results/shared-runs/<run
//! hash>.json`, where the run hash covers everything that determines its numbers (condition,
//! hyperparameter values, schedule, seed, epochs, dataset seed, whether it learns, software
//! version). A spec that needs a run another spec already trained (Table 3 and the five
//! condition figures share all 1,100 runs) takes that copy instead of training it again.

use crate::grid::RunKey;
use crate::spec::Spec;
use feedfreq_cacla::{EpochMetrics, Evaluation};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Everything one finished run produced; deterministic for a given spec, seed and build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    pub spec: String,
    pub spec_hash: String,
    pub version: String,
    pub key: RunKey,
    /// Test-set evaluation of the untrained agent.
    pub initial: Evaluation,
    pub epochs: Vec<EpochMetrics>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    spec: String,
    scale: String,
    spec_hash: String,
    version: String,
}

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error(
        "{dir} holds results of a different spec (hash {found}, this spec {expected}); \
         rerun with --fresh to start afresh (the old results are kept as {dir}.replaced-<time>)"
    )]
    Mismatch {
        dir: String,
        found: String,
        expected: String,
    },
}

pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` via a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let dir = path.parent().expect("store paths have a parent");
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// The record in `path`; `None` if there is no such file.
fn read_record(path: &Path) -> Result<Option<RunRecord>, StoreError> {
    match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| io(path, e)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io(path, e)),
    }
}

/// One spec's folder of results at one scale.
#[derive(Clone, Debug)]
pub struct Store {
    dir: PathBuf,
    shared: PathBuf,
    spec: String,
    hash: String,
}

impl Store {
    /// `results_root/<spec>/<scale>` for `spec` without creating or changing anything, and the
    /// spec hash its manifest names if that is another spec's (whose files are then not this
    /// spec's runs). For looking at what a grid would do.
    pub fn peek(results_root: &Path, spec: &Spec) -> Result<(Store, Option<String>), StoreError> {
        let dir = results_root.join(&spec.name).join(spec.scale.name());
        let hash = spec.hash();
        let other = Self::manifest_hash(&dir)?.filter(|found| *found != hash);
        let store = Store {
            dir,
            shared: results_root.join("shared-runs"),
            spec: spec.name.clone(),
            hash,
        };
        Ok((store, other))
    }

    /// The spec hash in `dir`'s manifest, if it has one.
    fn manifest_hash(dir: &Path) -> Result<Option<String>, StoreError> {
        let manifest_path = dir.join("manifest.json");
        if !manifest_path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&manifest_path).map_err(|e| io(&manifest_path, e))?;
        let found: Manifest = serde_json::from_str(&text).map_err(|e| io(&manifest_path, e))?;
        Ok(Some(found.spec_hash))
    }

    /// Opens (creating if needed) `results_root/<spec>/<scale>` for `spec`.
    pub fn open(results_root: &Path, spec: &Spec, fresh: bool) -> Result<Store, StoreError> {
        let dir = results_root.join(&spec.name).join(spec.scale.name());
        let hash = spec.hash();
        let manifest_path = dir.join("manifest.json");
        if let Some(found) = Self::manifest_hash(&dir)?.filter(|found| *found != hash) {
            if !fresh {
                return Err(StoreError::Mismatch {
                    dir: dir.display().to_string(),
                    found,
                    expected: hash,
                });
            }
            let secs = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let kept = PathBuf::from(format!("{}.replaced-{secs}", dir.display()));
            std::fs::rename(&dir, &kept).map_err(|e| io(&dir, e))?;
            eprintln!("kept the previous results as {}", kept.display());
        }
        let manifest = Manifest {
            spec: spec.name.clone(),
            scale: spec.scale.name().into(),
            spec_hash: hash.clone(),
            version: crate::VERSION.into(),
        };
        let text = serde_json::to_string_pretty(&manifest).expect("manifest serialises");
        write_atomic(&manifest_path, text.as_bytes())?;
        Ok(Store {
            dir,
            shared: results_root.join("shared-runs"),
            spec: spec.name.clone(),
            hash,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }
    pub fn spec_hash(&self) -> &str {
        &self.hash
    }
    pub fn path(&self, key: &RunKey) -> PathBuf {
        self.dir.join(key.relative_path())
    }

    /// The finished run `key`, if present. A file from another spec or that cannot be read is an
    /// error naming it.
    pub fn load(&self, key: &RunKey) -> Result<Option<RunRecord>, StoreError> {
        let path = self.path(key);
        let Some(record) = read_record(&path)? else {
            return Ok(None);
        };
        if record.spec_hash != self.hash || record.key != *key {
            return Err(io(
                &path,
                format!(
                    "belongs to spec hash {} / run {}, not {} / {key}",
                    record.spec_hash, record.key, self.hash
                ),
            ));
        }
        Ok(Some(record))
    }

    pub fn is_finished(&self, key: &RunKey) -> bool {
        self.path(key).exists()
    }

    pub fn save(&self, record: &RunRecord) -> Result<(), StoreError> {
        let text = serde_json::to_string(record).expect("record serialises");
        write_atomic(&self.path(&record.key), text.as_bytes())
    }

    /// Whether some spec saved the run with hash `run_hash`.
    pub fn is_shared(&self, run_hash: &str) -> bool {
        self.shared_path(run_hash).exists()
    }

    /// The run with hash `run_hash` as saved by any spec, if there is one.
    pub fn shared(&self, run_hash: &str) -> Result<Option<RunRecord>, StoreError> {
        read_record(&self.shared_path(run_hash))
    }

    /// Offers the finished run `key` to other specs under `run_hash`: its file is copied unless
    /// a copy is there already.
    pub fn share(&self, key: &RunKey, run_hash: &str) -> Result<(), StoreError> {
        let shared = self.shared_path(run_hash);
        if shared.exists() {
            return Ok(());
        }
        let path = self.path(key);
        let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
        write_atomic(&shared, &bytes)
    }

    fn shared_path(&self, run_hash: &str) -> PathBuf {
        self.shared.join(format!("{run_hash}.json"))
    }

    /// Saves another spec's copy of a run as `key` of this store.
    pub fn adopt(&self, key: &RunKey, shared: RunRecord) -> Result<(), StoreError> {
        self.save(&self.record(key.clone(), shared.initial, shared.epochs))
    }

    /// A record for `key` of this store's spec.
    pub fn record(&self, key: RunKey, initial: Evaluation, epochs: Vec<EpochMetrics>) -> RunRecord {
        RunRecord {
            spec: self.spec.clone(),
            spec_hash: self.hash.clone(),
            version: crate::VERSION.into(),
            key,
            initial,
            epochs,
        }
    }
}
