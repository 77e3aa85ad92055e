//! From stored runs to the paper's artefacts: learning curves per L, the Table 3 effect sizes,
//! figures, schedule areas and relative task complexity; beside each effect table the late
//! divergence per L (`<spec>-divergence.md`).
//!
//! Curves are the per-epoch test evaluations (the untrained evaluation is kept in each run file
//! but, as in the paper, not part of the curves).

use crate::conclusions;
use crate::output::Writer;
use crate::plot::{self, CurveSeries, ThresholdSeries};
use feedfreq_bench_harness::export;
use feedfreq_bench_harness::grid::{RunKey, expand};
use feedfreq_bench_harness::runner::run_hash;
use feedfreq_bench_harness::spec::{Kind, ScheduleEntry, Spec, axis_note, axis_title};
use feedfreq_bench_harness::store::{RunRecord, Store, StoreError};
use feedfreq_stats::{
    Curve, EffectTable, Group, MeanCurve, Outcome, RobustConfig, RobustTable, StatsError, Summary,
    Threshold, divergence, rank_sum, thresholded,
};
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
    /// `(schedule label, records of its seeds)`.
    pub groups: Vec<(String, Vec<RunRecord>)>,
}

impl ConditionRuns {
    /// Learning curves as statistics groups, over the step axis `axis`.
    pub fn curve_groups(&self, axis: StepCount) -> Result<Vec<Group>, StatsError> {
        self.groups
            .iter()
            .map(|(label, records)| {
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
                    label: label.clone(),
                    curves,
                })
            })
            .collect()
    }
}

/// Loads every run of the spec; all must be present.
pub fn load(spec: &Spec, store: &Store) -> Result<Vec<ConditionRuns>, AnalysisError> {
    let keys = expand(spec);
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
                .filter(|k| &k.condition == c && k.schedule == s.label)
            {
                records.push(store.load(k)?.expect("checked present"));
            }
            groups.push((s.label.clone(), records));
        }
        out.push(ConditionRuns {
            condition: c.clone(),
            groups,
        });
    }
    Ok(out)
}

/// The analysis across hyperparameter sets ([`crate::sets`]): `<spec>-sets.md` / `.csv` (one
/// row per set), `<spec>-sets-cells.md` (each paper cell's share of agreeing sets, with more
/// than one L) and `<spec>-sets-objective.svg` (the search's objective against the baseline's
/// rise after the best).
fn sets_outputs(
    spec: &Spec,
    effects: &EffectTable,
    set_groups: &[(String, Vec<feedfreq_stats::Group>)],
    late: &[(String, Vec<feedfreq_stats::divergence::GroupDivergence>)],
    comparison: Option<&crate::paper::PaperComparison>,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    use crate::sets::{SetsTable, cell_agreement, cell_agreement_markdown};
    let mut table = SetsTable::default();
    for (label, groups) in set_groups {
        let lates = &late
            .iter()
            .find(|(c, _)| c == label)
            .expect("every condition has its divergence")
            .1;
        table.add(label, &spec.sets[label], groups, lates, comparison)?;
    }
    let baseline = spec.schedules[0].label.as_str();
    let highest = (spec.schedules.len() > 1)
        .then(|| spec.schedules.last().expect("more than one").label.as_str());
    out.write(
        dir.join(format!("{}-sets.md", spec.name)),
        &table.to_markdown(baseline, highest),
    )?;
    out.write(dir.join(format!("{}-sets.csv", spec.name)), &table.to_csv())?;
    if highest.is_some() {
        let across = conclusions_across_sets(&table, effects);
        out.write(
            dir.join(format!("{}-sets-conclusions.md", spec.name)),
            &conclusions::to_markdown(&across),
        )?;
        out.write(
            dir.join(format!("{}-sets-conclusions.csv", spec.name)),
            &conclusions::to_csv(&across),
        )?;
    }
    if let (Some(cmp), Some(_)) = (comparison, highest) {
        let only_sets = crate::paper::PaperComparison {
            rows: cmp
                .rows
                .iter()
                .filter(|r| spec.sets.contains_key(&r.condition))
                .cloned()
                .collect(),
        };
        if !only_sets.rows.is_empty() {
            out.write(
                dir.join(format!("{}-sets-cells.md", spec.name)),
                &cell_agreement_markdown(&cell_agreement(&only_sets)),
            )?;
        }
    }
    let series: Vec<plot::ScatterSeries> = table
        .conditions()
        .into_iter()
        .map(|c| {
            let rows = table.rows_of(c);
            plot::ScatterSeries {
                label: c.to_owned(),
                points: rows
                    .iter()
                    .map(|r| (r.info.objective, 100.0 * r.baseline.rise.mean))
                    .collect(),
                marked: rows
                    .iter()
                    .enumerate()
                    .filter(|(_, r)| r.baseline.diverged > 0)
                    .map(|(i, _)| i)
                    .collect(),
            }
        })
        .collect();
    let title = format!(
        "{}: each set's search objective and late rise at L = {baseline}",
        spec.name
    );
    out.plot(
        dir.join(format!("{}-sets-objective.svg", spec.name)),
        |path| {
            plot::scatter(
                path,
                &title,
                "search objective (validation positioning error, goal radii)",
                "mean rise after the best (percentage points)",
                "a diverged agent",
                &series,
            )
        },
    )
}

