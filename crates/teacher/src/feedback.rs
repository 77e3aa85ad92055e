//! The feedback channel between agent and teacher: per step, a fresh draw decides whether the
//! teacher is consulted (with probability L); if so, the teacher judges the action.

use crate::ask_likelihood::{AskLikelihood, Progress, Schedule};
use crate::imperfection::Imperfection;
use crate::teacher::{MistakeCorrecting, Teacher, Verdict};
use feedfreq_rng::unit;
use rand_core::Rng;
use serde::{Deserialize, Serialize};

/// Consultations and reported mistakes, counted per epoch by the caller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FeedbackCounts {
    /// Steps on which the teacher was consulted.
    pub consultations: u64,
    /// Consultations on which the teacher reported a mistake (the action was undone).
    pub mistakes: u64,
}

/// Schedule + teacher + the generator of the consultation draws.
///
/// The draw is made on every step, whatever L is, so runs with different L see the same
/// sequence of draws: the steps consulted at a smaller L are a subset of those at a larger one.
///
/// Serialisable (with a generator that is: `feedfreq_rng::SeedRng` is), so a channel can be
/// saved mid-run and restored to continue with the same draws.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Feedback<R, T = MistakeCorrecting> {
    schedule: Schedule,
    teacher: T,
    rng: R,
    current: AskLikelihood,
    counts: FeedbackCounts,
    imperfection: Imperfection,
    /// Draws for wrong verdicts (only when the error rate is above 0).
    advice: Option<R>,
    /// Over the whole run, for the budgets.
    total: FeedbackCounts,
}

impl<R: Rng> Feedback<R, MistakeCorrecting> {
    /// The paper's mistake-correcting teacher under `schedule`, drawing from `rng`.
    pub fn new(schedule: Schedule, rng: R) -> Self {
        Feedback::with_teacher(schedule, MistakeCorrecting, rng)
    }
}

impl<R: Rng, T: Teacher> Feedback<R, T> {
    /// Another `teacher` under `schedule`, drawing the consultations from `rng`; L starts at the
    /// schedule's value for epoch 1.
    pub fn with_teacher(schedule: Schedule, teacher: T, rng: R) -> Self {
        let current = schedule.at(&Progress {
            epoch: 1,
            ..Progress::default()
        });
        Feedback {
            schedule,
            teacher,
            rng,
            current,
            counts: FeedbackCounts::default(),
            imperfection: Imperfection::default(),
            advice: None,
            total: FeedbackCounts::default(),
        }
    }

    /// The same channel with an imperfect teacher (see [`Imperfection`]); `advice` is the
    /// generator of its wrong verdicts, a stream of its own.
    pub fn imperfect(mut self, imperfection: Imperfection, advice: R) -> Self {
        self.imperfection = imperfection;
        self.advice = (imperfection.error_rate > 0.0).then_some(advice);
        self
    }

    /// The same channel as new again, its draws from `rng` and `advice`: L back at the
    /// schedule's value for epoch 1, every count zero. Equal to building it anew with
    /// [`Feedback::with_teacher`] and [`Feedback::imperfect`] from the same schedule, teacher and
    /// imperfection.
    pub fn restart(&mut self, rng: R, advice: R) {
        self.current = self.schedule.at(&Progress {
            epoch: 1,
            ..Progress::default()
        });
        self.rng = rng;
        self.counts = FeedbackCounts::default();
        self.total = FeedbackCounts::default();
        self.advice = (self.imperfection.error_rate > 0.0).then_some(advice);
    }

    /// Counts over the whole run.
    pub fn totals(&self) -> FeedbackCounts {
        self.total
    }

    /// Whether a budget is spent: the teacher is silent from now on.
    fn silent(&self) -> bool {
        self.imperfection.is_spent(self.total)
    }

    /// Sets L for the epoch about to start and resets the per-epoch counts.
    pub fn begin_epoch(&mut self, progress: &Progress) {
        self.current = self.schedule.at(progress);
        self.counts = FeedbackCounts::default();
    }

    /// L in force.
    pub fn ask_likelihood(&self) -> AskLikelihood {
        self.current
    }

    /// Counts since the last [`Feedback::begin_epoch`].
    pub fn counts(&self) -> FeedbackCounts {
        self.counts
    }

