//! Bad input: one clear error line naming what was wrong, a non-zero exit, no results touched.

use crate::common::*;
use feedfreq_bench_harness::spec::{Scale, Spec};

const GOOD: &str = r#"
name = "bad"
kind = "effect-table"
conditions = ["nao2"]
ask_likelihoods = [0.0, 0.5]
seeds = 2
epochs = 1
[thresholds]
nao2 = [50]
[quick]
"#;

fn reproduce_spec(text: &str, tag: &str) -> (String, Scratch) {
    let scratch = Scratch::new(tag);
    let spec = scratch.path().join("spec.toml");
    std::fs::write(&spec, text).unwrap();
    let results = scratch.path().join("results");
    let out = xtask()
        .args(["reproduce"])
        .arg(&spec)
        .arg("--results")
        .arg(&results)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{tag}: should fail with 1");
    assert!(!results.exists(), "{tag}: results were touched");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{tag}: {stderr}");
    (stderr, scratch)
}

#[test]
fn bad_specs_fail_cleanly() {
    let cases = [
        (
            "malformed",
            GOOD.replace("seeds = 2", "seeds = = 2"),
            "spec.toml",
        ),
        (
            "unknown-condition",
            GOOD.replace("\"nao2\"]", "\"nao3\"]"),
            "unknown condition `nao3`: allowed are nao2, nao4, kuka2, kuka4, kuka7",
        ),
        (
            "l-out-of-range",
            GOOD.replace("0.5]", "1.0]"),
            "ask_likelihoods[1] = 1: ask likelihood 1 is outside [0, 1)",
        ),
        (
            "no-seeds",
            GOOD.replace("seeds = 2", "seeds = 0"),
            "seeds = 0 (or missing): allowed is a whole number >= 1",
        ),
        (
            "schedule-epochs",
            GOOD.replace(
                "[quick]",
                "[[schedules]]\nlabel = \"a\"\npieces = [[1, 0.0], [9, 0.5], [4, 0.9]]\n[quick]",
            ),
            "pieces = [(1, 0.0), (9, 0.5), (4, 0.9)]: schedule epochs must start at 1 and strictly increase",
        ),
        (
            "unknown-key",
            GOOD.replace("epochs = 1", "epochs = 1\nseed = 3"),
            "unknown field `seed`",
        ),
        (
            "name-escapes",
            GOOD.replace("name = \"bad\"", "name = \"../x\""),
            "name = \"../x\": allowed is a plain name",
        ),
        (
            "a-billion-seeds",
            GOOD.replace("seeds = 2", "seeds = 1000000000"),
            "seeds = 1000000000: allowed are 1 to 10000",
        ),
        (
            "epochs-bound",
            GOOD.replace("epochs = 1", "epochs = 4000000000"),
            "epochs = 4000000000: allowed are 1 to 100000",
        ),
        (
            "repeated-condition",
            GOOD.replace(
                "conditions = [\"nao2\"]",
                "conditions = [\"nao2\", \"nao2\"]",
            ),
            "conditions[1] = \"nao2\" is conditions[0] = \"nao2\" again: allowed are distinct conditions",
        ),
        (
            "duplicate-threshold",
            GOOD.replace("nao2 = [50]", "nao2 = [50, 50]"),
            "thresholds.nao2 = [50.0, 50.0]: 50 then 50; allowed are distinct percentages",
        ),
        (
            "unordered-thresholds",
            GOOD.replace("nao2 = [50]", "nao2 = [10, 50]"),
            "10 then 50",
        ),
    ];
    // Through the library, as `reproduce` loads a spec: the error names the file and what
    // was wrong.
    for (tag, text, want) in &cases {
        let scratch = Scratch::new(tag);
        let spec = scratch.path().join("spec.toml");
        std::fs::write(&spec, text).unwrap();
        let err = Spec::load(&spec, Scale::Paper, &root())
            .map(|_| ())
            .expect_err(tag)
            .to_string();
        assert!(
            err.contains(want) && err.contains("spec.toml"),
            "{tag}: want `{want}` in\n{err}"
        );
    }
    // Through the command, once: exit code 1, the same line on stderr, no results folder.
    let (tag, text, want) = &cases[1];
    let (stderr, _scratch) = reproduce_spec(text, tag);
    assert!(stderr.contains(want), "{tag}: want `{want}` in\n{stderr}");
}