/// Each of the paper's conclusions over the sets of each condition of `table`, every set's
/// evidence its rows of `effects` and its late divergence.
fn conclusions_across_sets(
    table: &crate::sets::SetsTable,
    effects: &EffectTable,
) -> Vec<conclusions::AcrossSets> {
    let mut out = Vec::new();
    for cond in table.conditions() {
        let evidence: Vec<conclusions::Evidence> = table
            .rows_of(cond)
            .into_iter()
            .map(|r| conclusions::Evidence {
                rows: effects
                    .rows
                    .iter()
                    .filter(|row| row.condition == r.label)
                    .cloned()
                    .collect(),
                divergence: Some(conclusions::DivergenceEvidence {
                    baseline_agents: r.agents,
                    baseline_diverged: r.baseline.diverged,
                    early_best_then_diverged: r.early_best_then_diverged,
                    highest: r.highest.as_ref().map(|h| (h.rise.n, h.diverged)),
                }),
            })
            .collect();
        out.extend(conclusions::across_sets(cond, &evidence));
    }
    out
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
    let keys = expand(spec);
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
    let finished = |c: &str, label: &str| -> Vec<&RunKey> {
        done.iter()
            .copied()
            .filter(|k| k.condition == c && k.schedule == label)
            .collect()
    };
    let kept: Vec<&str> = spec
        .schedules
        .iter()
        .map(|s| s.label.as_str())
        .filter(|label| {
            spec.conditions
                .iter()
                .all(|c| finished(c, label).len() >= PARTIAL_MIN_SEEDS)
        })
        .collect();
    info.dropped = spec
        .schedules
        .iter()
        .map(|s| s.label.clone())
        .filter(|l| !kept.contains(&l.as_str()))
        .collect();
    if kept.first().copied() != spec.schedules.first().map(|s| s.label.as_str()) {
        return Err(AnalysisError::PartialRefused(format!(
            "needs at least {PARTIAL_MIN_SEEDS} finished runs of the baseline L = {} in every \
             condition of {}",
            spec.schedules[0].label,
            store.dir().display()
        )));
    }
    let mut runs = Vec::new();
    for c in &spec.conditions {
        let mut groups = Vec::new();
        for label in &kept {
            let mut records = Vec::new();
            for k in finished(c, label) {
                let record = match store.load(k)? {
                    Some(r) => Some(r),
                    None => store.shared(&run_hash(spec, k))?,
                };
                records.extend(record);
            }
            info.analysed += records.len();
            groups.push((label.to_string(), records));
        }
        runs.push(ConditionRuns {
            condition: c.clone(),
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
            let mut table = EffectTable::default();
            let mut robust = RobustTable::default();
            let mut late = Vec::new();
            let mut bars = Vec::new();
            let mut set_groups = Vec::new();
            for cr in &runs {
                let groups = cr.curve_groups(spec.step_axis)?;
                table.add_condition(&cr.condition, &groups, 0, &spec.thresholds[&cr.condition])?;
                robust.add_condition(
                    &cr.condition,
                    &groups,
                    0,
                    &spec.thresholds[&cr.condition],
                    &RobustConfig::default(),
                )?;
                late.push((cr.condition.clone(), divergence::divergence(&groups, 0)?));
                if spec.kind == Kind::Curves {
                    bars.extend(figures(spec, cr, &groups, &dir, &mut out)?);
                }
                if spec.sets.contains_key(&cr.condition) {
                    set_groups.push((cr.condition.clone(), groups));
                }
            }
            if spec.kind == Kind::Curves {
                out.write(
                    dir.join(format!("{}-b-thresholded.csv", spec.name)),
                    &export::thresholded_csv(&bars),
                )?;
            }
            out.write(
                dir.join(format!("{}-robust.md", spec.name)),
                &robust.to_markdown(),
            )?;
            // A sweep over sets would draw one figure per set: its robust table has them all.
            for cr in runs
                .iter()
                .filter(|cr| !spec.sets.contains_key(&cr.condition))
            {
                poi_figure(spec, &cr.condition, &robust, &dir, &mut out)?;
            }
            out.write(
                dir.join(format!("{}-robust.csv", spec.name)),
                &robust.to_csv(),
            )?;
            let md = match axis_note(spec.step_axis) {
                Some(note) => format!("{note}\n\n{}", table.to_markdown()),
                None => table.to_markdown(),
            };
            out.write(dir.join(format!("{}.md", spec.name)), &md)?;
            out.table_markdown = Some(md);
            out.write(dir.join(format!("{}.csv", spec.name)), &table.to_csv())?;
            out.write(dir.join(format!("{}.tex", spec.name)), &table.to_latex())?;
            out.write(
                dir.join(format!("{}-divergence.md", spec.name)),
                &divergence::to_markdown(&late),
            )?;
            let comparison = crate::paper::compare(&table);
            if let Some(cmp) = &comparison {
                let md = cmp.to_markdown();
                out.write(dir.join(format!("{}-vs-paper.md", spec.name)), &md)?;
                let title = format!("{} against the paper's Table 3", spec.name);
                out.plot(dir.join(format!("{}-vs-paper.svg", spec.name)), |path| {
                    plot::agreement(path, &title, cmp)
                })?;
            }
            if !set_groups.is_empty() {
                sets_outputs(
                    spec,
                    &table,
                    &set_groups,
                    &late,
                    comparison.as_ref(),
                    &dir,
                    &mut out,
                )?;
            }
            out.comparison = comparison;
            out.table = Some(table);
        }
        Kind::Schedules => {
            // Per condition, each schedule's area under its mean curve.
            let mut areas: Vec<(String, Vec<(String, f64)>)> = Vec::new();
            // Rows of the table against the best fixed L (conditions with thresholds).
            let mut against_best = String::new();
            let mut md = String::from(
                "| condition | schedule | area under the mean failure-rate curve up to the common step count | common step count | final mean failure rate | final mean steps |\n|---|---|---|---|---|---|\n",
            );
            for cr in &runs {
                let groups = cr.curve_groups(spec.step_axis)?;
                let means: Vec<MeanCurve> = groups
                    .iter()
                    .map(|g| MeanCurve::of(&g.curves))
                    .collect::<Result<_, _>>()?;
                // Schedules take different numbers of steps: compare areas over the range all cover.
                let common = means
                    .iter()
                    .filter_map(|m| m.steps.last().copied())
                    .fold(f64::INFINITY, f64::min);
                areas.push((
                    cr.condition.clone(),
                    groups
                        .iter()
                        .zip(&means)
                        .map(|(g, m)| (g.label.clone(), m.area_up_to(common)))
                        .collect(),
                ));
                for (g, m) in groups.iter().zip(&means) {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {:.1} | {common:.0} | {:.4} | {:.0} |",
                        cr.condition,
                        g.label,
                        m.area_up_to(common),
                        m.mean.last().copied().unwrap_or(f64::NAN),
                        m.steps.last().copied().unwrap_or(f64::NAN)
                    );
                }
                let series = curve_series(&groups, &means);
                if spec
                    .thresholds
                    .get(&cr.condition)
                    .is_some_and(|t| !t.is_empty())
                {
                    against_best.push_str(&against_best_fixed(spec, &cr.condition, &groups)?);
                }
                let title = format!("{}: schedules", cr.condition);
                out.plot(
                    dir.join(format!("{}-{}.svg", spec.name, cr.condition)),
                    |path| plot::evolution(path, &title, axis_title(spec.step_axis), &series, &[]),
                )?;
            }
            md.push_str(
                "\nArea: trapezoid rule over cumulative steps (linear axis) from the first evaluation up to the smallest final step count of the schedules; lower is better.\n",
            );
            if !against_best.is_empty() {
                md.push_str(AGAINST_BEST_HEADER);
                md.push_str(&against_best);
            }
            if let Some(band) = spec.complexity_band {
                md.push_str(&band_report(spec, &dir, band, &areas));
            }
            out.write(dir.join(format!("{}.md", spec.name)), &md)?;
        }
        Kind::Complexity => {
            let mut md = String::from(
                "| condition | L | untrained training-set failure rate | relative to L = 0 | p (vs L = 0) |\n|---|---|---|---|---|\n",
            );
            // Marks from the learning experiments of the same scale beside this folder: table3,
            // else the condition's own figure (both write the same effect-table CSV).
            let results = dir.parent().and_then(|p| p.parent());
            let marks_of = |condition: &str| -> Option<String> {
                let scale = spec.scale.name();
                [
                    ("table3".to_owned(), "table3.csv".to_owned()),
                    (format!("fig-{condition}"), format!("fig-{condition}.csv")),
                ]
                .into_iter()
                .filter_map(|(spec_dir, file)| {
                    std::fs::read_to_string(results?.join(spec_dir).join(scale).join(file)).ok()
                })
                .find(|csv| csv.lines().any(|l| l.starts_with(&format!("{condition},"))))
            };
            let mut marked = Vec::new();
            let mut series = Vec::new();
            let mut csv = String::from(
                "condition,ask_likelihood,train_failure_rate_mean,train_failure_rate_sem,relative,p_value\n",
            );
            for cr in &runs {
                let rates: Vec<Vec<f64>> = cr
                    .groups
                    .iter()
                    .map(|(_, rs)| rs.iter().map(|r| r.epochs[0].train_failure_rate).collect())
                    .collect();
                let base = Summary::of(&rates[0])?;
                let mut relative = Vec::new();
                for ((label, _), r) in cr.groups.iter().zip(&rates) {
                    let s = Summary::of(r)?;
                    let p = rank_sum(r, &rates[0])?.p_value;
                    let _ = writeln!(
                        md,
                        "| {} | {label} | {:.4} ± {:.4} | {:.3} | {:.3e} |",
                        cr.condition,
                        s.mean,
                        s.sem,
                        s.mean / base.mean,
                        p
                    );
                    let _ = writeln!(
                        csv,
                        "{},{label},{},{},{},{p}",
                        cr.condition,
                        s.mean,
                        s.sem,
                        s.mean / base.mean
                    );
                    relative.push(s.mean / base.mean);
                }
                // The paper compares with the best L at one early threshold per condition.
                let at = spec.thresholds[&cr.condition].first().map(|t| t * 100.0);
                let (best, detrimental) = match marks_of(&cr.condition) {
                    Some(m) => {
                        marked.push(cr.condition.clone());
                        learning_marks(&m, &cr.condition, &cr.groups, at)
                    }
                    None => (None, Vec::new()),
                };
                series.push(plot::ComplexitySeries {
                    condition: cr.condition.clone(),
                    relative,
                    best,
                    detrimental,
                });
            }
            if marked.is_empty() {
                md.push_str("\nNo table3 or fig-<condition> results of the same scale beside these: the figure has no best/detrimental marks.\n");
            } else {
                let _ = writeln!(
                    md,
                    "\nFigure marks for {} (from table3, else fig-<condition>, of the same scale): filled circle = the L with the lowest mean thresholded failure rate at the condition's threshold in [thresholds] (the \"best\" row where none is given; L = 0 when no L beats it), red cross = L significantly detrimental at some threshold.",
                    marked.join(", ")
                );
            }
            out.write(dir.join(format!("{}.md", spec.name)), &md)?;
            out.write(dir.join(format!("{}.csv", spec.name)), &csv)?;
            let labels: Vec<String> = spec.schedules.iter().map(|s| s.label.clone()).collect();
            out.plot(dir.join(format!("{}.svg", spec.name)), |path| {
                plot::complexity(path, &labels, &series)
            })?;
        }
    }
    Ok(out)
}

