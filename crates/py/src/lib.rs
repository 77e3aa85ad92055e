//! `feedfreq._core`: the Rust side of the Python package. It wraps, without reimplementing,
//! the task with its teacher ([`feedfreq_cacla::Interaction`]), the greedy test protocol
//! ([`feedfreq_cacla::Evaluator`]), actor checkpoints, the statistics of `feedfreq-stats` and the
//! long-format export of run records, so a Python agent faces bit for bit what a Rust one faces.
//! The Pythonic surface (Gymnasium environments, NumPy conversion, pandas) lives in
//! `python/feedfreq/`; everything here checks its input and raises `ValueError` naming the
//! argument and what is allowed.

use feedfreq_bench_harness::NUMERICS_VERSION;
use feedfreq_bench_harness::archive::read_batch;
use feedfreq_bench_harness::export::runs_csv;
use feedfreq_bench_harness::store::RunRecord;
use feedfreq_cacla::Evaluator;
use feedfreq_kinematics::condition::BASE_NAMES;
use feedfreq_kinematics::{Condition, Dataset, Datasets, Split};
use feedfreq_nn::{Checkpoint, Mlp};
use feedfreq_stats as stats;
use feedfreq_teacher::{Schedule, StepCount};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

mod render;
mod study;
mod task;
mod vector;

pub(crate) fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

pub(crate) fn condition(name: &str) -> PyResult<Condition> {
    Condition::by_name(name).map_err(|e| value_error(format!("condition: {e}")))
}

pub(crate) fn split(name: &str) -> PyResult<Split> {
    match name {
        "train" => Ok(Split::Train),
        "validation" => Ok(Split::Validation),
        "test" => Ok(Split::Test),
        _ => Err(value_error(format!(
            "split `{name}`: allowed are \"train\", \"validation\", \"test\""
        ))),
    }
}

pub(crate) fn dataset(datasets: Datasets, split: Split) -> Dataset {
    match split {
        Split::Train => datasets.train,
        Split::Validation => datasets.validation,
        Split::Test => datasets.test,
    }
}

/// `ask_likelihood` as a constant L, `(first epoch, L)` pieces, or a proficiency-driven
/// `(low, high)` (`feedfreq_teacher::Proficiency`).
pub(crate) fn schedule(
    constant: Option<f64>,
    pieces: Option<Vec<(u32, f64)>>,
    proficiency: Option<(f64, f64)>,
) -> PyResult<Schedule> {
    let result = match (constant, pieces, proficiency) {
        (Some(l), None, None) => Schedule::constant(l),
        (None, Some(p), None) => Schedule::piecewise(&p),
        (None, None, Some((low, high))) => Schedule::proficiency(low, high),
        _ => {
            return Err(value_error(
                "ask_likelihood: give one number, one list of pieces or one proficiency range",
            ));
        }
    };
    result.map_err(|e| value_error(format!("ask_likelihood: {e}")))
}

pub(crate) fn step_count(name: &str) -> PyResult<StepCount> {
    StepCount::ALL
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| {
            value_error(format!(
                "steps_max_counts `{name}`: allowed are \"executed\", \"kept\", \"undo-as-step\""
            ))
        })
}

