//! The reaching task of one condition with its teacher, episode after episode: the state one
//! environment copy carries ([`Episodes`]), what its copies share ([`Config`]), and the Python
//! class of one copy ([`Task`]). The vector environment (`vector.rs`) steps many [`Episodes`]
//! of one [`Config`].

use crate::render::{self, Frame};
use crate::{condition, dataset, schedule, split, step_count, value_error};
use feedfreq_cacla::training::streams;
use feedfreq_cacla::{Interaction, InteractionState, Step};
use feedfreq_kinematics::{Condition, Dataset, Datasets};
use feedfreq_rng::{SeedRng, stream, unit};
use feedfreq_teacher::{Imperfection, Progress, Schedule, StepCount};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, OnceLock};

/// A Python int as a `u64` argument: anything else (negative, 2**64 or more, not an int) is a
/// `ValueError` naming `name`.
pub(crate) fn u64_arg(value: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    if value.is_instance_of::<pyo3::types::PyBool>() {
        return Err(value_error(format!(
            "{name} = {value}: allowed are integers in [0, 2**64), not a bool"
        )));
    }
    value.extract::<u64>().map_err(|_| {
        value_error(format!(
            "{name} = {}: allowed are integers in [0, 2**64)",
            value
                .repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| "?".into())
        ))
    })
}

fn optional_u64(value: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<u64>> {
    match value {
        Some(v) if !v.is_none() => u64_arg(v, name).map(Some),
        _ => Ok(None),
    }
}

/// How the episodes walk through the split's pairs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum GoalOrder {
    /// Pair 0, 1, …, n − 1, 0, …: the order the Rust trainer uses in every epoch.
    Dataset,
    /// A fresh permutation every epoch, drawn from stream [`streams::GOAL_ORDER`] of the seed.
    Shuffled,
}

/// The constructor's arguments as given (what a pickled task is rebuilt from).
#[derive(Clone, Debug)]
pub(crate) struct Args {
    pub condition: String,
    pub ask_likelihood: Option<f64>,
    pub pieces: Option<Vec<(u32, f64)>>,
    pub dataset_seed: u64,
    pub split: String,
    pub error_rate: f64,
    pub correction_budget: Option<u64>,
    pub consultation_budget: Option<u64>,
    pub steps_max_counts: String,
    pub goal_order: String,
    pub proficiency: Option<(f64, f64)>,
}

/// What every copy of one environment shares: the condition, teacher, split and bounds.
pub(crate) struct Config {
    pub args: Args,
    pub condition: Condition,
    pub order: GoalOrder,
    pub data: Dataset,
    /// The observation box: every observation of every split of this dataset seed lies in it.
    pub low: Vec<f32>,
    pub high: Vec<f32>,
    /// A fresh interaction (agent seed 0), cloned for each copy.
    pub template: Interaction,
    /// The render window, computed on the first render.
    pub frame: OnceLock<Frame>,
}

impl Config {
    pub fn new(args: Args) -> PyResult<Config> {
        let cond = condition(&args.condition)?;
        let schedule: Schedule =
            schedule(args.ask_likelihood, args.pieces.clone(), args.proficiency)?;
        let teacher = Imperfection {
            error_rate: args.error_rate,
            correction_budget: args.correction_budget,
            consultation_budget: args.consultation_budget,
        };
        teacher.check().map_err(value_error)?;
        let charge: StepCount = step_count(&args.steps_max_counts)?;
        let order = match args.goal_order.as_str() {
            "dataset" => GoalOrder::Dataset,
            "shuffled" => GoalOrder::Shuffled,
            other => {
                return Err(value_error(format!(
                    "goal_order `{other}`: allowed are \"dataset\", \"shuffled\""
                )));
            }
        };
        let which = split(&args.split)?;
        let sets = Datasets::generate(&cond, args.dataset_seed);
        let template = Interaction::new(cond.clone(), schedule, teacher, charge, 0);
        // Joints lie in [-1, 1] (clipped to their limits); goals in [-1, 1] unless the task box,
        // estimated from a sample, misses a little of the reachable set: the box is widened to
        // every goal of the three splits, in the f32 values the observations carry.
        let (dof, task_dim) = (cond.dof(), cond.task_dim());
        let mut low = vec![-1.0f32; dof + task_dim];
        let mut high = vec![1.0f32; dof + task_dim];
        let task_box = template.env().task_box();
        for set in [&sets.train, &sets.validation, &sets.test] {
            for k in 0..set.len() {
                for (i, &g) in set.goal(k).iter().enumerate() {
                    let x = task_box.to_unit(i, g) as f32;
                    low[dof + i] = low[dof + i].min(x);
                    high[dof + i] = high[dof + i].max(x);
                }
            }
        }
        Ok(Config {
            data: dataset(sets, which),
            args,
            condition: cond,
            order,
            low,
            high,
            template,
            frame: OnceLock::new(),
        })
    }

