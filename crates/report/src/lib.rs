//! From stored runs to the paper's artefacts: the reporting half of feedfreq.
//!
//! `feedfreq-bench-harness` trains a spec's grid and stores one record per run; this crate
//! reads those records back and computes and writes what the spec asks for.
//! [`analysis::analyse`] dispatches on the spec's kind (curves and effect tables, schedules,
//! relative complexity), computes with `feedfreq-stats` and writes the spec's outputs
//! (Markdown, CSV, LaTeX, SVG; [`analysis::analyse_partial`] for a grid still running);
//! [`paper`] holds the paper's published Tables 1–3 as data and compares every effect table with
//! Table 3 cell by cell; [`episode_bounds`] and [`search_space`] render Tables 1 and 2 (the
//! kinds that train nothing); [`sets`] and [`conclusions`] read a grid across hyperparameter sets;
//! [`teachers`] reads an effect table across a sweep of teachers and [`budgets`] when its
//! budgeted teachers fell silent; [`capacity`] the networks'
//! capacity of runs that measured it against their late divergence; [`plot`] draws the figures with plotters' SVG backend, which needs no system fonts;
//! [`output::Writer`] writes every file of a spec in the formats it asks for, and
//! [`table_order`] is the one rule for the order of a table's rows and columns.
//!
//! Invariant: reporting never trains and never changes a stored run; the same folder of runs
//! gives byte-identical outputs (no clock, no thread count, no map iteration order in them).
//!
//! The crate's README follows: what the crate is for, and an example (a doc test).
#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod analysis;
pub mod budgets;
pub mod capacity;
pub mod conclusions;
pub mod episode_bounds;
pub mod heuristic;
pub mod output;
pub mod paper;
pub mod plot;
pub mod search_space;
pub mod sets;
pub mod table_order;
pub mod tasks;
pub mod teachers;
pub mod verdict;
