//! A sweep of teachers (`[[teachers]]`; Discussion, "Future work": advice quality and feedback
//! budgets): each L's effect against L = 0 *under the same teacher*, read across the teachers
//! of the sweep, so that one sees under which teacher an L's benefit vanishes and under which
//! it turns into harm.

use crate::table_order::first_appearance;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_stats::effect_table::{Cell, EffectTable};
use feedfreq_stats::threshold::Threshold;
use std::fmt::Write as _;

/// One condition, threshold and L across the teachers.
#[derive(Clone, Debug, PartialEq)]
pub struct TeacherRow {
    /// The condition (or set label) without the teacher.
    pub condition: String,
    /// The threshold (or "best").
    pub threshold: Threshold,
    /// The L label.
    pub label: String,
    /// Per teacher in spec order: the cell (`None`: the threshold is not reached under it).
    pub cells: Vec<Option<Cell>>,
}

impl TeacherRow {
    /// Index of the first teacher under which the L is significantly detrimental.
    pub fn harm_from(&self) -> Option<usize> {
        self.cells
            .iter()
            .position(|c| c.as_ref().is_some_and(Cell::detrimental))
    }

    /// Whether the L is significantly better than L = 0 under teacher `t` (spec order).
    pub fn helps_under(&self, t: usize) -> bool {
        self.cells
            .get(t)
            .and_then(Option::as_ref)
            .is_some_and(|c| c.significant() && c.effect_pp < 0.0)
    }

    /// Whether the L is significantly beneficial under the first teacher, and if so the index
    /// of the first teacher under which it no longer is (`None`: it stays beneficial).
    pub fn benefit_lost_at(&self) -> Option<Option<usize>> {
        (!self.cells.is_empty() && self.helps_under(0))
            .then(|| (0..self.cells.len()).find(|&t| !self.helps_under(t)))
    }
}

/// The effect table of a sweep read across its teachers.
#[derive(Clone, Debug, PartialEq)]
pub struct TeacherSweep {
    /// The teachers' labels, in spec order.
    pub teachers: Vec<String>,
    /// One row per condition, threshold and L.
    pub rows: Vec<TeacherRow>,
}

/// The sweep of `spec`'s `[[teachers]]` in `table`, or `None` if the spec has none.
pub fn sweep(spec: &Spec, table: &EffectTable) -> Option<TeacherSweep> {
    let of = || spec.conditions.iter().filter_map(|c| c.teacher_of.as_ref());
    let teachers: Vec<String> = first_appearance(of().map(|(_, t)| t.clone()));
    let bases: Vec<&str> = first_appearance(of().map(|(b, _)| b.as_str()));
    if teachers.is_empty() {
        return None;
    }
    let mut rows = Vec::new();
    for base in bases {
        let entry = |teacher: &str| {
            spec.conditions.iter().find(|c| {
                c.teacher_of
                    .as_ref()
                    .is_some_and(|(b, t)| b == base && t == teacher)
            })
        };
        let Some(first) = entry(&teachers[0]) else {
            continue;
        };
        for threshold in Threshold::rows(&first.thresholds) {
            for label in &table.columns {
                let cells = teachers
                    .iter()
                    .map(|t| {
                        let name = &entry(t)?.name;
                        let row = table
                            .rows
                            .iter()
                            .find(|r| r.condition == *name && r.threshold == threshold)?;
                        row.cells
                            .as_ref()?
                            .iter()
                            .find(|c| c.label == *label)
                            .cloned()
                    })
                    .collect();
                rows.push(TeacherRow {
                    condition: base.to_owned(),
                    threshold,
                    label: label.clone(),
                    cells,
                });
            }
        }
    }
    Some(TeacherSweep { teachers, rows })
}

/// A cell as Table 3 prints it: `-` when not significant, bold when detrimental.
fn cell_text(cell: &Option<Cell>) -> String {
    match cell {
        None => "not reached".into(),
        Some(c) if !c.significant() => "-".into(),
        Some(c) if c.detrimental() => format!("**{:+.2}{}**", c.effect_pp, c.marker()),
        Some(c) => format!("{:.2}{}", c.effect_pp, c.marker()),
    }
}

impl TeacherSweep {
    /// `<spec>-teachers.md`.
    pub fn to_markdown(&self) -> String {
        let mut s = String::from(
            "Each L against L = 0 under the same teacher: difference of means of the thresholded \
             failure rates in percentage points, as in Table 3 (◆ p < 0.05, ★ p < 0.001, \
             two-sided rank-sum test; **bold**: significantly detrimental; -: not significant). \
             Benefit lost at: the first teacher (in the sweep's order) under which an L that is \
             significantly better than L = 0 under the first teacher no longer is; harm from: \
             the first teacher under which it is significantly worse.\n\n| condition | failure \
             rate (%) | L |",
        );
        for t in &self.teachers {
            let _ = write!(s, " {t} |");
        }
        s.push_str(" benefit lost at | harm from |\n|---|---|---|");
        s.push_str(&"---|".repeat(self.teachers.len() + 2));
        s.push('\n');
        for r in &self.rows {
            let _ = write!(
                s,
                "| {} | {} | {} |",
                r.condition,
                r.threshold.label(),
                r.label
            );
            for c in &r.cells {
                let _ = write!(s, " {} |", cell_text(c));
            }
            let lost = match r.benefit_lost_at() {
                None => "no benefit".to_owned(),
                Some(None) => "never".to_owned(),
                Some(Some(i)) => self.teachers[i].clone(),
            };
            let harm = r
                .harm_from()
                .map_or_else(|| "never".to_owned(), |i| self.teachers[i].clone());
            let _ = writeln!(s, " {lost} | {harm} |");
        }
        s
    }