    pub fn state_dim(&self) -> usize {
        self.condition.dof() + self.condition.task_dim()
    }
    pub fn action_dim(&self) -> usize {
        self.condition.dof()
    }
    pub fn pairs(&self) -> usize {
        self.data.len()
    }

    /// `first_pair` checked against the split.
    pub fn first_pair(&self, first_pair: Option<usize>) -> PyResult<usize> {
        match first_pair {
            Some(k) if k >= self.pairs() => Err(value_error(format!(
                "first_pair = {k}: allowed are pairs 0 ... {} of the {} split",
                self.pairs() - 1,
                self.args.split
            ))),
            k => Ok(k.unwrap_or(0)),
        }
    }

    /// The action in `a` checked: one finite value in [-1, 1] per moving joint.
    pub fn check_action(&self, a: &[f32], name: &str) -> PyResult<()> {
        if a.len() != self.action_dim() {
            return Err(value_error(format!(
                "{name}: {} values, but {} has {} moving joints",
                a.len(),
                self.condition.name(),
                self.action_dim()
            )));
        }
        match a.iter().position(|x| !(-1.0..=1.0).contains(x)) {
            Some(i) => Err(bad_action(&format!("{name}[{i}]"), a[i])),
            None => Ok(()),
        }
    }

    pub fn frame(&self) -> &Frame {
        self.frame
            .get_or_init(|| Frame::of(&self.condition, self.template.env().task_box()))
    }
}

pub(crate) fn bad_action(at: &str, value: f32) -> PyErr {
    value_error(format!(
        "{at} = {value}: allowed are finite values in [-1, 1] (one per joint, × π/10 rad; \
         gymnasium.wrappers.ClipAction clips)"
    ))
}

/// One environment copy between two calls: its interaction, goal order and epoch account.
#[derive(Clone)]
pub(crate) struct Episodes {
    pub interaction: Interaction,
    order_rng: SeedRng,
    permutation: Vec<usize>,
    /// The order's offset: episode e of a pass takes pair `order[(e + first_pair) mod n]`.
    first_pair: usize,
    /// Episodes begun since the last seeded reset.
    pub episodes: u64,
    pub pair: usize,
    pub epoch: u32,
    pub cumulative_steps: u64,
    /// Episodes of the current pass that reached their goal, and the last pass' share that
    /// did not (what a proficiency schedule reads, as the Rust trainer's epochs give it).
    pass_reached: u64,
    last_train_failure_rate: Option<f64>,
    /// An episode is under way: neither terminated nor truncated since it began.
    pub running: bool,
}

/// [`Episodes`] as pickled (serde_json inside the pickle's bytes).
#[derive(Serialize, Deserialize)]
struct EpisodesState {
    interaction: InteractionState,
    order_rng: SeedRng,
    permutation: Vec<usize>,
    first_pair: usize,
    episodes: u64,
    pair: usize,
    epoch: u32,
    cumulative_steps: u64,
    pass_reached: u64,
    last_train_failure_rate: Option<f64>,
    running: bool,
}

impl Episodes {
    pub fn new(cfg: &Config) -> Episodes {
        Episodes {
            interaction: cfg.template.clone(),
            order_rng: stream(0, streams::GOAL_ORDER),
            permutation: (0..cfg.pairs()).collect(),
            first_pair: 0,
            episodes: 0,
            pair: 0,
            epoch: 0,
            cumulative_steps: 0,
            pass_reached: 0,
            last_train_failure_rate: None,
            running: false,
        }
    }