/// The paper's greedy test protocol on `split` of the condition's datasets. `policy` maps a
/// float32 batch `(rows, state_dim)` to actions `(rows, action_dim)`; the actions are clipped
/// to [-1, 1] as the paper's greedy policy clip(μ(s)) is. Returns (failure rate, positioning
/// error, mean episode length).
#[pyfunction]
#[pyo3(signature = (condition, policy, split="test", dataset_seed=0))]
fn evaluate(
    py: Python<'_>,
    condition: &str,
    policy: Bound<'_, PyAny>,
    split: &str,
    dataset_seed: u64,
) -> PyResult<(f64, f64, f64)> {
    let cond = self::condition(condition)?;
    let data = dataset(Datasets::generate(&cond, dataset_seed), self::split(split)?);
    let (sd, ad) = (cond.dof() + cond.task_dim(), cond.dof());
    let mut evaluator = Evaluator::new(cond);
    let mut call = |states: &[f32], actions: &mut [f32]| -> PyResult<()> {
        let rows = states.len() / sd;
        let batch = PyArray1::from_slice(py, states).reshape([rows, sd])?;
        let out = policy.call1((batch,))?;
        let out: PyReadonlyArray2<'_, f32> = out.extract().map_err(|_| {
            value_error(format!(
                "policy: must return a float32 array of shape ({rows}, {ad})"
            ))
        })?;
        if out.shape() != [rows, ad] {
            return Err(value_error(format!(
                "policy: returned shape {:?}, expected ({rows}, {ad})",
                out.shape()
            )));
        }
        let view = out.as_array();
        for (k, (a, &m)) in actions.iter_mut().zip(view.iter()).enumerate() {
            if !m.is_finite() {
                return Err(value_error(format!(
                    "policy: action [{}, {}] is {m}; allowed are finite values",
                    k / ad,
                    k % ad
                )));
            }
            *a = m.clamp(-1.0, 1.0);
        }
        Ok(())
    };
    let e = evaluator.evaluate(&data, &mut call)?;
    Ok((e.failure_rate, e.positioning_error, e.mean_episode_length))
}

/// A Rust actor checkpoint (`feedfreq-nn` JSON) as a policy: `clip(actor(s), −1, 1)`.
#[pyclass(module = "feedfreq._core")]
struct ActorPolicy {
    actor: Mlp,
}

#[pymethods]
impl ActorPolicy {
    #[new]
    fn new(path: &str) -> PyResult<ActorPolicy> {
        let (actor, _) =
            Checkpoint::load(Path::new(path)).map_err(|e| value_error(e.to_string()))?;
        Ok(ActorPolicy { actor })
    }

    #[getter]
    fn inputs(&self) -> usize {
        self.actor.shape().inputs
    }
    #[getter]
    fn outputs(&self) -> usize {
        self.actor.shape().outputs
    }

    /// Greedy actions of a float32 batch `(rows, inputs)`.
    fn __call__<'py>(
        &mut self,
        py: Python<'py>,
        states: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (inputs, outputs) = (self.inputs(), self.outputs());
        let shape = states.shape();
        if shape[1] != inputs {
            return Err(value_error(format!(
                "states: {} columns, the actor takes {inputs}",
                shape[1]
            )));
        }
        let rows = shape[0];
        let mut actions = vec![0.0f32; rows * outputs];
        let view = states.as_array();
        let mut row = vec![0.0f32; inputs];
        for (r, out) in actions.chunks_exact_mut(outputs).enumerate() {
            for (x, v) in row.iter_mut().zip(view.row(r).iter()) {
                *x = *v;
            }
            for (a, &m) in out.iter_mut().zip(self.actor.forward(&row)) {
                *a = m.clamp(-1.0, 1.0);
            }
        }
        PyArray1::from_vec(py, actions).reshape([rows, outputs])
    }
}

fn stats_error(e: stats::StatsError) -> PyErr {
    value_error(e.to_string())
}

/// `scipy.stats.ranksums(x, y)`: (statistic, p-value).
#[pyfunction]
fn rank_sum(x: Vec<f64>, y: Vec<f64>) -> PyResult<(f64, f64)> {
    let t = stats::rank_sum(&x, &y).map_err(stats_error)?;
    Ok((t.statistic, t.p_value))
}

/// `scipy.stats.mannwhitneyu(x, y)` with its defaults: (U of x, p-value).
#[pyfunction]
fn mann_whitney_u(x: Vec<f64>, y: Vec<f64>) -> PyResult<(f64, f64)> {
    let t = stats::mann_whitney_u(&x, &y).map_err(stats_error)?;
    Ok((t.statistic, t.p_value))
}

