//! The `schedules` kind: schedules of L (the paper's adaptive KUKA 2 DoF schedule, the
//! proficiency-driven one, fixed L) compared by the area under their mean failure-rate curve
//! over cumulative steps; where the spec gives thresholds, each schedule that is not a fixed L
//! against the best fixed L (thresholded as Table 3); with a `complexity_band`, the L the
//! paper's initial-L heuristic would pick from `fig-complexity` and where it ranks.

use super::{AnalysisError, ConditionRuns, Outputs, curve_series, plan};
use crate::plot;
use feedfreq_bench_harness::grid::ScheduleKey;
use feedfreq_bench_harness::spec::{ScheduleEntry, Spec, axis_title};
use feedfreq_stats::{Group, MeanCurve, Outcome, Threshold, thresholded};
use feedfreq_teacher::AskLikelihood;
use std::fmt::Write as _;
use std::path::Path;

/// One schedule of one condition: the area under its mean curve up to the step count every
/// schedule of the condition reaches.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaRow {
    /// The condition.
    pub condition: String,
    /// The schedule.
    pub schedule: ScheduleKey,
    /// Area under the mean curve (failure rate × steps) up to `common_steps`.
    pub area: f64,
    /// The smallest final mean step count of the condition's schedules.
    pub common_steps: f64,
    /// The mean curve's last failure rate.
    pub final_failure_rate: f64,
    /// The mean curve's last step count.
    pub final_steps: f64,
}

/// One row of the comparison with the best fixed L.
#[derive(Clone, Debug, PartialEq)]
pub enum AgainstBest {
    /// No schedule's mean curve reaches the threshold.
    NotReached {
        /// The condition.
        condition: String,
        /// The threshold's label.
        threshold: String,
    },
    /// A schedule that is not a fixed L against the best fixed L.
    Compared {
        /// The condition.
        condition: String,
        /// The threshold's label.
        threshold: String,
        /// The fixed L with the lowest mean thresholded failure rate, and that mean.
        best: String,
        /// The best fixed L's mean thresholded failure rate.
        best_mean: f64,
        /// The schedule compared.
        schedule: String,
        /// Its mean minus the best fixed L's (fraction).
        mean_difference: f64,
        /// Two-sided rank-sum p-value against the best fixed L.
        p_value: f64,
    },
}

/// The initial-L heuristic for one condition.
#[derive(Clone, Debug, PartialEq)]
pub struct BandRow {
    /// The condition.
    pub condition: String,
    /// The L picked, its relative complexity and its rank by area among the fixed L (`None`
    /// without `fig-complexity` results).
    pub chosen: Option<(AskLikelihood, f64, Option<usize>)>,
    /// The fixed L with the smallest area.
    pub best_fixed: Option<ScheduleKey>,
    /// Each schedule that is not a fixed L, with its rank among the fixed L.
    pub others: Vec<(ScheduleKey, usize)>,
}

/// What a schedules spec computes.
#[derive(Debug)]
pub struct ScheduleComparison {
    /// Every schedule's area, condition by condition.
    pub areas: Vec<AreaRow>,
    /// Every condition and threshold: each schedule that is not a fixed L against the best fixed L.
    pub against_best: Vec<AgainstBest>,
    /// The band and its rows, with the spec's `complexity_band`.
    pub band: Option<([f64; 2], Vec<BandRow>)>,
    /// Number of fixed L among the schedules.
    pub fixed: usize,
    /// The scale `fig-complexity` was read at.
    pub scale: &'static str,
    /// Per condition, each schedule's mean curve under its label (the figures).
    pub curves: Vec<(String, Vec<(String, MeanCurve)>)>,
}

