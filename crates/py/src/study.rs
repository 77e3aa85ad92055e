//! `feedfreq._core.Study`: one study of `feedfreq-study` — the CLI's own orchestration, not a
//! copy — and `StudyTrainer`, the folder held for a learner that trains in Python. The Python
//! side (`python/feedfreq/study.py`) owns the paper's loop for such a learner and hands each
//! finished run here as JSON; everything that decides a record's identity, its checks and the
//! analysis stays in Rust.

use crate::value_error;
use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::grid::{RunKey, Shard};
use feedfreq_bench_harness::learner::LearnerId;
use feedfreq_bench_harness::runner::Trained;
use feedfreq_bench_harness::spec::Scale;
use feedfreq_cacla::{EpochMetrics, Evaluation};
use feedfreq_study::{RunOptions, Selection, Study as RustStudy, StudyError, Trainer};
use feedfreq_teacher::Schedule;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

fn study_error(e: StudyError) -> PyErr {
    value_error(e.to_string())
}

/// `(k, n)`: slice k (0-based) of n, as `--shard K/N`.
fn shard(given: Option<(u32, u32)>) -> PyResult<Option<Shard>> {
    given
        .map(|(k, n)| {
            format!("{k}/{n}")
                .parse::<Shard>()
                .map_err(|e| value_error(format!("shard: {e}")))
        })
        .transpose()
}

fn selection(given: Option<(u32, u32)>, conditions: Option<Vec<String>>) -> PyResult<Selection> {
    Ok(Selection {
        shard: shard(given)?,
        conditions: conditions.unwrap_or_default(),
    })
}

/// A run key as Python sees it: (plan entry, L label, seed).
fn key_tuple(k: &RunKey) -> (String, String, u64) {
    (k.condition.clone(), k.schedule.label(), k.seed)
}

/// The project root of a spec file: the nearest folder at or above it that holds
/// `experiments/` (as `cargo xtask` finds it from its directory).
fn root_of(spec: &Path) -> PyResult<PathBuf> {
    let absolute = std::path::absolute(spec).map_err(|e| value_error(format!("spec: {e}")))?;
    absolute
        .ancestors()
        .skip(1)
        .find(|d| d.join("experiments").is_dir())
        .map(Path::to_path_buf)
        .ok_or_else(|| {
            value_error(format!(
                "spec {}: not inside a feedfreq working tree (no folder above it holds \
                 experiments/); pass root=",
                spec.display()
            ))
        })
}

/// The run archive in `dir`, read once per process and folder (reading it takes a second or
/// two; every study of a working tree shares it). A batch committed after the first read is
/// seen by the next process.
fn archive(dir: &Path) -> PyResult<Arc<Archive>> {
    static OPEN: Mutex<BTreeMap<PathBuf, Arc<Archive>>> = Mutex::new(BTreeMap::new());
    let key = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
    let mut open = OPEN.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(a) = open.get(&key) {
        return Ok(Arc::clone(a));
    }
    let read = Archive::open(&key).map_err(|e| value_error(format!("the run archive: {e}")))?;
    let read = Arc::new(read);
    open.insert(key, Arc::clone(&read));
    Ok(read)
}

/// One spec at one scale, its results folder and the committed run archive.
#[pyclass(module = "feedfreq._core")]
pub struct Study {
    inner: RustStudy,
}

