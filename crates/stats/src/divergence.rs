//! Late divergence: how far an agent's failure rate climbs back up after its best.
//!
//! The paper's first observation (Discussion, "policy robustness") is that low-L agents "are
//! prone to suffer from performance divergence after reaching an initial local optimum" (NAO
//! 2 DoF, KUKA 2 and 7 DoF) while high-L agents are not. Its Table 3 measures this only through
//! the late thresholds; here it is measured per agent:
//!
//! rise = mean failure rate over the last [`TAIL_FRACTION`] of the evaluations − the lowest
//! failure rate of the whole curve,
//!
//! which is 0 for an agent still at its best at the end, about the evaluation noise for one
//! that has levelled off, and large for one that diverged. Each L's rises are compared with
//! the baseline's by the same two-sided Wilcoxon rank-sum test as Table 3.

use crate::effect_table::{Cell, P_SIGNIFICANT};
use crate::learning_curve::{Curve, Group};
use crate::rank_sum::rank_sum;
use crate::summary::{StatsError, Summary};
use std::fmt::Write as _;

/// Share of an agent's evaluations, at the end of its curve, averaged as its final level.
pub const TAIL_FRACTION: f64 = 0.1;

/// An agent whose best failure rate never gets below this is *stuck* (it never learned the
/// task; in `fig-kuka7`'s runs, `docs/CONDITIONS.md`, the best of the high-L agents that never
/// learn lies at 15.2–74.3 %, that of every agent that learns at 0.1–8.6 %).
pub const STUCK_BEST: f64 = 0.15;

/// An agent whose rise after its best is at least this has *diverged*: ten percentage points,
/// far above the evaluation noise of an agent that has levelled off (in `table3`, the mean
/// rise of an L with no diverged or stuck agent is 0.6–4.4 points: `table3-divergence.md`).
pub const DIVERGED_RISE: f64 = 0.10;

/// Evaluations in the tail of a curve of `len` evaluations: 10 %, rounded up, at least 1.
pub fn tail_len(len: usize) -> usize {
    ((len as f64 * TAIL_FRACTION).ceil() as usize).clamp(1, len.max(1))
}

/// One agent's mean failure rate over the tail of its curve.
pub fn tail_level(curve: &Curve) -> f64 {
    let fr = curve.failure_rate();
    let tail = &fr[fr.len() - tail_len(fr.len())..];
    tail.iter().sum::<f64>() / tail.len() as f64
}

/// One agent's rise after its best (a fraction, ≥ 0).
pub fn late_rise(curve: &Curve) -> f64 {
    (tail_level(curve) - curve.best()).max(0.0)
}

/// One group's late divergence.
#[derive(Clone, Debug, PartialEq)]
pub struct GroupDivergence {
    /// The group's label (its L or schedule).
    pub label: String,
    /// Agents' best failure rates.
    pub best: Summary,
    /// Agents' mean failure rates over the tail.
    pub tail: Summary,
    /// Agents' rises.
    pub rise: Summary,
    /// Agents whose best stayed at or above [`STUCK_BEST`].
    pub stuck: usize,
    /// Agents whose rise is at least [`DIVERGED_RISE`].
    pub diverged: usize,
    /// Of those, the agents that had learned first (their best below [`STUCK_BEST`]): the
    /// divergence "after reaching an initial local optimum" of the paper's Discussion.
    pub learned_diverged: usize,
    /// Against the baseline (`None` for the baseline): the difference of mean rises in
    /// percentage points and its p-value.
    pub vs_baseline: Option<Cell>,
}

