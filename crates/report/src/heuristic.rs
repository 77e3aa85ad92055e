//! The paper's initial-L heuristic as rules fixed before a task's sweep is trained.
//!
//! The Discussion reads the best early L off the relative task complexity an untrained agent
//! sees under the teacher: the best choices lie where the teacher leaves about 0.78–0.95 of its
//! failures ([`paper::COMPLEXITY_BAND`]). [`pick`] turns that into one L per task, from the
//! complexity runs alone: the L ≠ 0 whose relative complexity lies in the band nearest its
//! middle (none in the band: the one nearest the band; ties: the lower L).
//!
//! To judge such a pick on a task the paper did not run, the task needs failure-rate
//! thresholds, and the paper states no rule for its own (Results: 4–5 per condition, chosen per
//! figure). [`thresholds`] is the rule this project fixes for new tasks, calibrated on nothing
//! but L = 0's own curve: from `u`, the mean test failure rate of the untrained agents (epoch 0),
//! and `f`, their mean at the last epoch,
//!
//! | level | value | rounding |
//! |---|---|---|
//! | 1 | u − (u − f)/4 | nearest 5 points |
//! | 2, the **early threshold** | (u + f)/2 | nearest 5 points |
//! | 3, 4, 5 | t₂·(f/t₂)^(j/3), j = 1, 2, 3 | 2 significant digits; level 5 upwards |
//!
//! Level 2 is the one the heuristic is judged at: the paper compares relative complexity with
//! "the second failure rate thresholds" (caption of its Figure 10). Rounded upwards, level 5 is
//! at least `f`, so L = 0 itself reaches every level. On the paper's five conditions, with this
//! project's L = 0 curves (archive, table3), level 2 gives 45/50/45/50/50 points for
//! nao2/nao4/kuka2/kuka4/kuka7 (pinned by the test `tests/tasks.rs`) against the paper's
//! 5/25/40/50/50 (its Table 3): the rule matches kuka4 and kuka7, lies 5 points above kuka2, and does
//! not match the NAO conditions, whose paper curves fall faster in the first epochs than this
//! project's.

use crate::paper;

/// Which of [`thresholds`]' levels is the early threshold (0-based): the second, as the paper's
/// Figure 10 takes "the second failure rate thresholds".
pub const EARLY: usize = 1;

/// How far relative complexity `r` is from `band`: inside, its distance to the middle; outside,
/// 1 plus its distance to the band (any L inside beats every L outside).
pub fn band_distance(band: [f64; 2], r: f64) -> f64 {
    let middle = (band[0] + band[1]) / 2.0;
    if r < band[0] {
        band[0] - r + 1.0
    } else if r > band[1] {
        r - band[1] + 1.0
    } else {
        (r - middle).abs()
    }
}

/// The heuristic's L among `candidates` (`(L, relative complexity)` in grid order, L = 0 left
/// out by the caller: it is the baseline the complexities are relative to): the first with the
/// smallest [`band_distance`]. `None` without candidates.
pub fn pick<K>(band: [f64; 2], candidates: impl IntoIterator<Item = (K, f64)>) -> Option<(K, f64)> {
    candidates
        .into_iter()
        .min_by(|a, b| band_distance(band, a.1).total_cmp(&band_distance(band, b.1)))
}

/// [`pick`] with the paper's band.
pub fn pick_in_paper_band<K>(candidates: impl IntoIterator<Item = (K, f64)>) -> Option<(K, f64)> {
    pick(paper::COMPLEXITY_BAND, candidates)
}

/// Why [`thresholds`] cannot set a task's levels.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThresholdError {
    /// A failure rate outside [0, 1] or not finite.
    #[error("{what} = {value}: allowed is a failure rate in [0, 1]")]
    NotARate {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// L = 0 ended no better than it started: there is no learning to set levels on.
    #[error(
        "L = 0's mean test failure rate went from {untrained} untrained to {last} at the last \
         epoch: it must fall for the threshold rule to set levels"
    )]
    NotLearned {
        /// `u`.
        untrained: f64,
        /// `f`.
        last: f64,
    },
}

/// The failure-rate thresholds (fractions, strictly decreasing) of a task from L = 0's mean
/// test failure rate untrained (`untrained`, u) and at the last epoch (`last`, f); see the
/// module docs for the rule. Levels that round to the same value are kept once, so a task that
/// learns little gets fewer than five.
pub fn thresholds(untrained: f64, last: f64) -> Result<Vec<f64>, ThresholdError> {
    for (what, value) in [("untrained", untrained), ("last", last)] {
        if !(0.0..=1.0).contains(&value) {
            return Err(ThresholdError::NotARate { what, value });
        }
    }
    if last >= untrained {
        return Err(ThresholdError::NotLearned { untrained, last });
    }
    let (u, f) = (untrained, last);
    let t2 = (u + f) / 2.0;
    let geometric = |j: i32| t2 * (f / t2).powf(f64::from(j) / 3.0);
    let levels = [
        nearest_five_points(u - (u - f) / 4.0),
        nearest_five_points(t2),
        significant(geometric(1), f64::round),
        significant(geometric(2), f64::round),
        significant(f, f64::ceil),
    ];
    let mut out: Vec<f64> = Vec::with_capacity(levels.len());
    for t in levels {
        // A level of 0 is never reached by a mean above 0; a repeat would count a row twice.
        if t > 0.0 && out.last().is_none_or(|&prev| t < prev - 1e-12) {
            out.push(t);
        }
    }
    Ok(out)
}