#[pymethods]
impl Study {
    /// `spec`: a spec file; `root`: the working tree its relative paths and the archive are
    /// resolved against (default: the nearest folder above the spec holding `experiments/`);
    /// `learner`: `(name, version)` of an outside learner (default: the one the folder's
    /// manifest names, else the built-in CACLA+Var).
    #[new]
    #[pyo3(signature = (spec, scale="paper", results=PathBuf::from("results"), root=None, learner=None))]
    fn new(
        spec: PathBuf,
        scale: &str,
        results: PathBuf,
        root: Option<PathBuf>,
        learner: Option<(String, String)>,
    ) -> PyResult<Study> {
        let scale = Scale::of_name(scale).map_err(|e| value_error(format!("scale: {e}")))?;
        if !spec.is_file() {
            return Err(value_error(format!(
                "spec {}: no such file; allowed are spec files such as experiments/table3.toml",
                spec.display()
            )));
        }
        let root = match root {
            Some(r) => r,
            None => root_of(&spec)?,
        };
        let archive = archive(&root.join("archive"))?;
        let mut inner =
            RustStudy::open(&spec, scale, &root, &results, archive).map_err(study_error)?;
        if let Some((name, version)) = learner {
            let id = LearnerId::new(&name, &version).map_err(value_error)?;
            inner = inner.with_learner(Some(id));
        }
        Ok(Study { inner })
    }

    /// The spec's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.spec().name.clone()
    }

    /// `paper` or `quick`.
    #[getter]
    fn scale(&self) -> &'static str {
        self.inner.spec().scale.name()
    }

    /// `(name, version)` of the study's learner; None for the built-in CACLA+Var.
    #[getter]
    fn learner(&self) -> Option<(String, String)> {
        self.inner
            .learner()
            .map(|l| (l.name.clone(), l.version.clone()))
    }

    /// The spec hash its records carry (the learner included).
    #[getter]
    fn spec_hash(&self) -> String {
        self.inner.spec().hash()
    }

    /// Every run of the grid, as (plan entry, L label, seed), in grid order.
    fn runs(&self) -> Vec<(String, String, u64)> {
        self.inner.spec().runs().iter().map(key_tuple).collect()
    }

    /// Where the selected runs stand, read without writing: a dict with `folder`, `runs`,
    /// `to_train`, `other_spec` and `groups` (per condition and L: finished, damaged, shared,
    /// archived, to_train).
    #[pyo3(signature = (shard=None, conditions=None))]
    fn status<'py>(
        &self,
        py: Python<'py>,
        shard: Option<(u32, u32)>,
        conditions: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let status = self
            .inner
            .status(&selection(shard, conditions)?)
            .map_err(study_error)?;
        let out = PyDict::new(py);
        out.set_item("folder", status.dir.display().to_string())?;
        out.set_item("runs", status.runs)?;
        out.set_item("to_train", status.to_train())?;
        out.set_item("other_spec", status.other_spec.clone())?;
        let groups = status
            .groups
            .iter()
            .map(|g| {
                let d = PyDict::new(py);
                d.set_item("condition", &g.condition)?;
                d.set_item("schedule", g.schedule.label())?;
                d.set_item("finished", g.finished)?;
                d.set_item("damaged", g.damaged)?;
                d.set_item("shared", g.shared)?;
                d.set_item("archived", g.archived)?;
                d.set_item("to_train", g.to_train)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        out.set_item("groups", groups)?;
        Ok(out)
    }

    /// Takes or trains (with the built-in CACLA+Var, on `jobs` threads, 0: all cores) every
    /// selected run, then analyses if the whole grid is there. Returns a dict: `selected`,
    /// `skipped`, `reused`, `archived`, `completed`, `steps`, `seconds`, `failed` (list of
    /// (run, why)), `outputs` (the files written, or None) and `missing` (runs of the grid
    /// still missing after a partial selection).
    #[pyo3(signature = (jobs=0, shard=None, conditions=None, fresh=false, no_reuse=false, no_train=false, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &self,
        py: Python<'py>,
        jobs: usize,
        shard: Option<(u32, u32)>,
        conditions: Option<Vec<String>>,
        fresh: bool,
        no_reuse: bool,
        no_train: bool,
        progress: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let options = RunOptions {
            jobs,
            selection: selection(shard, conditions)?,
            fresh,
            no_reuse,
            no_train,
            progress,
            log_every: None,
        };
        let outcome = py
            .detach(|| self.inner.run(&options))
            .map_err(study_error)?;
        let r = &outcome.report;
        let out = PyDict::new(py);
        out.set_item("selected", r.selected)?;
        out.set_item("skipped", r.skipped)?;
        out.set_item("reused", r.reused)?;
        out.set_item("archived", r.archived)?;
        out.set_item("completed", r.completed)?;
        out.set_item("steps", r.steps)?;
        out.set_item("seconds", r.seconds)?;
        let failed: Vec<(String, String)> = r
            .failed
            .iter()
            .map(|(k, why)| (k.to_string(), why.clone()))
            .collect();
        out.set_item("failed", failed)?;
        out.set_item(
            "outputs",
            outcome.outputs.as_ref().map(|o| files(o.written.files())),
        )?;
        out.set_item("missing", outcome.missing)?;
        Ok(out)
    }

    /// Analyses the folder (every run must be there): the files written, as the CLI writes
    /// them.
    fn analyse(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let outputs = py.detach(|| self.inner.analyse()).map_err(study_error)?;
        Ok(files(outputs.written.files()))
    }

    /// Retrains `n` archived runs drawn with `seed` (None: all) and compares each with its
    /// record bit for bit: a list of (run, run hash, None or where it differs).
    #[pyo3(signature = (n=None, seed=0, jobs=0))]
    fn verify(
        &self,
        py: Python<'_>,
        n: Option<usize>,
        seed: u64,
        jobs: usize,
    ) -> PyResult<Vec<(String, String, Option<String>)>> {
        let checked = py
            .detach(|| self.inner.verify(n, seed, jobs))
            .map_err(study_error)?;
        Ok(checked
            .into_iter()
            .map(|v| (v.key.to_string(), v.run_hash, v.outcome.err()))
            .collect())
    }

    /// Opens the folder for the study's outside learner (see `StudyTrainer`), locking it.
    #[pyo3(signature = (shard=None, conditions=None, fresh=false))]
    fn trainer(
        &self,
        shard: Option<(u32, u32)>,
        conditions: Option<Vec<String>>,
        fresh: bool,
    ) -> PyResult<StudyTrainer> {
        let trainer = self
            .inner
            .trainer(&selection(shard, conditions)?, fresh)
            .map_err(study_error)?;
        Ok(StudyTrainer {
            inner: Some(trainer),
        })
    }
}

