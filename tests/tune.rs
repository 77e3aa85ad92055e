//! `cargo xtask tune` end to end: a tiny search writes its trial log and chosen set, reports
//! progress in a batch log, scores any of its trials again, and a longer run of the same search
//! resumes from the log.

use crate::common::{Scratch, run_ok, xtask};

/// A tiny nao2 search into `out`, with `extra` arguments.
fn tune(out: &std::path::Path, trials: &str, extra: &[&str]) -> std::process::Output {
    run_ok(
        xtask()
            .args([
                "tune",
                "--condition",
                "nao2",
                "--trials",
                trials,
                "--epochs",
                "1",
                "--out-dir",
            ])
            .arg(out)
            .args(extra),
    )
}

#[test]
fn a_search_writes_its_set_and_resumes_from_its_log() {
    let scratch = Scratch::new("tune");
    let out = tune(scratch.path(), "3", &[]);
    assert!(out.status.success());
    let log = scratch.path().join("nao2-trials-tpe.csv");
    let first = std::fs::read_to_string(&log).unwrap();
    assert_eq!(first.lines().count(), 1 + 3, "{first}");
    let set = std::fs::read_to_string(scratch.path().join("nao2.toml")).unwrap();
    assert!(
        set.starts_with("# nao2: chosen by `cargo xtask tune")
            && set.contains("3 trials of 1 epochs"),
        "{set}"
    );
    // Scoring a trial of the log repeats it: the same objective, to the last digit.
    let row: Vec<&str> = first.lines().nth(1 + 2).unwrap().split(',').collect();
    let out = run_ok(
        xtask()
            .args([
                "tune",
                "--condition",
                "nao2",
                "--epochs",
                "1",
                "--score-trial",
                "2",
            ])
            .arg("--out-dir")
            .arg(scratch.path()),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let objective = row.last().unwrap();
    assert!(
        !objective.is_empty()
            && stdout.contains(&format!("validation positioning error {objective}\n")),
        "{objective} in: {stdout}"
    );
    let out = xtask()
        .args([
            "tune",
            "--condition",
            "nao2",
            "--score-trial",
            "7",
            "--out-dir",
        ])
        .arg(scratch.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("holds trials 0 to 2"),
        "{stderr}"
    );
    // Five trials of the same search: the first three come from the log, unchanged.
    let out = tune(scratch.path(), "5", &[]);
    assert!(out.status.success());
    let resumed = std::fs::read_to_string(&log).unwrap();
    assert_eq!(resumed.lines().count(), 1 + 5);
    assert!(resumed.starts_with(&first), "{first}\n---\n{resumed}");
}

/// A search under the residual-gradient learner writes a set for that learner.
#[test]
fn a_search_under_the_residual_reading_writes_a_residual_set() {
    let scratch = Scratch::new("tune-residual");
    tune(scratch.path(), "2", &["--critic-gradient", "residual"]);
    let set = feedfreq_cacla::Hyperparams::load(&scratch.path().join("nao2.toml")).unwrap();
    assert_eq!(
        set.critic_gradient,
        feedfreq_cacla::CriticGradient::Residual
    );
}

/// Hyperopt's treatment of failed trials is an option, and the chosen set says it was used.
#[test]
fn a_search_keeping_failed_trials_as_worst_says_so_in_its_set() {
    let scratch = Scratch::new("tune-worst");
    tune(scratch.path(), "2", &["--failed-trials", "worst"]);
    let set = feedfreq_cacla::Hyperparams::load(&scratch.path().join("nao2.toml")).unwrap();
    assert!(
        set.provenance
            .contains("failed trials kept as the worst loss"),
        "{}",
        set.provenance
    );
    let out = xtask()
        .args(["tune", "--condition", "nao2", "--failed-trials", "ignored"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}

/// docs/SETS.md's table of the committed searches (rows `` | `<trial log>` | failed | best trial
/// | objective | ``) is what the trial logs hold: the trials without an objective, the trial with
/// the lowest one and that objective to three decimals.
#[test]
fn the_searches_table_is_the_trial_logs() {
    let root = crate::common::root();
    let doc = std::fs::read_to_string(root.join("docs/SETS.md")).unwrap();
    let rows: Vec<&str> = doc
        .lines()
        .filter(|l| l.starts_with("| `experiments/hyperparams/"))
        .collect();
    assert!(rows.len() >= 5, "docs/SETS.md lists no trial logs");
    for row in rows {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        let log = cells[0].trim_matches('`');
        let text = std::fs::read_to_string(root.join(log)).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let (trial, objective) = (
            header.iter().position(|h| *h == "trial").unwrap(),
            header.iter().position(|h| *h == "objective").unwrap(),
        );
        let (mut failed, mut best) = (0, None::<(f64, String)>);
        for line in lines {
            let fields: Vec<&str> = line.split(',').collect();
            match fields[objective].parse::<f64>() {
                Ok(v) if best.as_ref().is_none_or(|(b, _)| v < *b) => {
                    best = Some((v, fields[trial].to_owned()))
                }
                Ok(_) => {}
                Err(_) => failed += 1,
            }
        }
        let (v, t) = best.unwrap();
        let want = format!("| `{log}` | {failed} | {t} | {v:.3} |");
        assert_eq!(row, want, "docs/SETS.md against {log}");
    }
}
