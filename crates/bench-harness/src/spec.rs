//! Experiment specs: one TOML file per paper artefact in `experiments/`.
//!
//! A spec names conditions, the L grid and/or named schedules, the number of seeds, epochs,
//! thresholds per condition, the outputs to write, what Steps_max and the step axis count ([`StepCount`]),
//! and a `[quick]` reduction. Unknown keys are errors; every error names the file, the key, the
//! bad value and what is allowed.
//!
//! Two kinds train nothing (Tables 1 and 2): they name conditions (and, for Table 2, the
//! hyperparameter files) and outputs only; grid keys in them are errors.

use crate::grid::{RunKey, ScheduleKey};
use crate::sets::{SetInfo, SetSource};
use feedfreq_cacla::Hyperparams;
use feedfreq_kinematics::Condition;
use feedfreq_teacher::{AskLikelihood, Imperfection, Schedule, Signal, StepCount};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a spec produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Table 3: effect sizes of every L against L = 0 at every threshold of every condition.
    EffectTable,
    /// A condition's figure: (a) failure-rate evolution, (b) time-thresholded failure rates.
    Curves,
    /// Schedules compared by their learning curves and the area under them.
    Schedules,
    /// Relative task complexity: failure rate of untrained agents on the training set with each
    /// L and no policy updates, normalised to L = 0.
    Complexity,
    /// Table 1: episode bounds (Steps_min, Steps_max, G_min) as used, derived and printed.
    EpisodeBounds,
    /// Table 2: the search space and the hyperparameters each condition runs with.
    SearchSpace,
    /// Across tasks (`fig-tasks`): the learning and complexity specs its `[tasks]` table names,
    /// read together; it trains no runs of its own.
    Tasks,
}

impl Kind {
    /// Whether the kind trains agents (has a grid of runs).
    pub fn trains(self) -> bool {
        !matches!(self, Kind::EpisodeBounds | Kind::SearchSpace | Kind::Tasks)
    }
}

/// A `tasks` spec's `[tasks]` table: the specs whose runs it reads, by name (`table3`) or path
/// relative to the project root (`experiments/tasks/sweep.toml`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TasksSection {
    /// Effect-table specs: each task's L sweep, thresholds and early threshold.
    pub learning: Vec<String>,
    /// Complexity specs: each task's relative complexity per L.
    pub complexity: Vec<String>,
    /// Prediction files (`cargo xtask predict`): the pre-registered L of the family's tasks.
    #[serde(default)]
    pub predictions: Vec<String>,
    /// The early threshold (percent) of each task whose learning spec lists its thresholds
    /// (the paper's, Results "Task complexity"); a task under a `threshold_rule` takes the
    /// rule's early level.
    #[serde(default)]
    pub early_thresholds: BTreeMap<String, f64>,
}

/// How a condition without listed thresholds gets its failure-rate thresholds: computed by
/// `feedfreq_report::heuristic::thresholds` from its own L = 0 runs (their mean test failure
/// rate untrained and at the last epoch) when the grid is analysed. The paper states no rule
/// for its thresholds; this one is fixed for tasks it did not run (the task family,
/// `experiments/tasks/sweep.toml`), before their sweeps are trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum ThresholdRule {
    /// Five levels from L = 0's untrained rate u to its last f: a quarter of the way, halfway
    /// (the early threshold), then geometric steps down to f.
    Halfway,
}

impl ThresholdRule {
    /// The name a spec writes.
    pub fn name(self) -> &'static str {
        match self {
            ThresholdRule::Halfway => "halfway",
        }
    }
}

/// A file format a spec may ask for; `outputs` defaults to all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// Tables as `.md` (also printed).
    Markdown,
    /// Tables and mean curves as `.csv`.
    Csv,
    /// Tables as `.tex`.
    Latex,
    /// Figures as `.svg`.
    Svg,
}

impl Format {
    /// Every format, the default of `outputs`.
    pub const ALL: [Format; 4] = [Format::Markdown, Format::Csv, Format::Latex, Format::Svg];

    /// Whether `outputs` selects `path`'s format (files of no listed format always are).
    pub fn selects(outputs: &[Format], path: &Path) -> bool {
        Format::of_path(path).is_none_or(|o| outputs.contains(&o))
    }

    /// The format of a file, by its extension.
    pub fn of_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()? {
            "md" => Some(Format::Markdown),
            "csv" => Some(Format::Csv),
            "tex" => Some(Format::Latex),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// The title of a figure's step axis under `axis`.
///
/// The paper measures learning "with respect to the cumulative steps" (Methods, "Performance
/// Metrics") without saying how an action the teacher corrected counts ([`StepCount`]). Each run
/// stores its executed actions and its corrections per epoch, so the spec key `step_axis` is
/// analysis only: the same runs, no retraining, not part of the spec hash. What ends an episode
/// is the separate, training-side key `steps_max_counts`, which is part of every run hash when
/// it is not the default.
pub fn axis_title(axis: StepCount) -> &'static str {
    match axis {
        StepCount::Executed => "cumulative environment steps",
        StepCount::Kept => "cumulative environment steps, corrected actions not counted",
        StepCount::UndoAsStep => "cumulative environment steps, each correction counted twice",
    }
}

/// The line tables start with when the step axis is not the default one.
pub fn axis_note(axis: StepCount) -> Option<String> {
    (!axis.is_default()).then(|| {
        format!(
            "Step axis: {} (step_axis = \"{}\").",
            axis_title(axis),
            axis.name()
        )
    })
}

fn all_outputs() -> Vec<Format> {
    Format::ALL.to_vec()
}

/// A named schedule, one of: piecewise by epoch, `pieces = [[1, 0.0], [14, 0.5], [18, 0.99]]`;
/// or driven by the agent's training episodes, `proficiency = { low = 0.0, high = 0.99 }`
/// (`feedfreq_teacher::Proficiency`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedSchedule {
    /// How tables, figures and folders name it; must not read as a number.
    pub label: String,
    /// `(first epoch, L)` pieces (`feedfreq_teacher::Schedule::piecewise`).
    #[serde(default)]
    pub pieces: Option<Vec<(u32, f64)>>,
    /// A proficiency-driven schedule instead.
    #[serde(default)]
    pub proficiency: Option<ProficiencyFile>,
}

/// `proficiency = { low = …, high = …, signal = … }` of a named schedule; `signal` is
/// `training` (the default: the previous epoch's training episodes, run with the teacher) or
/// `validation` (the greedy agent on the validation set, without it; the runs then evaluate the
/// validation set after every epoch).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProficiencyFile {
    /// L for an agent that reaches no goal.
    pub low: f64,
    /// L for an agent that reaches every goal.
    pub high: f64,
    /// Which failure rate the schedule reads.
    #[serde(default)]
    pub signal: Signal,
}

/// One `[[teachers]]` table: a teacher of the sweep, `label` and the keys of `[teacher]`
/// (`feedfreq_teacher::Imperfection`; none of them: the paper's teacher). Each condition `c`
/// becomes one plan entry `c~<label>` per teacher, treated downstream as a condition of its
/// own (as hyperparameter sets are); a teacher is part of a run's hash only where it is not
/// the paper's and L > 0, so the paper's teacher's runs are the plain condition's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedTeacher {
    /// How plan entries (`c~<label>`), tables and folders name the teacher.
    pub label: String,
    /// Probability that a verdict is wrong, in [0, 1).
    #[serde(default)]
    pub error_rate: f64,
    /// Corrections allowed over a run (`None`: unlimited).
    #[serde(default)]
    pub correction_budget: Option<u64>,
    /// Consultations allowed over a run (`None`: unlimited).
    #[serde(default)]
    pub consultation_budget: Option<u64>,
}

impl NamedTeacher {
    /// The teacher as `feedfreq_teacher` models it.
    pub fn imperfection(&self) -> Imperfection {
        Imperfection {
            error_rate: self.error_rate,
            correction_budget: self.correction_budget,
            consultation_budget: self.consultation_budget,
        }
    }
}

/// Separates a condition from its teacher in a plan entry's name: `nao2~wrong-0.1`.
pub const TEACHER_SEPARATOR: char = '~';

