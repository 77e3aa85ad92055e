//! The learner of Harnack et al. (2022): CACLA+Var on the reaching tasks, with a
//! mistake-correcting teacher consulted with probability L (Methods, "Interactive RL Setup").
//!
//! * [`environment`]: the reaching task (state, action, reward, undo).
//! * [`interaction`]: the task with the teacher in the loop, one action at a time (what the
//!   trainer and the Python environment step through).
//! * [`evaluation`]: the greedy test protocol, in lockstep over a dataset, for any policy.
//! * [`agent`]: CACLA+Var on two `feedfreq-nn` MLPs.
//! * [`training`]: epochs of training with the teacher in the loop, evaluation, metrics.
//! * [`hyperparams`]: the hyperparameter set and its TOML files.
//! * [`capacity`]: dormant units, feature rank and parameter norms of the networks after an
//!   epoch, on a fixed probe set (beyond the paper).
//!
//! Invariants: everything random derives from one `u64` agent seed (plus the dataset seed);
//! the per-step loop allocates nothing (all buffers live in [`training::Run`], the agent and
//! the networks); a non-finite network output or TD error stops the run with an error naming
//! condition, L, seed, epoch and step.
//!
//! The crate's README follows: what the crate is for, and an example (a doc test).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod agent;
pub mod capacity;
pub mod environment;
pub mod evaluation;
pub mod hyperparams;
pub mod interaction;
pub mod training;

pub use agent::{CaclaVar, LearnError, NonFinite, Update};
pub use capacity::{Capacity, NetworkCapacity};
pub use environment::{Reaching, Transition};
pub use evaluation::Evaluator;
pub use hyperparams::{CriticGradient, Hyperparams, NetworkSpec};
pub use interaction::{Interaction, InteractionState, Step};
pub use training::{
    ACTOR_UPDATES_PER_STEP, ActorBudget, EpochMetrics, Evaluation, Event, Run, RunConfig,
    TrainError, WorkCounts, train,
};
