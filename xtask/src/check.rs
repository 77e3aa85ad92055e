//! `cargo xtask check`: the archive tier of the tests.
//!
//! The workspace's tests come in two tiers. `cargo test --workspace` is the edit loop: unit and
//! property tests, the end-to-end tests on tiny specs, small golden files and fixture archives.
//! The archive tier is every check that regenerates something from the paper-scale run archive
//! (`archive/`) and compares it with what the repository states: `docs/RESULTS.md` (`docs
//! --check`), the documented figures (`figures --check`), the tables the documents quote, the
//! step counts, the rank bands, the paper-scale golden tables, the pre-registered prediction
//! (`predict --check`), a retrained sample of archived runs and the Python study's golden files.
//! Those tests live beside the others in `tests/` and are marked
//! `#[ignore = "archive tier: cargo xtask check"]`, so that the edit loop skips them and this
//! command runs exactly them.
//!
//! It builds the end-to-end test binary in the release profile (the binary it drives is the
//! `cargo xtask` binary itself), lists its ignored tests, runs each in a process of its own,
//! `--jobs` at a time, and prints each test's time, slowest first. A failing test prints its
//! output and makes the command fail; every test runs either way.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use std::process::Command;
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Tests run at once (default: the machine's cores). Each may start commands that use
    /// two threads of their own.
    #[arg(long)]
    jobs: Option<usize>,
    /// Only the archive-tier tests whose name contains this (repeatable), e.g. `regression::`.
    #[arg(long = "only", value_name = "TEXT")]
    only: Vec<String>,
    /// List the archive tier's tests and run nothing.
    #[arg(long)]
    list: bool,
}

/// One archive-tier test's outcome.
#[derive(Debug)]
pub struct Outcome {
    pub name: String,
    pub passed: bool,
    pub time: Duration,
    output: String,
}

pub fn run(args: &CheckArgs) -> Result<()> {
    if args.jobs == Some(0) {
        bail!("--jobs 0: allowed is a whole number >= 1");
    }
    let binary = build_e2e()?;
    let mut tests = list(&binary)?;
    if !args.only.is_empty() {
        tests.retain(|t| args.only.iter().any(|o| t.contains(o.as_str())));
        if tests.is_empty() {
            bail!(
                "--only {}: no archive-tier test matches; `cargo xtask check --list` lists them",
                args.only.join(", ")
            );
        }
    }
    if args.list {
        for t in &tests {
            println!("{t}");
        }
        return Ok(());
    }
    let jobs = args.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(usize::from)
            .unwrap_or(1)
    });
    eprintln!(
        "check: {} archive-tier tests, {} at a time",
        tests.len(),
        jobs.min(tests.len())
    );
    let started = Instant::now();
    let outcomes = run_all(&binary, &tests, jobs);
    print!("{}", report(&outcomes, started.elapsed()));
    let failed: Vec<&str> = outcomes
        .iter()
        .filter(|o| !o.passed)
        .map(|o| o.name.as_str())
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} of {} archive-tier tests failed: {}",
            failed.len(),
            outcomes.len(),
            failed.join(", ")
        );
    }
    Ok(())
}

/// Builds the end-to-end test binary in the release profile and returns its path. Cargo's own
/// output (compiling, warnings) goes to stderr as usual.
fn build_e2e() -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(&cargo)
        .args([
            "test",
            "--release",
            "--package",
            "xtask",
            "--test",
            "e2e",
            "--no-run",
            "--message-format",
            "json-render-diagnostics",
        ])
        .current_dir(crate::paths::root())
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("running {}", cargo.to_string_lossy()))?;
    if !out.status.success() {
        bail!("building the end-to-end tests (release) failed");
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "e2e")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
        .context("cargo built no e2e test executable")
}

