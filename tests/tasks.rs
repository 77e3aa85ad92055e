//! The task family's rules end to end: the threshold rule applied to the paper's
//! own conditions (its calibration, stated in `feedfreq_report::heuristic`), from the archive.

use crate::common::{Scratch, reproduce};

/// The rule's levels of the paper's five conditions, from this project's archived table3 L = 0
/// runs: the early level (the second) is 45/50/45/50/50 points where the paper's is 5/25/40/50/50.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_threshold_rule_on_the_paper_conditions_gives_the_documented_levels() {
    let scratch = Scratch::new("rule-on-paper");
    let spec = scratch.path().join("rule-on-paper.toml");
    std::fs::write(
        &spec,
        "name = \"rule-on-paper\"\nkind = \"effect-table\"\ndescription = \"the threshold rule on table3's runs\"\n\
         conditions = [\"nao2\", \"nao4\", \"kuka2\", \"kuka4\", \"kuka7\"]\n\
         ask_likelihoods = [0.0, 0.5]\nseeds = 20\nepochs = 100\ndataset_seed = 0\n\
         threshold_rule = \"halfway\"\noutputs = [\"csv\"]\n",
    )
    .unwrap();
    let results = scratch.path().join("results");
    reproduce(&spec, &results, &["--no-train"]);
    let csv =
        std::fs::read_to_string(results.join("rule-on-paper/paper/rule-on-paper.csv")).unwrap();
    let levels = |condition: &str| -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for line in csv
            .lines()
            .filter(|l| l.starts_with(&format!("{condition},")))
        {
            let t = line.split(',').nth(1).unwrap().to_owned();
            if t != "best" && !out.contains(&t) {
                out.push(t);
            }
        }
        out
    };
    let early: Vec<String> = ["nao2", "nao4", "kuka2", "kuka4", "kuka7"]
        .iter()
        .map(|c| levels(c)[1].clone())
        .collect();
    assert_eq!(early, ["45", "50", "45", "50", "50"], "{csv}");
    for c in ["nao2", "nao4", "kuka2", "kuka4", "kuka7"] {
        assert_eq!(levels(c).len(), 5, "{c}: {:?}", levels(c));
    }
    assert_eq!(levels("kuka7"), ["75", "50", "22", "9.7", "4.3"]);
}

/// A `tasks` spec over the paper's five conditions, from the archive: per task the best early
/// L at the paper's early thresholds, the heuristic's L picked after the fact from
/// fig-complexity, and whether it lands among the L not significantly worse than the best.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_tasks_analysis_reads_the_paper_conditions_from_the_archive() {
    let scratch = Scratch::new("tasks-paper");
    let spec = scratch.path().join("paper-tasks.toml");
    std::fs::write(
        &spec,
        "name = \"paper-tasks\"\nkind = \"tasks\"\ndescription = \"the paper's five\"\n\
         conditions = [\"nao2\", \"nao4\", \"kuka2\", \"kuka4\", \"kuka7\"]\n\
         [tasks]\nlearning = [\"table3\"]\ncomplexity = [\"fig-complexity\"]\n\
         [tasks.early_thresholds]\nnao2 = 5\nnao4 = 25\nkuka2 = 40\nkuka4 = 50\nkuka7 = 50\n",
    )
    .unwrap();
    let results = scratch.path().join("results");
    reproduce(&spec, &results, &["--no-train"]);
    let csv = std::fs::read_to_string(results.join("paper-tasks/paper/paper-tasks.csv")).unwrap();
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    let got: Vec<(&str, &str, &str, &str, &str)> = rows
        .iter()
        .map(|r| {
            (
                &r[col("task")],
                &r[col("best_l")],
                &r[col("best_in_band")],
                &r[col("heuristic_l")],
                &r[col("hit")],
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("nao2", "0.4", "true", "0.3", "true"),
            ("nao4", "0.9", "false", "0.6", "true"),
            ("kuka2", "0.7", "false", "0.2", "false"),
            ("kuka4", "0.7", "false", "0.4", "false"),
            ("kuka7", "0.5", "true", "0.6", "true"),
        ],
        "{csv}"
    );
    // The naive baseline's expected hits: 7 + 4 + 5 + 3 + 2 of the seven L 0.2..0.8.
    let expected: f64 = rows
        .iter()
        .map(|r| r[col("baseline_hit_probability")].parse::<f64>().unwrap())
        .sum();
    assert!((expected - 21.0 / 7.0).abs() < 1e-12, "{expected}");
    // No learner of table3 stopped early: 0 of each condition's 220 runs.
    assert!(
        rows.iter()
            .all(|r| (&r[col("stopped_runs")], &r[col("runs")]) == ("0", "220")),
        "{csv}"
    );
    // Nothing pre-registered among the paper's five.
    assert!(rows.iter().all(|r| &r[col("pre_registered")] == "false"));
    for svg in ["paper-tasks-complexity.svg", "paper-tasks-prediction.svg"] {
        assert!(
            results.join("paper-tasks/paper").join(svg).is_file(),
            "{svg}"
        );
    }
}