/// Each group's mean curve under its label, for the evolution figures.
fn curve_series<'a>(groups: &'a [Group], means: &'a [MeanCurve]) -> Vec<CurveSeries<'a>> {
    groups
        .iter()
        .zip(means)
        .map(|(g, m)| CurveSeries {
            label: &g.label,
            curve: m,
        })
        .collect()
}

/// A fixed L (the schedules that automatic ones are compared with).
fn is_fixed(s: &ScheduleEntry) -> bool {
    matches!(s.schedule, feedfreq_teacher::Schedule::Constant(_))
}

const AGAINST_BEST_HEADER: &str = "\nEach schedule that is not a fixed L against the best fixed L at each threshold: thresholded failure rates as in Table 3 (each agent's best failure rate up to the step where the first mean curve reaches the threshold; \"best\": over the whole run), the fixed L with the lowest mean as the baseline, two-sided rank-sum test. worse / better: p < 0.05.\n\n| condition | threshold (%) | best fixed L (mean %) | schedule | difference (points) | p | verdict |\n|---|---|---|---|---|---|---|\n";

/// The rows of [`AGAINST_BEST_HEADER`]'s table for one condition: at each of its thresholds
/// (and "best"), every non-constant schedule against the fixed L whose thresholded failure
/// rates have the lowest mean.
fn against_best_fixed(
    spec: &Spec,
    condition: &str,
    groups: &[Group],
) -> Result<String, AnalysisError> {
    let fixed: Vec<bool> = spec.schedules.iter().map(is_fixed).collect();
    let mut md = String::new();
    for threshold in Threshold::rows(&spec.thresholds[condition]) {
        let Outcome::Reached { per_group, .. } = thresholded(groups, 0, threshold)? else {
            let _ = writeln!(
                md,
                "| {condition} | {} | not reached by any schedule | | | | |",
                threshold.label()
            );
            continue;
        };
        let Some(best) = (0..groups.len())
            .filter(|&i| fixed[i])
            .min_by(|&a, &b| per_group[a].mean.total_cmp(&per_group[b].mean))
        else {
            continue;
        };
        let Outcome::Reached { comparisons, .. } = thresholded(groups, best, threshold)? else {
            continue;
        };
        for c in comparisons.iter().filter(|c| {
            groups
                .iter()
                .position(|g| g.label == c.label)
                .is_some_and(|i| !fixed[i])
        }) {
            let verdict = match (c.test.p_value < 0.05, c.mean_difference > 0.0) {
                (true, true) => "worse",
                (true, false) => "better",
                (false, _) => "not significant",
            };
            let _ = writeln!(
                md,
                "| {condition} | {} | {} ({:.2}) | {} | {:+.2} | {:.3} | {verdict} |",
                threshold.label(),
                groups[best].label,
                per_group[best].mean * 100.0,
                c.label,
                c.mean_difference * 100.0,
                c.test.p_value
            );
        }
    }
    Ok(md)
}

