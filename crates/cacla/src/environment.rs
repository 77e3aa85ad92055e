//! The reaching task (Methods, "Task and Reward", "State and Action Spaces").
//!
//! * State: the moving joints scaled to [-1, 1] by their limits, then the goal's task-space
//!   coordinates scaled to [-1, 1] by the condition's task box. The end effector's position is
//!   not part of the state (NAO 4 DoF: 7 inputs; KUKA 7 DoF: 10; 2 DoF conditions: 4).
//! * Action: one value in [-1, 1] per moving joint, applied as a displacement of
//!   `action × π/10` rad; the new angles are clipped to the joint limits.
//! * Reward 1 when the tool point's distance to the goal becomes strictly smaller than the goal
//!   zone radius (the episode ends), 0 otherwise.
//!
//! Forward kinematics is evaluated once per executed action; [`Reaching::undo`] restores the
//! previous configuration and distance exactly, without re-evaluating.

use feedfreq_kinematics::{Condition, TaskBox, distance};

/// What one executed action did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Tool point to goal before the action (metres).
    pub distance_before: f64,
    /// Tool point to goal after it (metres).
    pub distance_after: f64,
    /// The goal zone was entered (reward 1, terminal).
    pub reached: bool,
}

/// One condition's reaching environment with one current (start, goal) pair.
#[derive(Clone, Debug)]
pub struct Reaching {
    cond: Condition,
    task_box: TaskBox,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    goal: [f64; 3],
    distance: f64,
    distance_prev: f64,
}

impl Reaching {
    /// The environment of `cond`; call [`Reaching::reset`] before the first step.
    pub fn new(cond: Condition) -> Reaching {
        let task_box = TaskBox::of(&cond);
        let dof = cond.dof();
        Reaching {
            cond,
            task_box,
            q: vec![0.0; dof],
            q_prev: vec![0.0; dof],
            goal: [0.0; 3],
            distance: f64::INFINITY,
            distance_prev: f64::INFINITY,
        }
    }

    /// The condition.
    pub fn condition(&self) -> &Condition {
        &self.cond
    }
    /// Network input width: moving joints + task dimension.
    pub fn state_dim(&self) -> usize {
        self.cond.dof() + self.cond.task_dim()
    }
    /// Network output width of the actor: one per moving joint.
    pub fn action_dim(&self) -> usize {
        self.cond.dof()
    }
    /// The moving joints' current angles (radians).
    pub fn joints(&self) -> &[f64] {
        &self.q
    }
    /// The current goal (task-space coordinates, length [`Condition::task_dim`]).
    pub fn goal(&self) -> &[f64] {
        &self.goal[..self.cond.task_dim()]
    }
    /// Current distance of the tool point to the goal (metres).
    pub fn distance(&self) -> f64 {
        self.distance
    }
    /// The task-space box goals are scaled to [-1, 1] with.
    pub fn task_box(&self) -> &TaskBox {
        &self.task_box
    }

    /// Starts an episode at configuration `start` with task-space `goal`.
    pub fn reset(&mut self, start: &[f64], goal: &[f64]) {
        self.q.copy_from_slice(start);
        self.goal[..goal.len()].copy_from_slice(goal);
        self.distance = self.measure();
        self.distance_prev = self.distance;
    }

    fn measure(&self) -> f64 {
        let mut x = [0.0; 3];
        self.cond.task_point(&self.q, &mut x);
        let d = self.cond.task_dim();
        distance(&x[..d], &self.goal[..d])
    }

    /// Writes the scaled state into `out` (length [`Reaching::state_dim`]).
    pub fn state(&self, out: &mut [f32]) {
        let dof = self.cond.dof();
        for ((o, &x), &(lo, hi)) in out.iter_mut().zip(&self.q).zip(self.cond.limits()) {
            *o = (2.0 * (x - lo) / (hi - lo) - 1.0) as f32;
        }
        for i in 0..self.cond.task_dim() {
            out[dof + i] = self.task_box.to_unit(i, self.goal[i]) as f32;
        }
    }

    /// Executes `action` (each in [-1, 1]): displaces every moving joint by `action × π/10`,
    /// clips to the limits, and reports the distances before and after.
    pub fn apply(&mut self, action: &[f32]) -> Transition {
        self.q_prev.copy_from_slice(&self.q);
        self.distance_prev = self.distance;
        let step = self.cond.max_displacement();
        for ((q, &a), &(lo, hi)) in self.q.iter_mut().zip(action).zip(self.cond.limits()) {
            *q = (*q + f64::from(a) * step).clamp(lo, hi);
        }
        self.distance = self.measure();
        Transition {
            distance_before: self.distance_prev,
            distance_after: self.distance,
            reached: self.distance < self.cond.goal_radius(),
        }
    }

    /// Undoes the last [`Reaching::apply`], restoring configuration and distance exactly.
    pub fn undo(&mut self) {
        self.q.copy_from_slice(&self.q_prev);
        self.distance = self.distance_prev;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_is_scaled_and_has_the_papers_width() {
        for (name, width) in [
            ("nao2", 4),
            ("nao4", 7),
            ("kuka2", 4),
            ("kuka4", 7),
            ("kuka7", 10),
        ] {
            let env = Reaching::new(Condition::by_name(name).unwrap());
            assert_eq!(env.state_dim(), width);
        }
        let mut env = Reaching::new(Condition::nao2());
        let lim = env.condition().limits().to_vec();
        env.reset(&[lim[0].0, lim[1].1], &[0.2, 0.1]);
        let mut s = [0.0f32; 4];
        env.state(&mut s);
        assert_eq!(&s[..2], &[-1.0, 1.0]);
        assert!(s[2..].iter().all(|x| x.abs() <= 1.0));
    }

    #[test]
    fn actions_displace_by_pi_over_ten_and_clip() {
        let mut env = Reaching::new(Condition::kuka2());
        env.reset(&[0.0, 2.0], &[0.5, 0.5]);
        env.apply(&[1.0, 1.0]);
        let max = 120f64.to_radians();
        assert!((env.joints()[0] - std::f64::consts::PI / 10.0).abs() < 1e-12);
        assert_eq!(env.joints()[1], max, "clipped at the limit");
        env.apply(&[-0.5, 0.0]);
        assert!(env.joints()[0].abs() < 1e-7 + std::f64::consts::PI / 20.0);
    }

    #[test]
    fn undo_restores_the_exact_previous_state() {
        let mut env = Reaching::new(Condition::nao4());
        env.reset(&[0.1, 0.2, 0.3, -0.4], &[0.1, 0.1, 0.1]);
        env.apply(&[0.3, -0.2, 0.9, 0.1]);
        let (q, d) = (env.joints().to_vec(), env.distance());
        let t = env.apply(&[-0.7, 0.4, 0.2, -0.9]);
        assert_eq!(t.distance_before, d);
        env.undo();
        assert_eq!(env.joints(), &q[..]);
        assert_eq!(env.distance().to_bits(), d.to_bits());
    }

    #[test]
    fn reaching_the_zone_is_strict() {
        let cond = Condition::kuka2();
        let mut env = Reaching::new(cond.clone());
        let mut goal = [0.0; 2];
        cond.task_point(&[0.3, 0.3], &mut goal);
        env.reset(&[0.0, 0.0], &goal);
        let t = env.apply(&[
            0.3 / (std::f64::consts::PI / 10.0) as f32,
            0.3 / (std::f64::consts::PI / 10.0) as f32,
        ]);
        assert!(t.reached && t.distance_after < 1e-6);
        assert!(t.distance_before > t.distance_after);
    }
}
