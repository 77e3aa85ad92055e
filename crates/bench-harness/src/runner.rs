//! Executes a grid: pending runs in parallel on `jobs` worker threads, one progress bar for the
//! whole grid (ETA and environment steps per second) or, in a batch log, a line now and then;
//! every finished run saved at once.
//!
//! Each run depends only on its spec entry, its seed and the condition's datasets (built once
//! and shared read-only), so results are identical for any number of threads. A run another spec
//! already trained with the same run hash is copied instead of trained (`reuse`).

use crate::archive::Archive;
use crate::grid::{RunKey, ScheduleKey, Shard};
use crate::spec::{Spec, fingerprint};
use crate::store::{Rejected, RunRecord, Source, Stopped, Store, StoreError, Validated};
use feedfreq_cacla::{
    ACTOR_UPDATES_PER_STEP, ActorBudget, EpochMetrics, Evaluation, Event, Hyperparams, Run,
    RunConfig, TrainError,
};
use feedfreq_kinematics::{Condition, Datasets, Split};
use feedfreq_teacher::{Imperfection, Schedule, StepCount};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How [`run_grid`] runs a grid.
#[derive(Clone, Debug)]
pub struct GridOptions {
    /// Worker threads (0: all cores).
    pub jobs: usize,
    /// Only this slice of the grid (a cluster job's).
    pub shard: Option<Shard>,
    /// Only the runs of these conditions ([`crate::grid::of_conditions`]; empty: all).
    pub conditions: Vec<String>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
    /// Without a bar (a batch job's log, CI), print a line on stderr when a run finishes, at
    /// most this often: runs done, steps per second and the time left.
    pub log_every: Option<Duration>,
    /// Take runs another spec already saved under the same run hash (see [`crate::store`])
    /// instead of training them.
    pub reuse: bool,
}

/// What a grid execution did.
#[derive(Debug, Default)]
pub struct GridReport {
    /// Runs of the grid (of this shard, if sharded).
    pub selected: usize,
    /// Already finished before this execution.
    pub skipped: usize,
    /// Taken from another spec's identical run in `shared-runs/`.
    pub reused: usize,
    /// Taken from the committed run archive.
    pub archived: usize,
    /// Trained and saved now.
    pub completed: usize,
    /// Of the runs trained now, those whose learner failed deterministically (see
    /// [`Stopped`]): saved like the others, named here.
    pub stopped: Vec<(RunKey, Stopped)>,
    /// Runs that ended with an error of the grid (not of the learner) and were not saved; the
    /// others still finished and were saved.
    pub failed: Vec<(RunKey, String)>,
    /// Damaged or foreign run files renamed aside (new path, why) and taken again or trained.
    pub rejected: Vec<(String, String)>,
    /// Copies not taken because they are damaged: files of `shared-runs/` set aside, archived
    /// runs that fail their digest or value checks (what, why); the runs were taken from
    /// elsewhere or trained into the results folder.
    pub not_taken: Vec<Rejected>,
    /// Training steps of the episodes trained now.
    pub steps: u64,
    /// Wall-clock seconds of the execution.
    pub seconds: f64,
}

/// Why [`run_grid`] could not run the grid.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// The result store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The selected conditions are not the grid's (the message lists the allowed ones).
    #[error("{0}")]
    Selection(String),
}

