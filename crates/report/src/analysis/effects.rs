//! The `effect-table` and `curves` kinds: the paper's Table 3 (Results, "Effect of feedback
//! frequency"): per condition and threshold, each L's thresholded failure rates against
//! L = 0 by a two-sided rank-sum test; beside it the robust view (`<spec>-robust.*`), the late
//! divergence per L, the comparison with the paper's published cells and, for `curves`, the
//! condition's figures (a) and (b). Over `[[hyperparam_sets]]`, the analysis across sets.

use super::{AnalysisError, ConditionRuns, Outputs, curve_series, plan};
use crate::conclusions;
use crate::paper::PaperComparison;
use crate::plot::{self, ThresholdSeries};
use crate::sets::{CellAcrossSets, SetsTable, cell_agreement, cell_agreement_markdown};
use crate::table_order::first_appearance;
use crate::teachers::TeacherSweep;
use feedfreq_bench_harness::export::{self, ThresholdRow};
use feedfreq_bench_harness::spec::{Kind, Spec, axis_note, axis_title};
use feedfreq_stats::divergence::{self, GroupDivergence};
use feedfreq_stats::{
    EffectTable, Group, MeanCurve, Outcome, RobustConfig, RobustTable, Threshold, thresholded,
};
use std::path::Path;

/// What an effect-table or curves spec computes, before anything is written.
#[derive(Debug)]
pub struct EffectAnalysis {
    /// The effect table (Table 3's form).
    pub table: EffectTable,
    /// The same cells read robustly (probability of improvement, IQM, adjusted p-values, power).
    pub robust: RobustTable,
    /// The late divergence of every L, per condition.
    pub divergence: Vec<(String, Vec<GroupDivergence>)>,
    /// Per condition (with more than one L) what the paper's conclusions read
    /// ([`conclusions::CONCLUSIONS`]): its rows and the divergence at L = 0 and the highest L.
    pub evidence: Vec<(String, conclusions::Evidence)>,
    /// `curves` only: per condition what its figures (a) and (b) show.
    pub figures: Vec<ConditionFigures>,
    /// Against the paper's Table 3, when they share rows.
    pub comparison: Option<PaperComparison>,
    /// Over the spec's hyperparameter sets, if it has any.
    pub sets: Option<SetsAnalysis>,
    /// Across the spec's `[[teachers]]`, if it sweeps teachers.
    pub teachers: Option<TeacherSweep>,
    /// When each budgeted teacher fell silent, if the spec has one.
    pub budgets: Option<Vec<crate::budgets::Spending>>,
    /// Every agent's network capacity at its best and last epoch, if its runs measured it
    /// (`capacity = true`).
    pub capacity: Option<Vec<crate::capacity::AgentCapacity>>,
}

/// Figures (a) and (b) of one condition.
#[derive(Debug)]
pub struct ConditionFigures {
    /// The plan entry.
    pub condition: String,
    /// (a): each schedule's mean curve under its label.
    pub curves: Vec<(String, MeanCurve)>,
    /// (b): per threshold reached (in table order), one row per schedule.
    pub thresholded: Vec<Vec<ThresholdRow>>,
}

/// The analysis across hyperparameter sets ([`crate::sets`]).
#[derive(Debug)]
pub struct SetsAnalysis {
    /// The effect tables of every set, side by side.
    pub table: SetsTable,
    /// The baseline's label and, with more than one L, the highest L's.
    pub baseline: String,
    /// The highest L's label, with more than one L.
    pub highest: Option<String>,
    /// With more than one L: each of the paper's conclusions over each condition's sets.
    pub conclusions: Option<Vec<conclusions::AcrossSets>>,
    /// With more than one L and paper cells: each cell's share of agreeing sets.
    pub cells: Option<Vec<CellAcrossSets>>,
}

