//! When a feedback budget runs out (Discussion, "Future work": a fixed budget of feedback).
//!
//! A teacher with a `correction_budget` or `consultation_budget` is silent once the run has
//! used it up (`feedfreq_teacher::Imperfection`). Whether a budget helps depends on *when* it
//! is spent, so every sweep of teachers with budgets also says, per L, at which epoch each
//! agent's budget ran out: the first epoch after which the run's corrections (the mistakes the
//! teacher undid) or consultations add up to the budget. The epochs' counts are stored in
//! every run record, so this reads the records and trains nothing.

use crate::analysis::ConditionRuns;
use crate::table_order::first_appearance;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_bench_harness::store::RunRecord;
use feedfreq_teacher::{FeedbackCounts, Imperfection};
use std::fmt::Write as _;

/// The epoch (counted from 1) whose end first finds `teacher`'s budget spent in `record`
/// ([`Imperfection::is_spent`], the rule the teacher itself follows), or `None` if the run
/// never spent it.
pub fn spent_at(teacher: &Imperfection, record: &RunRecord) -> Option<u32> {
    let mut used = FeedbackCounts::default();
    record.epochs.iter().find_map(|e| {
        used.consultations += e.consultations;
        used.mistakes += e.mistakes;
        teacher.is_spent(used).then_some(e.epoch)
    })
}

/// One teacher's budget at one L: when each of its agents spent it.
#[derive(Clone, Debug, PartialEq)]
pub struct Spending {
    /// The condition without the teacher (`nao2`, `nao2@trial28`).
    pub condition: String,
    /// The teacher's label in the spec.
    pub teacher: String,
    /// The L's label (`0.5`, or a named schedule's).
    pub label: String,
    /// The agents at this L.
    pub agents: usize,
    /// The epoch each agent that used up its budget did so in, in seed order.
    pub spent: Vec<u32>,
}

impl Spending {
    /// Mean epoch over the agents that spent the budget (`None`: none did).
    pub fn mean_epoch(&self) -> Option<f64> {
        (!self.spent.is_empty()).then(|| {
            self.spent.iter().map(|&e| f64::from(e)).sum::<f64>() / self.spent.len() as f64
        })
    }
}

/// Every budgeted teacher's spending per L, in the order of the spec's plan and schedules;
/// `None` if no teacher of the spec has a budget. L = 0 is left out: no teacher is asked there.
pub fn spending(spec: &Spec, runs: &[ConditionRuns]) -> Option<Vec<Spending>> {
    let mut out = Vec::new();
    for cr in runs {
        let Some(plan) = spec.condition(&cr.condition) else {
            continue;
        };
        let Some((base, teacher)) = &plan.teacher_of else {
            continue;
        };
        if !plan.teacher.has_budget() {
            continue;
        }
        for (key, records) in &cr.groups {
            if key.fixed().is_some_and(|l| l.value() == 0.0) {
                continue;
            }
            out.push(Spending {
                condition: base.clone(),
                teacher: teacher.clone(),
                label: key.label(),
                agents: records.len(),
                spent: records
                    .iter()
                    .filter_map(|r| spent_at(&plan.teacher, r))
                    .collect(),
            });
        }
    }
    (!out.is_empty()).then_some(out)
}

/// A cell of the Markdown table: the mean epoch, with the share of agents when not all spent it.
fn cell_text(s: &Spending) -> String {
    match s.mean_epoch() {
        None => "never".into(),
        Some(m) if s.spent.len() == s.agents => format!("{m:.1}"),
        Some(m) => format!("{m:.1} ({} of {})", s.spent.len(), s.agents),
    }
}