/// The threads for `tasks` independent runs asked `jobs` (0: all cores): never more than
/// there are runs, at least one. The grid and the verification of archived runs both use it.
pub fn worker_threads(jobs: usize, tasks: usize) -> usize {
    match jobs {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .min(tasks)
    .max(1)
}

/// The training configuration of one run.
pub fn run_config(spec: &Spec, key: &RunKey) -> RunConfig {
    let schedule = spec
        .schedule(&key.schedule)
        .expect("keys come from the spec")
        .schedule
        .clone();
    let plan = spec
        .condition(&key.condition)
        .expect("keys come from the spec");
    // Only a schedule that reads it evaluates the validation set (every other run keeps its
    // hash and its cost).
    let validation = schedule.reads_validation();
    RunConfig {
        condition: Condition::by_name(plan.task()).expect("checked by the spec"),
        hyperparams: plan.hyperparams.clone(),
        schedule,
        seed: key.seed,
        epochs: spec.epochs,
        validation,
        learn: spec.kind != crate::spec::Kind::Complexity,
        steps_max_counts: spec.steps_max_counts,
        teacher: plan.teacher,
        actor_budget: ActorBudget::PerStep(ACTOR_UPDATES_PER_STEP),
        capacity: spec.capacity,
    }
}

/// What determines a run's numbers; its fingerprint is the run hash of [`crate::store`].
#[derive(Serialize)]
struct RunIdentity<'a> {
    /// [`Condition::identity`]: the task's content, not its name.
    condition: String,
    hyperparams: Hyperparams,
    schedule: &'a Schedule,
    seed: u64,
    epochs: u32,
    dataset_seed: u64,
    validation: bool,
    learn: bool,
    /// Left out while it is the default, so that runs saved before it existed keep their hash.
    #[serde(skip_serializing_if = "StepCount::is_default")]
    steps_max_counts: StepCount,
    /// Left out for the paper's teacher, so that every earlier run keeps its hash.
    #[serde(skip_serializing_if = "Imperfection::is_ideal")]
    teacher: Imperfection,
    /// The record keeps the networks' capacity per epoch (the training bits are the same, the
    /// record is not); left out while false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    capacity: bool,
    /// Another learner than the grid's own ([`crate::learner`]); left out for CACLA+Var.
    #[serde(skip_serializing_if = "Option::is_none")]
    learner: Option<&'a crate::learner::LearnerId>,
}

/// The run hash of `key` (independent of the spec's name, labels, the condition's name and the
/// hyperparameters' provenance text).
pub fn run_hash(spec: &Spec, key: &RunKey) -> String {
    let config = run_config(spec, key);
    let identity = RunIdentity {
        condition: config.condition.identity(),
        hyperparams: Hyperparams {
            provenance: String::new(),
            ..config.hyperparams
        },
        schedule: &config.schedule,
        seed: config.seed,
        epochs: config.epochs,
        dataset_seed: spec.dataset_seed,
        validation: config.validation,
        learn: config.learn,
        // Without consultations nothing is corrected, so every charge gives the same run.
        steps_max_counts: if config.schedule.never_consults() {
            StepCount::Executed
        } else {
            config.steps_max_counts
        },
        // Nor does any teacher matter where it is never consulted.
        teacher: if config.schedule.never_consults() {
            Imperfection::default()
        } else {
            config.teacher
        },
        capacity: config.capacity,
        learner: spec.learner.as_ref(),
    };
    fingerprint(&serde_json::to_string(&identity).expect("identity serialises"))
}

/// Where one condition and schedule of a grid stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GroupStatus {
    /// The plan entry.
    pub condition: String,
    /// The schedule.
    pub schedule: ScheduleKey,
    /// Saved in this spec's folder, intact.
    pub finished: usize,
    /// A file in this spec's folder that is damaged or foreign: set aside when the grid runs,
    /// and then counted below by where the run comes from.
    pub damaged: usize,
    /// Not in the folder, but saved by another spec under the same run hash: taken, not trained.
    pub shared: usize,
    /// Not in the folder nor in `shared-runs/`, but in the committed archive: taken, not trained.
    pub archived: usize,
    /// Would be trained.
    pub to_train: usize,
}

/// What [`run_grid`] would do with `runs` of `spec`, per condition and schedule in grid order,
/// found without training or writing anything (each run file is read and checked as the grid
/// checks it). `stale` is true when the folder holds another spec's results (see
/// [`Store::peek`]): its files then count for nothing.
pub fn grid_status(
    store: &Store,
    stale: bool,
    spec: &Spec,
    runs: &[RunKey],
) -> Result<Vec<GroupStatus>, StoreError> {
    let mut groups: Vec<GroupStatus> = Vec::new();
    for key in runs {
        let same = groups
            .last()
            .is_some_and(|g| g.condition == key.condition && g.schedule == key.schedule);
        if !same {
            groups.push(GroupStatus {
                condition: key.condition.clone(),
                schedule: key.schedule.clone(),
                finished: 0,
                damaged: 0,
                shared: 0,
                archived: 0,
                to_train: 0,
            });
        }
        let g = groups.last_mut().expect("pushed above");
        if !stale {
            match store.check(key, spec.epochs)? {
                Some(Ok(())) => {
                    g.finished += 1;
                    continue;
                }
                Some(Err(_)) => g.damaged += 1,
                None => {}
            }
        }
        match store.source(&run_hash(spec, key), spec.epochs)? {
            Source::Archived => g.archived += 1,
            Source::Shared => g.shared += 1,
            Source::None => g.to_train += 1,
        }
    }
    Ok(groups)
}

