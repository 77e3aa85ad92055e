//! Capacity loss and late divergence (beyond the paper; its Discussion asks whether the
//! divergence of low-L agents after an early optimum is a loss of capacity, and whether high-L
//! agents are more robust to it). Runs of a spec with `capacity = true` keep, per epoch, the
//! networks' dormant units, feature rank and parameter norms, the TD-error variance and the
//! actor updates per step (`feedfreq_cacla::capacity`). Per condition and L this reads them at
//! each agent's best epoch (lowest test failure rate, the first if tied) and at its last, and
//! compares the change between the two for the agents that diverged (their failure rate rose
//! by at least `feedfreq_stats::divergence::DIVERGED_RISE` after the best) with the others.

use crate::table_order::first_appearance;
use feedfreq_bench_harness::store::RunRecord;
use feedfreq_cacla::Capacity;
use feedfreq_stats::divergence::{DIVERGED_RISE, tail_len};
use feedfreq_stats::rank_sum;
use std::fmt::Write as _;

/// Reads one measure from an epoch's capacity.
pub type Measure = fn(&Capacity) -> f64;

/// The measures read, by name, from one epoch's capacity.
pub const MEASURES: [(&str, Measure); 8] = [
    ("actor dormant (tau 0.1)", |c| c.actor.dormant_tau),
    ("critic dormant (tau 0.1)", |c| c.critic.dormant_tau),
    ("actor feature rank", |c| f64::from(c.actor.feature_rank)),
    ("critic feature rank", |c| f64::from(c.critic.feature_rank)),
    ("actor parameter norm", |c| c.actor.parameter_norm),
    ("critic parameter norm", |c| c.critic.parameter_norm),
    ("TD-error variance", |c| c.td_variance),
    ("actor updates per step", |c| c.actor_updates_per_step),
];

/// One agent: whether it diverged, and each measure at its best and its last epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentCapacity {
    pub condition: String,
    pub schedule: String,
    pub seed: u64,
    /// Mean failure rate of the last evaluations minus the best, as `divergence` defines it.
    pub rise: f64,
    pub diverged: bool,
    pub at_best: [f64; 8],
    pub at_last: [f64; 8],
}

/// Every agent with capacity records, in run order (stopped runs left out); `None` if no
/// record has them.
pub fn agents(runs: &[(String, String, &RunRecord)]) -> Option<Vec<AgentCapacity>> {
    let mut out = Vec::new();
    for (condition, schedule, r) in runs {
        // A stopped run has no network after its stop to measure.
        if r.stopped.is_some() {
            continue;
        }
        let rates: Vec<f64> = r.epochs.iter().map(|e| e.failure_rate).collect();
        let (Some(best_i), Some(last)) = (
            (0..rates.len()).min_by(|&a, &b| rates[a].total_cmp(&rates[b])),
            r.epochs.last(),
        ) else {
            continue;
        };
        let (Some(best_c), Some(last_c)) = (&r.epochs[best_i].capacity, &last.capacity) else {
            continue;
        };
        let tail = &rates[rates.len() - tail_len(rates.len())..];
        let rise = tail.iter().sum::<f64>() / tail.len() as f64 - rates[best_i];
        out.push(AgentCapacity {
            condition: condition.clone(),
            schedule: schedule.clone(),
            seed: r.key.seed,
            rise,
            diverged: rise >= DIVERGED_RISE,
            at_best: MEASURES.map(|(_, m)| m(best_c)),
            at_last: MEASURES.map(|(_, m)| m(last_c)),
        });
    }
    (!out.is_empty()).then_some(out)
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// `<spec>-capacity.md`: per condition and L the means at the best and the last epoch, then per
/// condition the change best → last of the diverged agents against the others.
pub fn to_markdown(agents: &[AgentCapacity]) -> String {
    let mut s = format!(
        "Network capacity at each agent's best epoch → at its last epoch (means over agents; \
         feedfreq_cacla::capacity: dormant = share of hidden units with activation score ≤ 0.1, \
         feature rank = srank (δ = 0.01) of the last hidden layer on the validation set's start \
         states). Diverged: the failure rate rose by {:.0} points or more after the best.\n\n\
         | condition | L | agents | diverged |",
        100.0 * DIVERGED_RISE
    );
    for (name, _) in MEASURES {
        let _ = write!(s, " {name} |");
    }
    s.push_str("\n|---|---|---|---|");
    s.push_str(&"---|".repeat(MEASURES.len()));
    s.push('\n');
    let groups: Vec<(&str, &str)> = first_appearance(
        agents
            .iter()
            .map(|a| (a.condition.as_str(), a.schedule.as_str())),
    );
    for (c, l) in &groups {
        let of: Vec<&AgentCapacity> = agents
            .iter()
            .filter(|a| a.condition == *c && a.schedule == *l)
            .collect();
        let _ = write!(
            s,
            "| {c} | {l} | {} | {} |",
            of.len(),
            of.iter().filter(|a| a.diverged).count()
        );
        for m in 0..MEASURES.len() {
            let _ = write!(
                s,
                " {:.3} → {:.3} |",
                mean(of.iter().map(|a| a.at_best[m])),
                mean(of.iter().map(|a| a.at_last[m]))
            );
        }
        s.push('\n');
    }
    s.push_str(
        "\nChange from the best to the last epoch, diverged agents against the others (all L of \
         the condition pooled; two-sided rank-sum test):\n\n| condition | measure | diverged: \
         agents, mean change | others: agents, mean change | p |\n|---|---|---|---|---|\n",
    );
    let conditions = first_appearance(agents.iter().map(|a| a.condition.as_str()));
    for c in conditions {
        for (m, (name, _)) in MEASURES.iter().enumerate() {
            let change = |diverged: bool| -> Vec<f64> {
                agents
                    .iter()
                    .filter(|a| a.condition == c && a.diverged == diverged)
                    .map(|a| a.at_last[m] - a.at_best[m])
                    .collect()
            };
            let (d, o) = (change(true), change(false));
            let p = match rank_sum(&d, &o) {
                Ok(t) if !d.is_empty() && !o.is_empty() => format!("{:.3}", t.p_value),
                _ => "-".to_owned(),
            };
            let side = |v: &[f64]| {
                if v.is_empty() {
                    "0, -".to_owned()
                } else {
                    format!("{}, {:+.3}", v.len(), mean(v.iter().copied()))
                }
            };
            let _ = writeln!(s, "| {c} | {name} | {} | {} | {p} |", side(&d), side(&o));
        }
    }
    s
}

/// `<spec>-capacity.csv`: one row per agent and measure.
pub fn to_csv(agents: &[AgentCapacity]) -> String {
    let mut s = String::from("condition,schedule,seed,rise,diverged,measure,at_best,at_last\n");
    for a in agents {
        for (m, (name, _)) in MEASURES.iter().enumerate() {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{name},{},{}",
                a.condition, a.schedule, a.seed, a.rise, a.diverged, a.at_best[m], a.at_last[m]
            );
        }
    }
    s
}
