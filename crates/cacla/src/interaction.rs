//! The reaching task with the teacher in the loop, one executed action at a time (Methods,
//! "Interactive RL Setup", "Episodes"): what any agent — this crate's CACLA+Var or a Python one
//! behind the Gymnasium environment of `crates/py` — faces.
//!
//! A step executes the action; the feedback channel draws whether the teacher is consulted
//! (probability L) and, if so, judges the move; a mistake is undone at once, so the agent is
//! back in the state it acted from and the step teaches nothing. The goal zone ends the episode
//! (terminal) unless the action that entered it was undone; Steps_max ends it otherwise
//! (truncated, not terminal), counting a corrected action as [`StepCount`] says.
//!
//! Seeds: the teacher's draws come from streams 3 (consultations) and 4 (wrong verdicts of an
//! imperfect teacher) of the agent seed, as in [`crate::training`], so a Python agent with seed
//! s meets exactly the consultations a Rust agent with seed s meets after the same actions.

use crate::environment::{Reaching, Transition};
use crate::training::streams;
use feedfreq_kinematics::Condition;
use feedfreq_rng::{SeedRng, stream};
use feedfreq_teacher::{Feedback, Imperfection, Progress, Schedule, StepCount, Verdict};
use serde::{Deserialize, Serialize};

/// What one executed action came to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Distances before and after the action, as executed (before any undo).
    pub transition: Transition,
    /// `None`: the teacher was not consulted (or is silent, its budget spent).
    pub verdict: Option<Verdict>,
    /// The teacher called the action a mistake and it was undone: the state is the one the
    /// agent acted from, and the step is not learnt from.
    pub corrected: bool,
    /// The goal zone was entered and the action stands: reward 1, the episode ends (terminal).
    pub reached: bool,
    /// Steps_max is spent without reaching the goal: the episode ends, not terminal.
    pub truncated: bool,
}

impl Step {
    /// The reward of the step: 1 on reaching the goal zone, else 0 (a corrected step earns 0).
    pub fn reward(&self) -> f32 {
        if self.reached { 1.0 } else { 0.0 }
    }
}

/// An [`Interaction`] between two steps, as [`Interaction::save`] takes it: the feedback
/// channel (its draws included), the configuration, the goal and the episode's account. The
/// distance to the goal is not stored: it is recomputed from the configuration, with the same
/// bits.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct InteractionState {
    /// The feedback channel.
    pub feedback: Feedback<SeedRng>,
    /// The moving joints (radians).
    pub joints: Vec<f64>,
    /// The goal (task-space coordinates).
    pub goal: Vec<f64>,
    /// Steps_max spent in the episode.
    pub used: u32,
    /// Actions executed in the episode.
    pub executed: u32,
}

/// One agent's environment and teacher: a [`Reaching`] task, its feedback channel and the
/// Steps_max account of the current episode. Allocates nothing per step.
#[derive(Clone, Debug)]
pub struct Interaction {
    env: Reaching,
    feedback: Feedback<SeedRng>,
    charge: StepCount,
    steps_max: u32,
    /// Steps_max spent in this episode.
    used: u32,
    /// Actions executed in this episode.
    executed: u32,
}

impl Interaction {
    /// The task of `condition` with the teacher of `schedule` and `teacher`, its draws from the
    /// streams of agent seed `seed`.
    pub fn new(
        condition: Condition,
        schedule: Schedule,
        teacher: Imperfection,
        steps_max_counts: StepCount,
        seed: u64,
    ) -> Interaction {
        let steps_max = condition.steps_max() as u32;
        let feedback = Feedback::new(schedule, stream(seed, streams::TEACHER))
            .imperfect(teacher, stream(seed, streams::ADVICE));
        Interaction {
            env: Reaching::new(condition),
            feedback,
            charge: steps_max_counts,
            steps_max,
            used: 0,
            executed: 0,
        }
    }

