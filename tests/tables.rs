//! Tables 1 and 2 come from specs too: `reproduce table2` writes what `experiments/table2.toml`
//! asks for, and a copied spec with other `outputs` or another hyperparameter file changes the
//! files and the table accordingly. A grid still running can be analysed as far as it got
//! (`--partial`).

use crate::common::{Scratch, reproduce, reproduce_report, sources, xtask};
use std::path::Path;

#[test]
fn table2_follows_its_spec() {
    let scratch = Scratch::new("table2");
    let results = scratch.path().join("results");
    let out = reproduce(Path::new("table2"), &results, &[]);
    let md = std::fs::read_to_string(results.join("table2/table2.md")).unwrap();
    let csv = std::fs::read_to_string(results.join("table2/table2.csv")).unwrap();
    for c in ["nao2", "nao4", "kuka2", "kuka4", "kuka7"] {
        assert!(md.contains(&format!("| {c} |")), "{md}");
        assert!(csv.lines().any(|l| l.starts_with(&format!("{c},"))));
    }
    assert!(md.contains("log-uniform [1e-4, 1e-2]"));
    assert!(String::from_utf8_lossy(&out.stdout).contains("# Table 2"));

    // A researcher's copy: one condition, another critic, Markdown only.
    let spec = scratch.path().join("mine.toml");
    std::fs::write(
        &spec,
        r#"
name = "mine"
kind = "search-space"
conditions = ["kuka7"]
outputs = ["markdown"]
[hyperparams]
kuka7 = "experiments/hyperparams/variants/kuka7-critic-two-layers.toml"
"#,
    )
    .unwrap();
    reproduce(&spec, &results, &[]);
    let md = std::fs::read_to_string(results.join("mine/mine.md")).unwrap();
    let kuka7_row = md.lines().find(|l| l.starts_with("| kuka7 |")).unwrap();
    assert!(kuka7_row.contains("| [60, 60] softplus |"), "{kuka7_row}");
    assert!(!md.contains("| nao2 |"));
    assert!(!results.join("mine/mine.csv").exists());
}

