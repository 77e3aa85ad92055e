//! The result store: `results/<spec>/<scale>/`, one JSON file per finished run, plus a manifest
//! naming the spec hash. Files are written to a temporary name and renamed, so a crash never
//! leaves half a file; a store made by a different spec is refused unless started afresh (the
//! old folder is then kept under a new name, never deleted).
//!
//! Runs shared between specs: every saved run is also kept as `results/shared-runs/<run
//! hash>.json`, where the run hash covers everything that determines its numbers (the
//! condition's content, not its name; hyperparameter values, schedule, seed, epochs, dataset
//! seed, whether it learns, the numerics version). A spec that needs a run another spec already trained (Table 3 and the five
//! condition figures share all 1,100 runs) takes that copy instead of training it again.

use crate::archive::Archive;
use crate::grid::RunKey;
use crate::learner::LearnerId;
use crate::spec::Spec;
use feedfreq_cacla::{EpochMetrics, Evaluation};
use feedfreq_kinematics::Condition;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Everything one finished run produced; deterministic for a given spec, seed and build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// The spec's name.
    pub spec: String,
    /// The hash of the resolved spec it was trained for.
    pub spec_hash: String,
    /// The software version that trained it (provenance only: [`crate::VERSION`]).
    pub version: String,
    /// [`crate::NUMERICS_VERSION`] of the build that trained it (0: saved before numerics
    /// versions existed).
    #[serde(default)]
    pub numerics: u32,
    /// Which run of the grid.
    pub key: RunKey,
    /// Test-set evaluation of the untrained agent.
    pub initial: Evaluation,
    /// The epochs trained: all of the spec's, or those before [`RunRecord::stopped`]'s.
    pub epochs: Vec<EpochMetrics>,
    /// Set when the learner failed in the middle of the run (see [`Stopped`]). Left out of
    /// every record that ran to its end, so those keep their bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stopped>,
    /// The learner that trained it, when not the grid's own CACLA+Var ([`crate::learner`]);
    /// left out of CACLA's records, so those keep their bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learner: Option<LearnerId>,
}

/// Why a run ended before its last epoch. Only a failure of the learner itself ends a run
/// this way — its weights turned non-finite ([`TrainError::Diverged`]) or one update needed
/// more actor steps than the run's whole budget left ([`TrainError::ActorBudget`]) — and both
/// are deterministic: the same run stops at the same step on every machine, so training it
/// again would only repeat the failure. Such a run is kept, reused and archived like any
/// other; the analyses count it as missing every goal from the epoch it stopped in (see
/// `feedfreq_report::analysis`) and name it.
///
/// [`TrainError::Diverged`]: feedfreq_cacla::TrainError::Diverged
/// [`TrainError::ActorBudget`]: feedfreq_cacla::TrainError::ActorBudget
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stopped {
    /// The epoch the learner failed in (counted from 1); the record holds the epochs before it.
    pub epoch: u32,
    /// What stopped it.
    pub cause: StopCause,
    /// The learner's error, as it reported it.
    pub message: String,
}

/// What stopped a run (see [`Stopped`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopCause {
    /// A weight, the running TD variance or an output turned non-finite.
    Diverged,
    /// ⌈δ/√var⌉ asked for more actor steps than were left of the run's budget.
    ActorBudget,
}

impl StopCause {
    /// A short phrase for tables and logs.
    pub fn label(self) -> &'static str {
        match self {
            StopCause::Diverged => "diverged",
            StopCause::ActorBudget => "actor-update budget exhausted",
        }
    }
}

impl Stopped {
    /// The stop a training error means, if it is a failure of the learner (anything else, such
    /// as an invalid configuration, is an error of the grid and stays one).
    pub fn from_error(error: &feedfreq_cacla::TrainError, epoch: u32) -> Option<Stopped> {
        use feedfreq_cacla::TrainError;
        let cause = match error {
            TrainError::Diverged { .. } => StopCause::Diverged,
            TrainError::ActorBudget { .. } => StopCause::ActorBudget,
            TrainError::Config(_) => return None,
        };
        Some(Stopped {
            epoch,
            cause,
            message: error.to_string(),
        })
    }
}

impl RunRecord {
    /// Whether every value of the record is one a run can produce: finite numbers, rates
    /// (failure rates, L, the undone fraction) in [0, 1], errors and lengths at least 0, epochs
    /// numbered 1, 2, ... and step counts that never decrease. `Err` says which value breaks
    /// which rule (a damaged or edited record: never analysed).
    pub fn check_values(&self) -> Result<(), String> {
        // Each rule, with the field's name (formatted only when it is broken: this runs on
        // every archived epoch).
        const RATE: &str = "outside [0, 1]";
        const SIZE: &str = "not a finite number >= 0";
        const FINITE: &str = "not finite";
        let rule = |rule: &str, v: f64| match rule {
            RATE => (0.0..=1.0).contains(&v),
            SIZE => v.is_finite() && v >= 0.0,
            _ => v.is_finite(),
        };
        let i = &self.initial;
        for (field, v, r) in [
            ("failure_rate", i.failure_rate, RATE),
            ("positioning_error", i.positioning_error, SIZE),
            ("mean_episode_length", i.mean_episode_length, SIZE),
        ] {
            if !rule(r, v) {
                return Err(format!("initial.{field} = {v}, {r}"));
            }
        }
        let mut steps = 0;
        for (n, e) in self.epochs.iter().enumerate() {
            if e.epoch as usize != n + 1 {
                return Err(format!(
                    "epochs[{n}].epoch = {}, should be {}",
                    e.epoch,
                    n + 1
                ));
            }
            if e.cumulative_steps < steps {
                return Err(format!(
                    "epochs[{n}].cumulative_steps = {} is below the previous epoch's {steps}",
                    e.cumulative_steps
                ));
            }
            steps = e.cumulative_steps;
            let mut fields = vec![
                ("failure_rate", e.failure_rate, RATE),
                ("train_failure_rate", e.train_failure_rate, RATE),
                ("ask_likelihood", e.ask_likelihood, RATE),
                ("undone_fraction", e.undone_fraction, RATE),
                ("positioning_error", e.positioning_error, SIZE),
                ("test_mean_episode_length", e.test_mean_episode_length, SIZE),
                (
                    "train_mean_episode_length",
                    e.train_mean_episode_length,
                    SIZE,
                ),
            ];
            if let Some(v) = e.validation_failure_rate {
                fields.push(("validation_failure_rate", v, RATE));
            }
            if let Some(v) = e.validation_positioning_error {
                fields.push(("validation_positioning_error", v, SIZE));
            }
            if let Some(c) = &e.capacity {
                fields.extend([
                    ("capacity.actor.dormant", c.actor.dormant, RATE),
                    ("capacity.actor.dormant_tau", c.actor.dormant_tau, RATE),
                    (
                        "capacity.actor.parameter_norm",
                        c.actor.parameter_norm,
                        FINITE,
                    ),
                    ("capacity.critic.dormant", c.critic.dormant, RATE),
                    ("capacity.critic.dormant_tau", c.critic.dormant_tau, RATE),
                    (
                        "capacity.critic.parameter_norm",
                        c.critic.parameter_norm,
                        FINITE,
                    ),
                    ("capacity.td_variance", c.td_variance, FINITE),
                    (
                        "capacity.actor_updates_per_step",
                        c.actor_updates_per_step,
                        FINITE,
                    ),
                ]);
            }
            if let Some((field, v, r)) = fields.into_iter().find(|&(_, v, r)| !rule(r, v)) {
                return Err(format!("epochs[{n}].{field} = {v}, {r}"));
            }
        }
        Ok(())
    }

