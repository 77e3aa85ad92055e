//! The workspace's end-to-end tests as one test binary: each file below is a module, so the
//! suite links once and all its tests run in one parallel test run (`cargo test --test e2e`;
//! one file's tests: `cargo test --test e2e archive::`).

mod common;

mod archive;
mod bad_input;
mod beyond;
mod regression;
mod release;
mod resume;
mod reuse;
mod robots;
mod sets;
mod tables;
mod tasks;
mod tidy;
mod train;
mod tune;
