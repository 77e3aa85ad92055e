//! Across tasks (`fig-tasks`): does the paper's heuristic pick the best early L?
//!
//! Each task brings its L sweep (learning curves per L, L = 0 first), its failure-rate
//! thresholds with the early one among them, the relative task complexity of every L from
//! untrained agents, and, for a task of the family, the L pre-registered for it
//! (the stage's predictions.toml, written by `cargo xtask predict`). For the paper's five conditions the heuristic's L is
//! computed the same way from `fig-complexity`, after the fact (their sweeps exist already).
//!
//! Per task, at the early threshold's time point (Table 3's reference step count):
//! - the **best early L** (lowest mean thresholded failure rate, L = 0 included) and its
//!   relative complexity, and every L significantly worse than L = 0 there (the paper's
//!   Figure 10 marks);
//! - the heuristic's L against the best L (difference of means and the two-sided rank-sum p);
//!   a **hit** is an L not significantly worse than the best (p ≥ 0.05 or not worse on the
//!   mean), the best itself included;
//! - the naive **baseline**, L drawn uniformly from {0.2, …, 0.8}: its hit probability is the
//!   share of those seven L that are hits;
//! - whether the best L differs between thresholds (the paper: "no single L value remains the
//!   best through training") and whether low-L agents diverge after learning.
//!
//! Across tasks the heuristic's number of hits H is compared with the baseline's, whose number
//! of hits is Poisson-binomial with the tasks' hit probabilities: exact one-sided
//! p = P(X ≥ H) ([`poisson_binomial_tail`]).

use crate::heuristic;
use crate::paper::COMPLEXITY_BAND;
use feedfreq_stats::divergence::divergence;
use feedfreq_stats::effect_table::P_SIGNIFICANT;
use feedfreq_stats::threshold::{Outcome, Threshold, thresholded};
use feedfreq_stats::{Group, StatsError};
use feedfreq_teacher::AskLikelihood;
use std::fmt::Write as _;

/// Where a task comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// One of the paper's five conditions (its thresholds; the heuristic's L computed after
    /// its sweep existed).
    Paper,
    /// A task of the family (threshold rule; the heuristic's L pre-registered).
    Family,
}

impl Origin {
    /// `paper` or `family`.
    pub fn name(self) -> &'static str {
        match self {
            Origin::Paper => "paper",
            Origin::Family => "family",
        }
    }
}

/// The L of the paper's naive baseline: drawn uniformly from 0.2 to 0.8 (Discussion).
pub const BASELINE_L: [f64; 7] = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];

/// The low and high L of the divergence check: at most 0.2, at least 0.9.
pub const LOW_L_MAX: f64 = 0.2;
/// See [`LOW_L_MAX`].
pub const HIGH_L_MIN: f64 = 0.9;

/// One task's sweep and complexity, as the analysis reads them.
#[derive(Debug)]
pub struct TaskInput {
    /// The task (condition).
    pub task: String,
    /// Paper condition or family task.
    pub origin: Origin,
    /// The learning curves per L, in `schedules` order; the first is L = 0.
    pub groups: Vec<Group>,
    /// The fixed L of `groups`.
    pub schedules: Vec<AskLikelihood>,
    /// Table 3's thresholds (fractions), largest first.
    pub thresholds: Vec<f64>,
    /// The early threshold (one of `thresholds`).
    pub early: f64,
    /// Relative task complexity per L (untrained agents), L = 0 included.
    pub complexity: Vec<(AskLikelihood, f64)>,
    /// The pre-registered L (family tasks), `None` for the paper's (computed here).
    pub prediction: Option<AskLikelihood>,
    /// How many of the sweep's runs stopped early because their learner failed (diverged, or
    /// out of its actor-update budget); `groups` counts them as missing every goal from then
    /// on.
    pub stopped: usize,
}

