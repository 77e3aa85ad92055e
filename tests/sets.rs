//! A spec over hyperparameter sets end to end: the shipped `experiments/sets/sweep-nao2.toml`
//! at quick scale trains its first two sets over two L and writes the per-set table, the
//! per-cell agreement and the paper's conclusions across the sets.

use crate::common::{Scratch, reproduce};
use std::path::Path;

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn a_sweep_over_sets_writes_its_tables_and_the_conclusions() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scratch = Scratch::new("sets");
    let results = scratch.path().join("results");
    reproduce(
        &root.join("experiments/sets/sweep-nao2.toml"),
        &results,
        &["--scale", "quick", "--jobs", "2"],
    );
    let dir = results.join("sets-sweep-nao2/quick");

    let sets = csv_rows(&dir.join("sets-sweep-nao2-sets.csv"));
    let set_column = sets[0].iter().position(|c| c == "set").unwrap();
    let labels: Vec<&str> = sets[1..].iter().map(|r| r[set_column].as_str()).collect();
    // `[quick] sets = 2`: the first two trials of the first log, in the spec's order.
    assert_eq!(labels, ["nao2@trial28", "nao2@trial17"]);
    assert!(dir.join("sets-sweep-nao2-sets-cells.md").is_file());

    let conclusions = csv_rows(&dir.join("sets-sweep-nao2-sets-conclusions.csv"));
    assert_eq!(
        conclusions[0],
        [
            "condition",
            "conclusion",
            "paper",
            "holds",
            "measurable",
            "sets",
            "reach"
        ]
    );
    let body = &conclusions[1..];
    let ids: Vec<&str> = body.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(
        ids,
        [
            "early_benefit",
            "medium_l_early",
            "late_detriment_high_l",
            "high_l_long_run",
            "baseline_diverges",
            "high_l_protects",
            "divergence_after_horizon"
        ]
    );
    // The paper's verdicts for NAO 2 DoF: the checks on its Table 3 and its text.
    let paper: Vec<&str> = body.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(paper, ["yes", "yes", "no", "yes", "yes", "yes", "yes"]);
    for r in body {
        assert_eq!(r[0], "nao2");
        assert_eq!(r[5], "2", "two sets: {r:?}");
        let holds: usize = r[3].parse().unwrap();
        let measurable: usize = r[4].parse().unwrap();
        assert!(holds <= measurable && measurable <= 2, "{r:?}");
    }
    // Both sets train L = 0 for four epochs with two agents: the baseline's divergence can
    // always be told.
    assert_eq!(body[4][4], "2");
}

#[test]
fn a_complexity_spec_over_sets_takes_its_marks_from_the_named_sweep() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scratch = Scratch::new("sets-complexity");
    let results = scratch.path().join("results");
    let quick = ["--scale", "quick", "--jobs", "2"];
    // Before the sweep is analysed there are no marks, so no band checks.
    reproduce(
        &root.join("experiments/sets/complexity-nao2.toml"),
        &results,
        &quick,
    );
    let dir = results.join("sets-complexity-nao2/quick");
    assert!(!dir.join("sets-complexity-nao2-band.csv").exists());
    reproduce(
        &root.join("experiments/sets/sweep-nao2.toml"),
        &results,
        &quick,
    );
    reproduce(
        &root.join("experiments/sets/complexity-nao2.toml"),
        &results,
        &quick,
    );
    let rows = csv_rows(&dir.join("sets-complexity-nao2.csv"));
    let sets: Vec<&str> = rows[1..].iter().map(|r| r[0].as_str()).collect();
    assert_eq!(
        sets,
        [
            "nao2@trial28",
            "nao2@trial28",
            "nao2@trial17",
            "nao2@trial17"
        ]
    );
    let band = csv_rows(&dir.join("sets-complexity-nao2-band.csv"));
    assert_eq!(
        band[0],
        [
            "condition",
            "threshold_percent",
            "source",
            "mark",
            "ask_likelihood",
            "relative",
            "effect_pp",
            "band_low",
            "band_high",
            "position"
        ]
    );
    for r in &band[1..] {
        assert_eq!((r[1].as_str(), r[2].as_str()), ("5", "sets-sweep-nao2"));
    }
    let across = csv_rows(&dir.join("sets-complexity-nao2-band-conclusions.csv"));
    let ids: Vec<(&str, &str, &str, &str)> = across[1..]
        .iter()
        .map(|r| (r[0].as_str(), r[1].as_str(), r[2].as_str(), r[5].as_str()))
        .collect();
    assert_eq!(
        ids,
        [
            ("nao2", "best_early_l_in_band", "yes", "2"),
            ("nao2", "detrimental_below_band", "yes", "2")
        ]
    );
}

/// `experiments/sets/conclusions.toml` is the five per-condition set specs in one grid: each
/// condition's sets, thresholds, L grid, agents, epochs and data set are those of the spec that
/// trains them, so every run it needs is one of theirs by run hash and it trains none of its own.
#[test]
fn the_conclusions_spec_is_the_per_condition_set_specs_in_one_grid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let read = |name: &str| -> toml::Table {
        let path = root.join("experiments/sets").join(name);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        text.parse().unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let all = read("conclusions.toml");
    let parts = [
        ("nao2", "sweep-nao2.toml"),
        ("nao4", "search-nao4.toml"),
        ("kuka2", "sweep-kuka2.toml"),
        ("kuka4", "search-kuka4.toml"),
        ("kuka7", "search-kuka7.toml"),
    ];
    let conditions: Vec<&str> = all["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(conditions, parts.map(|(c, _)| c));
    for (condition, file) in parts {
        let part = read(file);
        assert_eq!(
            part["conditions"].as_array().unwrap(),
            &[toml::Value::from(condition)],
            "{file}"
        );
        for key in ["ask_likelihoods", "seeds", "epochs", "dataset_seed"] {
            assert_eq!(all[key], part[key], "{key} of {file}");
        }
        for table in ["hyperparam_sets", "thresholds"] {
            assert_eq!(
                all[table][condition], part[table][condition],
                "{table}.{condition} of {file}"
            );
        }
    }
}