/// Areas, the comparison with the best fixed L and the heuristic (which reads
/// `fig-complexity` beside the spec's folder `dir`).
pub fn compute(
    spec: &Spec,
    runs: &[ConditionRuns],
    dir: &Path,
) -> Result<ScheduleComparison, AnalysisError> {
    let mut result = ScheduleComparison {
        areas: Vec::new(),
        against_best: Vec::new(),
        band: None,
        fixed: spec.schedules.iter().filter(|s| s.is_fixed()).count(),
        scale: spec.scale.name(),
        curves: Vec::new(),
    };
    for cr in runs {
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
        for ((key, _), m) in cr.groups.iter().zip(&means) {
            result.areas.push(AreaRow {
                condition: cr.condition.clone(),
                schedule: key.clone(),
                area: m.area_up_to(common),
                common_steps: common,
                final_failure_rate: m.mean.last().copied().unwrap_or(f64::NAN),
                final_steps: m.steps.last().copied().unwrap_or(f64::NAN),
            });
        }
        if !plan(spec, &cr.condition).thresholds.is_empty() {
            result
                .against_best
                .extend(against_best_fixed(spec, &cr.condition, &groups)?);
        }
        let labels = groups.iter().map(|g| g.label.clone());
        result
            .curves
            .push((cr.condition.clone(), labels.zip(means).collect()));
    }
    if let Some(band) = spec.complexity_band {
        let rows = band_rows(spec, dir, band, runs, &result.areas);
        result.band = Some((band, rows));
    }
    Ok(result)
}

const AGAINST_BEST_HEADER: &str = "\nEach schedule that is not a fixed L against the best fixed L at each threshold: thresholded failure rates as in Table 3 (each agent's best failure rate up to the step where the first mean curve reaches the threshold; \"best\": over the whole run), the fixed L with the lowest mean as the baseline, two-sided rank-sum test. worse / better: p < 0.05.\n\n| condition | threshold (%) | best fixed L (mean %) | schedule | difference (points) | p | verdict |\n|---|---|---|---|---|---|---|\n";

impl ScheduleComparison {
    /// `<spec>.md`: areas, then the comparison with the best fixed L and the heuristic where
    /// the spec asks for them.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from(
            "| condition | schedule | area under the mean failure-rate curve up to the common step count | common step count | final mean failure rate | final mean steps |\n|---|---|---|---|---|---|\n",
        );
        for r in &self.areas {
            let _ = writeln!(
                md,
                "| {} | {} | {:.1} | {:.0} | {:.4} | {:.0} |",
                r.condition,
                r.schedule,
                r.area,
                r.common_steps,
                r.final_failure_rate,
                r.final_steps
            );
        }
        md.push_str(
            "\nArea: trapezoid rule over cumulative steps (linear axis) from the first evaluation up to the smallest final step count of the schedules; lower is better.\n",
        );
        if !self.against_best.is_empty() {
            md.push_str(AGAINST_BEST_HEADER);
            for row in &self.against_best {
                match row {
                    AgainstBest::NotReached {
                        condition,
                        threshold,
                    } => {
                        let _ = writeln!(
                            md,
                            "| {condition} | {threshold} | not reached by any schedule | | | | |"
                        );
                    }
                    AgainstBest::Compared {
                        condition,
                        threshold,
                        best,
                        best_mean,
                        schedule,
                        mean_difference,
                        p_value,
                    } => {
                        let verdict = match (*p_value < 0.05, *mean_difference > 0.0) {
                            (true, true) => "worse",
                            (true, false) => "better",
                            (false, _) => "not significant",
                        };
                        let _ = writeln!(
                            md,
                            "| {condition} | {threshold} | {best} ({:.2}) | {schedule} | {:+.2} | {p_value:.3} | {verdict} |",
                            best_mean * 100.0,
                            mean_difference * 100.0,
                        );
                    }
                }
            }
        }
        if let Some((band, rows)) = &self.band {
            let _ = write!(
                md,
                "\nThe paper's heuristic, automated: the L whose relative task complexity (fig-complexity, {} scale) lies in [{}, {}], nearest its middle; rank = place by area among the {} fixed L (1 = smallest area).\n\n| condition | complexity-chosen L | its relative complexity | its rank | best fixed L by area | rank of each other schedule |\n|---|---|---|---|---|---|\n",
                self.scale, band[0], band[1], self.fixed
            );
            for r in rows {
                let (l, rel, rank) = match r.chosen {
                    Some((l, rel, rank)) => (
                        l.to_string(),
                        format!("{rel:.3}"),
                        rank.map_or("-".to_owned(), |r| r.to_string()),
                    ),
                    None => (
                        "no fig-complexity results".to_owned(),
                        "-".to_owned(),
                        "-".to_owned(),
                    ),
                };
                let best = r.best_fixed.as_ref().map_or("-".to_owned(), |b| b.label());
                let others: Vec<String> = r
                    .others
                    .iter()
                    .map(|(key, rank)| format!("{key}: {rank}"))
                    .collect();
                let _ = writeln!(
                    md,
                    "| {} | {l} | {rel} | {rank} | {best} | {} |",
                    r.condition,
                    others.join(", ")
                );
            }
        }
        md
    }
}