    /// Restarts the teacher's draws from agent seed `seed`: the channel is then the one
    /// [`Interaction::new`] builds with that seed (L at epoch 1's value, every count zero), and
    /// the episode account is zero; call [`Interaction::reset`] before the next step. Cheaper
    /// than building anew, which estimates the condition's task box again.
    pub fn reseed(&mut self, seed: u64) {
        self.feedback.restart(
            stream(seed, streams::TEACHER),
            stream(seed, streams::ADVICE),
        );
        self.used = 0;
        self.executed = 0;
    }

    /// What of the interaction changes as it runs, for saving it mid-run.
    pub fn save(&self) -> InteractionState {
        InteractionState {
            feedback: self.feedback.clone(),
            joints: self.env.joints().to_vec(),
            goal: self.env.goal().to_vec(),
            used: self.used,
            executed: self.executed,
        }
    }

    /// Restores what [`Interaction::save`] saved from an interaction of the same condition:
    /// the next step is then the one the saved interaction would have taken. The condition's
    /// shapes are checked (an error says which), nothing else.
    pub fn restore(&mut self, state: InteractionState) -> Result<(), String> {
        let cond = self.env.condition();
        if state.joints.len() != cond.dof() || state.goal.len() != cond.task_dim() {
            return Err(format!(
                "a saved interaction of {} joints and {} goal coordinates, but {} has {} and {}",
                state.joints.len(),
                state.goal.len(),
                cond.name(),
                cond.dof(),
                cond.task_dim()
            ));
        }
        self.env.reset(&state.joints, &state.goal);
        self.feedback = state.feedback;
        self.used = state.used;
        self.executed = state.executed;
        Ok(())
    }

    /// The environment.
    pub fn env(&self) -> &Reaching {
        &self.env
    }
    /// The feedback channel: schedule, teacher and their counts.
    pub fn feedback(&self) -> &Feedback<SeedRng> {
        &self.feedback
    }
    /// Steps_max of the condition.
    pub fn steps_max(&self) -> u32 {
        self.steps_max
    }
    /// Actions executed in the current episode (corrected ones included).
    pub fn executed(&self) -> u32 {
        self.executed
    }
    /// Steps_max spent in the current episode.
    pub fn used(&self) -> u32 {
        self.used
    }

    /// Sets L for the epoch about to start and resets the per-epoch feedback counts.
    pub fn begin_epoch(&mut self, progress: &Progress) {
        self.feedback.begin_epoch(progress);
    }

    /// Starts an episode at configuration `start` with task-space `goal`.
    pub fn reset(&mut self, start: &[f64], goal: &[f64]) {
        self.env.reset(start, goal);
        self.used = 0;
        self.executed = 0;
    }

    /// The scaled state (see [`Reaching::state`]) into `out`.
    pub fn state(&self, out: &mut [f32]) {
        self.env.state(out);
    }