/// The `[quick]` reduction; absent keys keep the spec's value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reduction {
    /// Replaces `conditions`.
    pub conditions: Option<Vec<String>>,
    /// Replaces `ask_likelihoods`.
    pub ask_likelihoods: Option<Vec<f64>>,
    /// Replaces `seeds`.
    pub seeds: Option<u32>,
    /// Replaces `epochs`.
    pub epochs: Option<u32>,
    /// Keep the first this many sets of each condition's `[[hyperparam_sets]]`.
    pub sets: Option<usize>,
}

/// A spec file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// The spec's name (`fig-nao2`): results go to `results/<name>/<scale>/`.
    pub name: String,
    /// What it computes.
    pub kind: Kind,
    /// One line on what it is, carried into its outputs.
    #[serde(default)]
    pub description: String,
    /// Condition names (`feedfreq_kinematics::Condition::by_name`).
    pub conditions: Vec<String>,
    /// The fixed values of L of the grid.
    #[serde(default)]
    pub ask_likelihoods: Vec<f64>,
    /// Named schedules of the grid, beside the fixed L.
    #[serde(default)]
    pub schedules: Vec<NamedSchedule>,
    /// Agents per schedule: seeds 1..=seeds.
    #[serde(default)]
    pub seeds: u32,
    /// Epochs per run (default 100).
    #[serde(default = "default_epochs")]
    pub epochs: u32,
    /// Seed of the datasets (shared by every agent).
    #[serde(default)]
    pub dataset_seed: u64,
    /// Hyperparameter file per condition (default `experiments/hyperparams/<condition>.toml`).
    #[serde(default)]
    pub hyperparams: BTreeMap<String, PathBuf>,
    /// Hyperparameter sets to sweep per condition, instead of its one file
    /// (`[[hyperparam_sets.<condition>]]`; see [`crate::sets`]).
    #[serde(default)]
    pub hyperparam_sets: BTreeMap<String, Vec<SetSource>>,
    /// Failure-rate thresholds in percent per condition.
    #[serde(default)]
    pub thresholds: BTreeMap<String, Vec<f64>>,
    /// Formats to write (`markdown`, `csv`, `latex`, `svg`); all by default.
    #[serde(default = "all_outputs")]
    pub outputs: Vec<Format>,
    /// What the step axis counts (`executed`, `kept`, `undo-as-step`; see [`axis_title`]).
    #[serde(default)]
    pub step_axis: StepCount,
    /// What a corrected action uses of an episode's Steps_max (the same values).
    #[serde(default)]
    pub steps_max_counts: StepCount,
    /// An imperfect teacher (`error_rate`, `correction_budget`, `consultation_budget`; see
    /// `feedfreq_teacher::Imperfection`); the paper's ideal teacher by default.
    #[serde(default)]
    pub teacher: Imperfection,
    /// Teachers to sweep, instead of the one `[teacher]`: every condition is trained under
    /// each (`[[teachers]]`; see [`NamedTeacher`]).
    #[serde(default)]
    pub teachers: Vec<NamedTeacher>,
    /// Measure the networks' capacity after every epoch (`feedfreq_cacla::capacity`) and keep
    /// it in the run records; training bits are the same, the records are not, so it is part
    /// of the run hash when true.
    #[serde(default)]
    pub capacity: bool,
    /// `schedules` kind: the band of relative task complexity from which the paper's heuristic
    /// picks an initial L (Discussion: about 0.78 to 0.95), read off `fig-complexity` of the same
    /// scale; `complexity` kind: the band its best early L is checked against (the paper's by
    /// default). Analysis only.
    #[serde(default)]
    pub complexity_band: Option<[f64; 2]>,
    /// `effect-table` and `curves` kinds: how a condition without `[thresholds]` gets its
    /// failure-rate thresholds, from its own L = 0 runs when analysed ([`ThresholdRule`]).
    /// Analysis only, but part of the spec hash when set.
    #[serde(default)]
    pub threshold_rule: Option<ThresholdRule>,
    /// `tasks` kind: what it reads ([`TasksSection`]).
    #[serde(default)]
    pub tasks: Option<TasksSection>,
    /// `complexity` kind: the learning specs (by name) whose effect tables of the same scale,
    /// beside this spec's results, give the figure's marks, the first that has a condition's
    /// rows; by default `table3`, then `fig-<condition>`. Analysis only.
    #[serde(default)]
    pub marks: Vec<String>,
    /// The `[quick]` reduction ([`Scale::Quick`]).
    pub quick: Option<Reduction>,
}

fn default_epochs() -> u32 {
    100
}

/// `paper`: the spec as written; `quick`: with its `[quick]` reduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// The spec as written (for the paper's experiments: its seeds, epochs and values of L).
    Paper,
    /// The spec with its `[quick]` reduction applied (fewer conditions, L, seeds or epochs).
    Quick,
}

impl Scale {
    /// `paper` or `quick`, as `--scale` and results folders write it.
    pub fn name(self) -> &'static str {
        match self {
            Scale::Paper => "paper",
            Scale::Quick => "quick",
        }
    }

    /// The scale of that name, or an error naming the allowed ones.
    pub fn of_name(name: &str) -> Result<Scale, String> {
        [Scale::Paper, Scale::Quick]
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| format!("unknown scale `{name}`: allowed are paper, quick"))
    }
}

/// `"quick".parse::<Scale>()` is [`Scale::of_name`], with its error.
impl std::str::FromStr for Scale {
    type Err = String;

    fn from_str(name: &str) -> Result<Scale, String> {
        Scale::of_name(name)
    }
}

/// The scale's name ([`Scale::name`]).
impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One entry of the schedule axis of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScheduleEntry {
    /// A fixed L, or a named schedule by the spec's label (serialised as the label, under the
    /// name it had in the spec hash before it was typed).
    #[serde(rename = "label")]
    pub key: ScheduleKey,
    /// The schedule its runs train with.
    pub schedule: Schedule,
}

impl ScheduleEntry {
    /// A fixed L (the schedules that automatic ones are compared with).
    pub fn is_fixed(&self) -> bool {
        self.key.fixed().is_some()
    }
}

/// One condition of a spec's plan: the task its runs train, with what, and how its curves are
/// read. A `[[hyperparam_sets]]` condition becomes one entry per set ([`crate::sets`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionPlan {
    /// How runs, folders and tables name it: a condition (`nao2`) or a set label
    /// (`nao2@trial28`).
    pub name: String,
    /// The learner's hyperparameters.
    pub hyperparams: Hyperparams,
    /// Where the hyperparameters were read from (a set's trial log).
    pub hyperparam_file: PathBuf,
    /// Failure-rate thresholds as fractions (empty for kinds without thresholds).
    pub thresholds: Vec<f64>,
    /// Where a set label's set comes from; `None` for a plain condition.
    pub set: Option<SetInfo>,
    /// The teacher its runs train with: the spec's `[teacher]`, or one of its `[[teachers]]`.
    pub teacher: Imperfection,
    /// With `[[teachers]]`: the name without the teacher (`nao2`, `nao2@trial28`) and the
    /// teacher's label.
    pub teacher_of: Option<(String, String)>,
}

impl ConditionPlan {
    /// The task it trains: `nao2@trial28` → `nao2`.
    pub fn task(&self) -> &str {
        crate::sets::task_of(&self.name)
    }
}

/// A spec at one scale, checked and resolved into a plan: per condition what it trains with,
/// the schedules, and every run of the grid, listed once ([`Spec::runs`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The spec's name.
    pub name: String,
    /// What it computes.
    pub kind: Kind,
    /// Its one-line description.
    pub description: String,
    /// The scale it was resolved at.
    pub scale: Scale,
    /// In spec order (set labels where the spec names a condition's sets).
    pub conditions: Vec<ConditionPlan>,
    /// The schedule axis: the fixed L, then the named schedules.
    pub schedules: Vec<ScheduleEntry>,
    /// Agents per schedule: seeds 1..=seeds.
    pub seeds: u32,
    /// Epochs per run.
    pub epochs: u32,
    /// Seed of the datasets.
    pub dataset_seed: u64,
    /// Formats to write; not part of the hash (results do not depend on it).
    pub outputs: Vec<Format>,
    /// Analysis only, like `outputs`: not part of the hash.
    pub step_axis: StepCount,
    /// Training: part of the hash, but left out while it is the default so that results saved
    /// before the key existed keep their hashes.
    pub steps_max_counts: StepCount,
    /// Training, like `steps_max_counts`: in the hash only when not the paper's teacher.
    pub teacher: Imperfection,
    /// Analysis only, like `outputs`: not part of the hash.
    pub complexity_band: Option<[f64; 2]>,
    /// `tasks` kind: what it reads (analysis only).
    pub tasks: Option<TasksSection>,
    /// How a condition with empty `thresholds` gets them at analysis time (effect-table and
    /// curves kinds); in the hash only when set.
    pub threshold_rule: Option<ThresholdRule>,
    /// `complexity` kind: where the marks come from (empty: `table3`, then `fig-<condition>`).
    /// Analysis only, like `outputs`: not part of the hash.
    pub marks: Vec<String>,
    /// Runs measure and keep their networks' capacity per epoch (in the hash when true).
    pub capacity: bool,
    /// The learner, when not the grid's own CACLA+Var: never read from a spec file, set by
    /// whoever trains the runs (`feedfreq.Study` with a Python learner) or read from the
    /// results folder's manifest; in the spec hash and every run hash only when set
    /// ([`crate::learner`]).
    pub learner: Option<crate::learner::LearnerId>,
    /// Every run: conditions in order, then schedules, then seeds (empty for kinds that train
    /// nothing).
    runs: Vec<RunKey>,
}