/// One row of `fig-complexity.csv`, read by its header names.
#[derive(Debug, serde::Deserialize)]
struct ComplexityCsvRow {
    condition: String,
    ask_likelihood: String,
    relative: f64,
}

/// The paper's initial-L heuristic, automated (Discussion: the best early L lies where the
/// teacher leaves ≈ 0.78–0.95 of the untrained agent's failures): per condition, the L of the
/// `fig-complexity` results of the same scale beside this folder whose relative task complexity
/// lies in `band` and nearest its middle (none in the band: nearest to it; never the baseline
/// L = 0), and where that L and
/// each non-constant schedule rank among the fixed L by area (1 = smallest).
fn band_report(
    spec: &Spec,
    dir: &Path,
    band: [f64; 2],
    areas: &[(String, Vec<(String, f64)>)],
) -> String {
    let file = dir.parent().and_then(|p| p.parent()).map(|r| {
        r.join("fig-complexity")
            .join(spec.scale.name())
            .join("fig-complexity.csv")
    });
    let rows: Vec<ComplexityCsvRow> = file
        .as_ref()
        .and_then(|f| std::fs::read_to_string(f).ok())
        .map(|text| {
            csv::Reader::from_reader(text.as_bytes())
                .deserialize()
                .filter_map(Result::ok)
                .collect()
        })
        .unwrap_or_default();
    let mut md = format!(
        "\nThe paper's heuristic, automated: the L whose relative task complexity (fig-complexity, {} scale) lies in [{}, {}], nearest its middle; rank = place by area among the {} fixed L (1 = smallest area).\n\n| condition | complexity-chosen L | its relative complexity | its rank | best fixed L by area | rank of each other schedule |\n|---|---|---|---|---|---|\n",
        spec.scale.name(),
        band[0],
        band[1],
        spec.schedules.iter().filter(|s| is_fixed(s)).count()
    );
    let middle = (band[0] + band[1]) / 2.0;
    let distance = |r: f64| {
        if r < band[0] {
            band[0] - r + 1.0
        } else if r > band[1] {
            r - band[1] + 1.0
        } else {
            (r - middle).abs()
        }
    };
    for (condition, by_label) in areas {
        let fixed: Vec<(&str, f64)> = spec
            .schedules
            .iter()
            .filter(|s| is_fixed(s))
            .filter_map(|s| {
                by_label
                    .iter()
                    .find(|(l, _)| *l == s.label)
                    .map(|(l, a)| (l.as_str(), *a))
            })
            .collect();
        let rank = |area: f64| 1 + fixed.iter().filter(|(_, a)| *a < area).count();
        let best = fixed
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("-", |b| b.0);
        let chosen = rows
            .iter()
            // L = 0 is the baseline the complexities are relative to, not a choice.
            .filter(|r| {
                &r.condition == condition
                    && r.ask_likelihood != "0"
                    && fixed.iter().any(|(l, _)| *l == r.ask_likelihood)
            })
            .min_by(|a, b| distance(a.relative).total_cmp(&distance(b.relative)));
        let (l, rel, r) = match chosen {
            Some(c) => {
                let area = fixed
                    .iter()
                    .find(|(l, _)| *l == c.ask_likelihood)
                    .map(|f| f.1);
                (
                    c.ask_likelihood.clone(),
                    format!("{:.3}", c.relative),
                    area.map_or("-".to_owned(), |a| rank(a).to_string()),
                )
            }
            None => (
                "no fig-complexity results".to_owned(),
                "-".to_owned(),
                "-".to_owned(),
            ),
        };
        let others: Vec<String> = by_label
            .iter()
            .filter(|(label, _)| !fixed.iter().any(|(l, _)| l == label))
            .map(|(label, a)| format!("{label}: {}", rank(*a)))
            .collect();
        let _ = writeln!(
            md,
            "| {condition} | {l} | {rel} | {r} | {best} | {} |",
            others.join(", ")
        );
    }
    md
}