/// Writes each condition's figure `<spec>-<condition>.svg` and `<spec>.md`.
pub fn write(
    spec: &Spec,
    result: &ScheduleComparison,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    for (condition, curves) in &result.curves {
        let series = curve_series(curves);
        let title = format!("{condition}: schedules");
        out.plot(dir.join(format!("{}-{condition}.svg", spec.name)), |path| {
            plot::evolution(path, &title, axis_title(spec.step_axis), &series, &[])
        })?;
    }
    out.write(dir.join(format!("{}.md", spec.name)), &result.to_markdown())
}

/// At each of `condition`'s thresholds (and "best"), every schedule that is not a fixed L
/// against the fixed L whose thresholded failure rates have the lowest mean.
fn against_best_fixed(
    spec: &Spec,
    condition: &str,
    groups: &[Group],
) -> Result<Vec<AgainstBest>, AnalysisError> {
    let fixed: Vec<bool> = spec.schedules.iter().map(ScheduleEntry::is_fixed).collect();
    let mut rows = Vec::new();
    for threshold in Threshold::rows(&plan(spec, condition).thresholds) {
        let Outcome::Reached { per_group, .. } = thresholded(groups, 0, threshold)? else {
            rows.push(AgainstBest::NotReached {
                condition: condition.to_owned(),
                threshold: threshold.label(),
            });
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
            rows.push(AgainstBest::Compared {
                condition: condition.to_owned(),
                threshold: threshold.label(),
                best: groups[best].label.clone(),
                best_mean: per_group[best].mean,
                schedule: c.label.clone(),
                mean_difference: c.mean_difference,
                p_value: c.test.p_value,
            });
        }
    }
    Ok(rows)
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
/// L = 0), and where that L and each schedule that is not a fixed L rank among the fixed L by
/// area (1 = smallest).
fn band_rows(
    spec: &Spec,
    dir: &Path,
    band: [f64; 2],
    runs: &[ConditionRuns],
    areas: &[AreaRow],
) -> Vec<BandRow> {
    let file = dir.parent().and_then(|p| p.parent()).map(|r| {
        r.join("fig-complexity")
            .join(spec.scale.name())
            .join("fig-complexity.csv")
    });
    let complexities: Vec<(String, ScheduleKey, f64)> = file
        .as_ref()
        .and_then(|f| std::fs::read_to_string(f).ok())
        .map(|text| {
            csv::Reader::from_reader(text.as_bytes())
                .deserialize::<ComplexityCsvRow>()
                .filter_map(Result::ok)
                .map(|r| {
                    (
                        r.condition,
                        ScheduleKey::parse(&r.ask_likelihood),
                        r.relative,
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let mut rows = Vec::new();
    for cr in runs {
        let condition = &cr.condition;
        let of_condition: Vec<&AreaRow> =
            areas.iter().filter(|a| a.condition == *condition).collect();
        let fixed: Vec<(&ScheduleKey, f64)> = spec
            .schedules
            .iter()
            .filter(|s| s.is_fixed())
            .filter_map(|s| {
                of_condition
                    .iter()
                    .find(|a| a.schedule == s.key)
                    .map(|a| (&a.schedule, a.area))
            })
            .collect();
        let rank = |area: f64| 1 + fixed.iter().filter(|(_, a)| *a < area).count();
        let best_fixed = fixed
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|b| b.0.clone());
        let chosen = complexities
            .iter()
            // L = 0 is the baseline the complexities are relative to, not a choice.
            .filter(|(c, key, _)| {
                c == condition
                    && key.fixed() != Some(AskLikelihood::ZERO)
                    && fixed.iter().any(|(k, _)| *k == key)
            })
            .map(|(_, key, relative)| (key, *relative));
        let chosen = crate::heuristic::pick(band, chosen).map(|(key, relative)| {
            let area = fixed.iter().find(|(k, _)| *k == key).map(|f| f.1);
            (key.fixed().expect("a fixed L"), relative, area.map(rank))
        });
        let others = of_condition
            .iter()
            .filter(|a| !fixed.iter().any(|(k, _)| **k == a.schedule))
            .map(|a| (a.schedule.clone(), rank(a.area)))
            .collect();
        rows.push(BandRow {
            condition: condition.clone(),
            chosen,
            best_fixed,
            others,
        });
    }
    rows
}
