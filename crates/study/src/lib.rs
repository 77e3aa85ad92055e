//! One study: a spec at one scale, its results folder and the committed run archive, with
//! what can be asked of it — where it stands ([`Study::status`]), train what is missing
//! ([`Study::run`]), retrain archived runs to check them ([`Study::verify`]) and analyse
//! ([`Study::analyse`]).
//!
//! `feedfreq-bench-harness` trains and stores runs, `feedfreq-report` analyses stored runs;
//! this crate sits above both and is the one orchestration `cargo xtask reproduce` and the
//! Python package's `feedfreq.Study` share, so that a study run from either writes the same
//! records and the same tables. It computes and returns typed results; printing is the
//! caller's (ripgrep's split of computing from printing).
//!
//! Invariants: a run is trained only if it is neither finished in the folder, nor in
//! `shared-runs/` (unless reuse is off), nor in the archive; the folder is locked while a
//! study trains and analyses, so a second process on it is refused; the analysis reads the
//! folder only, never the clock or the thread count, so a resumed study and an uninterrupted
//! one write the same files.
//!
//! The crate's README follows: what it is for, and an example (a doc test).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::grid::{RunKey, Shard, of_conditions};
use feedfreq_bench_harness::learner::LearnerId;
use feedfreq_bench_harness::runner::{
    self, GridError, GridOptions, GridReport, GroupStatus, Verification,
};
use feedfreq_bench_harness::spec::{Scale, Spec, SpecError};
use feedfreq_bench_harness::store::{FolderLock, Rejected, Store, StoreError};
use feedfreq_report::analysis::{self, AnalysisError, Outputs};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// Why a study could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The spec file is malformed or names what does not exist.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The results folder or the archive failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The grid could not run (a selection that is not the grid's).
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The analysis failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The spec's kind trains nothing (Tables 1 and 2, `tasks`): it has no grid to study.
    #[error("{0}: its kind trains nothing, so it has no grid of runs")]
    NoGrid(String),
    /// `--no-train` and some runs are nowhere to be taken from.
    #[error(
        "--no-train: {missing} of {selected} runs of {spec} are neither finished in {dir} nor in \
         shared-runs nor in the archive, by condition and L: {groups}{damaged}; run without \
         --no-train to train them"
    )]
    WouldTrain {
        /// The spec.
        spec: String,
        /// Runs that would be trained.
        missing: usize,
        /// Runs selected.
        selected: usize,
        /// The results folder.
        dir: String,
        /// `condition L=… (n)`, comma-separated.
        groups: String,
        /// Archived copies that could not be used, if any.
        damaged: String,
    },
    /// Verification asked for more runs than are archived, or for all of none.
    #[error("{0}")]
    Verify(String),
    /// The built-in trainer asked to train runs of a study whose learner is another one (its
    /// runs come from Python), or a record handed in that is not one of the study's runs.
    #[error("{0}")]
    Learner(String),
}

/// Which runs of the grid an operation covers: a shard, some conditions, or all.
#[derive(Clone, Debug, Default)]
pub struct Selection {
    /// Only this slice of the grid.
    pub shard: Option<Shard>,
    /// Only the runs of these conditions (empty: all).
    pub conditions: Vec<String>,
}

impl Selection {
    /// The whole grid.
    pub fn all() -> Selection {
        Selection::default()
    }

    fn is_all(&self) -> bool {
        self.shard.is_none() && self.conditions.is_empty()
    }

    fn runs(&self, spec: &Spec) -> Result<Vec<RunKey>, StudyError> {
        let mut runs = of_conditions(spec.runs(), &self.conditions)
            .map_err(|e| StudyError::Grid(GridError::Selection(e)))?;
        if let Some(shard) = self.shard {
            runs = shard.select(&runs);
        }
        Ok(runs)
    }
}