fn files(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// A study's folder held (locked) for a learner that trains in Python: the runs to train,
/// what each trains on, and `save` for each finished one. `close()` (or the end of a `with`
/// block) releases the folder.
#[pyclass(module = "feedfreq._core")]
pub struct StudyTrainer {
    inner: Option<Trainer>,
}

/// What Python hands back per run: the untrained evaluation and each epoch's metrics, in the
/// Rust record's field names.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PythonRun {
    initial: Evaluation,
    epochs: Vec<EpochMetrics>,
}

impl StudyTrainer {
    fn held(&self) -> PyResult<&Trainer> {
        self.inner
            .as_ref()
            .ok_or_else(|| value_error("the trainer is closed: open another with Study.trainer()"))
    }

    fn key(&self, key: (String, String, u64)) -> PyResult<RunKey> {
        let trainer = self.held()?;
        trainer
            .to_train()
            .iter()
            .find(|k| key_tuple(k) == key)
            .cloned()
            .ok_or_else(|| {
                value_error(format!(
                    "run {key:?}: not one of the {} runs this trainer has to train \
                     (see to_train())",
                    trainer.to_train().len()
                ))
            })
    }
}

#[pymethods]
impl StudyTrainer {
    /// The selected runs not yet in the folder, as (plan entry, L label, seed).
    fn to_train(&self) -> PyResult<Vec<(String, String, u64)>> {
        Ok(self.held()?.to_train().iter().map(key_tuple).collect())
    }

