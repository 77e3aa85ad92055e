//! From stored runs to the paper's artefacts: learning curves per L, the Table 3 effect sizes,
//! figures, schedule areas and relative task complexity; beside each effect table the late
//! divergence per L (`<spec>-divergence.md`).
//!
//! Curves are the per-epoch test evaluations (the untrained evaluation is kept in each run file
//! but, as in the paper, not part of the curves: `feedfreq_stats::learning_curve` says why).
//!
//! A run whose learner failed in some epoch (`feedfreq_bench_harness::store::Stopped`: its
//! weights turned non-finite, or one update asked for more actor steps than the run's budget
//! left) has no evaluations from that epoch on. Its curve goes on as an agent that misses every
//! goal and takes no more steps: failure rate 1 from the epoch it stopped in, at the step
//! count it had reached. So it keeps the best it reached before (the thresholded rows take
//! each agent's best), counts as diverged once it had learned anything, and ranks last in
//! every later epoch — rather than vanishing from its cell, which would flatter its L. Every
//! such run is named in `<spec>-stopped.csv` and on the terminal.
//!
//! One module per kind of spec, each computing a typed result ([`EffectAnalysis`],
//! [`ScheduleComparison`], [`ComplexityTable`]) from the loaded runs and then writing it:
//! computing never formats, and the printers (`to_markdown`, `to_csv`, the figures) read only
//! the result.

mod complexity;
mod effects;
mod schedules;

pub use complexity::{ComplexityRow, ComplexityTable};
pub use effects::{ConditionFigures, EffectAnalysis, SetsAnalysis};
pub use schedules::{AgainstBest, AreaRow, BandRow, ScheduleComparison};

use crate::output::Writer;
use crate::plot::CurveSeries;
use feedfreq_bench_harness::export;
use feedfreq_bench_harness::grid::{RunKey, ScheduleKey};
use feedfreq_bench_harness::runner::run_hash;
use feedfreq_bench_harness::spec::{ConditionPlan, Kind, Spec};
use feedfreq_bench_harness::store::{RunRecord, Stopped, Store, StoreError};
use feedfreq_stats::{Curve, EffectTable, Group, MeanCurve, StatsError};
use feedfreq_teacher::StepCount;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why an analysis could not be made.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The result store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(
        "{missing} of {total} runs are not in {dir} yet (first: {first}); run the grid (every \
         shard) before the analysis"
    )]
    /// Some runs of the grid are not in the folder yet.
    Missing {
        /// Runs not there.
        missing: usize,
        /// Runs of the grid.
        total: usize,
        /// The results folder.
        dir: String,
        /// The first missing run.
        first: String,
    },
    /// A statistic could not be computed.
    #[error("statistics: {0}")]
    Stats(#[from] StatsError),
    /// A figure could not be drawn (the file and why).
    #[error("plot {0}")]
    Plot(String),
    /// The spec's kind trains nothing, so it has no runs to analyse.
    #[error("kind {0} trains nothing, so there are no runs to analyse")]
    NoRuns(String),
    /// A run the analysis needs stopped before its first epoch.
    #[error("{0}")]
    Stopped(String),
    /// The spec's threshold rule could not set a condition's thresholds.
    #[error("threshold_rule for {condition}: {message}")]
    Thresholds {
        /// The plan entry.
        condition: String,
        /// Why.
        message: String,
    },
    /// A partial analysis is not possible for this spec or these runs (the message says why).
    #[error("a partial analysis {0}")]
    PartialRefused(String),
}

/// One condition's runs, grouped by schedule in spec order.
#[derive(Debug)]
pub struct ConditionRuns {
    /// The plan entry.
    pub condition: String,
    /// The spec's epochs: every curve's length (see the module docs for stopped runs).
    pub epochs: u32,
    /// `(schedule, records of its seeds)`.
    pub groups: Vec<(ScheduleKey, Vec<RunRecord>)>,
}

impl ConditionRuns {
    /// Every run of the condition, group after group.
    pub fn records(&self) -> impl Iterator<Item = &RunRecord> {
        self.groups.iter().flat_map(|(_, records)| records)
    }

