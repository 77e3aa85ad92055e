//! Teachers: who judges an action, and how (Methods, "Interactive RL Setup").

/// A teacher's judgement of one executed action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The action is acceptable; the agent learns from it.
    Good,
    /// The action is a mistake; the agent undoes it and explores another from the same state.
    Mistake,
}

/// Judges an action from the end effector's distance to the goal before and after it.
/// Implementations may be stochastic (an imperfect teacher) by holding their own generator.
pub trait Teacher {
    /// The verdict on an action that moved the end effector from `distance_before` to
    /// `distance_after` from the goal.
    fn judge(&mut self, distance_before: f64, distance_after: f64) -> Verdict;
}

/// The paper's teacher: an action is good only if it strictly decreased the distance to the goal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MistakeCorrecting;

impl Teacher for MistakeCorrecting {
    #[inline]
    fn judge(&mut self, distance_before: f64, distance_after: f64) -> Verdict {
        if distance_after < distance_before {
            Verdict::Good
        } else {
            Verdict::Mistake
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mistake_iff_the_distance_did_not_strictly_decrease() {
        let mut t = MistakeCorrecting;
        assert_eq!(t.judge(1.0, 0.5), Verdict::Good);
        assert_eq!(t.judge(1.0, 1.0), Verdict::Mistake);
        assert_eq!(t.judge(1.0, 1.5), Verdict::Mistake);
        assert_eq!(t.judge(0.2, 0.2 - 1e-15), Verdict::Good);
        assert_eq!(t.judge(1.0, f64::NAN), Verdict::Mistake);
    }
}