/// One row of an effect table's CSV (`EffectTable::to_csv`), read by its header names.
#[derive(Debug, serde::Deserialize)]
struct EffectCsvRow {
    condition: String,
    /// A percentage, or `best`.
    threshold_percent: String,
    /// Empty where the row's threshold was not reached by any L.
    ask_likelihood: String,
    effect_pp: Option<f64>,
    detrimental: Option<bool>,
}

/// From an effect table's CSV (table3's or a figure's): the index (in `groups`) of the
/// condition's best L at the threshold `at` (percent; the "best" row if `None`): the most
/// negative effect against L = 0, or L = 0 itself if no L beats it; and of every L
/// significantly detrimental at some threshold. Rows that do not parse are skipped.
fn learning_marks(
    csv: &str,
    condition: &str,
    groups: &[(String, Vec<RunRecord>)],
    at: Option<f64>,
) -> (Option<usize>, Vec<usize>) {
    let index = |l: &str| groups.iter().position(|(label, _)| label == l);
    let mut best: Option<(f64, usize)> = None;
    let mut detrimental = Vec::new();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    for row in reader.deserialize::<EffectCsvRow>().filter_map(Result::ok) {
        if row.condition != condition {
            continue;
        }
        let (Some(i), Some(effect)) = (index(&row.ask_likelihood), row.effect_pp) else {
            continue;
        };
        if row.detrimental == Some(true) && !detrimental.contains(&i) {
            detrimental.push(i);
        }
        let at_row = match at {
            Some(t) => row
                .threshold_percent
                .parse::<f64>()
                .is_ok_and(|r| (r - t).abs() < 1e-9),
            None => row.threshold_percent == "best",
        };
        if at_row && effect < best.map_or(0.0, |b| b.0) {
            best = Some((effect, i));
        }
    }
    (Some(best.map_or(0, |b| b.1)), detrimental)
}

