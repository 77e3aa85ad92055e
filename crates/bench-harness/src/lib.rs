//! The experiment machinery of feedfreq: TOML specs → a grid of independent runs → a parallel,
//! resumable runner → a result store of one file per run (and the committed run archive).
//! Turning stored runs into tables and figures is `feedfreq-report`'s job.
//!
//! Data flow: [`spec::Spec::load`] checks a spec at a scale and resolves it into a plan — one
//! [`spec::ConditionPlan`] per condition (or hyperparameter set), the schedules by
//! [`grid::ScheduleKey`], and every run of the grid listed once ([`spec::Spec::runs`],
//! optionally one [`grid::Shard`] of them); [`runner::run_grid`] trains the pending ones on
//! worker threads, longest first, and saves each through [`store::Store`] (atomic writes, spec
//! hash, resume; [`runner::grid_status`]: what a grid would do, touching nothing). The paper's
//! hyperparameter search (Table 2) is `feedfreq-tuning`; [`sets`] reads its trial logs.
//!
//! Invariants: a run's file depends only on the spec, its key and the build (never on the
//! thread count or on other runs); a store never mixes results of two spec hashes; finished
//! results are never deleted.
//!
//! The crate's README follows: what the crate is for, and an example (a doc test).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod archive;
pub mod export;
pub mod grid;
pub mod learner;
pub mod runner;
pub mod sets;
pub mod spec;
pub mod store;

/// Software version written into every result (provenance only: it identifies no numbers).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The numerics version: what identifies the bits a training run produces. It is part of every
/// run hash and spec hash and is written into every run record and results manifest; a stored
/// run of another version is refused with an error, never reused.
///
/// Bump it in the same commit as any change that moves a bit of any run (learner, network
/// kernels, kinematics, datasets, teacher, evaluation, a default hyperparameter), and pin the new
/// digests in `tests/numerics.rs`, which fails when the bits of its pinned runs move while this
/// constant stays (`CHANGELOG.md` names the version of each release):
/// 1 — the learner with the semi-gradient critic by default and softplus
///     activations. Which point a condition name means (`nao4`: the wrist point, `nao4-hand`:
///     Kofinas' hand point) and a robot file's task geometry are part of the condition's identity
///     in every run hash, not of this version.
pub const NUMERICS_VERSION: u32 = 1;