/// Late divergence of every group, each compared with `groups[baseline]`.
pub fn divergence(groups: &[Group], baseline: usize) -> Result<Vec<GroupDivergence>, StatsError> {
    let Some(base) = groups.get(baseline) else {
        return Err(StatsError::Shape(format!(
            "baseline index {baseline} but {} groups",
            groups.len()
        )));
    };
    let rises = |g: &Group| -> Vec<f64> { g.curves.iter().map(late_rise).collect() };
    let base_rises = rises(base);
    let base_mean = Summary::of(&base_rises)?.mean;
    groups
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let r = rises(g);
            let tails: Vec<f64> = g.curves.iter().map(tail_level).collect();
            let bests: Vec<f64> = g.curves.iter().map(Curve::best).collect();
            let rise = Summary::of(&r)?;
            let vs_baseline = if i == baseline {
                None
            } else {
                Some(Cell {
                    label: g.label.clone(),
                    effect_pp: 100.0 * (rise.mean - base_mean),
                    p_value: rank_sum(&r, &base_rises)?.p_value,
                })
            };
            Ok(GroupDivergence {
                label: g.label.clone(),
                best: Summary::of(&bests)?,
                tail: Summary::of(&tails)?,
                rise,
                stuck: bests.iter().filter(|&&b| b >= STUCK_BEST).count(),
                diverged: r.iter().filter(|&&x| x >= DIVERGED_RISE).count(),
                learned_diverged: r
                    .iter()
                    .zip(&bests)
                    .filter(|&(&x, &b)| x >= DIVERGED_RISE && b < STUCK_BEST)
                    .count(),
                vs_baseline,
            })
        })
        .collect()
}