    /// Learning curves as statistics groups, over the step axis `axis`.
    pub fn curve_groups(&self, axis: StepCount) -> Result<Vec<Group>, StatsError> {
        self.groups
            .iter()
            .map(|(key, records)| {
                let curves = records
                    .iter()
                    .map(|r| {
                        let mut corrected = 0;
                        let mut steps: Vec<f64> = r
                            .epochs
                            .iter()
                            .map(|e| {
                                corrected += e.mistakes;
                                axis.steps(e.cumulative_steps, corrected) as f64
                            })
                            .collect();
                        let mut rates: Vec<f64> = r.epochs.iter().map(|e| e.failure_rate).collect();
                        if r.stopped.is_some() {
                            // Misses every goal from the epoch it stopped in, without a step.
                            let reached = steps.last().copied().unwrap_or(0.0);
                            steps.resize(self.epochs as usize, reached);
                            rates.resize(self.epochs as usize, 1.0);
                        }
                        Curve::new(steps, rates)
                    })
                    .collect::<Result<_, _>>()?;
                Ok(Group {
                    label: key.label(),
                    curves,
                })
            })
            .collect()
    }
}

/// The thresholds (fractions) `cr` is analysed at: its plan's, or, where the plan lists none
/// and the spec has a `threshold_rule`, the rule's levels from its L = 0 runs (the first
/// group): their mean test failure rate untrained and at the last epoch, a stopped run
/// counting as missing every goal there ([`crate::heuristic::thresholds`]).
pub fn thresholds_of(spec: &Spec, cr: &ConditionRuns) -> Result<Vec<f64>, AnalysisError> {
    let listed = &plan(spec, &cr.condition).thresholds;
    if !listed.is_empty() || spec.threshold_rule.is_none() {
        return Ok(listed.clone());
    }
    let Some((_, base)) = cr.groups.first().filter(|(_, b)| !b.is_empty()) else {
        return Err(AnalysisError::Thresholds {
            condition: cr.condition.clone(),
            message: "it has no L = 0 runs".into(),
        });
    };
    let mean = |f: &dyn Fn(&RunRecord) -> f64| base.iter().map(f).sum::<f64>() / base.len() as f64;
    let untrained = mean(&|r| r.initial.failure_rate);
    let last = mean(&|r| match (&r.stopped, r.epochs.last()) {
        (None, Some(e)) => e.failure_rate,
        _ => 1.0,
    });
    crate::heuristic::thresholds(untrained, last).map_err(|e| AnalysisError::Thresholds {
        condition: cr.condition.clone(),
        message: e.to_string(),
    })
}

/// The plan entry of a condition whose runs are analysed.
fn plan<'a>(spec: &'a Spec, condition: &str) -> &'a ConditionPlan {
    spec.condition(condition)
        .expect("analysed runs come from the spec's plan")
}

/// Loads every run of the spec; all must be present.
pub fn load(spec: &Spec, store: &Store) -> Result<Vec<ConditionRuns>, AnalysisError> {
    let keys = spec.runs();
    let missing: Vec<_> = keys.iter().filter(|k| !store.is_finished(k)).collect();
    if let Some(first) = missing.first() {
        return Err(AnalysisError::Missing {
            missing: missing.len(),
            total: keys.len(),
            dir: store.dir().display().to_string(),
            first: first.to_string(),
        });
    }
    let mut out = Vec::new();
    for c in &spec.conditions {
        let mut groups = Vec::new();
        for s in &spec.schedules {
            let mut records = Vec::new();
            for k in keys
                .iter()
                .filter(|k| k.condition == c.name && k.schedule == s.key)
            {
                records.push(store.load(k)?.expect("checked present"));
            }
            groups.push((s.key.clone(), records));
        }
        out.push(ConditionRuns {
            condition: c.name.clone(),
            epochs: spec.epochs,
            groups,
        });
    }
    Ok(out)
}