    /// [`RunRecord::complete_for`] and [`RunRecord::check_values`].
    pub fn usable_for(&self, epochs: u32) -> Result<(), String> {
        self.complete_for(epochs)?;
        self.check_values()
    }

    /// Whether the record is whole for a spec of `epochs` epochs: every epoch trained, or a
    /// learner failure in one of them with the epochs before it.
    pub fn complete_for(&self, epochs: u32) -> Result<(), String> {
        match &self.stopped {
            None if self.epochs.len() != epochs as usize => Err(format!(
                "holds {} epochs, the spec asks for {epochs}",
                self.epochs.len()
            )),
            Some(s) if s.epoch == 0 || s.epoch > epochs => Err(format!(
                "stopped in epoch {} of a {epochs}-epoch spec",
                s.epoch
            )),
            Some(s) if self.epochs.len() + 1 != s.epoch as usize => Err(format!(
                "stopped in epoch {} but holds {} epochs (should be {})",
                s.epoch,
                self.epochs.len(),
                s.epoch - 1
            )),
            _ => Ok(()),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    spec: String,
    scale: String,
    spec_hash: String,
    version: String,
    #[serde(default)]
    numerics: u32,
    /// The learner of the folder's runs, when not CACLA+Var (left out otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    learner: Option<LearnerId>,
    /// What each plan entry's runs were trained on: [`task_marks`]. The spec hash names a
    /// robot file's task by name only, so an edited URDF or robot file (a link length, the goal
    /// radius) shows here. Absent in folders written before it existed, whose runs are taken
    /// as they are.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    tasks: BTreeMap<String, TaskMark>,
}

/// The task a folder's runs of one plan entry were trained on.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct TaskMark {
    /// The fingerprint of [`Condition::identity`]: chain, moving joints and limits, task
    /// space, goal zone, displacement bound, Steps_max and N_train.
    identity: String,
    /// Where the task is defined: its robot file, or `built in`.
    source: String,
}

/// The task each plan entry of `spec` trains, as the folder's manifest records it. An entry
/// whose task cannot be looked up (it was resolved, so only if the registry changed) is left
/// out.
fn task_marks(spec: &Spec) -> BTreeMap<String, TaskMark> {
    let robots = feedfreq_kinematics::robot::registered();
    spec.conditions
        .iter()
        .filter_map(|plan| {
            let task = plan.task();
            let condition = Condition::by_name(task).ok()?;
            let source = robots
                .iter()
                .find(|t| t.name() == task)
                .map_or_else(|| "built in".to_owned(), |t| t.source().to_owned());
            Some((
                plan.name.clone(),
                TaskMark {
                    identity: crate::spec::fingerprint(&condition.identity()),
                    source,
                },
            ))
        })
        .collect()
}

/// The plan entries whose runs in the folder of `manifest` were trained on another task than
/// `spec` names now, with why.
fn changed_tasks(manifest: Option<&Manifest>, spec: &Spec) -> BTreeMap<String, String> {
    let Some(manifest) = manifest else {
        return BTreeMap::new();
    };
    task_marks(spec)
        .into_iter()
        .filter_map(|(name, now)| {
            let then = manifest.tasks.get(&name)?;
            (then.identity != now.identity).then(|| {
                (
                    name,
                    format!(
                        "it was trained on another version of its task (defined in {}; task \
                         fingerprint {} then, {} now)",
                        now.source, then.identity, now.identity
                    ),
                )
            })
        })
        .collect()
}

/// Why a result store cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{path}: {message}")]
    /// A file could not be read or written.
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    #[error(
        "{dir} holds results of a different spec (hash {found}, this spec {expected}); \
         rerun with --fresh to start afresh (the old results are kept as {dir}.replaced-<time>)"
    )]
    /// The folder holds another spec's results.
    Mismatch {
        /// The folder.
        dir: String,
        /// The spec hash found there.
        found: String,
        /// This spec's hash.
        expected: String,
    },
    #[error(
        "{dir} holds runs of numerics version {found} (0: older than numerics versions), and \
         this build trains version {expected}, whose bits differ; they are not reused. Rerun \
         with --fresh to train afresh (the old results are kept as {dir}.replaced-<time>)"
    )]
    /// The folder holds runs of another numerics version.
    Numerics {
        /// The folder.
        dir: String,
        /// The numerics version found there.
        found: u32,
        /// This build's, [`crate::NUMERICS_VERSION`].
        expected: u32,
    },
    #[error(
        "{dir} is in use: another process is training {what} into it (lock {lock}); wait for \
         it to finish, or split the grid with --shard K/N, whose shards may share a folder"
    )]
    /// Another process holds the folder's lock.
    Locked {
        /// The folder.
        dir: String,
        /// What the lock says the other process trains.
        what: String,
        /// The lock file.
        lock: String,
    },
}