/// The datasets of every task among `keys`, generated once each (shared read-only by the
/// runs of a task, whatever set or teacher they train with), keyed by [`crate::sets::task_of`].
fn datasets_of<'a>(
    spec: &Spec,
    keys: impl Iterator<Item = &'a RunKey>,
) -> BTreeMap<String, Datasets> {
    let mut datasets = BTreeMap::new();
    for key in keys {
        let task = crate::sets::task_of(&key.condition);
        datasets.entry(task.to_owned()).or_insert_with(|| {
            Datasets::generate(
                &Condition::by_name(task).expect("checked by the spec"),
                spec.dataset_seed,
            )
        });
    }
    datasets
}

/// Runs every pending run of `spec` (or of its shard) and saves each as it finishes.
pub fn run_grid(spec: &Spec, store: &Store, options: GridOptions) -> Result<GridReport, GridError> {
    let mut runs = crate::grid::of_conditions(spec.runs(), &options.conditions)
        .map_err(GridError::Selection)?;
    if let Some(shard) = options.shard {
        runs = shard.select(&runs);
    }
    let mut report = GridReport {
        selected: runs.len(),
        ..GridReport::default()
    };
    // (key, run hash) of the runs to train, and of those with the same hash as one of them.
    let mut pending: Vec<(RunKey, String)> = Vec::new();
    let mut pending_hashes: std::collections::HashSet<String> = std::collections::HashSet::new();
    let mut twins: Vec<(RunKey, String)> = Vec::new();
    for key in runs {
        let hash = run_hash(spec, &key);
        if let Validated::MovedAside { path, reason } = store.validate(&key, spec.epochs)? {
            report.rejected.push((path, reason));
        }
        if store.is_finished(&key) {
            // Finished here (perhaps before runs were shared): offer it to other specs.
            store.share(&key, &hash)?;
            report.skipped += 1;
        } else if options.reuse
            && let Some((shared, source)) = store.take(&hash, spec.epochs, &mut report.not_taken)?
        {
            if source == Source::Archived {
                report.archived += 1;
            } else {
                report.reused += 1;
            }
            store.adopt(&key, shared)?;
        } else if options.reuse && pending_hashes.contains(&hash) {
            // The same run under another key (L = 0 under every teacher of a sweep, a set
            // equal to another): trained once, then adopted like a shared run.
            twins.push((key, hash));
        } else {
            pending_hashes.insert(hash.clone());
            pending.push((key, hash));
        }
    }
    if pending.is_empty() {
        return Ok(report);
    }
    let datasets = datasets_of(spec, pending.iter().map(|(k, _)| k));
    // Longest runs first, handed out one at a time from a shared counter: the last runs to
    // finish are the short ones, so no core idles while a long run finishes alone (the order
    // changes no result). A counter rather than rayon's splitting, which would start a second
    // worker in the middle of the list.
    let cost = |k: &RunKey| {
        let c = Condition::by_name(crate::sets::task_of(&k.condition)).expect("checked");
        datasets[crate::sets::task_of(&k.condition)].train.len() * c.steps_max()
    };
    pending.sort_by_key(|(k, _)| std::cmp::Reverse(cost(k)));
    let episodes: u64 = pending
        .iter()
        .map(|(k, _)| {
            u64::from(spec.epochs) * datasets[crate::sets::task_of(&k.condition)].train.len() as u64
        })
        .sum();
    let bar = progress_bar(episodes, options.progress);
    bar.set_message(format!("{} runs", pending.len()));
    let steps = AtomicU64::new(0);
    let start = Instant::now();
    let log = options
        .log_every
        .filter(|_| bar.is_hidden())
        .map(|every| RunLog::new(pending.len(), every, start));
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::with_capacity(pending.len()));
    let workers = worker_threads(options.jobs, pending.len());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                while let Some((key, hash)) = pending.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let outcome = execute(
                        spec,
                        store,
                        (key, hash),
                        &datasets[crate::sets::task_of(&key.condition)],
                        &bar,
                        &steps,
                        start,
                    );
                    if let Some(log) = &log {
                        log.finished(key, &outcome, steps.load(Ordering::Relaxed));
                    }
                    results
                        .lock()
                        .expect("a worker panicked")
                        .push((key.clone(), outcome));
                }
            });
        }
    });
    let mut results = results.into_inner().expect("a worker panicked");
    // In key order, whatever order the workers finished in (failures are reported sorted).
    results.sort_by(|a, b| a.0.cmp(&b.0));
    bar.finish_and_clear();
    for (key, outcome) in results {
        match outcome {
            Ok(stopped) => {
                report.completed += 1;
                if let Some(stopped) = stopped {
                    report.stopped.push((key, stopped));
                }
            }
            Err(e) => report.failed.push((key, e)),
        }
    }
    for (key, hash) in twins {
        match store.take(&hash, spec.epochs, &mut report.not_taken)? {
            Some((shared, _)) => {
                store.adopt(&key, shared)?;
                report.reused += 1;
            }
            None => report
                .failed
                .push((key, "the run with the same hash failed".into())),
        }
    }
    report.steps = steps.load(Ordering::Relaxed);
    report.seconds = start.elapsed().as_secs_f64();
    Ok(report)
}