    /// Restarts the teacher's draws and the goal order from agent seed `seed`; the order begins
    /// at `first_pair` (checked by the caller).
    pub fn reseed(&mut self, seed: u64, first_pair: usize) {
        self.interaction.reseed(seed);
        self.order_rng = stream(seed, streams::GOAL_ORDER);
        for (k, p) in self.permutation.iter_mut().enumerate() {
            *p = k;
        }
        self.first_pair = first_pair;
        self.episodes = 0;
        self.epoch = 0;
        self.cumulative_steps = 0;
        self.pass_reached = 0;
        self.last_train_failure_rate = None;
        self.running = false;
    }

    /// Starts the next episode.
    pub fn begin(&mut self, cfg: &Config) {
        let n = cfg.pairs();
        let within = (self.episodes % n as u64) as usize;
        if within == 0 {
            // A new pass over the pairs: the next epoch of the schedule. An episode left before
            // its goal counts as one that missed it, as a truncated one does.
            if self.epoch > 0 {
                self.last_train_failure_rate = Some(1.0 - self.pass_reached as f64 / n as f64);
            }
            self.pass_reached = 0;
            self.epoch += 1;
            let consultations = self.interaction.feedback().totals().consultations;
            self.interaction.begin_epoch(&Progress {
                epoch: self.epoch,
                cumulative_steps: self.cumulative_steps,
                failure_rate: None,
                train_failure_rate: self.last_train_failure_rate,
                // The Python task has no validation set: its proficiency schedules read the
                // training episodes.
                validation_failure_rate: None,
                consultations,
            });
            if cfg.order == GoalOrder::Shuffled {
                // Fisher–Yates from 53-bit unit draws.
                for i in (1..n).rev() {
                    let j = (unit(&mut self.order_rng) * (i + 1) as f64) as usize;
                    self.permutation.swap(i, j.min(i));
                }
            }
        }
        self.pair = self.permutation[(within + self.first_pair) % n];
        self.episodes += 1;
        self.interaction
            .reset(cfg.data.start(self.pair), cfg.data.goal(self.pair));
        self.running = true;
    }

    /// Executes a checked action of a running episode.
    #[inline]
    pub fn step(&mut self, action: &[f32]) -> Step {
        let s = self.interaction.step(action);
        self.cumulative_steps += 1;
        self.pass_reached += u64::from(s.reached);
        if s.reached || s.truncated {
            self.running = false;
        }
        s
    }

    fn save(&self) -> EpisodesState {
        EpisodesState {
            interaction: self.interaction.save(),
            order_rng: self.order_rng.clone(),
            permutation: self.permutation.clone(),
            first_pair: self.first_pair,
            episodes: self.episodes,
            pair: self.pair,
            epoch: self.epoch,
            cumulative_steps: self.cumulative_steps,
            pass_reached: self.pass_reached,
            last_train_failure_rate: self.last_train_failure_rate,
            running: self.running,
        }
    }

    fn restore(&mut self, cfg: &Config, s: EpisodesState) -> Result<(), String> {
        let n = cfg.pairs();
        let mut seen = vec![false; n];
        let permutation_ok = s.permutation.len() == n
            && s.permutation
                .iter()
                .all(|&p| p < n && !std::mem::replace(&mut seen[p], true));
        if !permutation_ok || s.pair >= n || s.first_pair >= n {
            return Err(format!(
                "a saved goal order that is not one of this split's {n} pairs"
            ));
        }
        self.interaction.restore(s.interaction)?;
        self.order_rng = s.order_rng;
        self.permutation = s.permutation;
        self.first_pair = s.first_pair;
        self.episodes = s.episodes;
        self.pair = s.pair;
        self.epoch = s.epoch;
        self.cumulative_steps = s.cumulative_steps;
        self.pass_reached = s.pass_reached;
        self.last_train_failure_rate = s.last_train_failure_rate;
        self.running = s.running;
        Ok(())
    }

    /// The current picture of this copy (see `render.rs`).
    pub fn render<'py>(&self, py: Python<'py>, cfg: &Config) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let env = self.interaction.env();
        let (h, w) = render::SIZE;
        let mut pixels = vec![0u8; h * w * 3];
        render::draw(
            cfg.frame(),
            &cfg.condition,
            env.joints(),
            env.goal(),
            &mut pixels,
        );
        numpy::PyArray1::from_vec(py, pixels).reshape([h, w, 3])
    }
}