pub fn compute(spec: &Spec, runs: &[ConditionRuns]) -> Result<EffectAnalysis, AnalysisError> {
    let mut table = EffectTable::default();
    let mut robust = RobustTable::default();
    let mut late = Vec::new();
    let mut evidence = Vec::new();
    let mut figures = Vec::new();
    let mut set_groups = Vec::new();
    for cr in runs {
        let groups = cr.curve_groups(spec.step_axis)?;
        let plan = plan(spec, &cr.condition);
        let thresholds = super::thresholds_of(spec, cr)?;
        table.add_condition(&cr.condition, &groups, 0, &thresholds)?;
        robust.add_condition(
            &cr.condition,
            &groups,
            0,
            &thresholds,
            &RobustConfig::default(),
        )?;
        let lates = divergence::divergence(&groups, 0)?;
        if let (Some(horizon), [base, .., high]) = (search_horizon(&cr.condition), &lates[..]) {
            let rows = table.rows.iter().filter(|r| r.condition == cr.condition);
            evidence.push((
                cr.condition.clone(),
                conclusions::Evidence {
                    rows: rows.cloned().collect(),
                    divergence: Some(conclusions::DivergenceEvidence {
                        baseline_agents: base.rise.n,
                        baseline_diverged: base.diverged,
                        early_best_then_diverged: crate::sets::early_best_then_diverged(
                            &groups[0].curves,
                            horizon,
                        ),
                        baseline_learned: conclusions::Learned::of(base),
                        highest: Some(conclusions::Learned::of(high)),
                    }),
                    band: None,
                },
            ));
        }
        late.push((cr.condition.clone(), lates));
        if spec.kind == Kind::Curves {
            figures.push(condition_figures(&cr.condition, &thresholds, &groups)?);
        }
        if plan.set.is_some() {
            set_groups.push((cr.condition.clone(), groups));
        }
    }
    let comparison = crate::paper::compare(&table);
    let sets = if set_groups.is_empty() {
        None
    } else {
        Some(sets_analysis(
            spec,
            &table,
            &set_groups,
            &late,
            comparison.as_ref(),
        )?)
    };
    let teachers = crate::teachers::sweep(spec, &table);
    let budgets = crate::budgets::spending(spec, runs);
    let records: Vec<(String, String, &feedfreq_bench_harness::store::RunRecord)> = runs
        .iter()
        .flat_map(|cr| {
            cr.groups.iter().flat_map(move |(key, records)| {
                records
                    .iter()
                    .map(move |r| (cr.condition.clone(), key.label(), r))
            })
        })
        .collect();
    let capacity = crate::capacity::agents(&records);
    Ok(EffectAnalysis {
        capacity,
        teachers,
        budgets,
        table,
        robust,
        divergence: late,
        evidence,
        figures,
        comparison,
        sets,
    })
}

/// The hyperparameter search's number of epochs for the task of `condition` (a condition,
/// set label or teacher entry), `None` for a name that is no task.
fn search_horizon(condition: &str) -> Option<u32> {
    let task =
        feedfreq_kinematics::Condition::by_name(feedfreq_bench_harness::sets::task_of(condition));
    task.ok().map(|t| feedfreq_tuning::paper_epochs(&t))
}