/// What training one run produced, exactly what its record keeps.
#[derive(Clone, Debug, PartialEq)]
pub struct Trained {
    /// Test-set evaluation of the untrained agent.
    pub initial: Evaluation,
    /// Every epoch's metrics, or those before the epoch the learner failed in.
    pub epochs: Vec<EpochMetrics>,
    /// Why the learner stopped early, if it did.
    pub stopped: Option<Stopped>,
}

/// Trains run `key` of `spec` on the condition's datasets `data`. A failure of the learner in
/// some epoch ends the run there ([`Trained::stopped`]); only an error of the configuration is
/// an `Err`. `observer` sees every episode and epoch.
pub fn train_run(
    spec: &Spec,
    key: &RunKey,
    data: &Datasets,
    mut observer: impl FnMut(Event<'_>),
) -> Result<Trained, TrainError> {
    let mut run = Run::new(run_config(spec, key), data)?;
    let initial = run.evaluate(Split::Test)?;
    let mut epochs = Vec::with_capacity(spec.epochs as usize);
    for epoch in 1..=spec.epochs {
        match run.train_epoch(&mut observer) {
            Ok(metrics) => epochs.push(metrics),
            Err(e) => {
                let Some(stopped) = Stopped::from_error(&e, epoch) else {
                    return Err(e);
                };
                return Ok(Trained {
                    initial,
                    epochs,
                    stopped: Some(stopped),
                });
            }
        }
    }
    Ok(Trained {
        initial,
        epochs,
        stopped: None,
    })
}

/// One archived run retrained by [`verify_archived`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Verification {
    /// The run.
    pub key: RunKey,
    /// Its run hash.
    pub run_hash: String,
    /// `Err`: where the retrained run first differs from its record, or why it failed.
    pub outcome: Result<(), String>,
}

/// The runs of `spec` the archive holds (intact), in grid order.
pub fn archived_runs(spec: &Spec, archive: &Archive) -> Vec<RunKey> {
    spec.runs()
        .iter()
        .filter(|k| archive.contains(&run_hash(spec, k)))
        .cloned()
        .collect()
}

/// Retrains `n` of `spec`'s archived runs drawn with `seed` across conditions, schedules and
/// seeds ([`crate::archive::sample`]; `None`: all of them), and compares each with its record
/// bit for bit (see [`verify_records`]); fewer than `n` if fewer are archived.
pub fn verify_archived(
    spec: &Spec,
    archive: &Archive,
    n: Option<usize>,
    seed: u64,
    jobs: usize,
) -> Vec<Verification> {
    let archived = archived_runs(spec, archive);
    let picked = crate::archive::sample(&archived, n.unwrap_or(usize::MAX), seed)
        .into_iter()
        .map(|k| {
            let record = archive
                .get(&run_hash(spec, &k))
                .expect("picked from the archive");
            (k, record)
        })
        .collect();
    verify_records(spec, picked, jobs)
}