/// What a spec hash covers, laid out as the resolved spec was serialised when results were
/// first stored (flat maps keyed by condition): every stored results folder and archived
/// record names a hash of this JSON, so its shape is frozen (pinned by the test `spec_hashes_stay_put`).
/// Outputs, the step axis and the complexity band are analysis only and left out; a set's
/// provenance is covered by its label and hyperparameters. Also what an analysis' provenance
/// file records as the spec.
#[derive(Debug, Serialize)]
pub struct SpecIdentity<'a> {
    name: &'a str,
    kind: Kind,
    description: &'a str,
    scale: Scale,
    conditions: Vec<&'a str>,
    schedules: &'a [ScheduleEntry],
    seeds: u32,
    epochs: u32,
    dataset_seed: u64,
    /// Every condition's thresholds for kinds that train, none for the others.
    thresholds: BTreeMap<&'a str, &'a [f64]>,
    hyperparams: BTreeMap<&'a str, &'a Hyperparams>,
    #[serde(skip_serializing_if = "StepCount::is_default")]
    steps_max_counts: StepCount,
    #[serde(skip_serializing_if = "Imperfection::is_ideal")]
    teacher: Imperfection,
    /// With `[[teachers]]`, each entry's teacher (absent otherwise, so that earlier specs keep
    /// their hashes).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    teachers: BTreeMap<&'a str, Imperfection>,
    /// Only when true, so that earlier specs keep their hashes.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    capacity: bool,
    /// Only when set, likewise.
    #[serde(skip_serializing_if = "Option::is_none")]
    threshold_rule: Option<ThresholdRule>,
    /// Only for a learner other than the grid's own, likewise.
    #[serde(skip_serializing_if = "Option::is_none")]
    learner: Option<&'a crate::learner::LearnerId>,
}

impl<'a> SpecIdentity<'a> {
    fn of(spec: &'a Spec) -> SpecIdentity<'a> {
        let names = || spec.conditions.iter().map(|c| c.name.as_str());
        SpecIdentity {
            name: &spec.name,
            kind: spec.kind,
            description: &spec.description,
            scale: spec.scale,
            conditions: names().collect(),
            schedules: &spec.schedules,
            seeds: spec.seeds,
            epochs: spec.epochs,
            dataset_seed: spec.dataset_seed,
            thresholds: if spec.kind.trains() {
                names()
                    .zip(spec.conditions.iter().map(|c| &c.thresholds[..]))
                    .collect()
            } else {
                BTreeMap::new()
            },
            hyperparams: names()
                .zip(spec.conditions.iter().map(|c| &c.hyperparams))
                .collect(),
            steps_max_counts: spec.steps_max_counts,
            teacher: spec.teacher,
            teachers: spec
                .conditions
                .iter()
                .filter(|c| c.teacher_of.is_some())
                .map(|c| (c.name.as_str(), c.teacher))
                .collect(),
            capacity: spec.capacity,
            threshold_rule: spec.threshold_rule,
            learner: spec.learner.as_ref(),
        }
    }
}

/// The grid part of a spec (empty for kinds that train nothing).
#[derive(Default)]
struct Grid {
    schedules: Vec<ScheduleEntry>,
    seeds: u32,
    epochs: u32,
    thresholds: BTreeMap<String, Vec<f64>>,
}

/// A spec that cannot be used: file, key, value and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct SpecError {
    /// The spec file.
    pub file: String,
    /// The key, its value and what is allowed.
    pub message: String,
}

impl SpecFile {
    /// Parses a spec's TOML text as written, unchecked; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<SpecFile, SpecError> {
        toml::from_str(text).map_err(|e| SpecError {
            file: file.into(),
            message: e.to_string().trim_end().to_owned(),
        })
    }
}

impl Spec {
    /// Reads, checks and resolves the spec at `path` for `scale`; hyperparameter paths are
    /// relative to `root`.
    pub fn load(path: &Path, scale: Scale, root: &Path) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let text = feedfreq_kinematics::urdf::screen::read_file(path, "the spec file").map_err(
            |message| SpecError {
                file: file.clone(),
                message,
            },
        )?;
        Spec::from_toml(&text, &file, scale, root)
    }

    /// Checks and resolves the spec text `text` for `scale` (see [`Spec::load`]).
    pub fn from_toml(text: &str, file: &str, scale: Scale, root: &Path) -> Result<Spec, SpecError> {
        let raw = SpecFile::parse(text, file)?;
        raw.resolve(file, scale, root)
    }
}

/// The largest `seeds` a spec may ask for (the paper trains 20 agents per L; 500 times that).
pub const MAX_SEEDS: u32 = 10_000;
/// The largest `epochs` (the paper trains 100; 1,000 times that).
pub const MAX_EPOCHS: u32 = 100_000;
/// The largest grid, conditions × schedules × seeds (Table 3 is 1,100 runs; the largest specs
/// here, `fig-budget`, `sets-complexity` and `sets-conclusions`, 5,940).
pub const MAX_RUNS: usize = 1_000_000;
/// The most thresholds of one condition (Table 3 has at most 5).
pub const MAX_THRESHOLDS: usize = 100;

/// Whether `name` is a plain name: letters, digits, `-`, `_` and `.`, not starting with `.`
/// (so that it names one folder below a results folder, never a path out of it).
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 200
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && !name.starts_with('.')
}