/// Values that would ask for more memory than there is are clear errors before anything is
/// allocated, `--status` included; a spec named out of the results folder writes nothing.
#[test]
fn sizes_beyond_the_bounds_are_refused_before_allocation() {
    let scratch = Scratch::new("bounds");
    let hp = std::fs::read_to_string(root().join("experiments/hyperparams/nao2.toml")).unwrap();
    let wide = scratch.path().join("wide.toml");
    let at = hp.find("hidden = [").unwrap();
    let end = at + hp[at..].find(']').unwrap() + 1;
    std::fs::write(
        &wide,
        format!("{}hidden = [100000000]{}", &hp[..at], &hp[end..]),
    )
    .unwrap();
    let spec = scratch.path().join("spec.toml");
    let text = GOOD.replace(
        "[quick]",
        &format!(
            "[hyperparams]\nnao2 = {:?}\n[quick]",
            wide.to_str().unwrap()
        ),
    );
    std::fs::write(&spec, text).unwrap();
    let many = scratch.path().join("many.toml");
    std::fs::write(&many, GOOD.replace("seeds = 2", "seeds = 1000000000")).unwrap();
    for (file, want) in [
        (&spec, "a width of 100000000"),
        (&many, "seeds = 1000000000: allowed are 1 to 10000"),
    ] {
        let out = xtask()
            .arg("reproduce")
            .arg(file)
            .arg("--status")
            .arg("--results")
            .arg(scratch.path().join("results"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{file:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(want), "{stderr}");
        assert!(!stderr.contains("memory allocation"), "{stderr}");
    }
}

#[test]
fn bad_command_lines_fail_cleanly() {
    for (args, want) in [
        (
            vec!["reproduce", "table9"],
            "unknown target `table9`: allowed are all, a spec file path, or one of: fig-adaptive",
        ),
        (
            vec!["train", "--condition", "nao2", "--ask-likelihood", "1.5"],
            "outside [0, 1)",
        ),
        (
            vec!["fk", "--condition", "kuka7", "--joints", "1,2"],
            "kuka7 needs 7 values",
        ),
        (vec!["reproduce", "table3", "--shard", "4/4"], "0 <= K < N"),
        (
            vec![
                "tune",
                "--condition",
                "kuka2",
                "--score",
                "no-such-set.toml",
            ],
            "no-such-set.toml: cannot read the hyperparameter file: No such file",
        ),
        // Checked before training: a folder is not a CSV file.
        (
            vec![
                "train",
                "--condition",
                "nao2",
                "--epochs",
                "1",
                "--out",
                "/",
            ],
            "--out /: is a folder",
        ),
    ] {
        let out = xtask().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && stderr.contains(want) && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
        assert!(!stderr.contains("training"), "{args:?} trained: {stderr}");
    }
    // Usage errors exit 2, as clap's own do (docs/RELIABILITY.md): --verify-seed seeds
    // --verify's draw, so without --verify (or beside --status, which verifies nothing) it is
    // refused, not ignored.
    for args in [
        vec!["reproduce", "fig-nao2", "--verify-seed", "3"],
        vec!["reproduce", "fig-nao2", "--verify-seed", "3", "--status"],
    ] {
        let out = xtask().args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("--verify-seed"), "{args:?}: {stderr}");
    }
}

/// `xtask reproduce <spec> --results <results>`, run to its end.
fn reproduce_into(spec: &std::path::Path, results: &std::path::Path) -> std::process::Output {
    xtask()
        .arg("reproduce")
        .arg(spec)
        .arg("--results")
        .arg(results)
        .output()
        .unwrap()
}

#[test]
fn a_changed_spec_is_not_mixed_with_old_results() {
    let scratch = Scratch::new("changed-spec");
    let spec = scratch.path().join("spec.toml");
    let results = scratch.path().join("results");
    std::fs::write(&spec, GOOD).unwrap();
    let run = || reproduce_into(&spec, &results);
    assert!(run().status.success());
    let before = files(&results);
    std::fs::write(&spec, GOOD.replace("epochs = 1", "epochs = 2")).unwrap();
    let out = run();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && stderr.contains("holds results of a different spec")
            && stderr.contains("--fresh"),
        "{stderr}"
    );
    assert_eq!(files(&results), before, "old results untouched");
    let fresh = xtask()
        .arg("reproduce")
        .arg(&spec)
        .arg("--fresh")
        .arg("--results")
        .arg(&results)
        .output()
        .unwrap();
    assert!(fresh.status.success());
    let kept = std::fs::read_dir(results.join("bad"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("paper.replaced-")
        })
        .count();
    assert_eq!(kept, 1, "the old results are kept, not deleted");
}