/// Writes every table and figure of `analysis` and keeps the effect table, its Markdown (as
/// `<spec>.md` holds it, for printing) and the comparison in `out`.
pub fn write(
    spec: &Spec,
    analysis: EffectAnalysis,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    let name = &spec.name;
    for f in &analysis.figures {
        draw_figures(spec, f, dir, out)?;
    }
    if spec.kind == Kind::Curves {
        let bars: Vec<ThresholdRow> = analysis
            .figures
            .iter()
            .flat_map(|f| f.thresholded.iter().flatten().cloned())
            .collect();
        out.write(
            dir.join(format!("{name}-b-thresholded.csv")),
            &export::thresholded_csv(&bars),
        )?;
    }
    out.write(
        dir.join(format!("{name}-robust.md")),
        &analysis.robust.to_markdown(),
    )?;
    // A sweep over sets would draw one figure per set: its robust table has them all.
    for c in spec.conditions.iter().filter(|c| c.set.is_none()) {
        poi_figure(spec, &c.name, &analysis.robust, dir, out)?;
    }
    out.write(
        dir.join(format!("{name}-robust.csv")),
        &analysis.robust.to_csv(),
    )?;
    let table = &analysis.table;
    let md = match axis_note(spec.step_axis) {
        Some(note) => format!("{note}\n\n{}", table.to_markdown()),
        None => table.to_markdown(),
    };
    out.write(dir.join(format!("{name}.md")), &md)?;
    out.table_markdown = Some(md);
    out.write(dir.join(format!("{name}.csv")), &table.to_csv())?;
    out.write(dir.join(format!("{name}.tex")), &table.to_latex())?;
    out.write(
        dir.join(format!("{name}-divergence.md")),
        &divergence::to_markdown(&analysis.divergence),
    )?;
    if let Some(cmp) = &analysis.comparison {
        let corrected = crate::paper::corrected::corrected(cmp, &analysis.robust);
        out.write(
            dir.join(format!("{name}-vs-paper.md")),
            &format!(
                "{}{}",
                cmp.to_markdown(),
                crate::paper::corrected::to_markdown(&corrected)
            ),
        )?;
        out.write(dir.join(format!("{name}-vs-paper.csv")), &cmp.to_csv())?;
        let title = format!("{name} against the paper's Table 3");
        out.plot(dir.join(format!("{name}-vs-paper.svg")), |path| {
            plot::agreement(path, &title, cmp)
        })?;
    }
    if let Some(sets) = &analysis.sets {
        write_sets(spec, sets, dir, out)?;
    }
    if let Some(agents) = &analysis.capacity {
        out.write(
            dir.join(format!("{name}-capacity.md")),
            &crate::capacity::to_markdown(agents),
        )?;
        out.write(
            dir.join(format!("{name}-capacity.csv")),
            &crate::capacity::to_csv(agents),
        )?;
    }
    if let Some(sweep) = &analysis.teachers {
        out.write(
            dir.join(format!("{name}-teachers.md")),
            &sweep.to_markdown(),
        )?;
        out.write(dir.join(format!("{name}-teachers.csv")), &sweep.to_csv())?;
        for condition in sweep.conditions() {
            let (threshold, series) = sweep.series(condition);
            let at = match threshold {
                Threshold::Best => "best over the run".to_owned(),
                t => format!("up to {} %", t.label()),
            };
            let title = format!("{condition}: each L against L = 0 per teacher ({at})");
            out.plot(
                dir.join(format!("{name}-teachers-{condition}.svg")),
                |path| plot::effect_by_teacher(path, &title, &sweep.teachers, &series),
            )?;
        }
    }
    if let Some(spending) = &analysis.budgets {
        out.write(
            dir.join(format!("{name}-budgets.md")),
            &crate::budgets::to_markdown(spending),
        )?;
        out.write(
            dir.join(format!("{name}-budgets.csv")),
            &crate::budgets::to_csv(spending),
        )?;
    }
    out.comparison = analysis.comparison.clone();
    out.table = Some(analysis.table.clone());
    out.effects = Some(analysis);
    Ok(())
}

/// The sets table, the conclusions across sets and the paper cells' agreement across sets.
fn sets_analysis(
    spec: &Spec,
    effects: &EffectTable,
    set_groups: &[(String, Vec<Group>)],
    late: &[(String, Vec<GroupDivergence>)],
    comparison: Option<&PaperComparison>,
) -> Result<SetsAnalysis, AnalysisError> {
    let mut table = SetsTable::default();
    for (label, groups) in set_groups {
        let lates = &late
            .iter()
            .find(|(c, _)| c == label)
            .expect("every condition has its divergence")
            .1;
        let set = plan(spec, label)
            .set
            .as_ref()
            .expect("set groups are of set labels");
        table.add(label, set, groups, lates, comparison)?;
    }
    let baseline = spec.schedules[0].key.label();
    let highest = (spec.schedules.len() > 1)
        .then(|| spec.schedules.last().expect("more than one").key.label());
    let conclusions = highest
        .is_some()
        .then(|| conclusions_across_sets(&table, effects));
    let cells = comparison
        .filter(|_| highest.is_some())
        .map(|cmp| PaperComparison {
            rows: cmp
                .rows
                .iter()
                .filter(|r| {
                    spec.condition(&r.condition)
                        .is_some_and(|c| c.set.is_some())
                })
                .cloned()
                .collect(),
        })
        .filter(|only_sets| !only_sets.rows.is_empty())
        .map(|only_sets| cell_agreement(&only_sets));
    Ok(SetsAnalysis {
        table,
        baseline,
        highest,
        conclusions,
        cells,
    })
}