/// (a) and (b) figures of one condition.
/// The probability-of-improvement figure of one condition, `<spec>-poi-<condition>.svg`.
fn poi_figure(
    spec: &Spec,
    condition: &str,
    robust: &RobustTable,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    let cells: Vec<_> = robust
        .cells
        .iter()
        .filter(|c| c.condition == condition)
        .collect();
    let labels: Vec<String> = spec
        .schedules
        .iter()
        .skip(1)
        .map(|s| s.label.clone())
        .collect();
    let mut thresholds: Vec<&str> = Vec::new();
    for c in &cells {
        if !thresholds.contains(&c.threshold.as_str()) {
            thresholds.push(&c.threshold);
        }
    }
    let series: Vec<plot::PoiSeries> = thresholds
        .iter()
        .map(|t| plot::PoiSeries {
            threshold: (*t).to_owned(),
            intervals: labels
                .iter()
                .map(|l| {
                    cells
                        .iter()
                        .find(|c| c.threshold == *t && &c.label == l)
                        .map(|c| (c.poi.estimate, c.poi.low, c.poi.high))
                })
                .collect(),
        })
        .collect();
    out.plot(
        dir.join(format!("{}-poi-{condition}.svg", spec.name)),
        |path| {
            plot::probability_of_improvement(
                path,
                &format!("{condition}: probability of improvement over L = 0 (95 % CI)"),
                &labels,
                &series,
            )
        },
    )
}