/// The reaching task of one condition with its teacher, stepped one action at a time.
#[pyclass(module = "feedfreq._core")]
#[derive(Clone)]
pub(crate) struct Task {
    cfg: Arc<Config>,
    ep: Episodes,
    state: Vec<f32>,
}

impl Task {
    fn observation<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        self.ep.interaction.state(&mut self.state);
        PyArray1::from_slice(py, &self.state)
    }
}

#[pymethods]
impl Task {
    #[new]
    #[pyo3(signature = (condition, ask_likelihood=None, pieces=None, dataset_seed=None, split="train",
        error_rate=0.0, correction_budget=None, consultation_budget=None,
        steps_max_counts="executed", goal_order="dataset", proficiency=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        condition: &str,
        ask_likelihood: Option<f64>,
        pieces: Option<Vec<(u32, f64)>>,
        dataset_seed: Option<&Bound<'_, PyAny>>,
        split: &str,
        error_rate: f64,
        correction_budget: Option<&Bound<'_, PyAny>>,
        consultation_budget: Option<&Bound<'_, PyAny>>,
        steps_max_counts: &str,
        goal_order: &str,
        proficiency: Option<(f64, f64)>,
    ) -> PyResult<Task> {
        let args = args_from(
            condition,
            ask_likelihood,
            pieces,
            dataset_seed,
            split,
            error_rate,
            (correction_budget, consultation_budget),
            steps_max_counts,
            goal_order,
            proficiency,
        )?;
        let cfg = Arc::new(Config::new(args)?);
        Ok(Task {
            ep: Episodes::new(&cfg),
            state: vec![0.0; cfg.state_dim()],
            cfg,
        })
    }

    /// Starts the next episode; with `seed`, first restarts the teacher's draws and the goal
    /// order from that agent seed (the episode is then pair `first_pair` of the order, 0 by
    /// default). `first_pair` needs `seed`.
    #[pyo3(signature = (seed=None, first_pair=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<&Bound<'py, PyAny>>,
        first_pair: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let first_pair = optional_u64(first_pair, "first_pair")?
            .map(|k| usize::try_from(k).unwrap_or(usize::MAX));
        match optional_u64(seed, "seed")? {
            Some(seed) => {
                let first = self.cfg.first_pair(first_pair)?;
                self.ep.reseed(seed, first);
            }
            None if first_pair.is_some() => {
                return Err(value_error(
                    "first_pair: takes effect at a seeded reset (it starts the goal order \
                     again); pass seed too",
                ));
            }
            None => {}
        }
        self.ep.begin(&self.cfg);
        Ok(self.observation(py))
    }

    /// Executes `action` (float32, one per moving joint, each in [-1, 1]); returns
    /// `(observation, reward, terminated, truncated, corrected, consulted)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f32, bool, bool, bool, bool)> {
        if self.ep.episodes == 0 {
            return Err(value_error("action: step before reset: call reset() first"));
        }
        if !self.ep.running {
            return Err(value_error(
                "action: the episode has ended (terminated or truncated): call reset() first",
            ));
        }
        let a = action
            .as_slice()
            .map_err(|e| value_error(format!("action: {e}")))?;
        self.cfg.check_action(a, "action")?;
        let s = self.ep.step(a);
        let obs = self.observation(py);
        Ok((
            obs,
            s.reward(),
            s.reached,
            s.truncated,
            s.corrected,
            s.verdict.is_some(),
        ))
    }

    /// The arm and the goal zone as an RGB image (uint8, height × width × 3).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.ep.render(py, &self.cfg)
    }

    fn __copy__(&self) -> Task {
        self.clone()
    }
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Task {
        Task {
            cfg: self.cfg.clone(),
            ep: self.ep.clone(),
            state: self.state.clone(),
        }
    }

    /// The constructor's arguments, for pickling (with `__getstate__`).
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let a = &self.cfg.args;
        let kwargs = PyDict::new(py);
        kwargs.set_item("ask_likelihood", a.ask_likelihood)?;
        kwargs.set_item("pieces", a.pieces.clone())?;
        kwargs.set_item("dataset_seed", a.dataset_seed)?;
        kwargs.set_item("split", &a.split)?;
        kwargs.set_item("error_rate", a.error_rate)?;
        kwargs.set_item("correction_budget", a.correction_budget)?;
        kwargs.set_item("consultation_budget", a.consultation_budget)?;
        kwargs.set_item("steps_max_counts", &a.steps_max_counts)?;
        kwargs.set_item("goal_order", &a.goal_order)?;
        kwargs.set_item("proficiency", a.proficiency)?;
        Ok((PyTuple::new(py, [&a.condition])?, kwargs))
    }

    /// The task's state as bytes (the teacher's and the goal order's draws included).
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let text = serde_json::to_vec(&self.ep.save()).map_err(|e| value_error(e.to_string()))?;
        Ok(PyBytes::new(py, &text))
    }

    fn __setstate__(&mut self, state: &[u8]) -> PyResult<()> {
        let s: EpisodesState = serde_json::from_slice(state)
            .map_err(|e| value_error(format!("state: not a saved task: {e}")))?;
        self.ep
            .restore(&self.cfg, s)
            .map_err(|e| PyValueError::new_err(format!("state: {e}")))
    }

    #[getter]
    fn condition(&self) -> String {
        self.cfg.condition.name().to_owned()
    }
    #[getter]
    fn state_dim(&self) -> usize {
        self.cfg.state_dim()
    }
    #[getter]
    fn action_dim(&self) -> usize {
        self.cfg.action_dim()
    }
    #[getter]
    fn steps_max(&self) -> u32 {
        self.ep.interaction.steps_max()
    }
    #[getter]
    fn steps_max_counts(&self) -> String {
        self.cfg.args.steps_max_counts.clone()
    }
    #[getter]
    fn goal_radius(&self) -> f64 {
        self.cfg.condition.goal_radius()
    }
    #[getter]
    fn pairs(&self) -> usize {
        self.cfg.pairs()
    }
    /// (low, high) of the observations: every observation of every split lies within.
    #[getter]
    fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        (self.cfg.low.clone(), self.cfg.high.clone())
    }
    /// Index of the current episode's pair in the split.
    #[getter]
    fn pair(&self) -> usize {
        self.ep.pair
    }
    /// Passes over the split begun since the last seeded reset (the schedule's epoch).
    #[getter]
    fn epoch(&self) -> u32 {
        self.ep.epoch
    }
    /// Whether an episode is under way (begun, neither terminated nor truncated).
    #[getter]
    fn running(&self) -> bool {
        self.ep.running
    }
    #[getter]
    fn ask_likelihood(&self) -> f64 {
        self.ep.interaction.feedback().ask_likelihood().value()
    }
    /// Tool point distance to the goal (metres).
    #[getter]
    fn distance(&self) -> f64 {
        self.ep.interaction.env().distance()
    }
    /// Actions executed since the last seeded reset (corrected ones included).
    #[getter]
    fn cumulative_steps(&self) -> u64 {
        self.ep.cumulative_steps
    }
    /// (consultations, corrections) over the whole run.
    #[getter]
    fn teacher_totals(&self) -> (u64, u64) {
        let t = self.ep.interaction.feedback().totals();
        (t.consultations, t.mistakes)
    }
    /// The current joint angles (radians).
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.ep.interaction.env().joints())
    }
    /// The current goal (task-space coordinates, metres).
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.ep.interaction.env().goal())
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn args_from(
    condition: &str,
    ask_likelihood: Option<f64>,
    pieces: Option<Vec<(u32, f64)>>,
    dataset_seed: Option<&Bound<'_, PyAny>>,
    split: &str,
    error_rate: f64,
    budgets: (Option<&Bound<'_, PyAny>>, Option<&Bound<'_, PyAny>>),
    steps_max_counts: &str,
    goal_order: &str,
    proficiency: Option<(f64, f64)>,
) -> PyResult<Args> {
    Ok(Args {
        condition: condition.to_owned(),
        ask_likelihood,
        pieces,
        dataset_seed: optional_u64(dataset_seed, "dataset_seed")?.unwrap_or(0),
        split: split.to_owned(),
        error_rate,
        correction_budget: optional_u64(budgets.0, "correction_budget")?,
        consultation_budget: optional_u64(budgets.1, "consultation_budget")?,
        steps_max_counts: steps_max_counts.to_owned(),
        goal_order: goal_order.to_owned(),
        proficiency,
    })
}