/// Where a study stands, read without writing anything.
#[derive(Debug)]
pub struct Status {
    /// The folder the study's runs go to.
    pub dir: PathBuf,
    /// Runs selected.
    pub runs: usize,
    /// Per condition and L, in grid order.
    pub groups: Vec<GroupStatus>,
    /// The folder holds another spec's results (their spec hash): the study refuses to run
    /// there until started afresh.
    pub other_spec: Option<String>,
    /// The study's own spec hash.
    pub spec_hash: String,
    /// Archived runs the archive holds but cannot give (digest or value checks failed).
    pub damaged_archived: Vec<Rejected>,
}

impl Status {
    /// Runs that running the study would train.
    pub fn to_train(&self) -> usize {
        self.groups.iter().map(|g| g.to_train).sum()
    }

    /// The sum of one count over the groups.
    pub fn sum(&self, f: impl Fn(&GroupStatus) -> usize) -> usize {
        self.groups.iter().map(f).sum()
    }
}

/// How [`Study::run`] runs.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (0: all cores).
    pub jobs: usize,
    /// Which runs.
    pub selection: Selection,
    /// Start afresh when the folder holds another spec's results (kept under a new name).
    pub fresh: bool,
    /// Train every run, even one `shared-runs/` holds (the archive is still used).
    pub no_reuse: bool,
    /// Train nothing: fail before anything is trained or analysed if a run is missing.
    pub no_train: bool,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Without a bar, a line on stderr at most this often.
    pub log_every: Option<Duration>,
}

/// What [`Study::run`] did.
#[derive(Debug)]
pub struct RunOutcome {
    /// The grid execution.
    pub report: GridReport,
    /// The analysis, when every run of the grid is there; `None` after a partial selection
    /// with runs of other shards or conditions still missing ([`RunOutcome::missing`]).
    pub outputs: Option<Outputs>,
    /// Runs of the whole grid still missing after a partial selection.
    pub missing: usize,
}

/// A spec at one scale, its results folder and the run archive.
#[derive(Debug)]
pub struct Study {
    spec: Spec,
    results: PathBuf,
    archive: Arc<Archive>,
}

impl Study {
    /// The spec file `path` at `scale` (relative paths inside it resolved against `root`),
    /// with results under `results` and runs taken from `archive`.
    pub fn open(
        path: &Path,
        scale: Scale,
        root: &Path,
        results: &Path,
        archive: Arc<Archive>,
    ) -> Result<Study, StudyError> {
        let spec = Spec::load(path, scale, root)?;
        Store::manifest_learner(results, &spec)?;
        Ok(Study::of(spec, results, archive))
    }

    /// A study of an already loaded spec. Its learner is the one the folder's manifest names,
    /// if the folder holds another learner's runs (trained outside, from Python), else the
    /// spec's; a manifest that cannot be read is reported by the first operation that reads
    /// the folder.
    pub fn of(mut spec: Spec, results: &Path, archive: Arc<Archive>) -> Study {
        if spec.learner.is_none()
            && let Ok(Some(learner)) = Store::manifest_learner(results, &spec)
        {
            spec.learner = Some(learner);
        }
        Study {
            spec,
            results: results.to_path_buf(),
            archive,
        }
    }

    /// The resolved spec.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The same study with its runs trained by `learner` (`None`: the built-in CACLA+Var).
    /// [`Study::open`] takes the learner the folder's manifest names; a study of another
    /// learner than the folder's sees the folder as another spec's (their spec hashes differ).
    pub fn with_learner(mut self, learner: Option<LearnerId>) -> Study {
        self.spec.learner = learner;
        self
    }

    /// The learner of the study's runs (`None`: CACLA+Var).
    pub fn learner(&self) -> Option<&LearnerId> {
        self.spec.learner.as_ref()
    }

    /// The results root (the study's folder is `<results>/<spec>/<scale>/`).
    pub fn results(&self) -> &Path {
        &self.results
    }