/// `<spec>-sets.md` / `.csv` (one row per set), `<spec>-sets-conclusions.*`,
/// `<spec>-sets-verdicts.*` (each conclusion's verdict per set), `<spec>-sets-cells.md` (each
/// paper cell's share of agreeing sets), `<spec>-sets-objective.svg` (the search's
/// objective against the baseline's rise after the best) and, with more than one L,
/// `<spec>-sets-overview.svg` (per set its agreement with Table 3 and its diverged agents at
/// the baseline and the highest L).
fn write_sets(
    spec: &Spec,
    sets: &SetsAnalysis,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    let name = &spec.name;
    let table = &sets.table;
    out.write(
        dir.join(format!("{name}-sets.md")),
        &table.to_markdown(&sets.baseline, sets.highest.as_deref()),
    )?;
    out.write(dir.join(format!("{name}-sets.csv")), &table.to_csv())?;
    if let Some(across) = &sets.conclusions {
        out.write(
            dir.join(format!("{name}-sets-conclusions.md")),
            &conclusions::to_markdown(across),
        )?;
        out.write(
            dir.join(format!("{name}-sets-conclusions.csv")),
            &conclusions::to_csv(across),
        )?;
        let labels =
            |c: &str| -> Vec<String> { table.rows_of(c).iter().map(|r| r.label.clone()).collect() };
        out.write(
            dir.join(format!("{name}-sets-verdicts.md")),
            &conclusions::verdicts_to_markdown(across, labels),
        )?;
        out.write(
            dir.join(format!("{name}-sets-verdicts.csv")),
            &conclusions::verdicts_to_csv(across, labels),
        )?;
    }
    if let Some(cells) = &sets.cells {
        out.write(
            dir.join(format!("{name}-sets-cells.md")),
            &cell_agreement_markdown(cells),
        )?;
    }
    let series: Vec<plot::ScatterSeries> = table
        .conditions()
        .into_iter()
        .map(|c| {
            // The searched sets: a set from a file has no objective to plot against.
            let rows: Vec<_> = table.searched(c).collect();
            plot::ScatterSeries {
                label: c.to_owned(),
                points: rows
                    .iter()
                    .map(|(r, objective)| (*objective, 100.0 * r.baseline.rise.mean))
                    .collect(),
                marked: rows
                    .iter()
                    .enumerate()
                    .filter(|(_, (r, _))| r.baseline.diverged > 0)
                    .map(|(i, _)| i)
                    .collect(),
            }
        })
        .collect();
    let title = format!(
        "{name}: each set's search objective and late rise at L = {}",
        sets.baseline
    );
    out.plot(dir.join(format!("{name}-sets-objective.svg")), |path| {
        plot::scatter(
            path,
            &title,
            "search objective (validation positioning error, goal radii)",
            "mean rise after the best (percentage points)",
            "a diverged agent",
            &series,
        )
    })?;
    let Some(highest) = &sets.highest else {
        return Ok(());
    };
    let rows: Vec<plot::SetOverview> = table
        .rows
        .iter()
        .filter_map(|r| {
            Some(plot::SetOverview {
                condition: r.info.condition.clone(),
                label: r.label.clone(),
                agreement: r.agreement,
                baseline: plot::SetDivergence::of(&r.baseline),
                highest: plot::SetDivergence::of(r.highest.as_ref()?),
            })
        })
        .collect();
    let title = format!("{name}: agreement with Table 3 and late divergence, set by set");
    out.plot(dir.join(format!("{name}-sets-overview.svg")), |path| {
        plot::sets_overview(path, &title, &sets.baseline, highest, &rows)
    })
}