/// One task's result.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskResult {
    /// The task.
    pub task: String,
    /// Paper condition or family task.
    pub origin: Origin,
    /// Degrees of freedom are not known here; the early threshold (fraction).
    pub early: f64,
    /// The L with the lowest mean thresholded failure rate at the early threshold, its mean and
    /// relative complexity.
    pub best: (AskLikelihood, f64, f64),
    /// Whether the best early L's relative complexity lies in the band.
    pub best_in_band: bool,
    /// Every L significantly worse than L = 0 at the early threshold, with its relative
    /// complexity.
    pub detrimental: Vec<(AskLikelihood, f64)>,
    /// The heuristic's L and its relative complexity; `true` when it was pre-registered.
    pub heuristic: (AskLikelihood, f64, bool),
    /// Heuristic minus best, in percentage points of thresholded failure rate, and the rank-sum
    /// p of the heuristic's agents against the best's.
    pub heuristic_vs_best: (f64, f64),
    /// The heuristic's L is not significantly worse than the best.
    pub hit: bool,
    /// Every L not significantly worse than the best, in sweep order.
    pub not_worse: Vec<AskLikelihood>,
    /// The naive baseline's hit probability: the share of [`BASELINE_L`] in `not_worse`.
    pub baseline_hit: f64,
    /// The best L at each threshold (label as Table 3's rows, then `best`).
    pub best_by_threshold: Vec<(String, AskLikelihood)>,
    /// Agents that diverged after learning at low L ([`LOW_L_MAX`]) and their number; the
    /// same at high L ([`HIGH_L_MIN`]).
    pub divergence: [(usize, usize); 2],
    /// What the sweep cost: the environment steps of every agent of every L (each curve's last
    /// step count, undone steps included), a measure of compute that does not depend on the
    /// host. A stopped run counts the steps it took.
    pub sweep_steps: f64,
    /// The sweep's stopped runs ([`TaskInput::stopped`]) and all its runs.
    pub stopped: (usize, usize),
}

impl TaskResult {
    /// The best L differs between thresholds.
    pub fn best_changes(&self) -> bool {
        self.best_by_threshold.windows(2).any(|w| w[0].1 != w[1].1)
    }

    /// Low-L agents diverge after learning: at least 3 of them, and a larger share than at
    /// high L.
    pub fn low_l_divergence(&self) -> bool {
        let [(low, nl), (high, nh)] = self.divergence;
        low >= 3 && (low as f64 / nl.max(1) as f64) > (high as f64 / nh.max(1) as f64)
    }
}

/// Why a task cannot be analysed.
#[derive(Debug, thiserror::Error)]
pub enum TasksError {
    /// A statistic failed.
    #[error("{task}: {source}")]
    Stats {
        /// The task.
        task: String,
        /// The error.
        source: StatsError,
    },
    /// The inputs do not fit together (the message says how).
    #[error("{task}: {message}")]
    Input {
        /// The task.
        task: String,
        /// What is wrong.
        message: String,
    },
}

/// The whole analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct TasksAnalysis {
    /// Per task, paper conditions first, then the family in input order.
    pub tasks: Vec<TaskResult>,
}

/// A group of tasks' hit counts against the baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct HitTest {
    /// Tasks counted.
    pub tasks: usize,
    /// The heuristic's hits.
    pub hits: usize,
    /// The baseline's expected hits (sum of its hit probabilities).
    pub expected: f64,
    /// P(X ≥ hits) for X the baseline's Poisson-binomial number of hits.
    pub p_value: f64,
    /// The heuristic's misses (`tasks - hits`) whose L lies below the best early L: which way
    /// it errs, a description after the fact (the pre-registered test is `hits` alone).
    pub misses_below: usize,
}

/// `P(X ≥ k)` for `X` a sum of independent Bernoulli(`p[i]`).
pub fn poisson_binomial_tail(p: &[f64], k: usize) -> f64 {
    let mut dist = vec![1.0f64];
    for &q in p {
        let mut next = vec![0.0; dist.len() + 1];
        for (i, d) in dist.iter().enumerate() {
            next[i] += d * (1.0 - q);
            next[i + 1] += d * q;
        }
        dist = next;
    }
    dist.iter().skip(k).sum::<f64>().min(1.0)
}

fn stats(task: &str) -> impl Fn(StatsError) -> TasksError + '_ {
    move |source| TasksError::Stats {
        task: task.to_owned(),
        source,
    }
}