#[test]
fn a_figure_spec_writes_only_the_formats_asked_for() {
    let scratch = Scratch::new("outputs");
    let results = scratch.path().join("results");
    let spec = scratch.path().join("tiny.toml");
    let text = |outputs: &str| {
        format!(
            r#"
name = "tiny"
kind = "curves"
conditions = ["nao2"]
ask_likelihoods = [0.0, 0.5]
seeds = 2
epochs = 2
outputs = {outputs}
[thresholds]
nao2 = [90]
"#
        )
    };
    let listing = || {
        let mut names: Vec<String> = std::fs::read_dir(results.join("tiny/paper"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with("nao2"))
            .collect();
        names.sort();
        names
    };
    std::fs::write(&spec, text(r#"["csv"]"#)).unwrap();
    reproduce(&spec, &results, &[]);
    assert_eq!(
        listing(),
        [
            "manifest.json",
            "mean_curves.csv",
            "runs.csv",
            "tiny-b-thresholded.csv",
            "tiny-manifest.json",
            "tiny-robust.csv",
            "tiny-vs-paper.csv",
            "tiny.csv"
        ]
    );
    // Outputs are not part of the spec's identity: the runs are reused, the figures added.
    std::fs::write(&spec, text(r#"["svg", "markdown"]"#)).unwrap();
    let report = reproduce_report(&spec, &results, &[]);
    assert_eq!(sources(&report), (4, 0, 0, 0), "{report}");
    assert_eq!(
        listing(),
        [
            "manifest.json",
            "mean_curves.csv",
            "runs.csv",
            "tiny-a-evolution.svg",
            "tiny-b-thresholded.csv",
            "tiny-b-thresholded.svg",
            "tiny-divergence.md",
            "tiny-manifest.json",
            "tiny-poi-nao2.svg",
            "tiny-robust.csv",
            "tiny-robust.md",
            "tiny-vs-paper.csv",
            "tiny-vs-paper.md",
            "tiny-vs-paper.svg",
            "tiny.csv",
            "tiny.md"
        ]
    );
    // The analysis manifest: the resolved spec with its hyperparameter values, and provenance.
    let manifest: serde_json::Value = serde_json::from_slice(
        &std::fs::read(results.join("tiny/paper/tiny-manifest.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        manifest["numerics"],
        feedfreq_bench_harness::NUMERICS_VERSION
    );
    assert!(manifest["spec"]["hyperparams"]["nao2"]["actor_learning_rate"].is_number());
    for key in ["commit", "rustc", "simd", "spec_hash"] {
        assert!(manifest[key].is_string(), "{key}: {manifest}");
    }
    // The paper has nao2's "best" row (not the 90 % one) and its L = 0.5 column.
    let cmp = std::fs::read_to_string(results.join("tiny/paper/tiny-vs-paper.md")).unwrap();
    assert!(
        cmp.contains("| nao2 | best | ") && cmp.contains(" / -4.00★ |"),
        "{cmp}"
    );
    let svg = std::fs::read_to_string(results.join("tiny/paper/tiny-vs-paper.svg")).unwrap();
    assert!(
        svg.contains("nao2  best") && svg.contains("-4.00★") && svg.contains("L = 0.5"),
        "{svg}"
    );
}

#[test]
fn a_partial_analysis_takes_the_finished_runs_and_leaves_the_full_one_alone() {
    let scratch = Scratch::new("partial");
    let results = scratch.path().join("results");
    let spec = scratch.path().join("part.toml");
    std::fs::write(
        &spec,
        r#"
name = "part"
kind = "curves"
conditions = ["nao2"]
ask_likelihoods = [0.0, 0.5, 0.99]
seeds = 3
epochs = 2
outputs = ["markdown"]
[thresholds]
nao2 = [90]
"#,
    )
    .unwrap();
    reproduce(&spec, &results, &[]);
    let dir = results.join("part/paper");
    let full = std::fs::read_to_string(dir.join("part.md")).unwrap();
    // The same grid under another name finds every run in shared-runs, adopting none.
    let twin = scratch.path().join("twin.toml");
    let text = std::fs::read_to_string(&spec).unwrap();
    std::fs::write(&twin, text.replace(r#"name = "part""#, r#"name = "twin""#)).unwrap();
    // (Its table equals the full analysis' below: every run was analysed.)
    reproduce(&twin, &results, &["--partial"]);
    let twin_dir: Vec<_> = std::fs::read_dir(results.join("twin/paper"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(twin_dir, ["partial"]);
    assert_eq!(
        std::fs::read_to_string(results.join("twin/paper/partial/twin.md")).unwrap(),
        full
    );
    // As if the grid were still running: L = 0.99 has one seed left, L = 0.5 two.
    std::fs::remove_dir_all(results.join("shared-runs")).unwrap();
    for run in ["L0.99/seed1", "L0.99/seed2", "L0.5/seed3"] {
        std::fs::remove_file(dir.join(format!("nao2/{run}.json"))).unwrap();
    }
    reproduce(&spec, &results, &["--partial"]);
    let partial = std::fs::read_to_string(dir.join("partial/part.md")).unwrap();
    assert!(
        partial.contains("| L = 0.5 |") && !partial.contains("0.99"),
        "{partial}"
    );
    assert_eq!(std::fs::read_to_string(dir.join("part.md")).unwrap(), full);
    // Nothing was trained: the removed runs are still missing.
    assert!(!dir.join("nao2/L0.5/seed3.json").exists());
    // Without two baseline runs there is nothing to compare with.
    for run in ["L0/seed1", "L0/seed2"] {
        std::fs::remove_file(dir.join(format!("nao2/{run}.json"))).unwrap();
    }
    let out = xtask()
        .args(["reproduce", "--partial", "--results"])
        .arg(&results)
        .arg(&spec)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && stderr.contains("needs at least 2 finished runs of the baseline L = 0")
            && !stderr.contains("panicked"),
        "{stderr}"
    );
}