/// What an analysis wrote and computed.
#[derive(Debug, Default)]
pub struct Outputs {
    /// The files, through the one writer of the spec's formats.
    pub written: Writer,
    /// The effect table, for kinds that have one.
    pub table: Option<EffectTable>,
    /// The effect table as `<spec>.md` holds it (with the step axis' note), for printing.
    pub table_markdown: Option<String>,
    /// The effect table against the paper's Table 3, when they share rows.
    pub comparison: Option<crate::paper::PaperComparison>,
    /// Every analysed run whose learner failed before its last epoch, in run order.
    pub stopped: Vec<(RunKey, Stopped)>,
    /// The typed result of an effect-table or curves spec.
    pub effects: Option<EffectAnalysis>,
    /// The typed result of a schedules spec.
    pub schedules: Option<ScheduleComparison>,
    /// The typed result of a complexity spec.
    pub complexity: Option<ComplexityTable>,
}

impl Outputs {
    fn write(&mut self, path: PathBuf, text: &str) -> Result<(), AnalysisError> {
        Ok(self.written.write(&path, text)?)
    }

    fn plot(
        &mut self,
        path: PathBuf,
        draw: impl FnOnce(&Path) -> Result<(), String>,
    ) -> Result<(), AnalysisError> {
        self.written
            .draw(&path, |p| draw(p).map_err(AnalysisError::Plot))
    }
}

/// Runs the analysis of `spec`'s kind and writes its tables and figures into the store's folder.
pub fn analyse(spec: &Spec, store: &Store) -> Result<Outputs, AnalysisError> {
    if !spec.kind.trains() {
        return Err(AnalysisError::NoRuns(format!("{:?}", spec.kind)));
    }
    analyse_runs(spec, load(spec, store)?, store.dir().to_path_buf())
}

/// What a partial analysis left out.
#[derive(Debug, Default)]
pub struct Partial {
    /// Finished runs analysed, of the grid's total.
    pub analysed: usize,
    /// Runs of the grid.
    pub total: usize,
    /// Schedules left out because some condition has fewer than [`PARTIAL_MIN_SEEDS`] of them.
    pub dropped: Vec<String>,
}

/// Finished seeds a schedule needs, in every condition, to be part of a partial analysis.
pub const PARTIAL_MIN_SEEDS: usize = 2;

/// The analysis of the runs finished so far (in the spec's folder or, not yet adopted, in
/// `shared-runs/`), for a look at a grid that is still running: the same tables and figures, written to `<store>/partial/` (never where the full analysis goes,
/// and never read by `fig-complexity`), over the finished seeds of every schedule that has at
/// least [`PARTIAL_MIN_SEEDS`] of them in every condition. The baseline (the first schedule)
/// must be among them. Effect-table and curves specs only.
pub fn analyse_partial(spec: &Spec, store: &Store) -> Result<(Outputs, Partial), AnalysisError> {
    if !matches!(spec.kind, Kind::EffectTable | Kind::Curves) {
        return Err(AnalysisError::PartialRefused(format!(
            "is for effect-table and curves specs; {} is {:?}",
            spec.name, spec.kind
        )));
    }
    let keys = spec.runs();
    let mut info = Partial {
        total: keys.len(),
        ..Partial::default()
    };
    // Finished here, or saved by another spec under the same run hash (table3 finds its runs
    // in the fig-<condition> specs' before it has adopted them).
    let done: Vec<&RunKey> = keys
        .iter()
        .filter(|k| store.is_finished(k) || store.is_shared(&run_hash(spec, k)))
        .collect();
    let finished = |c: &str, schedule: &ScheduleKey| -> Vec<&RunKey> {
        done.iter()
            .copied()
            .filter(|k| k.condition == c && k.schedule == *schedule)
            .collect()
    };
    let kept: Vec<&ScheduleKey> = spec
        .schedules
        .iter()
        .map(|s| &s.key)
        .filter(|key| {
            spec.conditions
                .iter()
                .all(|c| finished(&c.name, key).len() >= PARTIAL_MIN_SEEDS)
        })
        .collect();
    info.dropped = spec
        .schedules
        .iter()
        .filter(|s| !kept.contains(&&s.key))
        .map(|s| s.key.label())
        .collect();
    if kept.first().copied() != spec.schedules.first().map(|s| &s.key) {
        return Err(AnalysisError::PartialRefused(format!(
            "needs at least {PARTIAL_MIN_SEEDS} finished runs of the baseline L = {} in every \
             condition of {}",
            spec.schedules[0].key,
            store.dir().display()
        )));
    }
    let mut runs = Vec::new();
    for c in &spec.conditions {
        let mut groups = Vec::new();
        for key in &kept {
            let mut records = Vec::new();
            for k in finished(&c.name, key) {
                let record = match store.load(k)? {
                    Some(r) => Some(r),
                    None => store.shared(&run_hash(spec, k))?,
                };
                records.extend(record);
            }
            info.analysed += records.len();
            groups.push(((*key).clone(), records));
        }
        runs.push(ConditionRuns {
            condition: c.name.clone(),
            epochs: spec.epochs,
            groups,
        });
    }
    let dir = store.dir().join("partial");
    // The SVG backend does not create folders; the text outputs would.
    std::fs::create_dir_all(&dir).map_err(|e| feedfreq_bench_harness::store::io(&dir, e))?;
    Ok((analyse_runs(spec, runs, dir)?, info))
}