/// A run whose ⌈δ/√var⌉ explodes (here a running variance starting at 1e-12) stops in its
/// first epoch instead of running for days. The failure is the learner's and deterministic, so
/// the run is kept as stopped, named, analysed as missing every goal, and not trained again.
#[test]
fn an_exploding_run_is_kept_as_stopped_and_analysed_as_failing() {
    let scratch = Scratch::new("explode");
    let hp = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../experiments/hyperparams/nao2.toml"),
    )
    .unwrap();
    let exploding: String = hp
        .lines()
        .map(|l| {
            if l.starts_with("initial_variance") {
                "initial_variance = 1e-12"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(scratch.path().join("explode.toml"), exploding).unwrap();
    std::fs::write(scratch.path().join("kuka2.toml"), &hp).unwrap();
    let spec = scratch.path().join("spec.toml");
    std::fs::write(
        &spec,
        format!(
            r#"
name = "explode"
kind = "effect-table"
conditions = ["nao2", "kuka2"]
ask_likelihoods = [0.0]
seeds = 1
epochs = 1
[thresholds]
nao2 = [50]
kuka2 = [50]
[hyperparams]
nao2 = "{}"
kuka2 = "{}"
"#,
            scratch.path().join("explode.toml").display(),
            scratch.path().join("kuka2.toml").display()
        ),
    )
    .unwrap();
    let results = scratch.path().join("results");
    let run = || reproduce_into(&spec, &results);
    let out = run();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("run nao2 L=0 seed 1 stopped in epoch 1: actor-update budget exhausted")
            && stdout
                .contains("run nao2 L=0 seed 1 stopped in epoch 1 (actor-update budget exhausted)")
            && !stderr.contains("panicked"),
        "{stderr}\n{stdout}"
    );
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(results.join("explode/paper/nao2/L0/seed1.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(record["stopped"]["epoch"], 1);
    assert_eq!(record["stopped"]["cause"], "actor-budget");
    assert_eq!(record["epochs"].as_array().unwrap().len(), 0);
    let kuka2: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(results.join("explode/paper/kuka2/L0/seed1.json")).unwrap(),
    )
    .unwrap();
    assert!(
        kuka2.get("stopped").is_none(),
        "a whole run has no stop field"
    );
    let mut csv =
        csv::Reader::from_path(results.join("explode/paper/explode-stopped.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 1);
    assert_eq!(&rows[0][0], "nao2");
    assert_eq!(&rows[0][3], "1");
    assert_eq!(&rows[0][4], "actor-update budget exhausted");
    // The analysed curve: failure rate 1 in the epoch it stopped in.
    let mut curves = csv::Reader::from_path(results.join("explode/paper/mean_curves.csv")).unwrap();
    let nao2: Vec<csv::StringRecord> = curves
        .records()
        .map(Result::unwrap)
        .filter(|r| &r[0] == "nao2")
        .collect();
    assert_eq!(nao2.len(), 1);
    assert_eq!(nao2[0][4].parse::<f64>().unwrap(), 1.0);
    // Run again: nothing is trained, the stop is kept.
    let again = run();
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{stderr}");
    assert!(
        stderr.contains("2 already finished") && stderr.contains("0 trained now"),
        "{stderr}"
    );
}

#[test]
fn a_reader_that_stops_reading_ends_the_command_without_a_panic() {
    // As `cargo xtask reproduce table3 --status | head -1` does: the read end closes first.
    let mut child = xtask()
        .args(["reproduce", "table3", "--status", "--results"])
        .arg(Scratch::new("pipe").path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn copy_tree(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// The project is the working tree the command runs in (found upwards from the current
/// directory, or `--root`), not the one the binary was built from; a relative `--results` is
/// relative to the current directory.
#[test]
fn a_copied_checkout_works_on_its_own_files() {
    let scratch = Scratch::new("copied-checkout");
    let copy = scratch.path().join("copy");
    copy_tree(&root().join("experiments"), &copy.join("experiments"));
    let inside = copy.join("experiments/hyperparams");
    let status = |cwd: &std::path::Path, extra: &[&str]| {
        xtask()
            .current_dir(cwd)
            .args(["reproduce", "fig-nao2", "--scale", "quick", "--status"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = status(&inside, &[]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let own = copy.join("results/fig-nao2/quick");
    assert!(stdout.contains(own.to_str().unwrap()), "{stdout}");
    // Outside any working tree: an error naming --root; with it, the copy.
    let out = status(scratch.path(), &[]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--root"));
    let out = status(scratch.path(), &["--root", "copy"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains(own.to_str().unwrap()));
    // A run with a relative --results writes below the current directory, and only there.
    let out = xtask()
        .current_dir(&inside)
        .args(["reproduce", "fig-nao2", "--scale", "quick", "--jobs", "2"])
        .args(["--results", "out"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(inside.join("out/fig-nao2/quick/fig-nao2.csv").exists());
    assert!(!copy.join("results").exists() && !root().join("experiments/hyperparams/out").exists());
}