/// A [`StoreError::Io`] naming `path`.
pub fn io(path: &Path, e: impl std::fmt::Display) -> StoreError {
    StoreError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` via a temporary file in the same folder and a rename, with the
/// temporary's data flushed to the disk (`fsync`) before the rename and the folder's entry after
/// it, so that a power loss leaves the old file or the new one, never a renamed file whose data
/// never reached the disk. For what cannot be had again without training: a trained run, a
/// manifest, an archive batch. The cost is in docs/RELIABILITY.md ("Atomic writes").
///
/// A process killed between the two leaves its temporary `<name>.tmp.<pid>`: the next whole-grid
/// [`Store::lock`] removes those of the grid's folder. One in `shared-runs/` stays (other
/// grids may be writing there); nothing reads it.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    write_via_temporary(path, bytes, true)
}

/// [`write_atomic`] without the flushes: a reader still finds the old file or the new one,
/// but a power loss may leave neither. For files made again from durable ones: analysis
/// outputs (tables, figures), a run copied from `shared-runs/` or the archive, a shared copy of
/// a finished run. (An analysis of the archive writes tens of thousands of them; flushing each
/// would add about 0.5 ms per file.)
pub fn write_replaceable(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    write_via_temporary(path, bytes, false)
}

fn write_via_temporary(path: &Path, bytes: &[u8], flush: bool) -> Result<(), StoreError> {
    use std::io::Write;
    let dir = path.parent().expect("store paths have a parent");
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let tmp = path.with_extension(format!("{TEMPORARY}.{}", std::process::id()));
    let mut file = std::fs::File::create(&tmp).map_err(|e| io(&tmp, e))?;
    file.write_all(bytes).map_err(|e| io(&tmp, e))?;
    if flush {
        file.sync_all().map_err(|e| io(&tmp, e))?;
    }
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))?;
    if flush {
        sync_folder(dir)?;
    }
    Ok(())
}

/// Flushes a folder's entries (a rename in it) to the disk. On Unix a folder opens read-only and
/// takes `fsync`; elsewhere the rename's durability is the file system's.
fn sync_folder(dir: &Path) -> Result<(), StoreError> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| io(dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// The marker of [`write_atomic`]'s temporaries, `<name>.tmp.<pid>`.
const TEMPORARY: &str = "tmp";

/// Whether `path` is a temporary of [`write_atomic`].
fn is_temporary(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        && path
            .file_stem()
            .is_some_and(|stem| Path::new(stem).extension().is_some_and(|e| e == TEMPORARY))
}

/// Deletes the temporaries below `dir` that a writer killed between its write and its rename
/// left behind (they hold no finished run). Only safe while no other process writes to `dir`.
/// Symlinks are neither followed nor removed: only regular files inside the folder go.
fn remove_temporaries(dir: &Path) -> Result<(), StoreError> {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).map_err(|e| io(&d, e))? {
            let entry = entry.map_err(|e| io(&d, e))?;
            let path = entry.path();
            let kind = entry.file_type().map_err(|e| io(&path, e))?;
            if kind.is_dir() {
                stack.push(path);
            } else if kind.is_file() && is_temporary(&path) {
                std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
            }
        }
    }
    Ok(())
}

/// Refuses shard `sh` of a folder while a shard of another count N trains into it (two
/// partitions of one grid would train runs twice). A lock file of another N that no process
/// holds is a finished grid's, and no obstacle.
fn refuse_other_shard_counts(dir: &Path, sh: crate::grid::Shard) -> Result<(), StoreError> {
    let (Some(parent), Some(base)) = (dir.parent(), dir.file_name()) else {
        return Ok(());
    };
    let prefix = format!("{}.lock-shard-", base.to_string_lossy());
    for entry in std::fs::read_dir(parent).map_err(|e| io(parent, e))? {
        let entry = entry.map_err(|e| io(parent, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some((k, n)) = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.split_once("-of-"))
        else {
            continue;
        };
        let (Ok(k), Ok(n)) = (k.parse::<usize>(), n.parse::<usize>()) else {
            continue;
        };
        if n == sh.count || !entry.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let path = entry.path();
        let file = std::fs::File::open(&path).map_err(|e| io(&path, e))?;
        match file.try_lock_shared() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(StoreError::Locked {
                    dir: dir.display().to_string(),
                    what: format!(
                        "shard {k}/{n}, of another shard count than this shard {}/{} (shards of \
                         one folder must split the grid the same way)",
                        sh.index, sh.count
                    ),
                    lock: path.display().to_string(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(&path, e)),
        }
    }
    Ok(())
}

/// [`Store::lock`] for the results folder `dir`.
fn lock_folder(dir: &Path, shard: Option<crate::grid::Shard>) -> Result<FolderLock, StoreError> {
    // Beside the folder, not in it, so the folder holds results only.
    let open = |suffix: &str| -> Result<(std::fs::File, PathBuf), StoreError> {
        let path = PathBuf::from(format!("{}{suffix}", dir.display()));
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        Ok((file, path))
    };
    let refuse = |path: &Path, what: String, e: std::fs::TryLockError| match e {
        std::fs::TryLockError::WouldBlock => StoreError::Locked {
            dir: dir.display().to_string(),
            what,
            lock: path.display().to_string(),
        },
        std::fs::TryLockError::Error(e) => io(path, e),
    };
    let (whole, whole_path) = open(".lock")?;
    match shard {
        None => {
            whole
                .try_lock()
                .map_err(|e| refuse(&whole_path, "this grid or a shard of it".into(), e))?;
            // No other process writes here now, so every temporary is a dead writer's.
            remove_temporaries(dir)?;
            Ok(FolderLock {
                _files: vec![whole],
            })
        }
        Some(sh) => {
            whole
                .try_lock_shared()
                .map_err(|e| refuse(&whole_path, "the whole grid".into(), e))?;
            let name = format!(".lock-shard-{}-of-{}", sh.index, sh.count);

            let (own, own_path) = open(&name)?;
            own.try_lock()
                .map_err(|e| refuse(&own_path, format!("shard {}/{}", sh.index, sh.count), e))?;
            refuse_other_shard_counts(dir, sh)?;
            Ok(FolderLock {
                _files: vec![whole, own],
            })
        }
    }
}

/// Why `record` cannot be used by this build, if it was trained under another numerics version.
fn other_numerics(record: &RunRecord) -> Option<String> {
    (record.numerics != crate::NUMERICS_VERSION).then(|| {
        format!(
            "trained under numerics version {}, this build trains version {}",
            record.numerics,
            crate::NUMERICS_VERSION
        )
    })
}

/// The name of the digest a run file carries as its last key (see [`run_file_text`]).
const DIGEST_KEY: &str = "digest";

/// The text of a run file holding `record`: the record's JSON with one more key, `digest`, the
/// SHA-256 of that JSON (hex). What [`parse_run_file`] checks on every read, so that an edited
/// or damaged run file is found even where it still parses to possible values.
pub fn run_file_text(record: &RunRecord) -> String {
    let json = serde_json::to_string(record).expect("record serialises");
    let digest = sha256_hex(json.as_bytes());
    let open = json
        .strip_suffix('}')
        .expect("a record serialises as an object");
    format!("{open},\"{DIGEST_KEY}\":\"{digest}\"}}")
}

/// The record of a run file's text, checked against the digest it carries: an error if it is
/// not a run record, carries no digest, or its content does not give its digest.
pub fn parse_run_file(text: &str) -> Result<RunRecord, String> {
    read_run_text(text, true)
}

/// The record of a run file's text; with `digest_required` false a text without a digest (a
/// record written by hand or by another tool) is taken as it is, one with a digest is still
/// checked. For readers that analyse what a folder holds (`feedfreq.load_runs`), not for the
/// store, which requires it.
pub fn read_run_text(text: &str, digest_required: bool) -> Result<RunRecord, String> {
    let parse_error = |e: serde_json::Error| format!("does not parse as a run record ({e})");
    let mut value: serde_json::Value = serde_json::from_str(text).map_err(parse_error)?;
    let stored = value
        .as_object_mut()
        .and_then(|fields| fields.remove(DIGEST_KEY));
    let record: RunRecord = serde_json::from_value(value).map_err(parse_error)?;
    let stored = match stored {
        Some(serde_json::Value::String(s)) => s,
        Some(other) => return Err(format!("its digest is {other}, not a SHA-256 in hex")),
        None if digest_required => {
            return Err(
                "carries no digest, so its content cannot be checked (written before run files \
                 carried one, or edited)"
                    .into(),
            );
        }
        None => return Ok(record),
    };
    let computed = sha256_hex(
        serde_json::to_string(&record)
            .expect("record serialises")
            .as_bytes(),
    );
    if stored != computed {
        return Err(format!(
            "its content does not match its digest (recorded {stored}, content gives \
             {computed}): changed after it was written"
        ));
    }
    Ok(record)
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    crate::archive::columns::hex(&sha2::Sha256::digest(bytes))
}

/// The record in `path`; `None` if there is no such file.
fn read_record(path: &Path) -> Result<Option<RunRecord>, StoreError> {
    match parse_record(path)? {
        None => Ok(None),
        Some(Ok(record)) => Ok(Some(record)),
        Some(Err(why)) => Err(io(path, why)),
    }
}

/// The largest run file read (a paper-scale record with capacity measures is about 100 KiB);
/// anything larger is damage, refused before it is read whole.
pub const LARGEST_RUN_FILE: u64 = 64 << 20;

/// The record in `path`: `None` if there is no such file, `Some(Err(why))` if its bytes are
/// not a run record (not UTF-8, not JSON, another shape, too large). Only a failure to read an
/// existing file is an error.
fn parse_record(path: &Path) -> Result<Option<Result<RunRecord, String>>, StoreError> {
    // Not through a symlink: a results folder holds files only.
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(path, e)),
        Ok(meta) => meta,
    };
    if !meta.is_file() {
        return Ok(Some(Err("is not a regular file".into())));
    }
    if meta.len() > LARGEST_RUN_FILE {
        return Ok(Some(Err(format!(
            "holds {} bytes, more than any run record ({LARGEST_RUN_FILE})",
            meta.len()
        ))));
    }
    let bytes = std::fs::read(path).map_err(|e| io(path, e))?;
    Ok(Some(match std::str::from_utf8(&bytes) {
        Err(u) => Err(format!("is not UTF-8 text ({u})")),
        Ok(text) => parse_run_file(text),
    }))
}

/// Renames the damaged file `path` to `<file>.rejected-<unix time>` (never deletes it) and
/// returns the new path.
fn set_aside(path: &Path) -> Result<String, StoreError> {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let aside = PathBuf::from(format!("{}.rejected-{secs}", path.display()));
    std::fs::rename(path, &aside).map_err(|e| io(path, e))?;
    Ok(aside.display().to_string())
}

/// A run not taken from where it was found, because it is damaged.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rejected {
    /// The file as now named (set aside), or the archive batch and run.
    pub what: String,
    /// Why it is not taken.
    pub reason: String,
}

/// Where [`Store::source`] would take a run from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// An intact copy in `shared-runs/`.
    Shared,
    /// An intact run of the archive (and none in `shared-runs/`).
    Archived,
    /// Nowhere (or only damaged copies): it would be trained.
    None,
}

/// An advisory lock on a results folder, held while a process trains into it (see
/// [`Store::lock`]); released when dropped or when the process ends, however it ends.
#[derive(Debug)]
pub struct FolderLock {
    _files: Vec<std::fs::File>,
}

/// What [`Store::validate`] found for one run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Validated {
    /// No file: the run is to train.
    Absent,
    /// An intact record of this spec's run.
    Finished,
    /// A damaged or foreign file, renamed to `path` (so the run is to train); `reason` says why.
    MovedAside {
        /// Where the file is now.
        path: String,
        /// Why it was moved.
        reason: String,
    },
}

/// One spec's folder of results at one scale.
#[derive(Clone, Debug)]
pub struct Store {
    dir: PathBuf,
    shared: PathBuf,
    spec: String,
    hash: String,
    /// The spec's learner, which every record saved here names.
    learner: Option<LearnerId>,
    /// Committed runs taken like `shared-runs/` (see [`Store::with_archive`]).
    archive: Option<Arc<Archive>>,
    /// Plan entries whose runs here were trained on another version of their task, with why
    /// ([`changed_tasks`]): their files are not finished runs. [`Store::open`] sets them aside;
    /// [`Store::peek`] only counts them.
    changed: BTreeMap<String, String>,
}

impl Store {
    /// `results_root/<spec>/<scale>` for `spec` without creating or changing anything, and the
    /// spec hash its manifest names if that is another spec's (whose files are then not this
    /// spec's runs). For looking at what a grid would do.
    pub fn peek(results_root: &Path, spec: &Spec) -> Result<(Store, Option<String>), StoreError> {
        let dir = results_root.join(&spec.name).join(spec.scale.name());
        let hash = spec.hash();
        let manifest = Self::read_manifest(&dir)?;
        let other = manifest
            .as_ref()
            .map(|m| m.spec_hash.clone())
            .filter(|found| *found != hash);
        let changed = if other.is_none() {
            changed_tasks(manifest.as_ref(), spec)
        } else {
            BTreeMap::new()
        };
        let store = Store {
            dir,
            shared: results_root.join("shared-runs"),
            spec: spec.name.clone(),
            hash,
            learner: spec.learner.clone(),
            archive: None,
            changed,
        };
        Ok((store, other))
    }

    /// `dir`'s manifest, if it has one; an error if it is of another numerics version.
    fn read_manifest(dir: &Path) -> Result<Option<Manifest>, StoreError> {
        let manifest_path = dir.join("manifest.json");
        if !manifest_path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&manifest_path).map_err(|e| io(&manifest_path, e))?;
        let found: Manifest = serde_json::from_str(&text).map_err(|e| io(&manifest_path, e))?;
        if found.numerics != crate::NUMERICS_VERSION {
            return Err(StoreError::Numerics {
                dir: dir.display().to_string(),
                found: found.numerics,
                expected: crate::NUMERICS_VERSION,
            });
        }
        Ok(Some(found))
    }

    /// Opens (creating if needed) `results_root/<spec>/<scale>` for `spec`.
    pub fn open(results_root: &Path, spec: &Spec, fresh: bool) -> Result<Store, StoreError> {
        let dir = results_root.join(&spec.name).join(spec.scale.name());
        let hash = spec.hash();
        let manifest_path = dir.join("manifest.json");
        let (replace, previous) = match Self::read_manifest(&dir) {
            Ok(Some(found)) if found.spec_hash != hash => (
                Some(StoreError::Mismatch {
                    dir: dir.display().to_string(),
                    found: found.spec_hash,
                    expected: hash.clone(),
                }),
                None,
            ),
            Ok(found) => (None, found),
            Err(e @ StoreError::Numerics { .. }) => (Some(e), None),
            Err(e) => return Err(e),
        };
        if let Some(refusal) = replace {
            if !fresh {
                return Err(refusal);
            }
            // Never move a folder out from under a process still training into it.
            drop(lock_folder(&dir, None)?);
            let secs = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let kept = PathBuf::from(format!("{}.replaced-{secs}", dir.display()));
            std::fs::rename(&dir, &kept).map_err(|e| io(&dir, e))?;
            eprintln!("kept the previous results as {}", kept.display());
        }
        // Runs trained on another version of their task (an edited robot file) are set aside
        // as rejected files before the manifest names the task as it is now, so a process
        // killed in between finds them changed again: they train again, and no copy of them
        // reaches shared-runs/ under the new task's run hashes.
        for (name, why) in changed_tasks(previous.as_ref(), spec) {
            let mut moved = 0;
            for key in spec.runs().iter().filter(|k| k.condition == name) {
                let path = dir.join(key.relative_path());
                if path.exists() {
                    set_aside(&path)?;
                    moved += 1;
                }
            }
            eprintln!(
                "note: {}: {moved} runs of {name} set aside (renamed *.rejected-<time>) and \
                 trained again: {why}",
                dir.display()
            );
        }
        let manifest = Manifest {
            spec: spec.name.clone(),
            scale: spec.scale.name().into(),
            spec_hash: hash.clone(),
            version: crate::VERSION.into(),
            numerics: crate::NUMERICS_VERSION,
            learner: spec.learner.clone(),
            tasks: task_marks(spec),
        };
        let text = serde_json::to_string_pretty(&manifest).expect("manifest serialises");
        write_atomic(&manifest_path, text.as_bytes())?;
        Ok(Store {
            dir,
            shared: results_root.join("shared-runs"),
            spec: spec.name.clone(),
            hash,
            learner: spec.learner.clone(),
            archive: None,
            changed: BTreeMap::new(),
        })
    }

    /// The learner that `results_root/<spec>/<scale>/`'s manifest names, if the folder exists
    /// and its runs are not CACLA+Var's: how a study of a folder another learner trained (from
    /// Python) knows whose runs it analyses. An error if the manifest cannot be read.
    pub fn manifest_learner(
        results_root: &Path,
        spec: &Spec,
    ) -> Result<Option<LearnerId>, StoreError> {
        let path = results_root
            .join(&spec.name)
            .join(spec.scale.name())
            .join("manifest.json");
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        let found: Manifest = serde_json::from_str(&text).map_err(|e| io(&path, e))?;
        Ok(found.learner)
    }

    /// The same store, also taking runs from `archive` by run hash, exactly as it takes
    /// `shared-runs/` (a run in both is the same run: its hash names its numbers).
    pub fn with_archive(mut self, archive: Arc<Archive>) -> Store {
        self.archive = Some(archive);
        self
    }

    /// Whether run `run_hash` comes from the archive (and not from `shared-runs/`).
    pub fn is_archived(&self, run_hash: &str) -> bool {
        !self.shared_path(run_hash).exists()
            && self.archive.as_ref().is_some_and(|a| a.contains(run_hash))
    }

    /// The folder: `results/<spec>/<scale>/` under the results root.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Takes the folder's advisory lock for training into it, or refuses at once if another
    /// process holds it. The lock files sit beside the folder: `<scale>.lock`, exclusive without
    /// a shard; shard K of N shares it with the other shards (which write disjoint runs) and
    /// holds `<scale>.lock-shard-K-of-N` alone, so two copies of one shard, or a whole grid
    /// beside its shards, are refused. The exclusive lock also removes the temporaries a killed
    /// writer left in the folder (see [`write_atomic`]).
    pub fn lock(&self, shard: Option<crate::grid::Shard>) -> Result<FolderLock, StoreError> {
        lock_folder(&self.dir, shard)
    }

    /// The hash of the spec the folder is for.
    pub fn spec_hash(&self) -> &str {
        &self.hash
    }
    /// The file of run `key`: [`RunKey::relative_path`] in the folder.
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
        match self.foreign(&record, key) {
            Some(why) => Err(io(&path, why)),
            None => Ok(Some(record)),
        }
    }

    /// Why `record` is not run `key` of this store's spec, if it is not.
    fn foreign(&self, record: &RunRecord, key: &RunKey) -> Option<String> {
        if let Some(why) = other_numerics(record) {
            return Some(why);
        }
        (record.spec_hash != self.hash || record.key != *key).then(|| {
            format!(
                "belongs to spec hash {} / run {}, not {} / {key}",
                record.spec_hash, record.key, self.hash
            )
        })
    }

    /// Whether run `key` has a file here (not checked; see [`Store::validate`]).
    pub fn is_finished(&self, key: &RunKey) -> bool {
        self.path(key).exists()
    }

    /// What the file of run `key` holds, read without changing anything: `Ok(None)` if there is
    /// no file, `Ok(Some(Ok(())))` for an intact record of this spec's run with `epochs` epochs,
    /// `Ok(Some(Err(why)))` for a file that is not UTF-8 or does not parse, is another spec's or
    /// run's, of another numerics version, has another number of epochs or impossible values
    /// ([`RunRecord::check_values`]).
    pub fn check(
        &self,
        key: &RunKey,
        epochs: u32,
    ) -> Result<Option<Result<(), String>>, StoreError> {
        let path = self.path(key);
        if let Some(why) = self.changed.get(&key.condition)
            && path.exists()
        {
            return Ok(Some(Err(why.clone())));
        }
        Ok(parse_record(&path)?.map(|parsed| {
            let record = parsed?;
            match self.foreign(&record, key) {
                Some(why) => Err(why),
                None => record.usable_for(epochs),
            }
        }))
    }

    /// [`Store::check`] before a grid counts run `key` as finished; a damaged or foreign file is
    /// renamed to `<file>.rejected-<unix time>` (never deleted), so that the run trains again.
    pub fn validate(&self, key: &RunKey, epochs: u32) -> Result<Validated, StoreError> {
        let why = match self.check(key, epochs)? {
            None => return Ok(Validated::Absent),
            Some(Ok(())) => return Ok(Validated::Finished),
            Some(Err(why)) => why,
        };
        Ok(Validated::MovedAside {
            path: set_aside(&self.path(key))?,
            reason: why,
        })
    }

    /// Saves `record` atomically (a temporary file, then a rename), with its digest
    /// ([`run_file_text`]).
    pub fn save(&self, record: &RunRecord) -> Result<(), StoreError> {
        write_atomic(&self.path(&record.key), run_file_text(record).as_bytes())
    }

    /// Whether some spec saved the run with hash `run_hash` (in `shared-runs/` or the archive).
    pub fn is_shared(&self, run_hash: &str) -> bool {
        self.shared_path(run_hash).exists()
            || self.archive.as_ref().is_some_and(|a| a.contains(run_hash))
    }

    /// The run with hash `run_hash` as saved by any spec, if there is an intact copy (one
    /// that parses, is of this numerics version and has possible values), read without
    /// changing anything; a damaged copy in `shared-runs/` gives way to the archive's.
    pub fn shared(&self, run_hash: &str) -> Result<Option<RunRecord>, StoreError> {
        let path = self.shared_path(run_hash);
        let intact = |r: &RunRecord| other_numerics(r).is_none() && r.check_values().is_ok();
        if let Some(Ok(record)) = parse_record(&path)?
            && intact(&record)
        {
            return Ok(Some(record));
        }
        Ok(self.archive.as_ref().and_then(|a| a.get(run_hash)).cloned())
    }

    /// Why the copy of `run_hash` in `shared-runs/` cannot be used for a spec of `epochs`
    /// epochs, if there is a copy and it cannot; `Ok(None)` also when there is none.
    fn shared_damage(&self, run_hash: &str, epochs: u32) -> Result<Option<String>, StoreError> {
        let path = self.shared_path(run_hash);
        Ok(parse_record(&path)?.and_then(|parsed| {
            let record = match parsed {
                Ok(r) => r,
                Err(why) => return Some(why),
            };
            other_numerics(&record).or_else(|| record.usable_for(epochs).err())
        }))
    }

    /// Where run `run_hash` of a spec of `epochs` epochs would be taken from, found without
    /// changing anything (damaged copies do not count).
    pub fn source(&self, run_hash: &str, epochs: u32) -> Result<Source, StoreError> {
        if self.shared_path(run_hash).exists() && self.shared_damage(run_hash, epochs)?.is_none() {
            return Ok(Source::Shared);
        }
        let archived = self.archive.as_ref().and_then(|a| a.get(run_hash));
        Ok(match archived {
            Some(r) if r.usable_for(epochs).is_ok() => Source::Archived,
            _ => Source::None,
        })
    }

    /// Why the archive holds run `run_hash` but cannot give it, if so (the batch and the
    /// reason, as [`Rejected`]).
    pub fn archive_damage(&self, run_hash: &str, epochs: u32) -> Option<Rejected> {
        let archive = self.archive.as_ref()?;
        if let Some(d) = archive.damaged_run(run_hash) {
            return Some(Rejected {
                what: format!(
                    "archived run {} ({}) in {}",
                    d.run_hash,
                    d.key,
                    d.batch.display()
                ),
                reason: d.reason.clone(),
            });
        }
        let record = archive.get(run_hash)?;
        let why = record.usable_for(epochs).err()?;
        let batch = archive
            .batch_of(run_hash)
            .map(|b| b.path.display().to_string());
        Some(Rejected {
            what: format!(
                "archived run {run_hash} ({}) in {}",
                record.key,
                batch.unwrap_or_default()
            ),
            reason: why,
        })
    }

    /// The run with hash `run_hash` for a spec of `epochs` epochs, from `shared-runs/` or else
    /// the archive. A damaged copy in `shared-runs/` is set aside (renamed, never deleted) and a
    /// damaged archived run is not used; each is pushed to `rejected`.
    pub fn take(
        &self,
        run_hash: &str,
        epochs: u32,
        rejected: &mut Vec<Rejected>,
    ) -> Result<Option<(RunRecord, Source)>, StoreError> {
        let path = self.shared_path(run_hash);
        match self.shared_damage(run_hash, epochs)? {
            Some(reason) => rejected.push(Rejected {
                what: set_aside(&path)?,
                reason,
            }),
            None => {
                if let Some(record) = read_record(&path)? {
                    return Ok(Some((record, Source::Shared)));
                }
            }
        }
        if let Some(damage) = self.archive_damage(run_hash, epochs) {
            rejected.push(damage);
            return Ok(None);
        }
        Ok(self
            .archive
            .as_ref()
            .and_then(|a| a.get(run_hash))
            .map(|r| (r.clone(), Source::Archived)))
    }

    /// Offers the finished run `key` to other specs under `run_hash`: its file is copied unless
    /// a copy is there already (or the run is archived).
    pub fn share(&self, key: &RunKey, run_hash: &str) -> Result<(), StoreError> {
        let shared = self.shared_path(run_hash);
        if self.is_shared(run_hash) {
            return Ok(());
        }
        let path = self.path(key);
        let bytes = std::fs::read(&path).map_err(|e| io(&path, e))?;
        write_replaceable(&shared, &bytes)
    }

    fn shared_path(&self, run_hash: &str) -> PathBuf {
        self.shared.join(format!("{run_hash}.json"))
    }

    /// Saves another spec's copy of a run as `key` of this store.
    pub fn adopt(&self, key: &RunKey, shared: RunRecord) -> Result<(), StoreError> {
        let record = self.record(key.clone(), shared.initial, shared.epochs, shared.stopped);
        write_replaceable(&self.path(key), run_file_text(&record).as_bytes())
    }

    /// A record for `key` of this store's spec.
    pub fn record(
        &self,
        key: RunKey,
        initial: Evaluation,
        epochs: Vec<EpochMetrics>,
        stopped: Option<Stopped>,
    ) -> RunRecord {
        RunRecord {
            spec: self.spec.clone(),
            spec_hash: self.hash.clone(),
            version: crate::VERSION.into(),
            numerics: crate::NUMERICS_VERSION,
            key,
            initial,
            epochs,
            stopped,
            learner: self.learner.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Scale;

    fn spec() -> Spec {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        Spec::load(&root.join("experiments/fig-nao2.toml"), Scale::Quick, &root).unwrap()
    }

    fn key() -> RunKey {
        RunKey {
            condition: "nao2".into(),
            schedule: "0".into(),
            seed: 1,
        }
    }

    #[test]
    fn a_stopped_record_is_whole_only_with_the_epochs_before_its_stop() {
        let spec = spec();
        let epoch = |epoch| EpochMetrics {
            epoch,
            cumulative_steps: 100 * u64::from(epoch),
            failure_rate: 0.5,
            positioning_error: 1.0,
            test_mean_episode_length: 10.0,
            ask_likelihood: 0.0,
            train_failure_rate: 0.5,
            train_mean_episode_length: 10.0,
            consultations: 0,
            mistakes: 0,
            undone_fraction: 0.0,
            validation_failure_rate: None,
            validation_positioning_error: None,
            capacity: None,
        };
        let mut r = RunRecord {
            spec: spec.name.clone(),
            spec_hash: spec.hash(),
            version: crate::VERSION.into(),
            numerics: crate::NUMERICS_VERSION,
            key: key(),
            initial: Evaluation {
                failure_rate: 1.0,
                positioning_error: 2.0,
                mean_episode_length: 20.0,
            },
            epochs: (1..=spec.epochs).map(epoch).collect(),
            stopped: None,
            learner: None,
        };
        assert_eq!(r.complete_for(spec.epochs), Ok(()));
        assert!(r.complete_for(spec.epochs + 1).is_err());
        let stop = |epoch| {
            Some(Stopped {
                epoch,
                cause: StopCause::Diverged,
                message: "m".into(),
            })
        };
        // A stop in the last epoch holds the epochs before it.
        r.epochs.pop();
        r.stopped = stop(spec.epochs);
        assert_eq!(r.complete_for(spec.epochs), Ok(()));
        for wrong in [0, spec.epochs - 1, spec.epochs + 1] {
            r.stopped = stop(wrong);
            assert!(
                r.complete_for(spec.epochs).is_err(),
                "stop in epoch {wrong}"
            );
        }
        // The field round-trips and is absent from a whole record.
        r.stopped = stop(spec.epochs);
        let text = serde_json::to_string(&r).unwrap();
        assert!(text.contains(r#""stopped":{"epoch":"#) && text.contains(r#""cause":"diverged""#));
        assert_eq!(serde_json::from_str::<RunRecord>(&text).unwrap(), r);
        r.stopped = None;
        assert!(!serde_json::to_string(&r).unwrap().contains("stopped"));
    }

    #[test]
    fn a_run_file_carries_its_digest_and_any_edit_is_found() {
        let spec = spec();
        let key = spec.runs()[0].clone();
        let evaluation = Evaluation {
            failure_rate: 0.5,
            positioning_error: 0.25,
            mean_episode_length: 10.0,
        };
        let record = RunRecord {
            spec: spec.name.clone(),
            spec_hash: spec.hash(),
            version: crate::VERSION.into(),
            numerics: crate::NUMERICS_VERSION,
            key,
            initial: evaluation,
            epochs: Vec::new(),
            stopped: None,
            learner: None,
        };
        let text = run_file_text(&record);
        assert_eq!(parse_run_file(&text), Ok(record.clone()));
        // The record's JSON is the file's, with the digest as its last key.
        let json = serde_json::to_string(&record).unwrap();
        assert!(text.starts_with(json.trim_end_matches('}')));
        // An edited value, a removed digest, a digest of another type: each refused.
        let edited = text.replacen("\"failure_rate\":0.5", "\"failure_rate\":0.75", 1);
        assert_ne!(edited, text);
        let got = parse_run_file(&edited).unwrap_err();
        assert!(got.contains("does not match its digest"), "{got}");
        assert!(
            parse_run_file(&json)
                .unwrap_err()
                .contains("carries no digest")
        );
        assert_eq!(read_run_text(&json, false), Ok(record.clone()));
        let wrong_type = format!("{},\"digest\":7}}", json.trim_end_matches('}'));
        assert!(
            parse_run_file(&wrong_type)
                .unwrap_err()
                .contains("not a SHA-256")
        );
        assert!(read_run_text(&edited, false).is_err());
    }

    #[test]
    fn runs_of_another_numerics_version_are_refused_not_reused() {
        let root = std::env::temp_dir().join(format!("feedfreq-numerics-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let spec = spec();
        let store = Store::open(&root, &spec, false).unwrap();
        let initial = Evaluation {
            failure_rate: 1.0,
            positioning_error: 0.5,
            mean_episode_length: 20.0,
        };
        let mut record = store.record(key(), initial, Vec::new(), None);
        // A record of this version with the wrong number of epochs, then one of another version.
        store.save(&record).unwrap();
        assert!(
            matches!(store.check(&key(), spec.epochs), Ok(Some(Err(why))) if why.contains("epochs"))
        );
        record.numerics = 0;
        store.save(&record).unwrap();
        let Ok(Some(Err(why))) = store.check(&key(), 0) else {
            panic!("an old record must not check out");
        };
        assert!(why.contains("numerics version 0"), "{why}");
        assert!(store.load(&key()).is_err());
        // validate() sets it aside (never deletes) and the run counts as absent.
        let Validated::MovedAside { path, .. } = store.validate(&key(), 0).unwrap() else {
            panic!("expected the file set aside");
        };
        assert!(Path::new(&path).exists() && !store.is_finished(&key()));
        assert_eq!(store.validate(&key(), 0).unwrap(), Validated::Absent);
        // A folder whose manifest is of another version: a refusal naming both versions...
        let manifest = store.dir().join("manifest.json");
        let text = std::fs::read_to_string(&manifest).unwrap();
        let old = text.replace(
            &format!("\"numerics\": {}", crate::NUMERICS_VERSION),
            "\"numerics\": 0",
        );
        assert_ne!(old, text);
        std::fs::write(&manifest, old).unwrap();
        match Store::open(&root, &spec, false) {
            Err(StoreError::Numerics {
                found, expected, ..
            }) => {
                assert_eq!((found, expected), (0, crate::NUMERICS_VERSION));
            }
            other => panic!("expected a numerics refusal, got {other:?}"),
        }
        assert!(Store::peek(&root, &spec).is_err());
        // ... until --fresh, which keeps the old folder.
        Store::open(&root, &spec, true).unwrap();
        let kept = std::fs::read_dir(root.join("fig-nao2"))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .contains("replaced")
            })
            .count();
        assert_eq!(kept, 1);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn one_process_per_folder_and_one_per_shard() {
        use crate::grid::Shard;
        let root = std::env::temp_dir().join(format!("feedfreq-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let store = Store::open(&root, &spec(), false).unwrap();
        let shard = |index| Some(Shard { index, count: 2 });
        let whole = store.lock(None).unwrap();
        // (File locks conflict between open file descriptions, so this models a second process.)
        assert!(matches!(store.lock(None), Err(StoreError::Locked { .. })));
        assert!(matches!(
            store.lock(shard(0)),
            Err(StoreError::Locked { .. })
        ));
        drop(whole);
        let zero = store.lock(shard(0)).unwrap();
        let one = store.lock(shard(1)).unwrap();
        assert!(matches!(
            store.lock(shard(0)),
            Err(StoreError::Locked { .. })
        ));
        assert!(matches!(store.lock(None), Err(StoreError::Locked { .. })));
        drop((zero, one));
        store.lock(None).unwrap();
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn shards_of_another_count_are_refused_while_they_train() {
        use crate::grid::Shard;
        let root = std::env::temp_dir().join(format!("feedfreq-shardn-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let store = Store::open(&root, &spec(), false).unwrap();
        let two = store.lock(Some(Shard { index: 0, count: 2 })).unwrap();
        match store.lock(Some(Shard { index: 1, count: 3 })) {
            Err(StoreError::Locked { what, .. }) => assert!(what.contains("0/2"), "{what}"),
            other => panic!("expected a refusal, got {other:?}"),
        }
        store.lock(Some(Shard { index: 1, count: 2 })).unwrap();
        drop(two);
        // The 2-shard grid is over: its lock files left beside the folder are no obstacle.
        store.lock(Some(Shard { index: 1, count: 3 })).unwrap();
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn the_clean_up_follows_no_symlink_out_of_the_folder() {
        let root = std::env::temp_dir().join(format!("feedfreq-symlink-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let outside = root.join("outside");
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("precious.tmp.123"), b"keep").unwrap();
        let store = Store::open(&root.join("results"), &spec(), false).unwrap();
        std::os::unix::fs::symlink(&outside, store.dir().join("link")).unwrap();
        std::os::unix::fs::symlink(
            outside.join("precious.tmp.123"),
            store.dir().join("f.tmp.9"),
        )
        .unwrap();
        // Two links up the tree: a loop for a walker that follows them.
        std::os::unix::fs::symlink("..", store.dir().join("up")).unwrap();
        std::os::unix::fs::symlink("..", outside.join("up")).unwrap();
        drop(store.lock(None).unwrap());
        assert_eq!(
            std::fs::read(outside.join("precious.tmp.123")).unwrap(),
            b"keep"
        );
        // A symlinked run file is not read through either: it is damage, set aside.
        let key = key();
        std::fs::create_dir_all(store.path(&key).parent().unwrap()).unwrap();
        std::os::unix::fs::symlink(outside.join("precious.tmp.123"), store.path(&key)).unwrap();
        assert!(matches!(
            store.check(&key, 1),
            Ok(Some(Err(why))) if why.contains("not a regular file")
        ));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn the_whole_grid_lock_removes_a_killed_writers_temporaries() {
        use crate::grid::Shard;
        let root = std::env::temp_dir().join(format!("feedfreq-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let store = Store::open(&root, &spec(), false).unwrap();
        let run = store.dir.join("nao2/L0.1");
        std::fs::create_dir_all(&run).unwrap();
        let names = [
            "seed3.json",
            "seed3.tmp.4711",
            "seed4.tmp.json",
            "notes.tmp",
        ];
        for name in names {
            std::fs::write(run.join(name), b"{}").unwrap();
        }
        let present = || names.map(|n| run.join(n).exists());
        // A shard's lock leaves them: another shard may be writing.
        drop(store.lock(Some(Shard { index: 0, count: 2 })).unwrap());
        assert_eq!(present(), [true; 4]);
        drop(store.lock(None).unwrap());
        assert_eq!(present(), [true, false, true, true]);
        std::fs::remove_dir_all(&root).unwrap();
    }
}