fn analyse_runs(
    spec: &Spec,
    runs: Vec<ConditionRuns>,
    dir: PathBuf,
) -> Result<Outputs, AnalysisError> {
    let mut out = Outputs {
        written: Writer::for_spec(spec),
        ..Outputs::default()
    };
    let mut curves_csv =
        String::from("condition,schedule,epoch,mean_steps,mean_failure_rate,sem\n");
    for cr in &runs {
        for (g, (label, _)) in cr.curve_groups(spec.step_axis)?.iter().zip(&cr.groups) {
            let m = MeanCurve::of(&g.curves)?;
            for i in 0..m.steps.len() {
                let _ = writeln!(
                    curves_csv,
                    "{},{label},{},{},{},{}",
                    cr.condition,
                    i + 1,
                    m.steps[i],
                    m.mean[i],
                    m.sem[i]
                );
            }
        }
    }
    out.write(dir.join("mean_curves.csv"), &curves_csv)?;
    let records = runs
        .iter()
        .flat_map(ConditionRuns::records)
        .map(|r| (r, run_hash(spec, &r.key)));
    out.write(dir.join("runs.csv"), &export::runs_csv(&spec.name, records))?;
    out.stopped = runs
        .iter()
        .flat_map(ConditionRuns::records)
        .filter_map(|r| Some((r.key.clone(), r.stopped.clone()?)))
        .collect();
    if !out.stopped.is_empty() {
        out.write(
            dir.join(format!("{}-stopped.csv", spec.name)),
            &stopped_csv(&out.stopped),
        )?;
    }
    match spec.kind {
        Kind::EpisodeBounds | Kind::SearchSpace | Kind::Tasks => {} // refused above
        Kind::EffectTable | Kind::Curves => {
            let analysis = effects::compute(spec, &runs)?;
            effects::write(spec, analysis, &dir, &mut out)?;
        }
        Kind::Schedules => {
            let comparison = schedules::compute(spec, &runs, &dir)?;
            schedules::write(spec, &comparison, &dir, &mut out)?;
            out.schedules = Some(comparison);
        }
        Kind::Complexity => {
            let table = complexity::compute(spec, &runs, &dir)?;
            complexity::write(spec, &table, &dir, &mut out)?;
            out.complexity = Some(table);
        }
    }
    Ok(out)
}

/// `<spec>-stopped.csv`: one row per stopped run (condition, schedule, seed, the epoch it
/// stopped in, the cause and the learner's message), read with the `csv` crate's quoting.
pub fn stopped_csv(stopped: &[(RunKey, Stopped)]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["condition", "schedule", "seed", "epoch", "cause", "message"])
        .expect("in memory");
    for (key, s) in stopped {
        w.write_record([
            key.condition.as_str(),
            &key.schedule.label(),
            &key.seed.to_string(),
            &s.epoch.to_string(),
            s.cause.label(),
            &s.message,
        ])
        .expect("in memory");
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8 fields")
}