/// One task's result.
pub fn analyse_task(input: &TaskInput) -> Result<TaskResult, TasksError> {
    let task = input.task.as_str();
    let bad = |message: String| TasksError::Input {
        task: task.to_owned(),
        message,
    };
    if input.groups.len() != input.schedules.len() || input.groups.is_empty() {
        return Err(bad(format!(
            "{} groups for {} L",
            input.groups.len(),
            input.schedules.len()
        )));
    }
    if input.schedules[0] != AskLikelihood::ZERO {
        return Err(bad("the first L of the sweep must be 0".into()));
    }
    let relative = |l: AskLikelihood| -> Result<f64, TasksError> {
        input
            .complexity
            .iter()
            .find(|(k, _)| *k == l)
            .map(|(_, r)| *r)
            .ok_or_else(|| bad(format!("no relative complexity for L = {l}")))
    };
    let early = Threshold::Rate(input.early);
    let Outcome::Reached {
        per_group,
        comparisons,
        ..
    } = thresholded(&input.groups, 0, early).map_err(stats(task))?
    else {
        return Err(bad(format!(
            "no L reaches the early threshold {}",
            early.label()
        )));
    };
    let best_idx = (0..per_group.len())
        .min_by(|&a, &b| per_group[a].mean.total_cmp(&per_group[b].mean))
        .expect("groups are not empty");
    let best_l = input.schedules[best_idx];
    let best_relative = relative(best_l)?;
    let mut detrimental = Vec::new();
    for (c, &l) in comparisons.iter().zip(&input.schedules[1..]) {
        if c.test.p_value < P_SIGNIFICANT && c.mean_difference > 0.0 {
            detrimental.push((l, relative(l)?));
        }
    }
    // Against the best L: which are not significantly worse.
    let Outcome::Reached {
        comparisons: vs_best,
        ..
    } = thresholded(&input.groups, best_idx, early).map_err(stats(task))?
    else {
        unreachable!("reached above");
    };
    let mut not_worse = vec![best_l];
    let mut vs_best_of = Vec::new();
    let others = (0..input.groups.len()).filter(|&i| i != best_idx);
    for (c, i) in vs_best.iter().zip(others) {
        let l = input.schedules[i];
        vs_best_of.push((l, 100.0 * c.mean_difference, c.test.p_value));
        if !(c.test.p_value < P_SIGNIFICANT && c.mean_difference > 0.0) {
            not_worse.push(l);
        }
    }
    not_worse.sort_by(|a, b| a.value().total_cmp(&b.value()));
    let heuristic = match input.prediction {
        Some(l) => (l, relative(l)?, true),
        None => {
            let candidates = input
                .complexity
                .iter()
                .filter(|(l, _)| *l != AskLikelihood::ZERO && input.schedules.contains(l))
                .copied();
            let (l, r) = heuristic::pick(COMPLEXITY_BAND, candidates)
                .ok_or_else(|| bad("no L other than 0 to pick from".into()))?;
            (l, r, false)
        }
    };
    if !input.schedules.contains(&heuristic.0) {
        return Err(bad(format!(
            "the heuristic's L = {} is not an L of the sweep",
            heuristic.0
        )));
    }
    let heuristic_vs_best = if heuristic.0 == best_l {
        (0.0, 1.0)
    } else {
        vs_best_of
            .iter()
            .find(|(l, _, _)| *l == heuristic.0)
            .map(|&(_, d, p)| (d, p))
            .expect("every L but the best is compared")
    };
    let in_group = |l: f64| not_worse.iter().any(|k| (k.value() - l).abs() < 1e-12);
    let baseline_hit =
        BASELINE_L.iter().filter(|&&l| in_group(l)).count() as f64 / BASELINE_L.len() as f64;
    let mut best_by_threshold = Vec::new();
    for t in Threshold::rows(&input.thresholds) {
        if let Outcome::Reached { per_group, .. } =
            thresholded(&input.groups, 0, t).map_err(stats(task))?
        {
            let i = (0..per_group.len())
                .min_by(|&a, &b| per_group[a].mean.total_cmp(&per_group[b].mean))
                .expect("groups are not empty");
            best_by_threshold.push((t.label(), input.schedules[i]));
        }
    }
    let lates = divergence(&input.groups, 0).map_err(stats(task))?;
    let mut div = [(0, 0), (0, 0)];
    for (g, l) in lates.iter().zip(&input.schedules) {
        let n = input
            .groups
            .iter()
            .find(|x| x.label == g.label)
            .map_or(0, |x| x.curves.len());
        if l.value() <= LOW_L_MAX + 1e-12 {
            div[0].0 += g.learned_diverged;
            div[0].1 += n;
        } else if l.value() >= HIGH_L_MIN - 1e-12 {
            div[1].0 += g.learned_diverged;
            div[1].1 += n;
        }
    }
    Ok(TaskResult {
        task: task.to_owned(),
        origin: input.origin,
        early: input.early,
        best: (best_l, per_group[best_idx].mean, best_relative),
        best_in_band: (COMPLEXITY_BAND[0]..=COMPLEXITY_BAND[1]).contains(&best_relative),
        detrimental,
        hit: in_group(heuristic.0.value()),
        heuristic,
        heuristic_vs_best,
        not_worse,
        baseline_hit,
        best_by_threshold,
        divergence: div,
        sweep_steps: input
            .groups
            .iter()
            .flat_map(|g| &g.curves)
            .filter_map(|c| c.steps().last())
            .sum(),
        stopped: (
            input.stopped,
            input.groups.iter().map(|g| g.curves.len()).sum(),
        ),
    })
}