/// Draws figures (a) and (b) of one condition and returns the values behind (b).
fn figures(
    spec: &Spec,
    cr: &ConditionRuns,
    groups: &[Group],
    dir: &std::path::Path,
    out: &mut Outputs,
) -> Result<Vec<export::ThresholdRow>, AnalysisError> {
    let mut bars = Vec::new();
    let means: Vec<MeanCurve> = groups
        .iter()
        .map(|g| MeanCurve::of(&g.curves))
        .collect::<Result<_, _>>()?;
    let mut markers = Vec::new();
    let mut series_b = Vec::new();
    for threshold in Threshold::rows(&spec.thresholds[&cr.condition]) {
        if let Outcome::Reached {
            reference_steps,
            comparisons,
            per_group,
            ..
        } = thresholded(groups, 0, threshold)?
        {
            if let Some(s) = reference_steps {
                markers.push((threshold.label(), s));
            }
            let mut significance = vec![None];
            significance.extend(comparisons.iter().map(|c| {
                Some((
                    c.test.p_value,
                    c.test.p_value < 0.05 && c.mean_difference > 0.0,
                ))
            }));
            for ((g, s), sig) in groups.iter().zip(&per_group).zip(&significance) {
                bars.push(export::ThresholdRow {
                    condition: cr.condition.clone(),
                    threshold: threshold.label(),
                    reference_steps,
                    schedule: g.label.clone(),
                    mean_best_failure_rate: s.mean,
                    sem: s.sem,
                    p_value: sig.map(|(p, _)| p),
                    detrimental: sig.map(|(_, d)| d),
                });
            }
            series_b.push(ThresholdSeries {
                label: threshold.label(),
                mean: per_group.iter().map(|s| s.mean).collect(),
                sem: per_group.iter().map(|s| s.sem).collect(),
                significance,
            });
        }
    }
    let series_a = curve_series(groups, &means);
    out.plot(dir.join(format!("{}-a-evolution.svg", spec.name)), |path| {
        plot::evolution(
            path,
            &format!("{}: failure-rate evolution", cr.condition),
            axis_title(spec.step_axis),
            &series_a,
            &markers,
        )
    })?;
    let labels: Vec<String> = groups.iter().map(|g| g.label.clone()).collect();
    out.plot(
        dir.join(format!("{}-b-thresholded.svg", spec.name)),
        |path| {
            plot::thresholded(
                path,
                &format!("{}: time-thresholded failure rates", cr.condition),
                &labels,
                &series_b,
            )
        },
    )?;
    Ok(bars)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complexity_marks_take_the_best_l_at_the_given_threshold() {
        let csv = "condition,threshold_percent,reference_steps,ask_likelihood,effect_pp,p_value,significance,detrimental
kuka2,40,100,0.5,-3.0,0.2,ns,false
kuka2,40,100,0.99,-5.0,0.01,sig,false
kuka2,20,300,0.5,-9.0,0.01,sig,false
kuka2,20,300,0.99,4.0,0.001,sig,true
kuka2,best,,0.5,1.0,0.5,ns,false
kuka2,best,,0.99,2.0,0.001,sig,true
nao2,40,100,0.5,-20.0,0.001,sig,false
";
        let groups: Vec<(String, Vec<RunRecord>)> = ["0", "0.5", "0.99"]
            .iter()
            .map(|l| (l.to_string(), Vec::new()))
            .collect();
        // At 40 %: 0.99 has the lowest mean (index 2); at 20 %: 0.5; detrimental: 0.99.
        assert_eq!(
            learning_marks(csv, "kuka2", &groups, Some(40.0)),
            (Some(2), vec![2])
        );
        assert_eq!(learning_marks(csv, "kuka2", &groups, Some(20.0)).0, Some(1));
        // In the "best" row no L beats L = 0.
        assert_eq!(learning_marks(csv, "kuka2", &groups, None).0, Some(0));
        // Columns are read by name, not position; a "not reached" row has no cells to read.
        let reordered: String = csv
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                format!(
                    "{},{},{},{},{},{},{},{}\n",
                    f[7], f[4], f[3], f[0], f[1], f[2], f[5], f[6]
                )
            })
            .collect::<String>()
            + "true,,,kuka2,5,,,not reached\n";
        for at in [Some(40.0), Some(20.0), Some(5.0), None] {
            assert_eq!(
                learning_marks(&reordered, "kuka2", &groups, at),
                learning_marks(csv, "kuka2", &groups, at),
                "{at:?}"
            );
        }
    }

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