fn checked(x: &[f64], name: &'static str) -> PyResult<()> {
    stats::summary::check(x, name).map_err(stats_error)
}

/// Interquartile mean (rliable's `aggregate_iqm`).
#[pyfunction]
fn iqm(x: Vec<f64>) -> PyResult<f64> {
    checked(&x, "x")?;
    Ok(stats::aggregate::iqm(&x))
}

/// P(X > Y) + ½ P(X = Y) (see `feedfreq-stats`): with lower-is-better scores, how likely a
/// draw of `y` beats one of `x`.
#[pyfunction]
fn probability_of_improvement(x: Vec<f64>, y: Vec<f64>) -> PyResult<f64> {
    checked(&x, "x")?;
    checked(&y, "y")?;
    Ok(stats::improvement::probability_of_improvement(&x, &y))
}

fn p_values(p: &[f64]) -> PyResult<()> {
    match p.iter().position(|v| !(0.0..=1.0).contains(v)) {
        Some(i) => Err(value_error(format!(
            "p[{i}] = {}: allowed are p-values in [0, 1]",
            p[i]
        ))),
        None => Ok(()),
    }
}

/// Holm-adjusted p-values (statsmodels `multipletests(method="holm")`).
#[pyfunction]
fn holm(p: Vec<f64>) -> PyResult<Vec<f64>> {
    p_values(&p)?;
    Ok(stats::multiple_comparisons::holm(&p))
}

/// Benjamini–Hochberg-adjusted p-values (statsmodels `method="fdr_bh"`).
#[pyfunction]
fn benjamini_hochberg(p: Vec<f64>) -> PyResult<Vec<f64>> {
    p_values(&p)?;
    Ok(stats::multiple_comparisons::benjamini_hochberg(&p))
}

/// Percentile bootstrap interval of `statistic` ("difference_of_means", "difference_of_iqms",
/// "probability_of_improvement") of x against y: (estimate, low, high).
#[pyfunction]
#[pyo3(signature = (statistic, x, y, resamples=2000, seed=0, level=0.95))]
fn bootstrap(
    statistic: &str,
    x: Vec<f64>,
    y: Vec<f64>,
    resamples: usize,
    seed: u64,
    level: f64,
) -> PyResult<(f64, f64, f64)> {
    let b = stats::Bootstrap {
        resamples,
        seed,
        level,
    };
    let i = match statistic {
        "difference_of_means" => b.difference_of_means(&x, &y),
        "difference_of_iqms" => b.difference_of_iqms(&x, &y),
        "probability_of_improvement" => b.probability_of_improvement(&x, &y),
        _ => {
            return Err(value_error(format!(
                "statistic `{statistic}`: allowed are \"difference_of_means\", \
                 \"difference_of_iqms\", \"probability_of_improvement\""
            )));
        }
    }
    .map_err(stats_error)?;
    Ok((i.estimate, i.low, i.high))
}

/// One agent's learning curve from Python: (cumulative steps, failure rates).
type AgentCurve = (Vec<f64>, Vec<f64>);