/// The ignored tests of the binary: the archive tier.
fn list(binary: &std::path::Path) -> Result<Vec<String>> {
    let out = Command::new(binary)
        .args(["--ignored", "--list", "--format", "terse"])
        .output()
        .with_context(|| format!("listing the tests of {}", binary.display()))?;
    if !out.status.success() {
        bail!("{} --list failed", binary.display());
    }
    let tests: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.strip_suffix(": test"))
        .map(str::to_owned)
        .collect();
    if tests.is_empty() {
        bail!("{} lists no archive-tier tests", binary.display());
    }
    Ok(tests)
}

/// Runs every test in a process of its own, `jobs` at a time, in the order listed; outcomes in
/// that order.
fn run_all(binary: &std::path::Path, tests: &[String], jobs: usize) -> Vec<Outcome> {
    let next = Mutex::new(0usize);
    let done: Mutex<Vec<Option<Outcome>>> = Mutex::new((0..tests.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(tests.len()) {
            s.spawn(|| {
                loop {
                    let i = {
                        let mut n = next.lock().unwrap();
                        let i = *n;
                        *n += 1;
                        i
                    };
                    let Some(name) = tests.get(i) else { break };
                    let outcome = run_one(binary, name);
                    eprintln!(
                        "check: {} {name} ({:.1} s)",
                        if outcome.passed { "ok" } else { "FAILED" },
                        outcome.time.as_secs_f64()
                    );
                    done.lock().unwrap()[i] = Some(outcome);
                }
            });
        }
    });
    done.into_inner()
        .unwrap()
        .into_iter()
        .map(|o| o.expect("every test ran"))
        .collect()
}

fn run_one(binary: &std::path::Path, name: &str) -> Outcome {
    let started = Instant::now();
    let result = Command::new(binary)
        .args(["--ignored", "--exact", name, "--test-threads", "1"])
        .env("CI", "1")
        .output();
    let time = started.elapsed();
    match result {
        Ok(out) => Outcome {
            name: name.to_owned(),
            // `--exact` with a name that matched nothing would pass having run nothing.
            passed: out.status.success()
                && String::from_utf8_lossy(&out.stdout).contains("1 passed"),
            time,
            output: format!(
                "{}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ),
        },
        Err(e) => Outcome {
            name: name.to_owned(),
            passed: false,
            time,
            output: format!("could not start {}: {e}", binary.display()),
        },
    }
}

/// What the command prints: each failing test's output, then every test slowest first with
/// its time, then one summary line.
pub fn report(outcomes: &[Outcome], wall: Duration) -> String {
    let mut out = String::new();
    for o in outcomes.iter().filter(|o| !o.passed) {
        out += &format!("---- {} ----\n{}\n", o.name, o.output.trim_end());
    }
    let mut by_time: Vec<&Outcome> = outcomes.iter().collect();
    by_time.sort_by(|a, b| b.time.cmp(&a.time).then(a.name.cmp(&b.name)));
    out += "archive tier, slowest first:\n";
    for o in by_time {
        out += &format!(
            "{:>8.1} s  {:<6}  {}\n",
            o.time.as_secs_f64(),
            if o.passed { "ok" } else { "FAILED" },
            o.name
        );
    }
    let passed = outcomes.iter().filter(|o| o.passed).count();
    out += &format!(
        "check: {passed} of {} archive-tier tests passed in {:.1} s\n",
        outcomes.len(),
        wall.as_secs_f64()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_lists_failures_first_then_every_test_slowest_first() {
        let o = |name: &str, passed, secs| Outcome {
            name: name.into(),
            passed,
            time: Duration::from_secs(secs),
            output: format!("output of {name}"),
        };
        let text = report(
            &[o("a", true, 1), o("b", false, 5), o("c", true, 3)],
            Duration::from_secs(6),
        );
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "---- b ----");
        assert_eq!(lines[1], "output of b");
        let order: Vec<&str> = lines
            .iter()
            .skip_while(|l| !l.starts_with("archive tier"))
            .skip(1)
            .take(3)
            .map(|l| l.split_whitespace().last().unwrap())
            .collect();
        assert_eq!(order, ["b", "c", "a"]);
        assert!(lines.last().unwrap().contains("2 of 3"));
    }
}