/// Every task's result, in input order.
pub fn analyse(inputs: &[TaskInput]) -> Result<TasksAnalysis, TasksError> {
    Ok(TasksAnalysis {
        tasks: inputs.iter().map(analyse_task).collect::<Result<_, _>>()?,
    })
}

impl TasksAnalysis {
    /// The hit test over the tasks `keep` selects.
    pub fn hit_test(&self, keep: impl Fn(&TaskResult) -> bool) -> HitTest {
        let kept: Vec<&TaskResult> = self.tasks.iter().filter(|t| keep(t)).collect();
        let p: Vec<f64> = kept.iter().map(|t| t.baseline_hit).collect();
        let hits = kept.iter().filter(|t| t.hit).count();
        HitTest {
            tasks: kept.len(),
            hits,
            expected: p.iter().sum(),
            p_value: poisson_binomial_tail(&p, hits),
            misses_below: kept
                .iter()
                .filter(|t| !t.hit && t.heuristic.0.value() < t.best.0.value())
                .count(),
        }
    }

    /// The pre-registered test: the family's tasks.
    pub fn family_test(&self) -> HitTest {
        self.hit_test(|t| t.origin == Origin::Family)
    }

    /// All tasks, the paper's five included (their L picked after the fact).
    pub fn all_test(&self) -> HitTest {
        self.hit_test(|_| true)
    }

    /// Tasks whose best early L lies in the band.
    pub fn in_band(&self) -> usize {
        self.tasks.iter().filter(|t| t.best_in_band).count()
    }

    /// The one-line summary.
    pub fn summary(&self) -> String {
        let f = self.family_test();
        let a = self.all_test();
        let n = self.tasks.len();
        let family = self
            .tasks
            .iter()
            .filter(|t| t.origin == Origin::Family)
            .count();
        let pre_registered = if f.tasks == 0 {
            "no pre-registered task yet".to_owned()
        } else {
            format!(
                "the heuristic's L is among the best in {} of {} pre-registered tasks (the naive \
                 baseline: {:.2} expected, exact p = {:.3}; in {} of its {} misses its L lies \
                 below the best)",
                f.hits,
                f.tasks,
                f.expected,
                f.p_value,
                f.misses_below,
                f.tasks - f.hits
            )
        };
        format!(
            "{n} tasks ({} of the paper, {family} of the family): the best early L lies in the \
             band [{}, {}] in {} of {n}; {pre_registered}; over all {n} (the paper's picked after \
             the fact) in {} (baseline {:.2}, p = {:.3}); the best L changes between thresholds \
             in {} of {n}; low-L divergence after learning in {} of {n}",
            n - family,
            COMPLEXITY_BAND[0],
            COMPLEXITY_BAND[1],
            self.in_band(),
            a.hits,
            a.expected,
            a.p_value,
            self.tasks.iter().filter(|t| t.best_changes()).count(),
            self.tasks.iter().filter(|t| t.low_l_divergence()).count(),
        )
    }