/// Markdown: per condition six rows (best, tail level, rise, stuck agents, diverged learners,
/// stuck agents that rose), one column per group; a rise significantly different from the baseline's carries the difference
/// and its marker.
pub fn to_markdown(conditions: &[(String, Vec<GroupDivergence>)]) -> String {
    let mut s = format!(
        "Late divergence per agent: mean over agents, in percent; rise = mean failure rate over \
         the last {:.0} % of the evaluations − the agent's best; in brackets the difference of \
         mean rises against L = 0 in points where a two-sided Wilcoxon rank-sum test gives \
         p < {P_SIGNIFICANT} (◆; ★ p < 0.001). Stuck: agents whose best stayed at or above \
         {:.0} % (they never learned); diverged learners: of the agents that learned, those \
         that then rose by {:.0} points or more (the paper's divergence after a local optimum); \
         stuck, rose: stuck agents that rose as much, which is no divergence from an optimum.\n",
        100.0 * TAIL_FRACTION,
        100.0 * STUCK_BEST,
        100.0 * DIVERGED_RISE
    );
    for (condition, groups) in conditions {
        let _ = write!(s, "\n| {condition} |");
        for g in groups {
            let _ = write!(s, " L = {} |", g.label);
        }
        s.push_str("\n|---|");
        s.push_str(&"---|".repeat(groups.len()));
        let mut line = |name: &str, cell: &dyn Fn(&GroupDivergence) -> String| {
            let _ = write!(s, "\n| {name} |");
            for g in groups {
                let _ = write!(s, " {} |", cell(g));
            }
        };
        line("best", &|g| format!("{:.2}", 100.0 * g.best.mean));
        line("last 10 %", &|g| format!("{:.2}", 100.0 * g.tail.mean));
        line("rise", &|g| match &g.vs_baseline {
            Some(c) if c.significant() => {
                format!(
                    "{:.2} ({:+.2}{})",
                    100.0 * g.rise.mean,
                    c.effect_pp,
                    c.marker()
                )
            }
            _ => format!("{:.2}", 100.0 * g.rise.mean),
        });
        line("stuck", &|g| format!("{} of {}", g.stuck, g.rise.n));
        line("diverged learners", &|g| {
            format!("{} of {}", g.learned_diverged, g.rise.n - g.stuck)
        });
        line("stuck, rose", &|g| {
            format!("{} of {}", g.diverged - g.learned_diverged, g.stuck)
        });
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(fr: &[f64]) -> Curve {
        Curve::new(
            (0..fr.len()).map(|i| i as f64 * 100.0).collect(),
            fr.to_vec(),
        )
        .unwrap()
    }

    #[test]
    fn rise_is_the_tail_level_above_the_best() {
        assert_eq!(tail_len(101), 11);
        assert_eq!(tail_len(5), 1);
        assert_eq!(tail_len(1), 1);
        // Still improving at the end: its best is its last point, the tail mean lies above it.
        let improving: Vec<f64> = (0..20).map(|i| 1.0 - 0.05 * i as f64).collect();
        assert!((late_rise(&curve(&improving)) - 0.025).abs() < 1e-12);
        // Best 0.1 in the middle, the last two of 20 at 0.4 and 0.6.
        let mut diverged = vec![0.5; 20];
        diverged[10] = 0.1;
        diverged[18] = 0.4;
        diverged[19] = 0.6;
        assert!((late_rise(&curve(&diverged)) - 0.4).abs() < 1e-12);
        assert_eq!(late_rise(&curve(&[0.3])), 0.0);
    }

    #[test]
    fn stuck_agents_are_counted_by_their_best() {
        let group = Group {
            label: "0.7".into(),
            curves: [0.9, 0.2, 0.15, 0.1499]
                .iter()
                .map(|&best| curve(&[0.95, best, best + 0.01]))
                .collect(),
        };
        let d = divergence(std::slice::from_ref(&group), 0).unwrap();
        assert_eq!((d[0].stuck, d[0].diverged), (3, 0));
    }

    #[test]
    fn only_agents_that_learned_count_as_learned_then_diverged() {
        // Best 0.05 then 0.40 (learned, diverged); best 0.20 then 0.45 (stuck, diverged);
        // best 0.05 then 0.08 (learned, steady).
        let group = Group {
            label: "0".into(),
            curves: [(0.05, 0.40), (0.20, 0.45), (0.05, 0.08)]
                .iter()
                .map(|&(best, end)| curve(&[0.9, best, end]))
                .collect(),
        };
        let d = divergence(std::slice::from_ref(&group), 0).unwrap();
        assert_eq!(
            (d[0].stuck, d[0].diverged, d[0].learned_diverged),
            (1, 2, 1)
        );
        // Reported apart: one of the two learners diverged, the stuck agent rose.
        let md = to_markdown(&[("kuka7".into(), d)]);
        assert!(md.contains("| diverged learners | 1 of 2 |"), "{md}");
        assert!(md.contains("| stuck, rose | 1 of 1 |"), "{md}");
    }

    #[test]
    fn diverging_agents_differ_from_steady_ones() {
        let group = |label: &str, end: f64| Group {
            label: label.into(),
            curves: (0..10)
                .map(|k| {
                    let mut fr = vec![0.5, 0.2, 0.05 + 0.001 * k as f64, 0.06, 0.06];
                    fr.extend([end + 0.002 * k as f64; 5]);
                    curve(&fr)
                })
                .collect(),
        };
        let groups = [group("0", 0.30), group("0.5", 0.30), group("0.99", 0.06)];
        let d = divergence(&groups, 0).unwrap();
        assert_eq!(d[0].vs_baseline, None);
        assert!((d[0].rise.mean - 0.2545).abs() < 1e-9);
        let same = d[1].vs_baseline.as_ref().unwrap();
        assert!(same.effect_pp.abs() < 1e-9 && !same.significant());
        let steady = d[2].vs_baseline.as_ref().unwrap();
        assert!((steady.effect_pp + 24.0).abs() < 1e-6 && steady.highly_significant());
        // Every baseline agent rose by 24-26 points, none stayed stuck (best 5-6 %).
        assert_eq!((d[0].stuck, d[0].diverged, d[2].diverged), (0, 10, 0));
        let md = to_markdown(&[("kuka7".into(), d)]);
        assert!(
            md.contains("| kuka7 | L = 0 | L = 0.5 | L = 0.99 |"),
            "{md}"
        );
        assert!(
            md.contains("| rise | 25.45 | 25.45 | 1.45 (-24.00★) |"),
            "{md}"
        );
        assert!(
            md.contains("| diverged learners | 10 of 10 | 10 of 10 | 0 of 10 |"),
            "{md}"
        );
        assert!(
            md.contains("| stuck, rose | 0 of 0 | 0 of 0 | 0 of 0 |"),
            "{md}"
        );
        assert!(
            md.contains("| stuck | 0 of 10 | 0 of 10 | 0 of 10 |"),
            "{md}"
        );
        assert!(divergence(&groups, 3).is_err());
    }
}