    /// What run `key` trains on, as a dict: `condition` (the task), `plan`, `schedule` (the L
    /// label), `seed`, `epochs`, `dataset_seed`, `ask_likelihood` (a float, a list of (first
    /// epoch, L) pieces, or {"proficiency": (low, high)}), `error_rate`,
    /// `correction_budget`, `consultation_budget`, `steps_max_counts`, `learn` (False for a
    /// complexity spec: the agent acts but does not learn) and `hyperparameters` (the set's
    /// JSON). Refused for a schedule the Python environment cannot run.
    fn task<'py>(
        &self,
        py: Python<'py>,
        key: (String, String, u64),
    ) -> PyResult<Bound<'py, PyDict>> {
        let k = self.key(key)?;
        let trainer = self.held()?;
        let c = trainer.config(&k);
        let out = PyDict::new(py);
        out.set_item("condition", c.condition.name())?;
        out.set_item("plan", &k.condition)?;
        out.set_item("schedule", k.schedule.label())?;
        out.set_item("seed", c.seed)?;
        out.set_item("epochs", c.epochs)?;
        out.set_item("dataset_seed", trainer.dataset_seed())?;
        match &c.schedule {
            Schedule::Constant(l) => out.set_item("ask_likelihood", l.value())?,
            Schedule::Piecewise(p) => out.set_item(
                "ask_likelihood",
                p.iter().map(|(e, l)| (*e, l.value())).collect::<Vec<_>>(),
            )?,
            Schedule::Proficiency(p) if !c.schedule.reads_validation() => {
                let d = PyDict::new(py);
                d.set_item("proficiency", (p.low.value(), p.high.value()))?;
                out.set_item("ask_likelihood", d)?;
            }
            Schedule::Proficiency(_) => {
                return Err(value_error(format!(
                    "run {k}: its schedule reads the validation set, which a Python learner's \
                     loop does not evaluate; allowed are fixed L, piecewise schedules and \
                     proficiency schedules of the training episodes"
                )));
            }
        }
        out.set_item("error_rate", c.teacher.error_rate)?;
        out.set_item("correction_budget", c.teacher.correction_budget)?;
        out.set_item("consultation_budget", c.teacher.consultation_budget)?;
        out.set_item("steps_max_counts", c.steps_max_counts.name())?;
        out.set_item("learn", c.learn)?;
        let hyperparameters = serde_json::to_string(&c.hyperparams)
            .map_err(|e| value_error(format!("hyperparameters: {e}")))?;
        out.set_item("hyperparameters", hyperparameters)?;
        Ok(out)
    }

    /// Saves run `key` from `record`, a JSON object `{"initial": {...}, "epochs": [...]}` with
    /// the Rust record's fields (`feedfreq.study` builds it). Nothing is written unless every
    /// epoch is there and every value is one a run can produce.
    fn save(&self, key: (String, String, u64), record: &str) -> PyResult<()> {
        let k = self.key(key)?;
        let run: PythonRun = serde_json::from_str(record)
            .map_err(|e| value_error(format!("record of run {k}: {e}")))?;
        self.held()?
            .save(
                &k,
                Trained {
                    initial: run.initial,
                    epochs: run.epochs,
                    stopped: None,
                },
            )
            .map_err(study_error)
    }

    /// Runs of the whole grid not yet in the folder.
    fn missing(&self) -> PyResult<usize> {
        Ok(self.held()?.missing())
    }

    /// Analyses the folder under the trainer's lock (every run of the grid must be there): the
    /// files written.
    fn analyse(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let trainer = self.held()?;
        let outputs = py.detach(|| trainer.analyse()).map_err(study_error)?;
        Ok(files(outputs.written.files()))
    }

    /// Releases the folder.
    fn close(&mut self) {
        self.inner = None;
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _kind: Option<Bound<'_, PyAny>>,
        _value: Option<Bound<'_, PyAny>>,
        _traceback: Option<Bound<'_, PyAny>>,
    ) {
        self.close();
    }
}