/// A tasks spec that leaves a paper condition's early threshold out is refused, naming the
/// key and the allowed values.
#[test]
fn a_tasks_spec_without_an_early_threshold_for_listed_thresholds_is_refused() {
    let scratch = Scratch::new("tasks-bad");
    let spec = scratch.path().join("bad-tasks.toml");
    std::fs::write(
        &spec,
        "name = \"bad-tasks\"\nkind = \"tasks\"\ndescription = \"x\"\nconditions = [\"nao2\"]\n\
         [tasks]\nlearning = [\"table3\"]\ncomplexity = [\"fig-complexity\"]\n",
    )
    .unwrap();
    let out = crate::common::xtask()
        .args(["reproduce"])
        .arg(&spec)
        .arg("--no-train")
        .arg("--results")
        .arg(scratch.path().join("results"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tasks.early_thresholds.nao2 must say which is the early one")
            && err.contains("[10.0, 5.0, 2.0, 0.3]"),
        "{err}"
    );
}

/// The committed prediction is what the archived complexity runs give, and its commit precedes
/// every archived batch of its sweep; an edited copy of it is refused.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_prediction_is_the_archives_and_an_edited_one_is_refused() {
    let scratch = Scratch::new("predict");
    let results = scratch.path().join("results");
    crate::common::run_ok(
        crate::common::xtask()
            .args(["predict", "--check", "--results"])
            .arg(&results),
    );
    let root = crate::common::root();
    let stage = scratch.path().join("stage");
    std::fs::create_dir_all(&stage).unwrap();
    for f in ["complexity.toml", "sweep.toml"] {
        std::fs::copy(root.join("experiments/tasks").join(f), stage.join(f)).unwrap();
    }
    let committed =
        std::fs::read_to_string(root.join("experiments/tasks/predictions.toml")).unwrap();
    let first = committed
        .lines()
        .find(|l| l.starts_with("ask_likelihood = "))
        .unwrap();
    let edited = committed.replacen(first, "ask_likelihood = 0.99", 1);
    assert_ne!(edited, committed);
    std::fs::write(stage.join("predictions.toml"), edited).unwrap();
    // `xtask <args> predict --check <more> --results ...` fails, saying `want`.
    let refused = |args: &[&std::ffi::OsStr], more: &[&std::ffi::OsStr], want: &str| {
        let out = crate::common::xtask()
            .args(args)
            .args(["predict", "--check"])
            .args(more)
            .arg("--results")
            .arg(&results)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{err}");
        assert!(err.contains(want), "want `{want}` in {err}");
    };
    refused(
        &[],
        &["--stage".as_ref(), stage.as_os_str()],
        "is not what the archived complexity runs give",
    );
    // In a clone whose history has the prediction edited and committed again (a rule changed
    // after the sweep, the file regenerated), --check fails on history alone.
    let clone = scratch.path().join("clone");
    let git = |dir: &std::path::Path, args: &[&str]| {
        let out = std::process::Command::new("git")
            .current_dir(dir)
            .args(["-c", "user.name=test", "-c", "user.email=test@invalid"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "git {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    git(
        scratch.path(),
        &[
            "clone",
            "--quiet",
            root.to_str().unwrap(),
            clone.to_str().unwrap(),
        ],
    );
    let in_clone = clone.join("experiments/tasks/predictions.toml");
    let text = std::fs::read_to_string(&in_clone).unwrap();
    std::fs::write(&in_clone, format!("{text}\n")).unwrap();
    git(
        &clone,
        &["commit", "--quiet", "-am", "regenerate the prediction"],
    );
    refused(
        &["--root".as_ref(), clone.as_os_str()],
        &[],
        "differs from the version its first commit",
    );
    // Without --check, an existing file that differs is not rewritten either.
    let out = crate::common::xtask()
        .args(["predict", "--stage"])
        .arg(&stage)
        .arg("--results")
        .arg(&results)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("is never edited"),
        "{err}"
    );
}