impl SpecFile {
    /// Applies the scale and checks every value.
    pub fn resolve(&self, file: &str, scale: Scale, root: &Path) -> Result<Spec, SpecError> {
        let err = |message: String| SpecError {
            file: file.into(),
            message,
        };
        if !is_plain_name(&self.name) {
            return Err(err(format!(
                "name = {:?}: allowed is a plain name of at most 200 characters (letters, \
                 digits, `-`, `_`, `.`, not starting with `.`), e.g. \"fig-nao2\": it names the \
                 spec's folder below the results folder",
                self.name
            )));
        }
        let mut conditions = self.conditions.clone();
        let mut ls = self.ask_likelihoods.clone();
        let (mut seeds, mut epochs) = (self.seeds, self.epochs);
        let mut sets_kept = None;
        // Kinds that train nothing are the same at every scale.
        if scale == Scale::Quick && self.kind.trains() {
            let q = self.quick.clone().ok_or_else(|| {
                err("no [quick] table: `--scale quick` needs one (keys: conditions, ask_likelihoods, seeds, epochs)".into())
            })?;
            conditions = q.conditions.unwrap_or(conditions);
            ls = q.ask_likelihoods.unwrap_or(ls);
            seeds = q.seeds.unwrap_or(seeds);
            epochs = q.epochs.unwrap_or(epochs);
            sets_kept = q.sets;
        }
        if conditions.is_empty() {
            return Err(err("conditions = []: name at least one condition".into()));
        }
        let mut resolved: Vec<(usize, String)> = Vec::with_capacity(conditions.len());
        for (i, c) in conditions.iter().enumerate() {
            let condition =
                Condition::by_name(c).map_err(|e| err(format!("conditions[{i}]: {e}")))?;
            // A repeated condition (or two names of one task) would repeat its table rows and
            // list each of its runs once per repetition and pair.
            let identity = condition.identity();
            if let Some((j, _)) = resolved.iter().find(|(_, o)| *o == identity) {
                return Err(err(format!(
                    "conditions[{i}] = {c:?} is conditions[{j}] = {:?} again: allowed are \
                     distinct conditions",
                    conditions[*j]
                )));
            }
            resolved.push((i, identity));
        }
        if !self.kind.trains() {
            return self.resolve_table(file, scale, root, conditions);
        }
        if seeds == 0 {
            return Err(err(
                "seeds = 0 (or missing): allowed is a whole number >= 1 (agents per schedule)"
                    .into(),
            ));
        }
        if seeds > MAX_SEEDS {
            return Err(err(format!(
                "seeds = {seeds}: allowed are 1 to {MAX_SEEDS} (agents per schedule)"
            )));
        }
        if epochs == 0 {
            return Err(err("epochs = 0: allowed is a whole number >= 1".into()));
        }
        if epochs > MAX_EPOCHS {
            return Err(err(format!(
                "epochs = {epochs}: allowed are 1 to {MAX_EPOCHS}"
            )));
        }
        let mut schedules = Vec::new();
        for (i, &l) in ls.iter().enumerate() {
            let schedule = Schedule::constant(l)
                .map_err(|e| err(format!("ask_likelihoods[{i}] = {l}: {e}")))?;
            schedules.push(ScheduleEntry {
                key: ScheduleKey::Fixed(AskLikelihood::new(l).expect("checked")),
                schedule,
            });
        }
        for (i, s) in self.schedules.iter().enumerate() {
            let schedule = match (&s.pieces, s.proficiency) {
                (Some(pieces), None) => Schedule::piecewise(pieces).map_err(|e| {
                    err(format!(
                        "schedules[{i}] (`{}`).pieces = {pieces:?}: {e}",
                        s.label
                    ))
                })?,
                (None, Some(p)) => Schedule::proficiency(p.low, p.high)
                    .map_err(|e| {
                        err(format!(
                            "schedules[{i}] (`{}`).proficiency = {{ low = {}, high = {} }}: {e}",
                            s.label, p.low, p.high
                        ))
                    })?
                    .with_signal(p.signal),
                _ => {
                    return Err(err(format!(
                        "schedules[{i}] (`{}`): give exactly one of `pieces = [[epoch, L], ...]` \
                         and `proficiency = {{ low = L, high = L }}`",
                        s.label
                    )));
                }
            };
            if s.label.trim().parse::<f64>().is_ok() {
                return Err(err(format!(
                    "schedules[{i}].label = \"{}\": a named schedule's label must not be a \
                     number (it would read as a fixed L); give fixed L in ask_likelihoods",
                    s.label
                )));
            }
            schedules.push(ScheduleEntry {
                key: ScheduleKey::Named(s.label.clone()),
                schedule,
            });
        }
        if schedules.is_empty() {
            return Err(err(
                "no schedules: give ask_likelihoods = [...] or [[schedules]]".into(),
            ));
        }
        let mut labels: Vec<String> = schedules.iter().map(|s| s.key.label()).collect();
        labels.sort_unstable();
        if let Some(w) = labels.windows(2).find(|w| w[0] == w[1]) {
            return Err(err(format!("schedule `{}` appears twice", w[0])));
        }
        if self.kind == Kind::Complexity && !self.step_axis.is_default() {
            return Err(err(format!(
                "step_axis = \"{}\": kind complexity has no learning curves, so no step axis; \
                 it applies to kinds effect-table, curves and schedules",
                self.step_axis.name()
            )));
        }
        let needs_baseline = matches!(
            self.kind,
            Kind::EffectTable | Kind::Curves | Kind::Complexity
        );
        if needs_baseline && schedules[0].key.fixed() != Some(AskLikelihood::ZERO) {
            return Err(err(format!(
                "ask_likelihoods = {ls:?}: a {:?} spec compares against L = 0, which must come first",
                self.kind
            )));
        }
        if self.threshold_rule.is_some() && !matches!(self.kind, Kind::EffectTable | Kind::Curves) {
            return Err(err(format!(
                "threshold_rule: allowed only for kind = \"effect-table\" or \"curves\" (this \
                 spec's kind is {:?})",
                self.kind
            )));
        }
        for key in self.thresholds.keys() {
            if !self.conditions.contains(key) {
                return Err(err(format!(
                    "`{key}` in [thresholds] is not one of conditions = {:?}",
                    self.conditions
                )));
            }
        }
        let mut thresholds = BTreeMap::new();
        for c in &conditions {
            let t = self.thresholds.get(c).cloned().unwrap_or_default();
            if matches!(self.kind, Kind::EffectTable | Kind::Curves)
                && t.is_empty()
                && self.threshold_rule.is_none()
            {
                return Err(err(format!(
                    "thresholds.{c} is missing: failure-rate thresholds in percent, e.g. [50, 25, 10], \
                     or threshold_rule = \"{}\" to derive them from its L = 0 runs",
                    ThresholdRule::Halfway.name()
                )));
            }
            if let Some(bad) = t.iter().find(|v| !(**v > 0.0 && **v <= 100.0)) {
                return Err(err(format!(
                    "thresholds.{c} holds {bad}: allowed are percentages in (0, 100]"
                )));
            }
            if t.len() > MAX_THRESHOLDS {
                return Err(err(format!(
                    "thresholds.{c} holds {} values: allowed are at most {MAX_THRESHOLDS}",
                    t.len()
                )));
            }
            if let Some(w) = t.windows(2).find(|w| w[1] >= w[0]) {
                return Err(err(format!(
                    "thresholds.{c} = {t:?}: {} then {}; allowed are distinct percentages from \
                     the largest down, e.g. [50, 25, 10] (a repeated one would count its cells \
                     twice)",
                    w[0], w[1]
                )));
            }
            thresholds.insert(c.clone(), t.iter().map(|v| v / 100.0).collect());
        }
        // Bounded before the grid is listed (a set sweep multiplies conditions later; the
        // runs are counted again there).
        let runs = conditions.len() * schedules.len() * seeds as usize;
        if runs > MAX_RUNS {
            return Err(err(format!(
                "{} conditions x {} schedules x {seeds} seeds = {runs} runs: allowed are at \
                 most {MAX_RUNS}",
                conditions.len(),
                schedules.len()
            )));
        }
        let grid = Grid {
            schedules,
            seeds,
            epochs,
            thresholds,
        };
        self.finish(file, root, scale, conditions, grid, sets_kept)
    }

    /// Each plan entry with its teacher: the `[teacher]` table's, or one entry per
    /// `[[teachers]]` table (`<name>~<label>`, in teacher order within each condition).
    fn with_teachers(
        &self,
        file: &str,
        conditions: Vec<ConditionPlan>,
    ) -> Result<Vec<ConditionPlan>, SpecError> {
        let err = |message: String| SpecError {
            file: file.into(),
            message,
        };
        let teacher = self.checked_teacher(file)?;
        if self.teachers.is_empty() {
            return Ok(conditions
                .into_iter()
                .map(|c| ConditionPlan { teacher, ..c })
                .collect());
        }
        if !teacher.is_ideal() {
            return Err(err(
                "[teacher] and [[teachers]] both given: give one teacher, or the teachers to sweep"
                    .into(),
            ));
        }
        let mut seen: Vec<&str> = Vec::new();
        for (i, t) in self.teachers.iter().enumerate() {
            let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_');
            if t.label.is_empty() || !t.label.chars().all(allowed) {
                return Err(err(format!(
                    "teachers[{i}].label = \"{}\": allowed are letters, digits, '.', '-' and '_' \
                     (at least one)",
                    t.label
                )));
            }
            if seen.contains(&t.label.as_str()) {
                return Err(err(format!(
                    "teachers[{i}]: label `{}` appears twice",
                    t.label
                )));
            }
            seen.push(&t.label);
            t.imperfection()
                .check()
                .map_err(|m| err(format!("teachers[{i}] (`{}`): {m}", t.label)))?;
        }
        let mut plan = Vec::new();
        for c in conditions {
            for t in &self.teachers {
                plan.push(ConditionPlan {
                    name: format!("{}{TEACHER_SEPARATOR}{}", c.name, t.label),
                    teacher: t.imperfection(),
                    teacher_of: Some((c.name.clone(), t.label.clone())),
                    ..c.clone()
                });
            }
        }
        Ok(plan)
    }