/// The paper's thresholded analysis (`feedfreq-stats` `threshold`): `groups` are
/// `(label, [(steps, failure_rate), …one per agent])`; returns one JSON outcome per row
/// (each of `thresholds`, then "best").
#[pyfunction]
fn thresholded(
    groups: Vec<(String, Vec<AgentCurve>)>,
    baseline: &str,
    thresholds: Vec<f64>,
) -> PyResult<Vec<(String, String)>> {
    let groups = groups
        .into_iter()
        .map(|(label, curves)| {
            let curves = curves
                .into_iter()
                .enumerate()
                .map(|(k, (s, f))| {
                    stats::Curve::new(s, f)
                        .map_err(|e| value_error(format!("group `{label}`, agent {k}: {e}")))
                })
                .collect::<PyResult<Vec<_>>>()?;
            Ok(stats::Group { label, curves })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let base = groups
        .iter()
        .position(|g| g.label == baseline)
        .ok_or_else(|| {
            let labels: Vec<_> = groups.iter().map(|g| g.label.as_str()).collect();
            value_error(format!(
                "baseline `{baseline}`: allowed are the group labels {labels:?}"
            ))
        })?;
    if let Some(t) = thresholds.iter().find(|t| !(0.0..=1.0).contains(*t)) {
        return Err(value_error(format!(
            "thresholds: {t} is not a failure rate in [0, 1] (fractions: 0.1 for the paper's 10)"
        )));
    }
    stats::Threshold::rows(&thresholds)
        .map(|row| {
            let outcome = stats::thresholded(&groups, base, row).map_err(stats_error)?;
            let json = serde_json::to_string(&outcome).map_err(|e| value_error(e.to_string()))?;
            Ok((row.label(), json))
        })
        .collect()
}

/// The runs of a run-archive batch (`*.columns.gz`, or `*.jsonl.gz` of layout version 1) or of
/// a results folder (every run record file below it) as `runs.csv` text. Run hashes come from the archive; a folder's records do
/// not carry theirs, so the column is empty for them.
#[pyfunction]
fn runs_csv_of(path: &str) -> PyResult<String> {
    let p = Path::new(path);
    if feedfreq_bench_harness::archive::is_batch(p) {
        let (header, runs) = read_batch(p).map_err(|e| value_error(e.to_string()))?;
        if header.numerics != NUMERICS_VERSION {
            return Err(value_error(format!(
                "{path}: runs of numerics version {}, this build reads version {NUMERICS_VERSION}",
                header.numerics
            )));
        }
        return Ok(runs_csv(
            &header.spec,
            runs.iter().map(|r| (&r.record, r.run_hash.clone())),
        ));
    }
    if !p.is_dir() {
        return Err(value_error(format!(
            "{path}: neither a results folder nor a run-archive batch (*.columns.gz, *.jsonl.gz)"
        )));
    }
    let mut files = Vec::new();
    collect_run_files(p, &mut files).map_err(|e| value_error(format!("{path}: {e}")))?;
    files.sort();
    let mut records = Vec::new();
    for f in &files {
        let text =
            std::fs::read_to_string(f).map_err(|e| value_error(format!("{}: {e}", f.display())))?;
        // A digest, where the file carries one, is checked; files without one (written by
        // hand or another tool) are read as they are.
        let record: RunRecord = feedfreq_bench_harness::store::read_run_text(&text, false)
            .map_err(|e| value_error(format!("{}: not a run record: {e}", f.display())))?;
        records.push(record);
    }
    if records.is_empty() {
        return Err(value_error(format!("{path}: holds no run records")));
    }
    let spec = records[0].spec.clone();
    Ok(runs_csv(&spec, records.iter().map(|r| (r, String::new()))))
}

/// Run record files: `*.json` below `dir` except manifests and the shared-runs cache; files set
/// aside (`*.rejected-*`, `*.replaced-*`) do not end in `.json` and are skipped.
fn collect_run_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if name != "shared-runs" && name != "partial" {
                collect_run_files(&path, out)?;
            }
        } else if name.ends_with(".json")
            && name != "manifest.json"
            && !name.ends_with("-manifest.json")
        {
            out.push(path);
        }
    }
    Ok(())
}

/// The robot files of the repository the extension was built from (`build.rs`).
mod embedded {
    include!(concat!(env!("OUT_DIR"), "/robots.rs"));
}

