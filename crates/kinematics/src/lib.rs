//! Forward kinematics of the NAO arm and the KUKA LBR iiwa 14 R820, the five reaching conditions
//! of Harnack et al. (2022), their task-space geometry and their datasets; and reaching tasks on
//! any serial arm from its URDF robot description (`robot`, `urdf`, `serial_chain`).
//!
//! Invariants:
//! * f64 throughout, metres and radians; chains evaluate exactly the joint vector given (clipping
//!   to joint limits belongs to the environment) and allocate nothing per evaluation.
//! * Every random draw is seeded and portable (ChaCha8, one stream per purpose).
//! * This crate knows nothing of learning.
//!
//! The crate's README follows: what the crate is for, and an example (a doc test).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod boundary;
pub mod chain;
pub mod condition;
pub mod dataset;
pub mod robot;
pub mod sampling;
pub mod serial_chain;
pub mod task_space;
pub mod urdf;

pub use chain::{Chain, KukaIiwa14, MAX_POINTS, NaoArm, NaoTool, Side};
pub use condition::{Condition, PAPER_NAMES, UnknownCondition, paper_condition};
pub use dataset::{Dataset, Datasets, Split, distance};
pub use glam::DVec3;
pub use serial_chain::SerialChain;
pub use task_space::{TaskBox, TaskSpace};
pub use urdf::{Description, RobotError};