    /// The `[teacher]` table, checked.
    fn checked_teacher(&self, file: &str) -> Result<Imperfection, SpecError> {
        self.teacher.check().map_err(|message| SpecError {
            file: file.into(),
            message: format!("[teacher] {message}"),
        })?;
        Ok(self.teacher)
    }

    /// The checked spec: hyperparameters loaded into one plan entry per condition (or set),
    /// outputs checked, the grid's runs listed.
    fn finish(
        &self,
        file: &str,
        root: &Path,
        scale: Scale,
        conditions: Vec<String>,
        grid: Grid,
        sets_kept: Option<usize>,
    ) -> Result<Spec, SpecError> {
        let conditions =
            self.plan_conditions(file, root, &conditions, &grid.thresholds, sets_kept)?;
        let conditions = self.with_teachers(file, conditions)?;
        let runs = conditions
            .len()
            .saturating_mul(grid.schedules.len())
            .saturating_mul(grid.seeds as usize);
        if runs > MAX_RUNS {
            return Err(SpecError {
                file: file.into(),
                message: format!(
                    "{} plan entries (conditions, sets, teachers) x {} schedules x {} seeds = \
                     {runs} runs: allowed are at most {MAX_RUNS}",
                    conditions.len(),
                    grid.schedules.len(),
                    grid.seeds
                ),
            });
        }
        let runs = crate::grid::expand(&conditions, &grid.schedules, grid.seeds);
        Ok(Spec {
            name: self.name.clone(),
            kind: self.kind,
            description: self.description.clone(),
            scale,
            conditions,
            schedules: grid.schedules,
            seeds: grid.seeds,
            epochs: grid.epochs,
            dataset_seed: self.dataset_seed,
            outputs: self.checked_outputs(file)?,
            step_axis: self.step_axis,
            steps_max_counts: self.steps_max_counts,
            teacher: self.checked_teacher(file)?,
            complexity_band: self.checked_band(file)?,
            marks: self.checked_marks(file)?,
            threshold_rule: self.threshold_rule,
            tasks: self.checked_tasks(file)?,
            capacity: self.capacity,
            learner: None,
            runs,
        })
    }

    /// `[tasks]`: required by the `tasks` kind and allowed only there; its lists not empty,
    /// its early thresholds percentages of its conditions.
    fn checked_tasks(&self, file: &str) -> Result<Option<TasksSection>, SpecError> {
        let err = |message: String| SpecError {
            file: file.to_owned(),
            message,
        };
        match (&self.tasks, self.kind) {
            (None, Kind::Tasks) => Err(err(
                "kind = \"tasks\" needs a [tasks] table: learning = [specs], complexity = [specs]"
                    .into(),
            )),
            (None, _) => Ok(None),
            (Some(_), kind) if kind != Kind::Tasks => Err(err(format!(
                "[tasks]: allowed only for kind = \"tasks\" (this spec's kind is {kind:?})"
            ))),
            (Some(t), _) => {
                for (key, list) in [("learning", &t.learning), ("complexity", &t.complexity)] {
                    if list.is_empty() {
                        return Err(err(format!(
                            "tasks.{key} is empty: allowed is a list of spec names or paths"
                        )));
                    }
                }
                for (c, &v) in &t.early_thresholds {
                    if !self.conditions.contains(c) {
                        return Err(err(format!(
                            "`{c}` in [tasks.early_thresholds] is not one of conditions = {:?}",
                            self.conditions
                        )));
                    }
                    if !(v > 0.0 && v <= 100.0) {
                        return Err(err(format!(
                            "tasks.early_thresholds.{c} = {v}: allowed is a percentage in (0, 100]"
                        )));
                    }
                }
                Ok(Some(t.clone()))
            }
        }
    }

    /// `complexity_band = [low, high]` with 0 < low < high <= 1, for the `schedules` and
    /// `complexity` kinds only.
    fn checked_band(&self, file: &str) -> Result<Option<[f64; 2]>, SpecError> {
        let Some([lo, hi]) = self.complexity_band else {
            return Ok(None);
        };
        let err = |message: String| SpecError {
            file: file.to_owned(),
            message,
        };
        if !matches!(self.kind, Kind::Schedules | Kind::Complexity) {
            return Err(err(format!(
                "complexity_band: allowed only for kind = \"schedules\" or \"complexity\" (this \
                 spec's kind is {:?})",
                self.kind
            )));
        }
        if !(lo > 0.0 && lo < hi && hi <= 1.0) {
            return Err(err(format!(
                "complexity_band = [{lo}, {hi}]: allowed are 0 < low < high <= 1 (relative task \
                 complexity; the paper's band is [0.78, 0.95])"
            )));
        }
        Ok(Some([lo, hi]))
    }

    /// `marks = ["<spec name>", ...]`, for the `complexity` kind only: names, not paths.
    fn checked_marks(&self, file: &str) -> Result<Vec<String>, SpecError> {
        let err = |message: String| SpecError {
            file: file.to_owned(),
            message,
        };
        if !self.marks.is_empty() && self.kind != Kind::Complexity {
            return Err(err(format!(
                "marks: allowed only for kind = \"complexity\" (this spec's kind is {:?})",
                self.kind
            )));
        }
        if let Some(bad) = self.marks.iter().find(|m| !is_plain_name(m)) {
            return Err(err(format!(
                "marks holds {bad:?}: allowed are spec names (letters, digits, `-`, `_`, `.`; the \
                 `name` of a learning spec whose results lie beside this one's), e.g. \"table3\""
            )));
        }
        Ok(self.marks.clone())
    }

    /// A kind that trains nothing: only conditions, hyperparameter files and outputs apply.
    fn resolve_table(
        &self,
        file: &str,
        scale: Scale,
        root: &Path,
        conditions: Vec<String>,
    ) -> Result<Spec, SpecError> {
        let unused = [
            ("ask_likelihoods", !self.ask_likelihoods.is_empty()),
            ("schedules", !self.schedules.is_empty()),
            ("seeds", self.seeds != 0),
            ("thresholds", !self.thresholds.is_empty()),
            ("step_axis", !self.step_axis.is_default()),
            ("steps_max_counts", !self.steps_max_counts.is_default()),
            ("teacher", !self.teacher.is_ideal()),
            ("teachers", !self.teachers.is_empty()),
            ("capacity", self.capacity),
            ("hyperparam_sets", !self.hyperparam_sets.is_empty()),
        ];
        if let Some((key, _)) = unused.iter().find(|(_, given)| *given) {
            return Err(SpecError {
                file: file.into(),
                message: format!(
                    "`{key}` is not used by kind {:?}, which trains nothing: allowed keys are name, \
                     kind, description, conditions, hyperparams, outputs",
                    self.kind
                ),
            });
        }
        self.finish(file, root, scale, conditions, Grid::default(), None)
    }

    /// One plan entry per condition in order, each with its hyperparameters (its file, or
    /// the default path) and its thresholds; a condition of `[[hyperparam_sets]]` is replaced
    /// by its set labels (in source order; `kept` is the `[quick]` table's `sets`).
    fn plan_conditions(
        &self,
        file: &str,
        root: &Path,
        conditions: &[String],
        thresholds: &BTreeMap<String, Vec<f64>>,
        kept: Option<usize>,
    ) -> Result<Vec<ConditionPlan>, SpecError> {
        let err = |message: String| SpecError {
            file: file.into(),
            message,
        };
        let tables = [
            ("hyperparams", self.hyperparams.keys().collect::<Vec<_>>()),
            ("hyperparam_sets", self.hyperparam_sets.keys().collect()),
        ];
        for (table, keys) in tables {
            if let Some(key) = keys.into_iter().find(|k| !self.conditions.contains(k)) {
                return Err(err(format!(
                    "`{key}` in [{table}] is not one of conditions = {:?}",
                    self.conditions
                )));
            }
        }
        if self.quick.as_ref().and_then(|q| q.sets) == Some(0) {
            return Err(err("[quick] sets = 0: allowed is 1 or more".into()));
        }
        let mut plan = Vec::new();
        for c in conditions {
            let thresholds = thresholds.get(c).cloned().unwrap_or_default();
            let Some(sources) = self.hyperparam_sets.get(c) else {
                let path = match self.hyperparams.get(c) {
                    Some(p) if p.is_absolute() => p.clone(),
                    Some(p) => root.join(p),
                    None => default_hyperparams_path(root, c),
                };
                let hyperparams = Hyperparams::load(&path)
                    .map_err(|e| err(format!("hyperparameters of {c}: {e}")))?;
                plan.push(ConditionPlan {
                    name: c.clone(),
                    hyperparams,
                    hyperparam_file: path,
                    thresholds,
                    set: None,
                    teacher: Imperfection::default(),
                    teacher_of: None,
                });
                continue;
            };
            if self.hyperparams.contains_key(c) {
                return Err(err(format!(
                    "{c} is in both [hyperparams] and [hyperparam_sets]: give one set file or \
                     sets from trial logs, not both"
                )));
            }
            let mut sets = crate::sets::expand(root, c, sources).map_err(err)?;
            if sets.is_empty() {
                return Err(err(format!(
                    "[hyperparam_sets] gives {c} no sets (empty list)"
                )));
            }
            sets.truncate(kept.unwrap_or(usize::MAX));
            for (label, info, hyperparams) in sets {
                plan.push(ConditionPlan {
                    name: label,
                    hyperparams,
                    hyperparam_file: root.join(&info.source),
                    thresholds: thresholds.clone(),
                    set: Some(info),
                    teacher: Imperfection::default(),
                    teacher_of: None,
                });
            }
        }
        Ok(plan)
    }