/// Retrains each run of `spec` named in `records` on `jobs` threads (0: all cores) and compares
/// it with its record bit for bit (the records' JSON, which round-trips every float exactly).
/// One [`Verification`] per run, in key order.
pub fn verify_records(
    spec: &Spec,
    mut records: Vec<(RunKey, &RunRecord)>,
    jobs: usize,
) -> Vec<Verification> {
    records.sort_by(|a, b| a.0.cmp(&b.0));
    let datasets = datasets_of(spec, records.iter().map(|(k, _)| k));
    let check = |(key, record): &(RunKey, &RunRecord)| {
        let data = &datasets[crate::sets::task_of(&key.condition)];
        let outcome = match train_run(spec, key, data, |_| {}) {
            Err(e) => Err(format!("training failed: {e}")),
            Ok(trained) => first_difference(record, &trained),
        };
        Verification {
            key: key.clone(),
            run_hash: run_hash(spec, key),
            outcome,
        }
    };
    let threads = worker_threads(jobs, records.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        use rayon::prelude::*;
        records.par_iter().map(check).collect()
    })
}

/// Where a retrained run first differs from `record`, compared as JSON (every float exactly).
fn first_difference(record: &RunRecord, trained: &Trained) -> Result<(), String> {
    let (initial, epochs) = (&trained.initial, &trained.epochs);
    if json(&record.initial) != json(initial) {
        return Err(format!(
            "the untrained evaluation differs: archived {}, retrained {}",
            json(&record.initial),
            json(initial)
        ));
    }
    if record.epochs.len() != epochs.len() {
        return Err(format!(
            "{} epochs archived, {} retrained",
            record.epochs.len(),
            epochs.len()
        ));
    }
    match record
        .epochs
        .iter()
        .zip(epochs)
        .find(|(a, b)| json(a) != json(b))
    {
        Some((a, b)) => Err(format!(
            "epoch {} differs: archived {}, retrained {}",
            a.epoch,
            json(a),
            json(b)
        )),
        None if record.stopped != trained.stopped => Err(format!(
            "the stop differs: archived {}, retrained {}",
            json(&record.stopped),
            json(&trained.stopped)
        )),
        None => Ok(()),
    }
}

/// A value's JSON, for a bitwise comparison (serde_json round-trips every float exactly).
fn json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).expect("metrics serialise")
}

/// Trains run `key` (whose run hash is `run_hash`), saves it and offers it to other specs.
fn execute(
    spec: &Spec,
    store: &Store,
    (key, run_hash): (&RunKey, &str),
    data: &Datasets,
    bar: &ProgressBar,
    steps: &AtomicU64,
    start: Instant,
) -> Result<Option<Stopped>, String> {
    // Progress is published every 64 episodes and at each epoch's end, so the shared bar and
    // counter are touched rarely (no contention between workers in the hot loop).
    let (mut episodes, mut local_steps) = (0u64, 0u64);
    let mut observer = |event: Event<'_>| {
        match event {
            Event::Episode { steps: s } => {
                episodes += 1;
                local_steps += u64::from(s);
                if episodes < 64 {
                    return;
                }
            }
            Event::Epoch { .. } => {}
        }
        let total = steps.fetch_add(local_steps, Ordering::Relaxed) + local_steps;
        bar.inc(episodes);
        (episodes, local_steps) = (0, 0);
        let rate = total as f64 / start.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{rate:.0} steps/s"));
    };
    let trained = train_run(spec, key, data, &mut observer).map_err(|e| e.to_string())?;
    let record = store.record(
        key.clone(),
        trained.initial,
        trained.epochs,
        trained.stopped.clone(),
    );
    store
        .save(&record)
        .and_then(|()| store.share(key, run_hash))
        .map_err(|e| e.to_string())?;
    Ok(trained.stopped)
}

/// The progress lines of a grid without a bar. Touched once per finished run, never in the
/// learner's loop.
struct RunLog {
    total: usize,
    every: Duration,
    start: Instant,
    /// (runs finished, when the last line was printed).
    state: Mutex<(usize, Instant)>,
}

impl RunLog {
    fn new(total: usize, every: Duration, start: Instant) -> RunLog {
        RunLog {
            total,
            every,
            start,
            state: Mutex::new((0, start)),
        }
    }

    fn finished(&self, key: &RunKey, outcome: &Result<Option<Stopped>, String>, steps: u64) {
        let ok = matches!(outcome, Ok(None));
        let mut state = self.state.lock().expect("a worker panicked");
        state.0 += 1;
        let now = Instant::now();
        let done = state.0;
        if ok && done < self.total && now.duration_since(state.1) < self.every {
            return;
        }
        state.1 = now;
        let elapsed = now.duration_since(self.start).as_secs_f64();
        // Runs are taken longest first, so this overestimates the time left.
        let left = elapsed / done as f64 * (self.total - done) as f64;
        eprintln!(
            "[{}] {done}/{} runs trained (last: {key}{}), {:.0} steps/s, about {} left",
            clock(elapsed),
            self.total,
            match outcome {
                Ok(None) => String::new(),
                Ok(Some(s)) => format!(", stopped in epoch {}: {}", s.epoch, s.cause.label()),
                Err(_) => ", failed".to_owned(),
            },
            steps as f64 / elapsed.max(1e-9),
            clock(left)
        );
    }
}

