//! N copies of one reaching task stepped in one call: the Rust side of
//! `feedfreq.envs.ReachingVectorEnv`. Each copy is an [`Episodes`], exactly what one
//! [`crate::task::Task`] steps, so copy i faces bit for bit what a single environment with the
//! same seed, first pair and actions faces. A step writes into buffers allocated once and
//! allocates nothing but the arrays it returns.

use crate::task::{Args, Config, Episodes, args_from, bad_action};
use crate::value_error;
use numpy::ndarray::ArrayView2;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods, ToPyArray};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// Rows of `flags`.
const TERMINATED: usize = 0;
const TRUNCATED: usize = 1;
const CORRECTED: usize = 2;
const CONSULTED: usize = 3;
/// The copy executed its action (False: it was reset instead, next-step autoreset).
const STEPPED: usize = 4;
const FLAG_ROWS: usize = 5;

/// N copies of a reaching task with next-step autoreset.
#[pyclass(module = "feedfreq._core")]
pub(crate) struct VecTask {
    cfg: Arc<Config>,
    copies: Vec<Episodes>,
    /// The copy's episode ended at the last step: its next step is a reset.
    autoreset: Vec<bool>,
    /// Gymnasium's `TimeLimit`: an episode is truncated once this many actions were executed.
    max_episode_steps: Option<u32>,
    /// The actions of the step under way, copied out of the caller's array.
    actions: Vec<f32>,
    /// (num_envs, state_dim), row-major.
    observations: Vec<f32>,
    rewards: Vec<f64>,
    /// (FLAG_ROWS, num_envs), row-major.
    flags: Vec<bool>,
}

/// What a step returns: observations, rewards, terminated, truncated, info.
type StepOutput<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

impl VecTask {
    /// A fresh array of the observations.
    fn observation_array<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = (self.copies.len(), self.cfg.state_dim());
        let view = ArrayView2::from_shape(shape, &self.observations)
            .map_err(|e| value_error(e.to_string()))?;
        Ok(view.to_pyarray(py))
    }

    fn flag_array<'py>(&self, py: Python<'py>, row: usize) -> Bound<'py, PyArray1<bool>> {
        let n = self.copies.len();
        PyArray1::from_slice(py, &self.flags[row * n..][..n])
    }

    fn check_copy(&self, i: usize) -> PyResult<()> {
        if i < self.copies.len() {
            Ok(())
        } else {
            Err(value_error(format!(
                "index = {i}: allowed are copies 0 ... {}",
                self.copies.len() - 1
            )))
        }
    }
}