/// `x` (a fraction) to the nearest multiple of 5 points, at least 5 points.
fn nearest_five_points(x: f64) -> f64 {
    ((x * 20.0).round() / 20.0).max(0.05)
}

/// `x` (a fraction) to 2 significant digits of its percentage, rounded by `round` (with a
/// tolerance of 1e-9 of a digit, so that a value that is already round stays put), read back
/// from its decimal form so that it prints as written (4.3 points is `0.043`).
fn significant(x: f64, round: fn(f64) -> f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let pct = x * 100.0;
    let exponent = pct.log10().floor() as i32 - 1;
    let scaled = pct / 10f64.powi(exponent);
    let nearest = scaled.round();
    let digits = if (scaled - nearest).abs() < 1e-9 {
        nearest
    } else {
        round(scaled)
    };
    format!("{digits}e{}", exponent - 2)
        .parse()
        .expect("a number in scientific notation parses")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pick_prefers_the_band_middle_then_the_nearest_outside_then_the_lower_l() {
        let band = [0.78, 0.95];
        // 0.87 is nearer 0.865 than 0.93.
        assert_eq!(
            pick(band, [(1, 0.93), (2, 0.87), (3, 0.6)]),
            Some((2, 0.87))
        );
        // Nothing inside: 0.97 is 0.02 above, 0.7 is 0.08 below.
        assert_eq!(pick(band, [(1, 0.97), (2, 0.7)]), Some((1, 0.97)));
        // Inside, even at the band's edge, beats just outside.
        assert_eq!(pick(band, [(1, 0.955), (2, 0.79)]), Some((2, 0.79)));
        // A tie keeps the first (lower) L.
        assert_eq!(pick(band, [(1, 0.85), (2, 0.88)]), Some((1, 0.85)));
        assert_eq!(pick::<u8>(band, []), None);
    }

    #[test]
    fn the_rule_gives_five_decreasing_levels_with_the_early_one_halfway() {
        // kuka7's L = 0 in this project's table3 runs: u = 0.963, f = 0.0426.
        let t = thresholds(0.963, 0.0426).unwrap();
        assert_eq!(t.len(), 5);
        assert!((t[0] - 0.75).abs() < 1e-12, "{t:?}");
        assert!((t[EARLY] - 0.50).abs() < 1e-12, "{t:?}");
        // 0.503 * (0.0426 / 0.503)^(1/3) = 0.2204 -> 22 points; ^(2/3) = 0.0968 -> 9.7 points.
        assert!((t[2] - 0.22).abs() < 1e-12, "{t:?}");
        assert!((t[3] - 0.097).abs() < 1e-12, "{t:?}");
        // f = 4.26 points rounded up to 4.3: L = 0's last mean reaches it.
        assert!((t[4] - 0.043).abs() < 1e-12 && t[4] >= 0.0426, "{t:?}");
        assert!(t.windows(2).all(|w| w[1] < w[0]));
    }

    #[test]
    fn levels_that_round_together_are_kept_once_and_the_last_is_reached() {
        // Little learning: u = 0.30, f = 0.25 -> 29 -> 30, 27.5 -> 30 (dropped), ...
        let t = thresholds(0.30, 0.25).unwrap();
        assert!(t.windows(2).all(|w| w[1] < w[0]), "{t:?}");
        assert!(*t.last().unwrap() >= 0.25, "{t:?}");
        assert!(t.len() < 5, "{t:?}");
        // A tiny last rate keeps two significant digits: 0.00123 -> 0.0013.
        let t = thresholds(0.9, 0.00123).unwrap();
        assert!((t.last().unwrap() - 0.0013).abs() < 1e-15, "{t:?}");
    }

    #[test]
    fn rates_that_do_not_fall_or_are_not_rates_are_refused() {
        assert_eq!(
            thresholds(0.5, 0.5),
            Err(ThresholdError::NotLearned {
                untrained: 0.5,
                last: 0.5
            })
        );
        assert!(matches!(
            thresholds(f64::NAN, 0.1),
            Err(ThresholdError::NotARate {
                what: "untrained",
                ..
            })
        ));
        assert!(matches!(
            thresholds(0.9, -0.1),
            Err(ThresholdError::NotARate { what: "last", .. })
        ));
    }
}