/// Each of the paper's conclusions over the sets of each condition of `table`, every set's
/// evidence its rows of `effects` and its late divergence.
fn conclusions_across_sets(
    table: &SetsTable,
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
                    baseline_learned: conclusions::Learned::of(&r.baseline),
                    highest: r.highest.as_ref().map(conclusions::Learned::of),
                }),
                band: None,
            })
            .collect();
        out.extend(conclusions::across_sets(cond, &evidence));
    }
    out
}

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
        .map(|s| s.key.label())
        .collect();
    let thresholds = first_appearance(cells.iter().map(|c| c.threshold.as_str()));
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

/// What figures (a) and (b) of one condition show: the mean curves, and at each threshold
/// every schedule's mean best failure rate with its comparison against L = 0.
fn condition_figures(
    condition: &str,
    thresholds: &[f64],
    groups: &[Group],
) -> Result<ConditionFigures, AnalysisError> {
    let mut rows = Vec::new();
    for threshold in Threshold::rows(thresholds) {
        if let Outcome::Reached {
            reference_steps,
            comparisons,
            per_group,
            ..
        } = thresholded(groups, 0, threshold)?
        {
            let mut rows_of_threshold = Vec::new();
            let mut significance = vec![None];
            significance.extend(comparisons.iter().map(|c| {
                Some((
                    c.test.p_value,
                    c.test.p_value < 0.05 && c.mean_difference > 0.0,
                ))
            }));
            for ((g, s), sig) in groups.iter().zip(&per_group).zip(&significance) {
                rows_of_threshold.push(ThresholdRow {
                    condition: condition.to_owned(),
                    threshold: threshold.label(),
                    reference_steps,
                    schedule: g.label.clone(),
                    mean_best_failure_rate: s.mean,
                    sem: s.sem,
                    p_value: sig.map(|(p, _)| p),
                    detrimental: sig.map(|(_, d)| d),
                });
            }
            rows.push(rows_of_threshold);
        }
    }
    let curves = groups
        .iter()
        .map(|g| Ok((g.label.clone(), MeanCurve::of(&g.curves)?)))
        .collect::<Result<_, AnalysisError>>()?;
    Ok(ConditionFigures {
        condition: condition.to_owned(),
        curves,
        thresholded: rows,
    })
}

/// Draws figures (a) and (b) of one condition.
fn draw_figures(
    spec: &Spec,
    f: &ConditionFigures,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    // Every threshold reached has one row per schedule (so a first row).
    let per_threshold: Vec<(&ThresholdRow, &Vec<ThresholdRow>)> = f
        .thresholded
        .iter()
        .filter_map(|rows| Some((rows.first()?, rows)))
        .collect();
    let markers: Vec<(String, f64)> = per_threshold
        .iter()
        .filter_map(|(first, _)| first.reference_steps.map(|s| (first.threshold.clone(), s)))
        .collect();
    let series_b: Vec<ThresholdSeries> = per_threshold
        .iter()
        .map(|(first, rows)| ThresholdSeries {
            label: first.threshold.clone(),
            mean: rows.iter().map(|r| r.mean_best_failure_rate).collect(),
            sem: rows.iter().map(|r| r.sem).collect(),
            significance: rows.iter().map(|r| r.p_value.zip(r.detrimental)).collect(),
        })
        .collect();
    let series_a = curve_series(&f.curves);
    out.plot(dir.join(format!("{}-a-evolution.svg", spec.name)), |path| {
        plot::evolution(
            path,
            &format!("{}: failure-rate evolution", f.condition),
            axis_title(spec.step_axis),
            &series_a,
            &markers,
        )
    })?;
    let labels: Vec<String> = f.curves.iter().map(|(label, _)| label.clone()).collect();
    out.plot(
        dir.join(format!("{}-b-thresholded.svg", spec.name)),
        |path| {
            plot::thresholded(
                path,
                &format!("{}: time-thresholded failure rates", f.condition),
                &labels,
                &series_b,
            )
        },
    )
}
