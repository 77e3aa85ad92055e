//! The `complexity` kind: relative task complexity (Discussion, Fig. 9 of the paper). Untrained
//! agents (no policy updates) are run on the training set with each L; the failure rate with
//! L, relative to L = 0, is how much of the task the teacher leaves. The figure marks each
//! condition's best and detrimental L from the learning experiments of the same scale.

use super::{AnalysisError, ConditionRuns, Outputs, plan};
use crate::plot;
use feedfreq_bench_harness::grid::ScheduleKey;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_stats::{Summary, rank_sum};
use std::fmt::Write as _;
use std::path::Path;

/// One condition and L: the untrained agents' training-set failure rate.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplexityRow {
    pub condition: String,
    pub schedule: ScheduleKey,
    pub mean: f64,
    pub sem: f64,
    /// `mean` over L = 0's mean.
    pub relative: f64,
    /// Two-sided rank-sum test against L = 0.
    pub p_value: f64,
}

/// What a complexity spec computes: its rows in condition and schedule order, and per
/// condition the figure's line with the marks from the learning experiments.
#[derive(Debug)]
pub struct ComplexityTable {
    pub rows: Vec<ComplexityRow>,
    pub series: Vec<plot::ComplexitySeries>,
    /// The conditions whose marks were found (table3, else `fig-<condition>`).
    pub marked: Vec<String>,
}

/// The rows and marks of `runs`; `dir` is the spec's result folder, beside which the learning
/// experiments' effect tables of the same scale are looked for.
pub fn compute(
    spec: &Spec,
    runs: &[ConditionRuns],
    dir: &Path,
) -> Result<ComplexityTable, AnalysisError> {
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
    let mut table = ComplexityTable {
        rows: Vec::new(),
        series: Vec::new(),
        marked: Vec::new(),
    };
    for cr in runs {
        let rates: Vec<Vec<f64>> = cr
            .groups
            .iter()
            .map(|(_, rs)| rs.iter().map(|r| r.epochs[0].train_failure_rate).collect())
            .collect();
        let base = Summary::of(&rates[0])?;
        let mut relative = Vec::new();
        for ((key, _), r) in cr.groups.iter().zip(&rates) {
            let s = Summary::of(r)?;
            let row = ComplexityRow {
                condition: cr.condition.clone(),
                schedule: key.clone(),
                mean: s.mean,
                sem: s.sem,
                relative: s.mean / base.mean,
                p_value: rank_sum(r, &rates[0])?.p_value,
            };
            relative.push(row.relative);
            table.rows.push(row);
        }
        // The paper compares with the best L at one early threshold per condition.
        let at = plan(spec, &cr.condition)
            .thresholds
            .first()
            .map(|t| t * 100.0);
        let (best, detrimental) = match marks_of(&cr.condition) {
            Some(m) => {
                table.marked.push(cr.condition.clone());
                let keys: Vec<ScheduleKey> = cr.groups.iter().map(|(k, _)| k.clone()).collect();
                learning_marks(&m, &cr.condition, &keys, at)
            }
            None => (None, Vec::new()),
        };
        table.series.push(plot::ComplexitySeries {
            condition: cr.condition.clone(),
            relative,
            best,
            detrimental,
        });
    }
    Ok(table)
}

impl ComplexityTable {
    /// `<spec>.md`: the rows and where the figure's marks come from.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from(
            "| condition | L | untrained training-set failure rate | relative to L = 0 | p (vs L = 0) |\n|---|---|---|---|---|\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                md,
                "| {} | {} | {:.4} ± {:.4} | {:.3} | {:.3e} |",
                r.condition, r.schedule, r.mean, r.sem, r.relative, r.p_value
            );
        }
        if self.marked.is_empty() {
            md.push_str("\nNo table3 or fig-<condition> results of the same scale beside these: the figure has no best/detrimental marks.\n");
        } else {
            let _ = writeln!(
                md,
                "\nFigure marks for {} (from table3, else fig-<condition>, of the same scale): filled circle = the L with the lowest mean thresholded failure rate at the condition's threshold in [thresholds] (the \"best\" row where none is given; L = 0 when no L beats it), red cross = L significantly detrimental at some threshold.",
                self.marked.join(", ")
            );
        }
        md
    }

    /// `<spec>.csv`, read back by the schedules kind's initial-L heuristic.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from(
            "condition,ask_likelihood,train_failure_rate_mean,train_failure_rate_sem,relative,p_value\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{}",
                r.condition, r.schedule, r.mean, r.sem, r.relative, r.p_value
            );
        }
        csv
    }
}

/// Writes `<spec>.md`, `<spec>.csv` and the figure `<spec>.svg`.
pub fn write(
    spec: &Spec,
    table: &ComplexityTable,
    dir: &Path,
    out: &mut Outputs,
) -> Result<(), AnalysisError> {
    out.write(dir.join(format!("{}.md", spec.name)), &table.to_markdown())?;
    out.write(dir.join(format!("{}.csv", spec.name)), &table.to_csv())?;
    let labels: Vec<String> = spec.schedules.iter().map(|s| s.key.label()).collect();
    out.plot(dir.join(format!("{}.svg", spec.name)), |path| {
        plot::complexity(path, &labels, &table.series)
    })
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

/// From an effect table's CSV (table3's or a figure's): the index (in `schedules`) of the
/// condition's best L at the threshold `at` (percent; the "best" row if `None`): the most
/// negative effect against L = 0, or L = 0 itself if no L beats it; and of every L
/// significantly detrimental at some threshold. Rows that do not parse are skipped.
fn learning_marks(
    csv: &str,
    condition: &str,
    schedules: &[ScheduleKey],
    at: Option<f64>,
) -> (Option<usize>, Vec<usize>) {
    let index = |l: &str| {
        let key = ScheduleKey::parse(l);
        schedules.iter().position(|k| *k == key)
    };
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
        let groups: Vec<ScheduleKey> = ["0", "0.5", "0.99"]
            .into_iter()
            .map(ScheduleKey::parse)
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
}