    fn checked_outputs(&self, file: &str) -> Result<Vec<Format>, SpecError> {
        if self.outputs.is_empty() {
            return Err(SpecError {
                file: file.into(),
                message:
                    "outputs = []: name at least one of \"markdown\", \"csv\", \"latex\", \"svg\" \
                          (or leave the key out for all)"
                        .into(),
            });
        }
        let mut outputs = self.outputs.clone();
        outputs.sort_unstable();
        outputs.dedup();
        Ok(outputs)
    }
}

/// `experiments/hyperparams/<base>.toml` under `root`, where `<base>` is the paper condition the
/// name starts with (`nao4-alt` and `nao4-right` use `nao4`).
pub fn default_hyperparams_path(root: &Path, condition: &str) -> PathBuf {
    let base = feedfreq_kinematics::paper_condition(condition).unwrap_or(condition);
    root.join("experiments/hyperparams")
        .join(format!("{base}.toml"))
}

impl Spec {
    /// Whether the spec's `outputs` ask for files of `path`'s format.
    pub fn wants(&self, path: &Path) -> bool {
        Format::selects(&self.outputs, path)
    }

    /// FNV-1a 64 of the resolved spec's canonical JSON ([`SpecIdentity`]; hyperparameter
    /// values included) and the numerics version: results carry it so a changed spec is never
    /// mixed with old results.
    pub fn hash(&self) -> String {
        fingerprint(&serde_json::to_string(&self.identity()).expect("spec serialises"))
    }

    /// What the spec hash covers, to serialise ([`SpecIdentity`]).
    pub fn identity(&self) -> SpecIdentity<'_> {
        SpecIdentity::of(self)
    }

    /// Every run of the grid: conditions in spec order, then schedules, then seeds
    /// 1..=seeds (the one listing; empty for kinds that train nothing).
    pub fn runs(&self) -> &[RunKey] {
        &self.runs
    }

    /// The plan entry of condition (or set label) `name`.
    pub fn condition(&self, name: &str) -> Option<&ConditionPlan> {
        self.conditions.iter().find(|c| c.name == name)
    }

    /// The conditions' (and set labels') names, in order.
    pub fn condition_names(&self) -> impl Iterator<Item = &str> {
        self.conditions.iter().map(|c| c.name.as_str())
    }

    /// The schedule a run key names.
    pub fn schedule(&self, key: &ScheduleKey) -> Option<&ScheduleEntry> {
        self.schedules.iter().find(|s| s.key == *key)
    }
}