/// `h:mm:ss`.
fn clock(seconds: f64) -> String {
    let s = seconds.round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

fn progress_bar(len: u64, visible: bool) -> ProgressBar {
    let target = if visible {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {percent}% of episodes, {msg} (eta {eta})",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Scale;
    use std::path::Path;

    fn spec(path: &str) -> Spec {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        Spec::load(&root.join(path), Scale::Paper, &root).unwrap()
    }

    fn key(schedule: &str) -> RunKey {
        RunKey {
            condition: "nao2".into(),
            schedule: schedule.into(),
            seed: 1,
        }
    }

    #[test]
    fn run_hashes_of_stored_runs_stay_put_and_charges_split_them() {
        let plain = spec("experiments/fig-nao2.toml");
        // Pinned: the hash under which the paper-scale run is stored in results/shared-runs/
        // and in the archive, under numerics version 1 with the condition's identity (it was
        // 990ec9fe16573eb1 while the hash mixed in the crate version and the condition's name).
        // If it moves without a numerics bump, every stored and archived run is orphaned.
        assert_eq!(
            crate::NUMERICS_VERSION,
            1,
            "a numerics bump moves every run hash"
        );
        assert_eq!(run_hash(&plain, &key("0.5")), "0f91c4eb0e00f781");
        for v in ["kept", "undo-as-step"] {
            let charged = spec(&format!("experiments/steps-max/fig-nao2-{v}.toml"));
            assert_ne!(
                run_hash(&charged, &key("0.5")),
                run_hash(&plain, &key("0.5"))
            );
            // L = 0 corrects nothing: the same run, shared.
            assert_eq!(run_hash(&charged, &key("0")), run_hash(&plain, &key("0")));
        }
        // An imperfect teacher is another run wherever it is consulted; at L = 0 it is not.
        // The paper's teacher in a sweep of teachers is the plain condition's run.
        let sweep = spec("experiments/fig-advice-quality.toml");
        let entry = |teacher: &str, l: &str| RunKey {
            condition: format!("nao2~{teacher}"),
            ..key(l)
        };
        assert_eq!(
            run_hash(&sweep, &entry("ideal", "0.5")),
            run_hash(&plain, &key("0.5"))
        );
        let noisy = run_hash(&sweep, &entry("error-0.1", "0.5"));
        assert_ne!(noisy, run_hash(&plain, &key("0.5")));
        // Pinned: the hash the run had under the one-teacher spec fig-nao2-advice-error-0.1.
        assert_eq!(noisy, "fcb52793eb5180c7");
        assert_eq!(
            run_hash(&sweep, &entry("error-0.1", "0")),
            run_hash(&plain, &key("0"))
        );
        // Runs that keep their capacity measures are other records (the same training bits).
        let capacity = spec("experiments/fig-capacity.toml");
        assert_ne!(run_hash(&capacity, &key("0")), run_hash(&plain, &key("0")));
        // The residual critic gradient is another learner: its own runs, at every L.
        let residual = spec("experiments/fidelity/fig-nao2-residual-semi-set.toml");
        for l in ["0", "0.5"] {
            assert_ne!(run_hash(&residual, &key(l)), run_hash(&plain, &key(l)));
        }
    }

    #[test]
    fn a_task_has_one_run_hash_under_any_of_its_names() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let nao4 = spec("experiments/fig-nao4.toml");
        let text = std::fs::read_to_string(root.join("experiments/fig-nao4.toml"))
            .unwrap()
            .replace("nao4", "nao4-left-wrist");
        let tmp = std::env::temp_dir().join(format!("feedfreq-alias-{}.toml", std::process::id()));
        std::fs::write(&tmp, text).unwrap();
        let alias = Spec::load(&tmp, Scale::Paper, &root).unwrap();
        std::fs::remove_file(&tmp).unwrap();
        let k = |c: &str| RunKey {
            condition: c.into(),
            schedule: "0.5".into(),
            seed: 3,
        };
        // nao4 is the left arm's wrist point: the same runs under either name.
        assert_eq!(
            run_hash(&nao4, &k("nao4")),
            run_hash(&alias, &k("nao4-left-wrist"))
        );
        // The hand point with the same set is another task.
        let hand = spec("experiments/fidelity/fig-nao4-hand.toml");
        assert_ne!(
            run_hash(&hand, &k("nao4-hand")),
            run_hash(&nao4, &k("nao4"))
        );
    }

    #[test]
    fn status_counts_finished_shared_and_pending_runs_without_writing() {
        let root = std::env::temp_dir().join(format!("feedfreq-status-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let fig = spec("experiments/fig-nao2.toml");
        let runs = fig.runs().to_vec();
        // Nothing there yet: peeking creates nothing, every run is to train.
        let (store, stale) = Store::peek(&root, &fig).unwrap();
        assert_eq!(stale, None);
        let status = grid_status(&store, false, &fig, &runs).unwrap();
        assert!(!root.exists());
        assert_eq!(status.len(), 11);
        assert!(
            status
                .iter()
                .all(|g| g.to_train == 20 && g.finished + g.shared == 0)
        );
        // Seed 1 of L = 0 finished here, seed 2 saved by another spec, seed 3's file damaged
        // (a rate of -3), seed 4's file not UTF-8.
        let store = Store::open(&root, &fig, false).unwrap();
        let seed = |n: u64| RunKey {
            condition: "nao2".into(),
            schedule: "0".into(),
            seed: n,
        };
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
        let initial = Evaluation {
            failure_rate: 1.0,
            positioning_error: 0.5,
            mean_episode_length: 20.0,
        };
        let record = |n| {
            store.record(
                seed(n),
                initial,
                (1..=fig.epochs).map(epoch).collect(),
                None,
            )
        };
        store.save(&record(1)).unwrap();
        let mut bad = record(3);
        bad.epochs[4].failure_rate = -3.0;
        store.save(&bad).unwrap();
        std::fs::write(store.path(&seed(4)), b"{\"spec\": \"\xff\"}").unwrap();
        std::fs::create_dir_all(root.join("shared-runs")).unwrap();
        let shared = root.join(format!("shared-runs/{}.json", run_hash(&fig, &seed(2))));
        std::fs::write(&shared, crate::store::run_file_text(&record(2))).unwrap();
        let (store, stale) = Store::peek(&root, &fig).unwrap();
        assert_eq!(stale, None);
        let status = grid_status(&store, false, &fig, &runs).unwrap();
        assert_eq!(
            status[0],
            GroupStatus {
                condition: "nao2".into(),
                schedule: "0".into(),
                finished: 1,
                damaged: 2,
                shared: 1,
                archived: 0,
                to_train: 18
            }
        );
        assert!(status[1..].iter().all(|g| g.to_train == 20));
        // The grid's own check says why, and sets such files aside (never deletes them).
        let Validated::MovedAside { reason, path } = store.validate(&seed(3), fig.epochs).unwrap()
        else {
            panic!("a rate of -3 must not count as finished");
        };
        assert!(reason.contains("epochs[4].failure_rate = -3"), "{reason}");
        assert!(Path::new(&path).exists());
        let Validated::MovedAside { reason, .. } = store.validate(&seed(4), fig.epochs).unwrap()
        else {
            panic!("a file that is not UTF-8 must not count as finished");
        };
        assert!(reason.contains("not UTF-8"), "{reason}");
        // A damaged shared copy is neither taken nor counted as shared.
        std::fs::write(&shared, "{").unwrap();
        let status = grid_status(&store, false, &fig, &runs).unwrap();
        assert_eq!((status[0].shared, status[0].to_train), (0, 19));
        // Another spec under the same name: its files are not this spec's runs.
        let mut changed = fig.clone();
        changed.epochs += 1;
        let (store, stale) = Store::peek(&root, &changed).unwrap();
        assert_eq!(stale.as_deref(), Some(fig.hash().as_str()));
        let status = grid_status(&store, true, &changed, changed.runs()).unwrap();
        assert_eq!((status[0].finished, status[0].to_train), (0, 20));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn clock_reads_hours_minutes_seconds() {
        assert_eq!(clock(0.4), "0:00:00");
        assert_eq!(clock(59.6), "0:01:00");
        assert_eq!(clock(3_725.0), "1:02:05");
        assert_eq!(clock(90_000.0), "25:00:00");
    }
}