    /// One step's feedback: `None` when the teacher is not consulted, else its verdict.
    #[inline]
    pub fn consult(&mut self, distance_before: f64, distance_after: f64) -> Option<Verdict> {
        // Consulted iff u < L, so L = 0 never consults.
        let u = unit(&mut self.rng);
        if u >= self.current.value() || self.silent() {
            return None;
        }
        self.counts.consultations += 1;
        self.total.consultations += 1;
        let mut verdict = self.teacher.judge(distance_before, distance_after);
        if let Some(advice) = &mut self.advice
            && unit(advice) < self.imperfection.error_rate
        {
            verdict = match verdict {
                Verdict::Good => Verdict::Mistake,
                Verdict::Mistake => Verdict::Good,
            };
        }
        if verdict == Verdict::Mistake {
            self.counts.mistakes += 1;
            self.total.mistakes += 1;
        }
        Some(verdict)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::SeedableRng;

    fn feedback(l: f64) -> Feedback<ChaCha8Rng> {
        Feedback::new(Schedule::constant(l).unwrap(), ChaCha8Rng::seed_from_u64(5))
    }

    #[test]
    fn zero_never_consults() {
        let mut f = feedback(0.0);
        for _ in 0..100_000 {
            assert_eq!(f.consult(1.0, 2.0), None);
        }
        assert_eq!(f.counts(), FeedbackCounts::default());
    }

    /// The consultation frequency is binomial(n, L): within 5 standard deviations of n L.
    #[test]
    fn consultation_frequency_matches_l() {
        let n = 200_000u64;
        for l in AskLikelihood::paper_grid() {
            let mut f = feedback(l.value());
            for _ in 0..n {
                f.consult(1.0, 0.5);
            }
            let p = l.value();
            let sd = (n as f64 * p * (1.0 - p)).sqrt();
            let got = f.counts().consultations as f64;
            assert!(
                (got - n as f64 * p).abs() <= 5.0 * sd + 1e-9,
                "L={p}: {got}"
            );
            assert_eq!(f.counts().mistakes, 0, "0.5 < 1.0 is never a mistake");
        }
    }

    #[test]
    fn mistakes_are_counted_and_epochs_reset_counts() {
        let mut f = Feedback::new(Schedule::paper_adaptive(), ChaCha8Rng::seed_from_u64(1));
        assert_eq!(f.ask_likelihood().value(), 0.0);
        f.begin_epoch(&Progress {
            epoch: 18,
            ..Progress::default()
        });
        assert_eq!(f.ask_likelihood().value(), 0.99);
        let verdicts: Vec<_> = (0..1000).map(|_| f.consult(1.0, 1.0)).collect();
        let mistakes = verdicts
            .iter()
            .filter(|v| **v == Some(Verdict::Mistake))
            .count() as u64;
        assert_eq!(f.counts().mistakes, mistakes);
        assert_eq!(f.counts().consultations, mistakes);
        assert!(mistakes > 950);
        f.begin_epoch(&Progress {
            epoch: 19,
            ..Progress::default()
        });
        assert_eq!(f.counts(), FeedbackCounts::default());
    }

    fn imperfect(l: f64, imperfection: Imperfection) -> Feedback<ChaCha8Rng> {
        feedback(l).imperfect(imperfection, ChaCha8Rng::seed_from_u64(99))
    }

    #[test]
    fn a_restarted_channel_is_a_new_one() {
        let noisy = Imperfection {
            error_rate: 0.3,
            correction_budget: Some(40),
            ..Imperfection::default()
        };
        let mut used = Feedback::new(Schedule::paper_adaptive(), ChaCha8Rng::seed_from_u64(1))
            .imperfect(noisy, ChaCha8Rng::seed_from_u64(2));
        used.begin_epoch(&Progress {
            epoch: 18,
            ..Progress::default()
        });
        for i in 0..500 {
            used.consult(1.0, if i % 2 == 0 { 0.5 } else { 1.5 });
        }
        assert!(used.totals().mistakes > 0);
        used.restart(ChaCha8Rng::seed_from_u64(7), ChaCha8Rng::seed_from_u64(8));
        let mut new = Feedback::new(Schedule::paper_adaptive(), ChaCha8Rng::seed_from_u64(7))
            .imperfect(noisy, ChaCha8Rng::seed_from_u64(8));
        assert_eq!(used.ask_likelihood(), new.ask_likelihood());
        assert_eq!((used.counts(), used.totals()), (new.counts(), new.totals()));
        for epoch in [1, 18] {
            let progress = Progress {
                epoch,
                ..Progress::default()
            };
            used.begin_epoch(&progress);
            new.begin_epoch(&progress);
            for i in 0..500 {
                let d = if i % 3 == 0 { 0.5 } else { 1.5 };
                assert_eq!(used.consult(1.0, d), new.consult(1.0, d));
            }
        }
        assert_eq!(used.totals(), new.totals());
    }

    #[test]
    fn a_saved_channel_goes_on_with_the_same_draws() {
        let mut f = imperfect(
            0.7,
            Imperfection {
                error_rate: 0.2,
                ..Imperfection::default()
            },
        );
        for _ in 0..123 {
            f.consult(1.0, 0.5);
        }
        let text = serde_json::to_string(&f).unwrap();
        let mut g: Feedback<ChaCha8Rng> = serde_json::from_str(&text).unwrap();
        for i in 0..1000 {
            let d = if i % 2 == 0 { 0.5 } else { 1.5 };
            assert_eq!(f.consult(1.0, d), g.consult(1.0, d));
        }
        assert_eq!(f.totals(), g.totals());
    }

    #[test]
    fn an_ideal_imperfection_changes_nothing() {
        let (mut a, mut b) = (feedback(0.6), imperfect(0.6, Imperfection::default()));
        for i in 0..10_000 {
            let d = if i % 3 == 0 { 0.5 } else { 1.5 };
            assert_eq!(a.consult(1.0, d), b.consult(1.0, d));
        }
        assert_eq!(a.totals(), b.totals());
    }

    #[test]
    fn wrong_verdicts_come_at_the_error_rate_on_the_same_consulted_steps() {
        let eps = 0.2;
        let (mut ideal, mut noisy) = (
            feedback(0.5),
            imperfect(
                0.5,
                Imperfection {
                    error_rate: eps,
                    ..Imperfection::default()
                },
            ),
        );
        let (mut consulted, mut flipped) = (0u64, 0u64);
        for i in 0..100_000 {
            let d = if i % 2 == 0 { 0.5 } else { 1.5 };
            match (ideal.consult(1.0, d), noisy.consult(1.0, d)) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    consulted += 1;
                    flipped += u64::from(a != b);
                }
                other => panic!("the consultation draws must not move: {other:?}"),
            }
        }
        let n = consulted as f64;
        let sd = (n * eps * (1.0 - eps)).sqrt();
        assert!(
            (flipped as f64 - n * eps).abs() < 5.0 * sd,
            "{flipped} of {consulted}"
        );
    }

    #[test]
    fn a_spent_budget_silences_the_teacher_for_the_rest_of_the_run() {
        let mut f = imperfect(
            0.9,
            Imperfection {
                correction_budget: Some(50),
                ..Imperfection::default()
            },
        );
        // Every consulted step is a mistake: 50 corrections, then silence, across epochs too.
        let verdicts: Vec<_> = (0..1000).map(|_| f.consult(1.0, 2.0)).collect();
        assert_eq!(verdicts.iter().filter(|v| v.is_some()).count(), 50);
        f.begin_epoch(&Progress {
            epoch: 2,
            ..Progress::default()
        });
        assert!((0..1000).all(|_| f.consult(1.0, 2.0).is_none()));
        assert_eq!(f.totals().mistakes, 50);
        let mut c = imperfect(
            0.9,
            Imperfection {
                consultation_budget: Some(7),
                ..Imperfection::default()
            },
        );
        let consulted = (0..1000).filter(|_| c.consult(1.0, 0.5).is_some()).count();
        assert_eq!((consulted, c.totals().consultations), (7, 7));
        assert!(
            Imperfection {
                error_rate: 1.0,
                ..Imperfection::default()
            }
            .check()
            .is_err()
        );
        assert!(
            Imperfection {
                error_rate: f64::NAN,
                ..Imperfection::default()
            }
            .check()
            .is_err()
        );
    }

    #[test]
    fn consulted_steps_at_smaller_l_are_a_subset() {
        let (mut lo, mut hi) = (feedback(0.3), feedback(0.7));
        for _ in 0..10_000 {
            let (a, b) = (lo.consult(1.0, 0.5), hi.consult(1.0, 0.5));
            assert!(a.is_none() || b.is_some());
        }
    }
}