/// FNV-1a 64 of `text` followed by the numerics version ([`crate::NUMERICS_VERSION`]), as 16
/// hex digits: a run or spec hash names the numbers of one numerics version only.
pub fn fingerprint(text: &str) -> String {
    let numerics = format!("numerics {}", crate::NUMERICS_VERSION);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes().chain(numerics.bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    const GOOD: &str = r#"
        name = "t"
        kind = "effect-table"
        conditions = ["nao2"]
        ask_likelihoods = [0.0, 0.5]
        seeds = 2
        epochs = 3
        [thresholds]
        nao2 = [10, 5]
        [quick]
        seeds = 1
        epochs = 1
    "#;

    fn load(text: &str, scale: Scale) -> Result<Spec, SpecError> {
        Spec::from_toml(text, "t.toml", scale, &root())
    }

    #[test]
    fn a_threshold_rule_stands_in_for_missing_thresholds_and_enters_the_hash() {
        let without = GOOD.replace("[thresholds]\n        nao2 = [10, 5]\n", "");
        let e = load(&without, Scale::Paper).unwrap_err().to_string();
        assert!(e.contains("threshold_rule = \"halfway\""), "{e}");
        let ruled = without.replace("epochs = 3\n", "epochs = 3\nthreshold_rule = \"halfway\"\n");
        let spec = load(&ruled, Scale::Paper).unwrap();
        assert_eq!(spec.threshold_rule, Some(ThresholdRule::Halfway));
        assert!(spec.condition("nao2").unwrap().thresholds.is_empty());
        // Listed thresholds still win for their condition, and the rule changes the hash.
        let both = GOOD.replace("epochs = 3\n", "epochs = 3\nthreshold_rule = \"halfway\"\n");
        let both = load(&both, Scale::Paper).unwrap();
        assert_eq!(both.condition("nao2").unwrap().thresholds, [0.1, 0.05]);
        assert_ne!(both.hash(), load(GOOD, Scale::Paper).unwrap().hash());
        let e = load(
            &without.replace("epochs = 3\n", "epochs = 3\nthreshold_rule = \"third\"\n"),
            Scale::Paper,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("t.toml") && e.contains("halfway"), "{e}");
        let schedules = ruled.replace("effect-table", "complexity");
        let e = load(&schedules, Scale::Paper).unwrap_err().to_string();
        assert!(e.contains("threshold_rule: allowed only for kind"), "{e}");
    }

    #[test]
    fn scales_parse_by_name_and_display_their_name() {
        for scale in [Scale::Paper, Scale::Quick] {
            assert_eq!(scale.to_string().parse::<Scale>(), Ok(scale));
            assert_eq!(Scale::of_name(scale.name()), Ok(scale));
        }
        let err = "full".parse::<Scale>().unwrap_err();
        assert_eq!(err, Scale::of_name("full").unwrap_err());
        assert_eq!(err, "unknown scale `full`: allowed are paper, quick");
    }

    #[test]
    fn scales_apply_the_reduction() {
        let paper = load(GOOD, Scale::Paper).unwrap();
        assert_eq!((paper.seeds, paper.epochs), (2, 3));
        assert_eq!(paper.condition("nao2").unwrap().thresholds, [0.1, 0.05]);
        // The grid, listed once: conditions, then schedules, then seeds.
        let keys: Vec<String> = paper.runs().iter().map(|k| k.to_string()).collect();
        assert_eq!(
            keys,
            [
                "nao2 L=0 seed 1",
                "nao2 L=0 seed 2",
                "nao2 L=0.5 seed 1",
                "nao2 L=0.5 seed 2"
            ]
        );
        let quick = load(GOOD, Scale::Quick).unwrap();
        assert_eq!((quick.seeds, quick.epochs), (1, 1));
        assert_ne!(paper.hash(), quick.hash());
        assert_eq!(paper.hash(), load(GOOD, Scale::Paper).unwrap().hash());
    }

    #[test]
    fn errors_name_file_key_value_and_what_is_allowed() {
        let cases = [
            (
                GOOD.replace("seeds = 2", "seeds = 0"),
                "seeds = 0 (or missing): allowed",
            ),
            (
                GOOD.replace("[0.0, 0.5]", "[0.0, 1.0]"),
                "ask_likelihoods[1] = 1: ask likelihood 1 is outside [0, 1)",
            ),
            (
                GOOD.replace("[\"nao2\"]", "[\"nao9\"]"),
                "conditions[0]: unknown condition `nao9`: allowed are nao2",
            ),
            (
                GOOD.replace("epochs = 3", "epochs = 3\nepoch = 4"),
                "unknown field `epoch`",
            ),
            (
                GOOD.replace("nao2 = [10, 5]", "nao2 = [10, 500]"),
                "thresholds.nao2 holds 500",
            ),
            (GOOD.replace("[0.0, 0.5]", "[0.5, 0.0]"), "must come first"),
            (GOOD.replace("seeds = 2", "seeds = \"many\""), "seeds"),
        ];
        for (text, want) in cases {
            let e = load(&text, Scale::Paper).unwrap_err().to_string();
            assert!(
                e.starts_with("t.toml: ") && e.contains(want),
                "want `{want}` in: {e}"
            );
        }
        let bad_schedule = GOOD.replace(
            "[quick]",
            "[[schedules]]\nlabel = \"a\"\npieces = [[1, 0.0], [1, 0.5]]\n[quick]",
        );
        let e = load(&bad_schedule, Scale::Paper).unwrap_err().to_string();
        assert!(
            e.contains("schedules[0] (`a`).pieces") && e.contains("strictly increase"),
            "{e}"
        );
        let schedule = |body: &str| {
            GOOD.replace(
                "[quick]",
                &format!("[[schedules]]\nlabel = \"a\"\n{body}\n[quick]"),
            )
        };
        for (body, want) in [
            (
                "proficiency = { low = 0.0, high = 1.0 }",
                "schedules[0] (`a`).proficiency = { low = 0, high = 1 }: ask likelihood 1 is outside [0, 1)",
            ),
            (
                "pieces = [[1, 0.0]]\nproficiency = { low = 0.0, high = 0.5 }",
                "give exactly one of `pieces",
            ),
            ("", "give exactly one of `pieces"),
            // `label = "a"` replaced below: a number would read as a fixed L.
            (
                "pieces = [[1, 0.5]]",
                "schedules[0].label = \"0.5\": a named schedule's label must not be a number",
            ),
            ("proficiency = { low = 0.0 }", "missing field `high`"),
            (
                "proficiency = { low = 0.0, high = 0.5, rate = 2 }",
                "unknown field `rate`",
            ),
        ] {
            let text = if body == "pieces = [[1, 0.5]]" {
                schedule(body).replace("label = \"a\"", "label = \"0.5\"")
            } else {
                schedule(body)
            };
            let e = load(&text, Scale::Paper).unwrap_err().to_string();
            assert!(
                e.starts_with("t.toml") && e.contains(want),
                "want `{want}` in: {e}"
            );
        }
        let band =
            |b: &str| GOOD.replace("epochs = 3", &format!("epochs = 3\ncomplexity_band = {b}"));
        let schedules_kind = |b: &str| band(b).replace("effect-table", "schedules");
        let e = load(&schedules_kind("[0.95, 0.78]"), Scale::Paper)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("complexity_band = [0.95, 0.78]: allowed are 0 < low < high <= 1"),
            "{e}"
        );
        let e = load(&band("[0.78, 0.95]"), Scale::Paper)
            .unwrap_err()
            .to_string();
        assert!(e.contains("allowed only for kind = \"schedules\""), "{e}");
        let ok = load(&schedules_kind("[0.78, 0.95]"), Scale::Paper).unwrap();
        assert_eq!(ok.complexity_band, Some([0.78, 0.95]));
        // The complexity kind checks its marks against a band too, and names their sources.
        let complexity_kind = |extra: &str| {
            GOOD.replace("epochs = 3", &format!("epochs = 3\n{extra}"))
                .replace("kind = \"effect-table\"", "kind = \"complexity\"")
        };
        let ok = load(
            &complexity_kind("complexity_band = [0.7, 0.9]\nmarks = [\"sets-sweep-nao2\"]"),
            Scale::Paper,
        )
        .unwrap();
        assert_eq!(ok.complexity_band, Some([0.7, 0.9]));
        assert_eq!(ok.marks, ["sets-sweep-nao2"]);
        // Analysis only: neither moves the spec hash.
        let plain = load(&complexity_kind(""), Scale::Paper).unwrap();
        assert_eq!(plain.marks, Vec::<String>::new());
        assert_eq!(plain.hash(), ok.hash());
        for (extra, want) in [
            (
                "marks = [\"../table3\"]",
                "marks holds \"../table3\": allowed are spec names",
            ),
            ("marks = [\"\"]", "marks holds \"\": allowed are spec names"),
        ] {
            let e = load(&complexity_kind(extra), Scale::Paper)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("t.toml") && e.contains(want), "{e}");
        }
        let e = load(
            &GOOD.replace("epochs = 3", "epochs = 3\nmarks = [\"table3\"]"),
            Scale::Paper,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("marks: allowed only for kind = \"complexity\""),
            "{e}"
        );
        let good = load(
            &schedule("proficiency = { low = 0.1, high = 0.9 }"),
            Scale::Paper,
        )
        .unwrap();
        let last = good.schedules.last().unwrap();
        assert_eq!(last.key, ScheduleKey::Named("a".into()));
        assert_eq!(last.schedule, Schedule::proficiency(0.1, 0.9).unwrap());
        let no_quick = GOOD.split("[quick]").next().unwrap().to_owned();
        assert!(
            load(&no_quick, Scale::Quick)
                .unwrap_err()
                .to_string()
                .contains("no [quick] table")
        );
    }

    /// The spec hash is the canonical JSON of the resolved spec; every results folder and
    /// archived record names it, so a change of how `Spec` is laid out in memory must not move
    /// it. Pinned: the two archived specs' hashes as their records carry them
    /// (`archive/<spec>/paper-1.columns.gz`), a sets spec and a spec with every training key.
    #[test]
    fn spec_hashes_stay_put() {
        let shipped = |path: &str, scale| {
            Spec::load(&root().join(path), scale, &root())
                .unwrap()
                .hash()
        };
        assert_eq!(
            shipped(
                "experiments/fidelity/fig-kuka7-descendant.toml",
                Scale::Paper
            ),
            "492ec4bd48e2cfd0"
        );
        assert_eq!(
            shipped("experiments/fig-nao2.toml", Scale::Paper),
            "95e98c4204ec325b"
        );
        let sets = Spec::from_toml(
            crate::sets::tests::SPEC,
            "sets-test.toml",
            Scale::Paper,
            &root(),
        )
        .unwrap();
        assert_eq!(sets.hash(), "2b9185a05c7a3c65");
        let every_key = GOOD
            .replace(
                "epochs = 3",
                "epochs = 3\ndataset_seed = 7\nsteps_max_counts = \"kept\"\n\
                 [teacher]\nerror_rate = 0.1",
            )
            .replace(
                "[quick]",
                "[[schedules]]\nlabel = \"p\"\nproficiency = { low = 0.1, high = 0.9 }\n\
                 [[schedules]]\nlabel = \"w\"\npieces = [[1, 0.0], [3, 0.5]]\n[quick]",
            );
        assert_eq!(
            load(&every_key, Scale::Paper).unwrap().hash(),
            "d8ddeceb7933ce42"
        );
        assert_eq!(
            load(&every_key, Scale::Quick).unwrap().hash(),
            "2a5ef9750a9513c4"
        );
    }

    #[test]
    fn teachers_sweep_each_condition_and_are_checked() {
        let sweep = GOOD.replace(
            "[quick]",
            "[[teachers]]\nlabel = \"ideal\"\n[[teachers]]\nlabel = \"wrong-0.1\"\nerror_rate = 0.1\n\
             [[teachers]]\nlabel = \"b100\"\ncorrection_budget = 100\n[quick]",
        );
        let spec = load(&sweep, Scale::Paper).unwrap();
        let names: Vec<&str> = spec.condition_names().collect();
        assert_eq!(names, ["nao2~ideal", "nao2~wrong-0.1", "nao2~b100"]);
        let wrong = spec.condition("nao2~wrong-0.1").unwrap();
        assert_eq!(wrong.teacher.error_rate, 0.1);
        assert_eq!(wrong.task(), "nao2");
        assert_eq!(
            wrong.teacher_of,
            Some(("nao2".to_owned(), "wrong-0.1".to_owned()))
        );
        assert_eq!(wrong.thresholds, [0.1, 0.05]);
        assert!(spec.condition("nao2~ideal").unwrap().teacher.is_ideal());
        assert_eq!(
            spec.condition("nao2~b100")
                .unwrap()
                .teacher
                .correction_budget,
            Some(100)
        );
        assert_eq!(spec.runs().len(), 3 * 2 * 2);
        // A teacher's settings are part of the spec.
        let other = load(
            &sweep.replace("error_rate = 0.1", "error_rate = 0.2"),
            Scale::Paper,
        );
        assert_ne!(other.unwrap().hash(), spec.hash());
        for (bad, want) in [
            (
                sweep.replace("label = \"b100\"", "label = \"ideal\""),
                "teachers[2]: label `ideal` appears twice",
            ),
            (
                sweep.replace("label = \"b100\"", "label = \"a b\""),
                "teachers[2].label = \"a b\": allowed are letters",
            ),
            (
                sweep.replace("error_rate = 0.1", "error_rate = 1.0"),
                "teachers[1] (`wrong-0.1`): `error_rate` = 1: allowed is a probability in [0, 1)",
            ),
            (
                sweep.replace("error_rate = 0.1", "error = 0.1"),
                "unknown field `error`",
            ),
            (
                sweep.replace("[thresholds]", "[teacher]\nerror_rate = 0.1\n[thresholds]"),
                "[teacher] and [[teachers]] both given",
            ),
        ] {
            let e = load(&bad, Scale::Paper).unwrap_err().to_string();
            assert!(
                e.starts_with("t.toml: ") && e.contains(want),
                "want `{want}` in: {e}"
            );
        }
    }

    #[test]
    fn outputs_default_to_all_and_are_checked() {
        let all = load(GOOD, Scale::Paper).unwrap();
        assert_eq!(all.outputs, Format::ALL);
        let some = load(
            &GOOD.replace(
                "epochs = 3",
                "epochs = 3\noutputs = [\"svg\", \"csv\", \"svg\"]",
            ),
            Scale::Paper,
        )
        .unwrap();
        assert_eq!(some.outputs, [Format::Csv, Format::Svg]);
        assert!(some.wants(Path::new("a/b.svg")) && !some.wants(Path::new("b.tex")));
        assert!(some.wants(Path::new("manifest.json")));
        // Outputs do not change which results a spec stands for.
        assert_eq!(some.hash(), all.hash());
        for (bad, want) in [
            ("outputs = []", "outputs = []: name at least one of"),
            (
                "outputs = [\"pdf\"]",
                "unknown variant `pdf`, expected one of",
            ),
        ] {
            let e = load(
                &GOOD.replace("epochs = 3", &format!("epochs = 3\n{bad}")),
                Scale::Paper,
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains(want), "want `{want}` in: {e}");
        }
    }

    #[test]
    fn the_step_axis_is_analysis_only_and_checked() {
        let executed = load(GOOD, Scale::Paper).unwrap();
        assert_eq!(executed.step_axis, StepCount::Executed);
        let kept = load(
            &GOOD.replace("epochs = 3", "epochs = 3\nstep_axis = \"kept\""),
            Scale::Paper,
        )
        .unwrap();
        assert_eq!(kept.step_axis, StepCount::Kept);
        // The same runs: the hash (and so every run hash) is unchanged.
        assert_eq!(kept.hash(), executed.hash());
        let e = load(
            &GOOD.replace("epochs = 3", "epochs = 3\nstep_axis = \"all\""),
            Scale::Paper,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("unknown variant `all`, expected one of `executed`, `kept`, `undo-as-step`"),
            "{e}"
        );
        let e = load(
            &GOOD
                .replace("kind = \"effect-table\"", "kind = \"complexity\"")
                .replace("epochs = 3", "epochs = 3\nstep_axis = \"undo-as-step\""),
            Scale::Paper,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("step_axis = \"undo-as-step\": kind complexity has no learning curves"),
            "{e}"
        );
    }

    #[test]
    fn steps_max_counts_is_part_of_the_hash_unless_default() {
        let plain = load(GOOD, Scale::Paper).unwrap();
        let with = |v: &str| {
            load(
                &GOOD.replace(
                    "epochs = 3",
                    &format!("epochs = 3\nsteps_max_counts = \"{v}\""),
                ),
                Scale::Paper,
            )
        };
        let explicit = with("executed").unwrap();
        assert_eq!(explicit.hash(), plain.hash());
        let kept = with("kept").unwrap();
        assert_eq!(kept.steps_max_counts, StepCount::Kept);
        assert_ne!(kept.hash(), plain.hash());
        assert_ne!(with("undo-as-step").unwrap().hash(), kept.hash());
        let e = with("twice").unwrap_err().to_string();
        assert!(
            e.contains("steps_max_counts") && e.contains("`undo-as-step`"),
            "{e}"
        );
    }

    #[test]
    fn table_kinds_take_conditions_and_refuse_grid_keys() {
        let table = r#"
            name = "t2"
            kind = "search-space"
            conditions = ["nao2", "kuka7"]
            [hyperparams]
            kuka7 = "experiments/hyperparams/variants/kuka7-critic-two-layers.toml"
        "#;
        for scale in [Scale::Paper, Scale::Quick] {
            let spec = load(table, scale).unwrap();
            assert!(!spec.kind.trains());
            assert!(spec.schedules.is_empty());
            assert!(spec.runs().is_empty());
            let kuka7 = spec.condition("kuka7").unwrap();
            assert_eq!(kuka7.hyperparams.critic.hidden.len(), 2);
            assert!(
                spec.condition("nao2")
                    .unwrap()
                    .hyperparam_file
                    .ends_with("experiments/hyperparams/nao2.toml")
            );
        }
        for key in ["seeds = 3", "steps_max_counts = \"kept\""] {
            let e = load(
                &table.replace("[hyperparams]", &format!("{key}\n[hyperparams]")),
                Scale::Paper,
            )
            .unwrap_err()
            .to_string();
            let name = key.split(' ').next().unwrap();
            assert!(
                e.contains(&format!("`{name}` is not used by kind SearchSpace"))
                    && e.contains("allowed keys are"),
                "{e}"
            );
        }
        let e = load(&table.replace("kuka7 =", "kuka4 ="), Scale::Paper)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`kuka4` in [hyperparams] is not one of conditions"),
            "{e}"
        );
    }

    #[test]
    fn the_shipped_specs_load_at_both_scales() {
        // experiments/ and its spec folders (not the hyperparameter files); fig-tasks names
        // the robot files' tasks.
        feedfreq_kinematics::robot::register_dir(&root().join("experiments/robots")).unwrap();
        let mut paths = Vec::new();
        for dir in [
            "",
            "bench",
            "step-axis",
            "steps-max",
            "other-sets",
            "fidelity",
            "sets",
        ] {
            for entry in std::fs::read_dir(root().join("experiments").join(dir)).unwrap() {
                paths.push(entry.unwrap().path());
            }
        }
        assert!(paths.len() > 15, "{paths:?}");
        for path in paths {
            if path.extension().is_some_and(|e| e == "toml") {
                for scale in [Scale::Paper, Scale::Quick] {
                    Spec::load(&path, scale, &root())
                        .unwrap_or_else(|e| panic!("{} at {scale:?}: {e}", path.display()));
                }
            }
        }
    }

    #[test]
    fn a_teacher_table_is_checked_and_hashed_only_when_imperfect() {
        let dir = std::env::temp_dir().join(format!("feedfreq-teacher-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let base = std::fs::read_to_string(root().join("experiments/fig-nao2.toml")).unwrap();
        let write = |name: &str, table: &str| {
            let p = dir.join(name);
            std::fs::write(
                &p,
                base.replace("[thresholds]", &format!("{table}\n[thresholds]")),
            )
            .unwrap();
            p
        };
        let load = |p: &Path| Spec::load(p, Scale::Paper, &root());
        let plain = load(&root().join("experiments/fig-nao2.toml")).unwrap();
        let ideal = load(&write("ideal.toml", "[teacher]\nerror_rate = 0.0")).unwrap();
        assert_eq!(
            ideal.hash(),
            plain.hash(),
            "the paper's teacher spelled out is the same spec"
        );
        let noisy = load(&write("noisy.toml", "[teacher]\nerror_rate = 0.1")).unwrap();
        assert_ne!(noisy.hash(), plain.hash());
        let e = load(&write("bad.toml", "[teacher]\nerror_rate = 1.5"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.toml") && e.contains("error_rate") && e.contains("[0, 1)"),
            "{e}"
        );
        let e = load(&write("typo.toml", "[teacher]\nerror = 0.1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("typo.toml") && e.contains("error"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
