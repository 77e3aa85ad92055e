//! From stored runs to the paper's artefacts: learning curves per L, the Table 3 effect sizes,
//! figures, schedule areas and relative task complexity; beside each effect table the late
//! divergence per L (`<spec>-divergence.md`).
//!
//! Curves are the per-epoch test evaluations (the untrained evaluation is kept in each run file
//! but, as in the paper, not part of the curves).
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
use feedfreq_bench_harness::store::{RunRecord, Store, StoreError};
use feedfreq_stats::{Curve, EffectTable, Group, MeanCurve, StatsError};
use feedfreq_teacher::StepCount;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(
        "{missing} of {total} runs are not in {dir} yet (first: {first}); run the grid (every \
         shard) before the analysis"
    )]
    Missing {
        missing: usize,
        total: usize,
        dir: String,
        first: String,
    },
    #[error("statistics: {0}")]
    Stats(#[from] StatsError),
    #[error("plot {0}")]
    Plot(String),
    #[error("kind {0} trains nothing, so there are no runs to analyse")]
    NoRuns(String),
    #[error("a partial analysis {0}")]
    PartialRefused(String),
}

/// One condition's runs, grouped by schedule in spec order.
#[derive(Debug)]
pub struct ConditionRuns {
    pub condition: String,
    /// `(schedule, records of its seeds)`.
    pub groups: Vec<(ScheduleKey, Vec<RunRecord>)>,
}

impl ConditionRuns {
    /// Learning curves as statistics groups, over the step axis `axis`.
    pub fn curve_groups(&self, axis: StepCount) -> Result<Vec<Group>, StatsError> {
        self.groups
            .iter()
            .map(|(key, records)| {
                let curves = records
                    .iter()
                    .map(|r| {
                        let mut corrected = 0;
                        let steps = r.epochs.iter().map(|e| {
                            corrected += e.mistakes;
                            axis.steps(e.cumulative_steps, corrected) as f64
                        });
                        Curve::new(
                            steps.collect(),
                            r.epochs.iter().map(|e| e.failure_rate).collect(),
                        )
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
        .flat_map(|cr| cr.groups.iter().flat_map(|(_, records)| records))
        .map(|r| (r, run_hash(spec, &r.key)));
    out.write(dir.join("runs.csv"), &export::runs_csv(&spec.name, records))?;
    match spec.kind {
        Kind::EpisodeBounds | Kind::SearchSpace => {} // refused above
        Kind::EffectTable | Kind::Curves => {
            let analysis = effects::compute(spec, &runs)?;
            effects::write(spec, analysis, &dir, &mut out)?;
        }
        Kind::Schedules => {
            let comparison = schedules::compute(spec, &runs, &dir)?;
            schedules::write(spec, &comparison, &dir, &mut out)?;
        }
        Kind::Complexity => {
            let table = complexity::compute(spec, &runs, &dir)?;
            complexity::write(spec, &table, &dir, &mut out)?;
        }
    }
    Ok(out)
}

/// Each mean curve under its label, for the evolution figures.
fn curve_series(curves: &[(String, MeanCurve)]) -> Vec<CurveSeries<'_>> {
    curves
        .iter()
        .map(|(label, curve)| CurveSeries { label, curve })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run whose epochs executed `steps` actions (cumulative) with `corrected` of each epoch's
    /// undone.
    fn record(steps: &[u64], corrected: &[u64]) -> RunRecord {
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
        }
    }

    #[test]
    fn the_step_axis_counts_corrections_as_asked() {
        let runs = ConditionRuns {
            condition: "kuka2".into(),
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
}