/// Registers the embedded robot files' tasks (at import).
fn register_embedded_robots() -> PyResult<()> {
    for (path, text) in embedded::ROBOT_FILES {
        let Some(stem) = path.strip_suffix(".toml") else {
            continue;
        };
        let dir = Path::new(path).parent().unwrap_or(Path::new(""));
        let origin = format!("experiments/robots/{stem}.toml");
        feedfreq_kinematics::robot::register_text(text, &origin, |urdf| {
            let want = dir.join(urdf);
            embedded::ROBOT_FILES
                .iter()
                .find(|(p, _)| Path::new(p) == want)
                .map(|(_, t)| (*t).to_owned())
                .ok_or_else(|| feedfreq_kinematics::RobotError {
                    file: origin.clone(),
                    message: format!(
                        "urdf = \"{}\" is not among the embedded files",
                        urdf.display()
                    ),
                })
        })
        .map_err(|e| value_error(e.to_string()))?;
    }
    Ok(())
}

/// Registers the tasks of a robot file, or of every `*.toml` robot file in a folder; returns
/// their names. A bad file raises `ValueError` naming the file, the element and what is allowed.
#[pyfunction]
fn register_robots(path: PathBuf) -> PyResult<Vec<String>> {
    let result = if path.is_dir() {
        feedfreq_kinematics::robot::register_dir(&path)
    } else {
        feedfreq_kinematics::robot::register_file(&path)
    };
    result.map_err(|e| value_error(e.to_string()))
}

/// Names of the registered robot files' tasks, in registration order.
#[pyfunction]
fn robot_tasks() -> Vec<String> {
    feedfreq_kinematics::robot::registered()
        .iter()
        .map(|t| t.name().to_owned())
        .collect()
}

/// Names `Condition::by_name` accepts before any NAO suffix.
#[pyfunction]
fn base_conditions() -> Vec<&'static str> {
    BASE_NAMES.to_vec()
}

/// Static facts of a condition: (moving joints, task dimensions, Steps_max, goal radius, N_train).
#[pyfunction]
fn condition_facts(name: &str) -> PyResult<(usize, usize, usize, f64, usize)> {
    let c = condition(name)?;
    Ok((
        c.dof(),
        c.task_dim(),
        c.steps_max(),
        c.goal_radius(),
        c.n_train(),
    ))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<task::Task>()?;
    m.add_class::<vector::VecTask>()?;
    m.add_class::<ActorPolicy>()?;
    m.add_class::<study::Study>()?;
    m.add_class::<study::StudyTrainer>()?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(rank_sum, m)?)?;
    m.add_function(wrap_pyfunction!(mann_whitney_u, m)?)?;
    m.add_function(wrap_pyfunction!(iqm, m)?)?;
    m.add_function(wrap_pyfunction!(probability_of_improvement, m)?)?;
    m.add_function(wrap_pyfunction!(holm, m)?)?;
    m.add_function(wrap_pyfunction!(benjamini_hochberg, m)?)?;
    m.add_function(wrap_pyfunction!(bootstrap, m)?)?;
    m.add_function(wrap_pyfunction!(thresholded, m)?)?;
    m.add_function(wrap_pyfunction!(runs_csv_of, m)?)?;
    m.add_function(wrap_pyfunction!(base_conditions, m)?)?;
    m.add_function(wrap_pyfunction!(condition_facts, m)?)?;
    m.add_function(wrap_pyfunction!(register_robots, m)?)?;
    m.add_function(wrap_pyfunction!(robot_tasks, m)?)?;
    register_embedded_robots()?;
    m.add("NUMERICS_VERSION", NUMERICS_VERSION)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let colours = pyo3::types::PyDict::new(m.py());
    for (name, rgb) in [
        ("background", render::BACKGROUND),
        ("divider", render::DIVIDER),
        ("goal", render::GOAL),
        ("link", render::LINK),
        ("joint", render::JOINT),
        ("tool", render::TOOL),
    ] {
        colours.set_item(name, (rgb[0], rgb[1], rgb[2]))?;
    }
    m.add("RENDER_COLOURS", colours)?;
    m.add("RENDER_SIZE", render::SIZE)?;
    Ok(())
}