/// Each mean curve under its label, for the evolution figures.
fn curve_series(curves: &[(String, MeanCurve)]) -> Vec<CurveSeries<'_>> {
    curves
        .iter()
        .map(|(label, curve)| CurveSeries { label, curve })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A run whose epochs executed `steps` actions (cumulative) with `corrected` of each epoch's
    /// undone (and twice as many consultations).
    pub(crate) fn record(steps: &[u64], corrected: &[u64]) -> RunRecord {
        use feedfreq_cacla::{EpochMetrics, Evaluation};
        let epochs = steps
            .iter()
            .zip(corrected)
            .enumerate()
            .map(|(i, (&s, &m))| EpochMetrics {
                epoch: i as u32 + 1,
                cumulative_steps: s,
                failure_rate: 0.5 / (i + 1) as f64,
                positioning_error: 1.0,
                test_mean_episode_length: 10.0,
                ask_likelihood: 0.5,
                train_failure_rate: 0.5,
                train_mean_episode_length: 10.0,
                consultations: 2 * m,
                mistakes: m,
                undone_fraction: 0.0,
                validation_failure_rate: None,
                validation_positioning_error: None,
                capacity: None,
            })
            .collect();
        RunRecord {
            spec: "t".into(),
            spec_hash: "h".into(),
            version: "v".into(),
            numerics: feedfreq_bench_harness::NUMERICS_VERSION,
            key: feedfreq_bench_harness::grid::RunKey {
                condition: "kuka2".into(),
                schedule: "0.5".into(),
                seed: 1,
            },
            initial: Evaluation {
                failure_rate: 1.0,
                positioning_error: 2.0,
                mean_episode_length: 20.0,
            },
            epochs,
            stopped: None,
            learner: None,
        }
    }

    #[test]
    fn the_step_axis_counts_corrections_as_asked() {
        let runs = ConditionRuns {
            condition: "kuka2".into(),
            epochs: 3,
            groups: vec![("0.5".into(), vec![record(&[100, 250, 300], &[10, 20, 0])])],
        };
        let steps = |axis| {
            runs.curve_groups(axis).unwrap()[0].curves[0]
                .steps()
                .to_vec()
        };
        // Corrections so far: 10, 30, 30.
        assert_eq!(steps(StepCount::Executed), [100.0, 250.0, 300.0]);
        assert_eq!(steps(StepCount::Kept), [90.0, 220.0, 270.0]);
        assert_eq!(steps(StepCount::UndoAsStep), [110.0, 280.0, 330.0]);
        let rates = runs.curve_groups(StepCount::Kept).unwrap()[0].curves[0]
            .failure_rate()
            .to_vec();
        assert_eq!(rates, [0.5, 0.25, 0.5 / 3.0]);
    }

    #[test]
    fn a_stopped_run_misses_every_goal_from_its_stop_without_a_step() {
        use feedfreq_bench_harness::store::{StopCause, Stopped};
        let mut stopped = record(&[100, 250], &[10, 20]);
        stopped.stopped = Some(Stopped {
            epoch: 3,
            cause: StopCause::ActorBudget,
            message: "m".into(),
        });
        let mut at_once = record(&[], &[]);
        at_once.stopped = Some(Stopped {
            epoch: 1,
            cause: StopCause::Diverged,
            message: "m".into(),
        });
        let runs = ConditionRuns {
            condition: "kuka2".into(),
            epochs: 4,
            groups: vec![("0.5".into(), vec![stopped, at_once])],
        };
        let groups = runs.curve_groups(StepCount::Executed).unwrap();
        let curves = &groups[0].curves;
        assert_eq!(curves[0].steps(), [100.0, 250.0, 250.0, 250.0]);
        assert_eq!(curves[0].failure_rate(), [0.5, 0.25, 1.0, 1.0]);
        assert_eq!(curves[0].best(), 0.25, "it keeps the best it reached");
        assert_eq!(curves[1].steps(), [0.0; 4]);
        assert_eq!(curves[1].failure_rate(), [1.0; 4]);
    }
}