/// `<spec>-budgets.md`: per condition, one row per budgeted teacher and one column per L.
pub fn to_markdown(spending: &[Spending]) -> String {
    let mut s = String::from(
        "When each budget runs out: the epoch (counted from 1) at whose end an agent's \
         corrections or consultations first add up to its teacher's budget, mean over the \
         agents that used it up (how many of them, when not all did); never: no agent did. \
         The teacher is silent from the next step on.\n",
    );
    for condition in first_appearance(spending.iter().map(|r| r.condition.as_str())) {
        let rows: Vec<&Spending> = spending
            .iter()
            .filter(|r| r.condition == condition)
            .collect();
        let labels = first_appearance(rows.iter().map(|r| r.label.as_str()));
        let _ = write!(s, "\n{condition}\n\n| teacher |");
        for l in &labels {
            let _ = write!(s, " L = {l} |");
        }
        s.push_str("\n|---|");
        s.push_str(&"---|".repeat(labels.len()));
        for teacher in first_appearance(rows.iter().map(|r| r.teacher.as_str())) {
            let _ = write!(s, "\n| {teacher} |");
            for l in &labels {
                let cell = rows
                    .iter()
                    .find(|r| r.teacher == teacher && r.label == *l)
                    .map_or_else(|| "-".to_owned(), |r| cell_text(r));
                let _ = write!(s, " {cell} |");
            }
        }
        s.push('\n');
    }
    s
}

/// `<spec>-budgets.csv`: one row per condition, teacher and L; `mean_epoch` empty when no agent
/// spent the budget.
pub fn to_csv(spending: &[Spending]) -> String {
    let mut s = String::from("condition,teacher,ask_likelihood,agents,agents_spent,mean_epoch\n");
    for r in spending {
        let mean = r.mean_epoch().map(|m| m.to_string()).unwrap_or_default();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{mean}",
            r.condition,
            r.teacher,
            r.label,
            r.agents,
            r.spent.len()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::tests::record;

    #[test]
    fn a_budget_is_spent_in_the_epoch_its_count_reaches_it() {
        // Corrections 20, 20, 10 (40 after epoch 2), consultations twice as many.
        let record = record(&[100, 200, 300], &[20, 20, 10]);
        let at = |corrections: Option<u64>, consultations: Option<u64>| {
            let teacher = Imperfection {
                correction_budget: corrections,
                consultation_budget: consultations,
                ..Imperfection::default()
            };
            spent_at(&teacher, &record)
        };
        assert_eq!(at(None, Some(80)), Some(2));
        assert_eq!(at(None, Some(40)), Some(1));
        assert_eq!(at(None, Some(101)), None);
        assert_eq!(at(Some(50), None), Some(3));
        assert_eq!(at(Some(51), None), None);
        // Both budgets: silent at the first spent.
        assert_eq!(at(Some(50), Some(41)), Some(2));
    }

    #[test]
    fn the_table_gives_the_mean_epoch_and_the_share_that_spent_it() {
        let row = |teacher: &str, label: &str, spent: Vec<u32>| Spending {
            condition: "nao2".into(),
            teacher: teacher.into(),
            label: label.into(),
            agents: 4,
            spent,
        };
        let rows = vec![
            row("corrections-100", "0.5", vec![1, 1, 2, 2]),
            row("corrections-100", "0.99", vec![3]),
            row("consultations-100", "0.5", vec![]),
            row("consultations-100", "0.99", vec![1, 2, 2, 2]),
        ];
        assert_eq!(rows[0].mean_epoch(), Some(1.5));
        assert_eq!(rows[2].mean_epoch(), None);
        let md = to_markdown(&rows);
        assert!(md.contains("| teacher | L = 0.5 | L = 0.99 |"), "{md}");
        assert!(
            md.contains("| corrections-100 | 1.5 | 3.0 (1 of 4) |"),
            "{md}"
        );
        assert!(md.contains("| consultations-100 | never | 1.8 |"), "{md}");
        let csv = to_csv(&rows);
        assert_eq!(csv.lines().count(), 5);
        assert!(csv.contains("nao2,corrections-100,0.99,4,1,3\n"), "{csv}");
        assert!(csv.contains("nao2,consultations-100,0.5,4,0,\n"), "{csv}");
    }
}