    /// The archive.
    pub fn archive(&self) -> &Arc<Archive> {
        &self.archive
    }

    fn grid(&self) -> Result<(), StudyError> {
        if self.spec.kind.trains() {
            Ok(())
        } else {
            Err(StudyError::NoGrid(self.spec.name.clone()))
        }
    }

    /// Where the selected runs stand: finished, damaged, in `shared-runs/`, archived, to
    /// train (`no_reuse`: shared runs would be trained). Reads, never writes.
    pub fn status(&self, selection: &Selection) -> Result<Status, StudyError> {
        self.grid()?;
        let (store, other) = Store::peek(&self.results, &self.spec)?;
        let store = store.with_archive(Arc::clone(&self.archive));
        let runs = selection.runs(&self.spec)?;
        let groups = runner::grid_status(&store, other.is_some(), &self.spec, &runs)?;
        Ok(Status {
            dir: store.dir().to_path_buf(),
            runs: runs.len(),
            groups,
            other_spec: other,
            spec_hash: store.spec_hash().to_owned(),
            damaged_archived: damaged_archived(&self.spec, &store, &runs),
        })
    }

    /// Takes or trains every selected run that is not finished, then, if the whole grid is
    /// there, analyses it into the study's folder. The folder is locked throughout.
    pub fn run(&self, options: &RunOptions) -> Result<RunOutcome, StudyError> {
        self.grid()?;
        if let Some(learner) = self.learner()
            && !options.no_train
        {
            let missing = self.status(&options.selection)?.to_train();
            if missing > 0 {
                return Err(StudyError::Learner(format!(
                    "{}: {missing} runs of learner {} are missing; the built-in trainer trains \
                     only CACLA+Var, so train them where the learner lives (Python: \
                     feedfreq.Study(...).run(learner=...)), or analyse what is there with \
                     --no-train once every run is in",
                    self.results
                        .join(&self.spec.name)
                        .join(self.spec.scale.name())
                        .display(),
                    learner.label()
                )));
            }
        }
        let store = Store::open(&self.results, &self.spec, options.fresh)?
            .with_archive(Arc::clone(&self.archive));
        let _lock = store.lock(options.selection.shard)?;
        if options.no_train {
            refuse_training(&self.spec, &store, &options.selection)?;
        }
        let report = runner::run_grid(
            &self.spec,
            &store,
            GridOptions {
                jobs: options.jobs,
                shard: options.selection.shard,
                conditions: options.selection.conditions.clone(),
                progress: options.progress,
                log_every: options.log_every,
                reuse: !options.no_reuse,
            },
        )?;
        if !report.failed.is_empty() {
            return Ok(RunOutcome {
                report,
                outputs: None,
                missing: 0,
            });
        }
        if !options.selection.is_all() {
            let missing = self
                .spec
                .runs()
                .iter()
                .filter(|k| !store.is_finished(k))
                .count();
            if missing > 0 {
                return Ok(RunOutcome {
                    report,
                    outputs: None,
                    missing,
                });
            }
        }
        let outputs = analysis::analyse(&self.spec, &store)?;
        Ok(RunOutcome {
            report,
            outputs: Some(outputs),
            missing: 0,
        })
    }

    /// Analyses the study's folder (every run must be there).
    pub fn analyse(&self) -> Result<Outputs, StudyError> {
        self.grid()?;
        let store =
            Store::open(&self.results, &self.spec, false)?.with_archive(Arc::clone(&self.archive));
        let _lock = store.lock(None)?;
        Ok(analysis::analyse(&self.spec, &store)?)
    }

    /// The study's runs as the analysis reads them, per condition (every run must be in the
    /// folder).
    pub fn load(&self) -> Result<Vec<analysis::ConditionRuns>, StudyError> {
        self.grid()?;
        let store =
            Store::open(&self.results, &self.spec, false)?.with_archive(Arc::clone(&self.archive));
        Ok(analysis::load(&self.spec, &store)?)
    }