    /// Executes `action` (each in [-1, 1], one per moving joint), lets the teacher judge it and
    /// undoes it if the teacher says so. The caller ends the episode when the step is
    /// `reached` or `truncated`.
    #[inline]
    pub fn step(&mut self, action: &[f32]) -> Step {
        let transition = self.env.apply(action);
        self.executed += 1;
        let verdict = self
            .feedback
            .consult(transition.distance_before, transition.distance_after);
        let corrected = verdict == Some(Verdict::Mistake);
        self.used += self.charge.cost(corrected);
        if corrected {
            self.env.undo();
        }
        let reached = !corrected && transition.reached;
        Step {
            transition,
            verdict,
            corrected,
            reached,
            truncated: !reached && self.used >= self.steps_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interaction(l: f64, charge: StepCount) -> Interaction {
        Interaction::new(
            Condition::kuka2(),
            Schedule::constant(l).unwrap(),
            Imperfection::default(),
            charge,
            5,
        )
    }

    #[test]
    fn a_mistake_is_undone_and_ends_nothing() {
        let mut it = interaction(0.99, StepCount::Executed);
        it.reset(&[0.0, 0.0], &[0.5, 0.3]);
        let mut before = [0.0f32; 4];
        it.state(&mut before);
        // Alternate a move and its reverse: one of the two moves away from the goal.
        let mut corrected = 0;
        for k in 0..20 {
            let a = if k % 2 == 0 { [0.4, -0.3] } else { [-0.4, 0.3] };
            let mut s0 = [0.0f32; 4];
            it.state(&mut s0);
            let s = it.step(&a);
            let mut s1 = [0.0f32; 4];
            it.state(&mut s1);
            if s.corrected {
                corrected += 1;
                assert_eq!(s0, s1, "a corrected step leaves the state as it was");
                assert!(!s.reached && s.reward() == 0.0);
                assert!(s.transition.distance_after > s.transition.distance_before);
            }
        }
        assert!(corrected > 5, "{corrected}");
        assert_eq!(it.executed(), 20);
    }

    /// Steps `it` with a fixed cycle of actions, returning every outcome and state.
    fn walk(it: &mut Interaction, n: usize) -> Vec<(Step, [f32; 4])> {
        (0..n)
            .map(|k| {
                let a = [[0.4, -0.3], [-0.4, 0.3], [0.9, 0.2]][k % 3];
                let s = it.step(&a);
                let mut state = [0.0f32; 4];
                it.state(&mut state);
                if s.reached || s.truncated {
                    it.reset(&[0.1, -0.2], &[0.5, 0.3]);
                }
                (s, state)
            })
            .collect()
    }

    #[test]
    fn a_reseeded_interaction_is_a_new_one() {
        let mut used = interaction(0.6, StepCount::Executed);
        used.reset(&[0.0, 0.0], &[0.5, 0.3]);
        walk(&mut used, 50);
        used.reseed(9);
        let mut new = Interaction::new(
            Condition::kuka2(),
            Schedule::constant(0.6).unwrap(),
            Imperfection::default(),
            StepCount::Executed,
            9,
        );
        for it in [&mut used, &mut new] {
            it.reset(&[0.0, 0.0], &[0.5, 0.3]);
        }
        assert_eq!(walk(&mut used, 200), walk(&mut new, 200));
    }

    #[test]
    fn a_restored_interaction_takes_the_saved_ones_next_steps() {
        let mut it = interaction(0.7, StepCount::UndoAsStep);
        it.reset(&[0.0, 0.0], &[0.5, 0.3]);
        walk(&mut it, 37);
        let saved = it.save();
        let mut other = interaction(0.1, StepCount::UndoAsStep);
        other.restore(saved.clone()).unwrap();
        assert_eq!(
            other.env().distance().to_bits(),
            it.env().distance().to_bits()
        );
        assert_eq!(walk(&mut other, 200), walk(&mut it, 200));
        let mut nao = Interaction::new(
            Condition::nao4(),
            Schedule::constant(0.5).unwrap(),
            Imperfection::default(),
            StepCount::Executed,
            1,
        );
        assert!(nao.restore(saved).unwrap_err().contains("nao4"));
    }

    #[test]
    fn steps_max_truncates_as_the_step_count_says() {
        for charge in StepCount::ALL {
            let mut it = interaction(0.99, charge);
            it.reset(&[0.0, 0.0], &[0.5, 0.3]);
            // Moving away from the goal is corrected (almost always at L = 0.99) until a joint
            // sits at its limit; then the moves stand and nothing is reached.
            let (mut executed, mut corrected) = (0u64, 0u64);
            loop {
                let used_before = it.used();
                let s = it.step(&[-1.0, -1.0]);
                executed += 1;
                corrected += u64::from(s.corrected);
                assert!(!s.reached);
                assert_eq!(u64::from(it.used()), charge.steps(executed, corrected));
                if s.truncated {
                    assert!(used_before < it.steps_max() && it.used() >= it.steps_max());
                    break;
                }
                assert!(executed < 100_000, "{charge:?} never truncates");
            }
            assert!(corrected > 0, "{charge:?}");
            assert_eq!(u64::from(it.executed()), executed);
        }
    }
}