    /// Per task, as CSV (one row per task).
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "task,origin,early_threshold_percent,best_l,best_mean_failure_rate,best_relative_complexity,best_in_band,detrimental_l,heuristic_l,heuristic_relative_complexity,pre_registered,heuristic_minus_best_pp,heuristic_vs_best_p,hit,not_worse_l,baseline_hit_probability,best_by_threshold,best_changes,low_l_learned_diverged,low_l_agents,high_l_learned_diverged,high_l_agents,sweep_steps,stopped_runs,runs\n",
        );
        let ls = |v: &[AskLikelihood]| {
            v.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(" ")
        };
        for t in &self.tasks {
            let det: Vec<AskLikelihood> = t.detrimental.iter().map(|d| d.0).collect();
            let by: Vec<String> = t
                .best_by_threshold
                .iter()
                .map(|(label, l)| format!("{label}:{l}"))
                .collect();
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                t.task,
                t.origin.name(),
                Threshold::Rate(t.early).label(),
                t.best.0,
                t.best.1,
                t.best.2,
                t.best_in_band,
                ls(&det),
                t.heuristic.0,
                t.heuristic.1,
                t.heuristic.2,
                t.heuristic_vs_best.0,
                t.heuristic_vs_best.1,
                t.hit,
                ls(&t.not_worse),
                t.baseline_hit,
                by.join(" "),
                t.best_changes(),
                t.divergence[0].0,
                t.divergence[0].1,
                t.divergence[1].0,
                t.divergence[1].1,
                t.sweep_steps,
                t.stopped.0,
                t.stopped.1,
            );
        }
        s
    }

    /// The answer first, then the per-task tables, in Markdown.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let f = self.family_test();
        let a = self.all_test();
        let _ = writeln!(s, "{}\n", self.summary());
        let _ = writeln!(
            s,
            "| tasks | heuristic's hits | baseline's expected hits | exact p (hits ≥) | misses with the heuristic's L below the best |\n|---|---|---|---|---|"
        );
        for (group, t) in [("family, pre-registered", &f), ("all", &a)] {
            let _ = writeln!(
                s,
                "| {group} ({}) | {} | {:.2} | {:.3} | {} of {} |",
                t.tasks,
                t.hits,
                t.expected,
                t.p_value,
                t.misses_below,
                t.tasks - t.hits
            );
        }
        s.push('\n');
        let _ = writeln!(
            s,
            "| task | origin | early threshold (%) | best early L (rel. complexity) | detrimental L | heuristic's L (rel. complexity) | heuristic − best (pp, p) | hit | not significantly worse than the best | baseline hit prob. |\n|---|---|---|---|---|---|---|---|---|---|"
        );
        for t in &self.tasks {
            let det: Vec<String> = t
                .detrimental
                .iter()
                .map(|(l, r)| format!("{l} ({r:.2})"))
                .collect();
            let nw: Vec<String> = t.not_worse.iter().map(ToString::to_string).collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} ({:.2}){} | {} | {} ({:.2}){} | {:+.2}, {:.3} | {} | {} | {:.2} |",
                t.task,
                t.origin.name(),
                Threshold::Rate(t.early).label(),
                t.best.0,
                t.best.2,
                if t.best_in_band { " in band" } else { "" },
                if det.is_empty() {
                    "-".into()
                } else {
                    det.join(", ")
                },
                t.heuristic.0,
                t.heuristic.1,
                if t.heuristic.2 { "" } else { " (post hoc)" },
                t.heuristic_vs_best.0,
                t.heuristic_vs_best.1,
                if t.hit { "yes" } else { "no" },
                nw.join(", "),
                t.baseline_hit,
            );
        }
        let _ = writeln!(
            s,
            "\n| task | best L per threshold | changes | low-L agents diverged after learning | high-L | runs stopped by their learner | sweep cost (million env steps) |\n|---|---|---|---|---|---|---|"
        );
        for t in &self.tasks {
            let by: Vec<String> = t
                .best_by_threshold
                .iter()
                .map(|(label, l)| format!("{label}: {l}"))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} of {} | {} of {} | {} of {} | {:.0} |",
                t.task,
                by.join("; "),
                if t.best_changes() { "yes" } else { "no" },
                t.divergence[0].0,
                t.divergence[0].1,
                t.divergence[1].0,
                t.divergence[1].1,
                t.stopped.0,
                t.stopped.1,
                t.sweep_steps / 1e6,
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use feedfreq_stats::Curve;

    #[test]
    fn the_poisson_binomial_tail_matches_the_binomial_and_hand_values() {
        // Three fair coins: P(X >= 2) = 4/8.
        assert!((poisson_binomial_tail(&[0.5; 3], 2) - 0.5).abs() < 1e-15);
        assert!((poisson_binomial_tail(&[0.5; 3], 0) - 1.0).abs() < 1e-15);
        // p = (0.2, 0.9): P(X >= 2) = 0.18, P(X >= 1) = 1 - 0.8 * 0.1 = 0.92.
        assert!((poisson_binomial_tail(&[0.2, 0.9], 2) - 0.18).abs() < 1e-15);
        assert!((poisson_binomial_tail(&[0.2, 0.9], 1) - 0.92).abs() < 1e-15);
        assert_eq!(poisson_binomial_tail(&[0.3], 2), 0.0);
        // Binomial(10, 3/7) upper tail at 8: sum_{k>=8} C(10,k) p^k (1-p)^(10-k).
        let p: f64 = 3.0 / 7.0;
        let choose = [45.0, 10.0, 1.0];
        let exact: f64 = (8..=10)
            .zip(choose)
            .map(|(k, c)| c * p.powi(k) * (1.0 - p).powi(10 - k))
            .sum();
        assert!((poisson_binomial_tail(&[p; 10], 8) - exact).abs() < 1e-15);
    }

    /// A group of `n` agents whose curves fall from 1 to `end` over 10 evaluations, each agent
    /// shifted by a small amount so that rank-sum tests have spread.
    fn group(label: &str, end: f64, n: usize) -> Group {
        let curves = (0..n)
            .map(|a| {
                let steps: Vec<f64> = (1..=10).map(|e| 100.0 * e as f64).collect();
                let rates: Vec<f64> = (1..=10)
                    .map(|e| {
                        let x = e as f64 / 10.0;
                        (1.0 - x) + x * end + 0.002 * a as f64
                    })
                    .collect();
                Curve::new(steps, rates).unwrap()
            })
            .collect();
        Group {
            label: label.into(),
            curves,
        }
    }

    fn l(v: f64) -> AskLikelihood {
        AskLikelihood::new(v).unwrap()
    }

    #[test]
    fn a_task_reads_the_best_early_l_the_detrimental_ones_and_the_heuristics_hit() {
        // L = 0 ends at 0.3, L = 0.3 at 0.1 (best), L = 0.5 at 0.1 too, L = 0.9 at 0.6 (worse).
        let groups = vec![
            group("0", 0.3, 8),
            group("0.3", 0.1, 8),
            group("0.5", 0.1, 8),
            group("0.9", 0.6, 8),
        ];
        let schedules = vec![l(0.0), l(0.3), l(0.5), l(0.9)];
        let complexity = vec![(l(0.0), 1.0), (l(0.3), 0.88), (l(0.5), 0.7), (l(0.9), 0.4)];
        let input = TaskInput {
            task: "t".into(),
            origin: Origin::Family,
            groups,
            schedules,
            thresholds: vec![0.5, 0.4],
            early: 0.4,
            complexity,
            prediction: Some(l(0.5)),
            stopped: 1,
        };
        let r = analyse_task(&input).unwrap();
        // At the step the fastest mean reaches 0.4, L = 0.3 and 0.5 tie: the first (0.3) wins.
        assert_eq!(r.best.0, l(0.3));
        assert!(r.best_in_band);
        assert_eq!(
            r.detrimental.iter().map(|d| d.0).collect::<Vec<_>>(),
            [l(0.9)]
        );
        assert_eq!(r.heuristic, (l(0.5), 0.7, true));
        assert!(r.hit, "{r:?}");
        assert_eq!(r.not_worse, [l(0.3), l(0.5)]);
        // Of 0.2..0.8, only 0.3 and 0.5 are in the sweep's not-worse group.
        assert!((r.baseline_hit - 2.0 / 7.0).abs() < 1e-12);
        // 4 L x 8 agents, each curve ending at step 1,000.
        assert_eq!(r.sweep_steps, 32_000.0);
        // The stopped runs the caller counted, of all 32.
        assert_eq!(r.stopped, (1, 32));
        // Without a prediction, the heuristic picks 0.3 (0.88, nearest 0.865) after the fact.
        let post_hoc = analyse_task(&TaskInput {
            prediction: None,
            origin: Origin::Paper,
            ..input
        })
        .unwrap();
        assert_eq!(post_hoc.heuristic, (l(0.3), 0.88, false));
        assert_eq!(post_hoc.heuristic_vs_best, (0.0, 1.0));
        let analysis = TasksAnalysis {
            tasks: vec![r, post_hoc],
        };
        let f = analysis.family_test();
        assert_eq!((f.tasks, f.hits), (1, 1));
        assert!((f.p_value - 2.0 / 7.0).abs() < 1e-12);
        assert!(
            analysis
                .summary()
                .starts_with("2 tasks (1 of the paper, 1 of the family)")
        );
        assert_eq!(analysis.to_csv().lines().count(), 3);
    }

    #[test]
    fn the_hit_test_counts_the_misses_whose_l_lies_below_the_best() {
        // L = 0.5 is the best (ends at 0.1); 0.3 and 0.9 are both worse (0.6).
        let input = |prediction: f64| TaskInput {
            task: format!("t{prediction}"),
            origin: Origin::Family,
            groups: vec![
                group("0", 0.3, 8),
                group("0.3", 0.6, 8),
                group("0.5", 0.1, 8),
                group("0.9", 0.6, 8),
            ],
            schedules: vec![l(0.0), l(0.3), l(0.5), l(0.9)],
            thresholds: vec![0.5, 0.4],
            early: 0.4,
            complexity: vec![(l(0.0), 1.0), (l(0.3), 0.9), (l(0.5), 0.6), (l(0.9), 0.3)],
            prediction: Some(l(prediction)),
            stopped: 0,
        };
        let analysis = analyse(&[input(0.3), input(0.9), input(0.5)]).unwrap();
        let hits: Vec<bool> = analysis.tasks.iter().map(|t| t.hit).collect();
        assert_eq!(hits, [false, false, true]);
        let f = analysis.family_test();
        // Two misses, one below the best (0.3 < 0.5) and one above (0.9).
        assert_eq!((f.tasks, f.hits, f.misses_below), (3, 1, 1));
        assert!(
            analysis
                .summary()
                .contains("in 1 of its 2 misses its L lies below the best"),
            "{}",
            analysis.summary()
        );
        assert!(
            analysis.to_markdown().contains("| 1 of 2 |"),
            "{}",
            analysis.to_markdown()
        );
    }

    #[test]
    fn inputs_that_do_not_fit_are_named() {
        let input = TaskInput {
            task: "t".into(),
            origin: Origin::Paper,
            groups: vec![group("0", 0.3, 4), group("0.5", 0.2, 4)],
            schedules: vec![l(0.0), l(0.5)],
            thresholds: vec![0.4],
            early: 0.05,
            complexity: vec![(l(0.0), 1.0), (l(0.5), 0.8)],
            prediction: None,
            stopped: 0,
        };
        let e = analyse_task(&input).unwrap_err().to_string();
        assert!(e.contains("t: no L reaches the early threshold 5"), "{e}");
        let e = analyse_task(&TaskInput {
            early: 0.4,
            complexity: vec![(l(0.0), 1.0)],
            ..input
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("no relative complexity for L = 0.5"), "{e}");
    }
}