    /// Archived runs of the study.
    pub fn archived(&self) -> usize {
        runner::archived_runs(&self.spec, &self.archive).len()
    }

    /// Retrains `n` archived runs drawn with `seed` (`None`: all) and returns each run's
    /// comparison with its record; refuses `n` above the number archived before training.
    pub fn verify(
        &self,
        n: Option<usize>,
        seed: u64,
        jobs: usize,
    ) -> Result<Vec<Verification>, StudyError> {
        self.grid()?;
        let archived = self.archived();
        let where_ = || {
            format!(
                "the archive ({}) holds {archived} of {}'s runs at {} scale",
                self.archive.dir().display(),
                self.spec.name,
                self.spec.scale.name()
            )
        };
        match n {
            None if archived == 0 => {
                return Err(StudyError::Verify(format!("--verify all: {}", where_())));
            }
            Some(n) if n > archived => {
                return Err(StudyError::Verify(format!(
                    "--verify {n}: {}; allowed are 1 to {archived}, or `all`",
                    where_()
                )));
            }
            Some(0) => {
                return Err(StudyError::Verify(
                    "--verify 0 retrains nothing: allowed are 1 to the number archived, or `all`"
                        .into(),
                ));
            }
            _ => {}
        }
        Ok(runner::verify_archived(
            &self.spec,
            &self.archive,
            n,
            seed,
            jobs,
        ))
    }
}

/// A study's folder held for a learner that trains outside this process (a Python agent):
/// the runs it still has to train, and [`Trainer::save`] for each one it finishes. The folder
/// is locked while it lives, as [`Study::run`] locks it.
#[derive(Debug)]
pub struct Trainer {
    spec: Spec,
    store: Store,
    to_train: Vec<RunKey>,
    _lock: FolderLock,
}

impl Study {
    /// Opens the study's folder (`fresh`: afresh if it holds another spec's or learner's
    /// runs, kept under a new name) for training the selected runs outside, by the study's
    /// learner, which must not be the built-in one.
    pub fn trainer(&self, selection: &Selection, fresh: bool) -> Result<Trainer, StudyError> {
        self.grid()?;
        if self.learner().is_none() {
            return Err(StudyError::Learner(
                "a study of the built-in CACLA+Var trains with Study::run; name the outside \
                 learner with Study::with_learner"
                    .into(),
            ));
        }
        let store = Store::open(&self.results, &self.spec, fresh)?;
        let lock = store.lock(selection.shard)?;
        let to_train = selection
            .runs(&self.spec)?
            .into_iter()
            .filter(|k| !store.is_finished(k))
            .collect();
        Ok(Trainer {
            spec: self.spec.clone(),
            store,
            to_train,
            _lock: lock,
        })
    }
}

impl Trainer {
    /// The selected runs not yet finished in the folder, in grid order.
    pub fn to_train(&self) -> &[RunKey] {
        &self.to_train
    }

    /// What run `key` trains on (the task, L schedule, seed, epochs, teacher, Steps_max
    /// accounting, hyperparameters), as the built-in trainer would.
    pub fn config(&self, key: &RunKey) -> feedfreq_cacla::RunConfig {
        runner::run_config(&self.spec, key)
    }

    /// The datasets' seed.
    pub fn dataset_seed(&self) -> u64 {
        self.spec.dataset_seed
    }

    /// Runs of the whole grid (every shard and condition) not yet in the folder.
    pub fn missing(&self) -> usize {
        self.spec
            .runs()
            .iter()
            .filter(|k| !self.store.is_finished(k))
            .count()
    }

    /// Analyses the folder under the trainer's lock, as [`Study::run`] analyses after its
    /// shard (so that shards that finish together do not lock each other out); every run of
    /// the grid must be there.
    pub fn analyse(&self) -> Result<Outputs, StudyError> {
        Ok(analysis::analyse(&self.spec, &self.store)?)
    }