#[pymethods]
impl VecTask {
    #[new]
    #[pyo3(signature = (condition, num_envs, ask_likelihood=None, pieces=None, dataset_seed=None,
        split="train", error_rate=0.0, correction_budget=None, consultation_budget=None,
        steps_max_counts="executed", goal_order="dataset", proficiency=None, max_episode_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        condition: &str,
        num_envs: usize,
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
        max_episode_steps: Option<u32>,
    ) -> PyResult<VecTask> {
        if num_envs == 0 {
            return Err(value_error("num_envs = 0: allowed are integers >= 1"));
        }
        if max_episode_steps == Some(0) {
            return Err(value_error(
                "max_episode_steps = 0: allowed are None, -1 (no limit) or an integer >= 1",
            ));
        }
        let args: Args = args_from(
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
        let first = Episodes::new(&cfg);
        let sd = cfg.state_dim();
        Ok(VecTask {
            copies: vec![first; num_envs],
            autoreset: vec![false; num_envs],
            max_episode_steps,
            actions: vec![0.0; num_envs * cfg.action_dim()],
            observations: vec![0.0; num_envs * sd],
            rewards: vec![0.0; num_envs],
            flags: vec![false; FLAG_ROWS * num_envs],
            cfg,
        })
    }

    /// Starts the next episode of every copy; copy i is first reseeded from `seeds[i]` (when
    /// not None), its goal order then beginning at `first_pairs[i]` (0 when None).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
        first_pairs: Vec<Option<usize>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.copies.len();
        if seeds.len() != n || first_pairs.len() != n {
            return Err(value_error(format!(
                "seed: {} seeds and {} first pairs for {n} copies",
                seeds.len(),
                first_pairs.len()
            )));
        }
        let mut firsts = Vec::with_capacity(n);
        for (i, (s, f)) in seeds.iter().zip(&first_pairs).enumerate() {
            if s.is_none() && f.is_some() {
                return Err(value_error(format!(
                    "first_pair[{i}]: takes effect at a seeded reset; pass a seed for copy {i}"
                )));
            }
            firsts.push(
                self.cfg
                    .first_pair(*f)
                    .map_err(|e| value_error(format!("copy {i}: {e}")))?,
            );
        }
        for ((ep, seed), first) in self.copies.iter_mut().zip(&seeds).zip(firsts) {
            if let Some(seed) = seed {
                ep.reseed(*seed, first);
            }
            ep.begin(&self.cfg);
        }
        let sd = self.cfg.state_dim();
        for (ep, row) in self
            .copies
            .iter()
            .zip(self.observations.chunks_exact_mut(sd))
        {
            ep.interaction.state(row);
        }
        self.autoreset.iter_mut().for_each(|a| *a = false);
        self.rewards.fill(0.0);
        self.flags.fill(false);
        self.observation_array(py)
    }

    /// Executes `actions` (float32, one row per copy); a copy whose episode ended at the last
    /// step is reset instead (its action unused, reward 0, every flag False, `stepped` False).
    /// Returns fresh arrays: observations, rewards, terminated, truncated, and the info dict of
    /// `corrected`, `consulted` and their masks `_corrected`, `_consulted` (the `stepped` row).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<StepOutput<'py>> {
        let (n, ad, sd) = (
            self.copies.len(),
            self.cfg.action_dim(),
            self.cfg.state_dim(),
        );
        let actions = actions.cast::<PyArray2<f32>>().map_err(|_| {
            value_error(format!(
                "actions: a float32 array of shape ({n}, {ad}) (one row of {ad} per copy)"
            ))
        })?;
        if actions.shape() != [n, ad] {
            return Err(value_error(format!(
                "actions: shape {:?}, expected ({n}, {ad}) (one row of {ad} per copy of {})",
                actions.shape(),
                self.cfg.condition.name()
            )));
        }
        {
            let view = actions
                .try_readonly()
                .map_err(|e| value_error(format!("actions: {e}")))?;
            match view.as_slice() {
                Ok(a) => self.actions.copy_from_slice(a),
                // Not contiguous: row by row, in the array's logical order.
                Err(_) => {
                    for (to, &x) in self.actions.iter_mut().zip(view.as_array().iter()) {
                        *to = x;
                    }
                }
            }
        }
        let a = &self.actions[..];
        if let Some(i) = self.copies.iter().position(|ep| ep.episodes == 0) {
            return Err(value_error(format!(
                "actions: copy {i} was never reset: call reset() first"
            )));
        }
        // Every action that will be executed is checked first, so a bad one changes nothing.
        for (i, (row, &reset)) in a.chunks_exact(ad).zip(&self.autoreset).enumerate() {
            if !reset && let Some(j) = row.iter().position(|x| !(-1.0..=1.0).contains(x)) {
                return Err(bad_action(&format!("actions[{i}, {j}]"), row[j]));
            }
        }
        let (obs, rewards, flags) = (&mut self.observations, &mut self.rewards, &mut self.flags);
        let limit = self.max_episode_steps;
        for (i, (ep, action)) in self.copies.iter_mut().zip(a.chunks_exact(ad)).enumerate() {
            let row = &mut obs[i * sd..][..sd];
            if self.autoreset[i] {
                ep.begin(&self.cfg);
                self.autoreset[i] = false;
                rewards[i] = 0.0;
                for r in 0..FLAG_ROWS {
                    flags[r * n + i] = false;
                }
            } else {
                let s = ep.step(action);
                let cut = limit.is_some_and(|m| ep.interaction.executed() >= m);
                let truncated = s.truncated || cut;
                rewards[i] = f64::from(s.reward());
                flags[TERMINATED * n + i] = s.reached;
                flags[TRUNCATED * n + i] = truncated;
                flags[CORRECTED * n + i] = s.corrected;
                flags[CONSULTED * n + i] = s.verdict.is_some();
                flags[STEPPED * n + i] = true;
                self.autoreset[i] = s.reached || truncated;
            }
            ep.interaction.state(row);
        }
        let info = PyDict::new(py);
        let stepped = self.flag_array(py, STEPPED);
        info.set_item(intern!(py, "corrected"), self.flag_array(py, CORRECTED))?;
        info.set_item(intern!(py, "consulted"), self.flag_array(py, CONSULTED))?;
        info.set_item(intern!(py, "_corrected"), &stepped)?;
        info.set_item(intern!(py, "_consulted"), stepped)?;
        Ok((
            self.observation_array(py)?,
            PyArray1::from_slice(py, &self.rewards),
            self.flag_array(py, TERMINATED),
            self.flag_array(py, TRUNCATED),
            info,
        ))
    }

    /// The picture of copy `index` (see `Task.render`).
    fn render<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.check_copy(index)?;
        self.copies[index].render(py, &self.cfg)
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.copies.len()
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
    fn pairs(&self) -> usize {
        self.cfg.pairs()
    }
    #[getter]
    fn steps_max(&self) -> u32 {
        self.cfg.template.steps_max()
    }
    #[getter]
    fn steps_max_counts(&self) -> String {
        self.cfg.args.steps_max_counts.clone()
    }
    #[getter]
    fn max_episode_steps(&self) -> Option<u32> {
        self.max_episode_steps
    }
    #[getter]
    fn goal_radius(&self) -> f64 {
        self.cfg.condition.goal_radius()
    }
    #[getter]
    fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        (self.cfg.low.clone(), self.cfg.high.clone())
    }
    /// Each copy's current pair.
    #[getter]
    fn pair(&self) -> Vec<usize> {
        self.copies.iter().map(|e| e.pair).collect()
    }
    /// Each copy's epoch (passes over the split since its seeded reset).
    #[getter]
    fn epoch(&self) -> Vec<u32> {
        self.copies.iter().map(|e| e.epoch).collect()
    }
    /// Each copy's L in force.
    #[getter]
    fn ask_likelihood(&self) -> Vec<f64> {
        self.copies
            .iter()
            .map(|e| e.interaction.feedback().ask_likelihood().value())
            .collect()
    }
    /// Each copy's actions executed since its seeded reset.
    #[getter]
    fn cumulative_steps(&self) -> Vec<u64> {
        self.copies.iter().map(|e| e.cumulative_steps).collect()
    }
    /// Each copy's (consultations, corrections).
    #[getter]
    fn teacher_totals(&self) -> Vec<(u64, u64)> {
        self.copies
            .iter()
            .map(|e| {
                let t = e.interaction.feedback().totals();
                (t.consultations, t.mistakes)
            })
            .collect()
    }
    /// Each copy's tool point distance to its goal (metres).
    #[getter]
    fn distance(&self) -> Vec<f64> {
        self.copies
            .iter()
            .map(|e| e.interaction.env().distance())
            .collect()
    }
}