    /// `<spec>-teachers.csv`: one row per condition, teacher, threshold and L.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "condition,teacher,threshold_percent,ask_likelihood,effect_pp,p_value,detrimental\n",
        );
        for r in &self.rows {
            for (t, c) in self.teachers.iter().zip(&r.cells) {
                let (effect, p, bad) = c.as_ref().map_or_else(
                    || (String::new(), String::new(), String::new()),
                    |c| {
                        (
                            c.effect_pp.to_string(),
                            c.p_value.to_string(),
                            c.detrimental().to_string(),
                        )
                    },
                );
                let _ = writeln!(
                    s,
                    "{},{t},{},{},{effect},{p},{bad}",
                    r.condition,
                    r.threshold.label(),
                    r.label
                );
            }
        }
        s
    }

    /// The conditions of the sweep, in order.
    pub fn conditions(&self) -> Vec<&str> {
        first_appearance(self.rows.iter().map(|r| r.condition.as_str()))
    }

    /// The figure's lines for `condition`, one per L, at its first threshold (in table order)
    /// that every teacher's agents reach ("best" if there is none).
    pub fn series(&self, condition: &str) -> (Threshold, Vec<crate::plot::TeacherSeries>) {
        let first = self
            .rows
            .iter()
            .find(|r| r.condition == condition && r.cells.iter().all(Option::is_some))
            .map_or(Threshold::Best, |r| r.threshold);
        let series = self
            .rows
            .iter()
            .filter(|r| r.condition == condition && r.threshold == first)
            .map(|r| crate::plot::TeacherSeries {
                label: r.label.clone(),
                points: r
                    .cells
                    .iter()
                    .map(|c| c.as_ref().map(|c| (c.effect_pp, c.significant())))
                    .collect(),
            })
            .collect();
        (first, series)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(cells: &[Option<(f64, f64)>]) -> TeacherRow {
        TeacherRow {
            condition: "nao2".into(),
            threshold: Threshold::Best,
            label: "0.5".into(),
            cells: cells
                .iter()
                .map(|c| {
                    c.map(|(effect_pp, p_value)| Cell {
                        label: "0.5".into(),
                        effect_pp,
                        p_value,
                    })
                })
                .collect(),
        }
    }

    #[test]
    fn benefit_and_harm_are_read_across_the_teachers() {
        // Helps under the first two teachers, not significant under the third, harms at the fourth.
        let r = row(&[
            Some((-3.0, 0.0005)),
            Some((-2.0, 0.01)),
            Some((1.0, 0.4)),
            Some((4.0, 0.01)),
        ]);
        assert_eq!(r.benefit_lost_at(), Some(Some(2)));
        assert_eq!(r.harm_from(), Some(3));
        let stays = row(&[Some((-3.0, 0.001)), Some((-1.0, 0.04))]);
        assert_eq!(stays.benefit_lost_at(), Some(None));
        assert_eq!(stays.harm_from(), None);
        // No benefit under the first teacher; not reached counts as no benefit.
        assert_eq!(row(&[Some((-3.0, 0.2)), None]).benefit_lost_at(), None);
        assert_eq!(row(&[None]).benefit_lost_at(), None);
        // A budget sweep is no ordered degradation: lost under a small budget, helping again
        // under a larger one.
        let again = row(&[Some((-3.0, 0.001)), None, Some((-2.5, 0.01))]);
        assert_eq!(again.benefit_lost_at(), Some(Some(1)));
        assert_eq!(
            (0..4).map(|t| again.helps_under(t)).collect::<Vec<_>>(),
            [true, false, true, false]
        );
        let sweep = TeacherSweep {
            teachers: vec!["ideal".into(), "e0.1".into(), "e0.2".into(), "e0.3".into()],
            rows: vec![r],
        };
        let md = sweep.to_markdown();
        assert!(
            md.contains("| nao2 | best | 0.5 | -3.00★ | -2.00◆ | - | **+4.00◆** | e0.2 | e0.3 |"),
            "{md}"
        );
        let csv = sweep.to_csv();
        assert_eq!(csv.lines().count(), 1 + 4);
        assert!(csv.contains("nao2,e0.3,best,0.5,4,0.01,true"), "{csv}");
    }
}