    /// Saves run `key` as trained outside: its record names the study's learner. Refused
    /// (nothing written) unless `key` is one of the runs to train, `trained` holds every
    /// epoch of the spec (or those before a stop) and its values are ones a run can produce.
    pub fn save(&self, key: &RunKey, trained: runner::Trained) -> Result<(), StudyError> {
        if !self.to_train.contains(key) {
            return Err(StudyError::Learner(format!(
                "run {}/L{}/seed{} is not one of the {} runs this trainer has to train",
                key.condition,
                key.schedule.label(),
                key.seed,
                self.to_train.len()
            )));
        }
        let record = self.store.record(
            key.clone(),
            trained.initial,
            trained.epochs,
            trained.stopped,
        );
        let bad = |why: String| {
            StudyError::Learner(format!(
                "run {}/L{}/seed{}: {why}",
                key.condition,
                key.schedule.label(),
                key.seed
            ))
        };
        record.usable_for(self.spec.epochs).map_err(bad)?;
        self.store.save(&record)?;
        Ok(())
    }
}

/// `no_train`: fails unless every selected run is finished, shared or archived.
fn refuse_training(spec: &Spec, store: &Store, selection: &Selection) -> Result<(), StudyError> {
    let runs = selection.runs(spec)?;
    let groups = runner::grid_status(store, false, spec, &runs)?;
    let missing: Vec<String> = groups
        .iter()
        .filter(|g| g.to_train > 0)
        .map(|g| format!("{} L={} ({})", g.condition, g.schedule, g.to_train))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let damaged: Vec<String> = damaged_archived(spec, store, &runs)
        .into_iter()
        .map(|d| format!("{}: {}", d.what, d.reason))
        .collect();
    Err(StudyError::WouldTrain {
        spec: spec.name.clone(),
        missing: groups.iter().map(|g| g.to_train).sum(),
        selected: runs.len(),
        dir: store.dir().display().to_string(),
        groups: first_and_count(&missing, ", ", SHOWN_GROUPS, "groups"),
        damaged: if damaged.is_empty() {
            String::new()
        } else {
            format!(
                "; among them, archived but not used (damaged): {}",
                first_and_count(&damaged, "; ", SHOWN_DAMAGED, "damaged runs")
            )
        },
    })
}

/// How many groups (condition and L) and damaged runs a `--no-train` refusal names before it
/// counts the rest: a grid of thousands of missing runs is one readable line, not one of
/// hundreds of kilobytes.
const SHOWN_GROUPS: usize = 12;
const SHOWN_DAMAGED: usize = 3;

/// The first `shown` of `items` joined by `sep`, then `... and N more <what>` for the rest.
fn first_and_count(items: &[String], sep: &str, shown: usize, what: &str) -> String {
    let mut text = items[..items.len().min(shown)].join(sep);
    if items.len() > shown {
        text += &format!("{sep}and {} more {what}", items.len() - shown);
    }
    text
}

/// The archived runs among `runs` that the archive holds but cannot give, for runs not
/// finished in the folder.
fn damaged_archived(spec: &Spec, store: &Store, runs: &[RunKey]) -> Vec<Rejected> {
    runs.iter()
        .filter(|k| !matches!(store.check(k, spec.epochs), Ok(Some(Ok(())))))
        .filter_map(|k| store.archive_damage(&runner::run_hash(spec, k), spec.epochs))
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_long_refusal_names_the_first_items_and_counts_the_rest() {
        let items: Vec<String> = (0..5).map(|i| format!("g{i}")).collect();
        assert_eq!(
            super::first_and_count(&items, ", ", 5, "groups"),
            "g0, g1, g2, g3, g4"
        );
        assert_eq!(
            super::first_and_count(&items, ", ", 2, "groups"),
            "g0, g1, and 3 more groups"
        );
    }
}
