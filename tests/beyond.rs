//! Beyond the paper: the targets of its Future Work run end to end at quick scale and write
//! what their analyses promise.

use crate::common::{Scratch, reproduce};
use std::path::Path;

/// `fig-auto-l`: the proficiency-driven schedule trains beside the fixed L, raises L as its
/// agents reach their training goals, and is compared by the area under the curve.
#[test]
fn the_proficiency_schedule_trains_and_is_compared_with_fixed_l() {
    let scratch = Scratch::new("auto-l");
    let results = scratch.path().join("results");
    let experiments = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments");
    // The complexity measurement beside it, for the heuristic's choice of L.
    reproduce(
        &experiments.join("fig-complexity.toml"),
        &results,
        &["--scale", "quick"],
    );
    reproduce(
        &experiments.join("fig-auto-l.toml"),
        &results,
        &["--scale", "quick"],
    );
    let dir = results.join("fig-auto-l/quick");
    let table = std::fs::read_to_string(dir.join("fig-auto-l.md")).unwrap();
    for row in [
        "| nao2 | proficiency |",
        "| kuka2 | proficiency |",
        "| kuka2 | 0.99 |",
    ] {
        assert!(table.contains(row), "{row} in\n{table}");
    }
    // Against the best fixed L: a row per threshold (4 + "best") and non-constant schedule, or
    // one "not reached" row.
    let against = table
        .split("| condition | threshold (%) |")
        .nth(1)
        .unwrap()
        .split("\n\n")
        .next()
        .unwrap();
    for condition in ["nao2", "kuka2"] {
        let rows: Vec<&str> = against
            .lines()
            .filter(|l| l.starts_with(&format!("| {condition} | ")))
            .collect();
        let answered = rows
            .iter()
            .filter(|r| r.contains("| proficiency |"))
            .count()
            + rows.iter().filter(|r| r.contains("not reached")).count();
        assert_eq!(answered, 5, "{condition}:\n{against}");
        assert!(
            rows.iter()
                .any(|r| r.contains("| best | ") && r.contains("| adaptive |"))
        );
    }
    // Per epoch: L starts at `low` (0) and follows the previous epoch's training episodes.
    let mut reader = csv::Reader::from_path(dir.join("runs.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (schedule, epoch, l, train) = (
        col("schedule"),
        col("epoch"),
        col("ask_likelihood"),
        col("train_failure_rate"),
    );
    let validation = col("validation_failure_rate");
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    // The training signal reads the training episodes; the validation signal the greedy agent
    // on the validation set, which only its runs evaluate.
    for (label, signal) in [
        ("proficiency", train),
        ("proficiency-validation", validation),
    ] {
        let mut checked = 0;
        for pair in rows.windows(2) {
            let (prev, this) = (&pair[0], &pair[1]);
            if &this[schedule] != label || &this[epoch] == "0" {
                continue;
            }
            let got: f64 = this[l].parse().unwrap();
            let want = if &this[epoch] == "1" {
                0.0
            } else {
                0.99 * (1.0 - prev[signal].parse::<f64>().unwrap())
            };
            assert!((got - want).abs() < 1e-12, "{this:?}: L {got}, want {want}");
            assert_eq!(this[validation].is_empty(), signal == train, "{this:?}");
            checked += 1;
        }
        // 2 conditions × 3 agents × 5 epochs.
        assert_eq!(checked, 30, "{label}");
    }
    // The heuristic's L per condition comes from fig-complexity.csv: an L > 0 of the grid,
    // the one nearest the band's middle.
    let complexity =
        std::fs::read_to_string(results.join("fig-complexity/quick/fig-complexity.csv")).unwrap();
    for condition in ["nao2", "kuka2"] {
        let rel = |l: &str| -> f64 {
            let line = complexity
                .lines()
                .find(|r| r.starts_with(&format!("{condition},{l},")))
                .unwrap();
            line.split(',').nth(4).unwrap().parse().unwrap()
        };
        let want = ["0.5", "0.99"]
            .into_iter()
            .min_by(|a, b| {
                let d = |l: &str| {
                    let r = rel(l);
                    if (0.78..=0.95).contains(&r) {
                        (r - 0.865).abs()
                    } else {
                        1.0 + (r - 0.865).abs()
                    }
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let band_table = table.split("| complexity-chosen L |").nth(1).unwrap();
        let row = band_table
            .lines()
            .find(|l| l.starts_with(&format!("| {condition} | {want} | ")))
            .unwrap_or_else(|| panic!("{condition}: L = {want} in\n{table}"));
        assert!(row.contains("proficiency: "), "{row}");
    }
}

/// `fig-advice-quality` and `fig-budget`: a sweep of teachers trains every L under each (L = 0,
/// which consults no teacher, once for all of them), compares each L with L = 0 under the same
/// teacher, and reads the cells across the teachers.
#[test]
fn teacher_sweeps_train_once_per_run_and_read_across_teachers() {
    let scratch = Scratch::new("teachers");
    let results = scratch.path().join("results");
    let experiments = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments");
    // (spec, teachers, runs taken from other keys or specs, runs trained): 3 L x 3 seeds per
    // teacher. fig-advice-quality trains L = 0's 3 runs once for its 5 teachers; fig-budget
    // then takes all of its L = 0 runs and its paper's teacher's from fig-advice-quality.
    for (spec, teachers, taken, trained) in [
        ("fig-advice-quality", 5, 3 * 4, 3 + 5 * 6),
        ("fig-budget", 9, 9 * 3 + 6, 8 * 6),
    ] {
        let path = experiments.join(format!("{spec}.toml"));
        // A condition the grid does not have is refused, naming the ones it has.
        let out = crate::common::xtask()
            .args(["reproduce", path.to_str().unwrap(), "--scale", "quick"])
            .arg("--results")
            .arg(&results)
            .args(["--condition", "nao4"])
            .output()
            .unwrap();
        assert!(!out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("--condition nao4") && stderr.contains("nao2~ideal"),
            "{stderr}"
        );
        let report = crate::common::reproduce_report(
            &path,
            &results,
            &["--scale", "quick", "--condition", "nao2"],
        );
        assert_eq!(taken + trained, 9 * teachers);
        assert_eq!(
            crate::common::sources(&report),
            (0, taken, 0, trained),
            "{spec}: {report}"
        );
        let dir = results.join(spec).join("quick");
        // Long format: every teacher, threshold (4 + best) and L > 0 (0.5, 0.99).
        let mut reader = csv::Reader::from_path(dir.join(format!("{spec}-teachers.csv"))).unwrap();
        let headers = reader.headers().unwrap().clone();
        let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), teachers as usize * 5 * 2, "{spec}");
        let labels: std::collections::BTreeSet<&str> =
            rows.iter().map(|r| &r[col("teacher")]).collect();
        assert_eq!(labels.len(), teachers as usize);
        assert!(labels.contains("ideal"));
        assert!(rows.iter().all(|r| &r[col("condition")] == "nao2"));
        assert!(dir.join(format!("{spec}-teachers-nao2.svg")).exists());
        // Each teacher's entry is an effect-table condition of its own.
        let table = std::fs::read_to_string(dir.join(format!("{spec}.csv"))).unwrap();
        assert!(
            table.lines().any(|l| l.starts_with("nao2~ideal,")),
            "{table}"
        );
        let budgets = dir.join(format!("{spec}-budgets.csv"));
        if spec == "fig-budget" {
            budgets_match_the_records(&budgets, &dir);
        } else {
            assert!(!budgets.exists(), "no teacher of {spec} has a budget");
        }
    }
}

/// Every row of `<spec>-budgets.csv` against the run files it reads: how many agents' summed
/// corrections (`corrections-B`) or consultations (`consultations-B`) reach B, and at which
/// epoch on average.
fn budgets_match_the_records(csv_path: &Path, dir: &Path) {
    let mut reader = csv::Reader::from_path(csv_path).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    // 8 budgeted teachers x L 0.5 and 0.99 (L = 0 asks no teacher).
    assert_eq!(rows.len(), 8 * 2);
    for row in &rows {
        let (teacher, l) = (&row[1], &row[2]);
        let (what, budget) = teacher.split_once('-').unwrap();
        let field = match what {
            "corrections" => "mistakes",
            "consultations" => "consultations",
            other => panic!("{other}"),
        };
        let budget: u64 = budget.parse().unwrap();
        let runs = dir.join(format!("nao2~{teacher}")).join(format!("L{l}"));
        let mut spent = Vec::new();
        for file in std::fs::read_dir(&runs).unwrap() {
            let record: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(file.unwrap().path()).unwrap())
                    .unwrap();
            let mut sum = 0;
            let at = record["epochs"].as_array().unwrap().iter().position(|e| {
                sum += e[field].as_u64().unwrap();
                sum >= budget
            });
            spent.extend(at.map(|i| i as f64 + 1.0));
        }
        assert_eq!(&row[3], "3", "{row:?}");
        assert_eq!(row[4].parse::<usize>().unwrap(), spent.len(), "{row:?}");
        let mean = (!spent.is_empty()).then(|| spent.iter().sum::<f64>() / spent.len() as f64);
        assert_eq!(row[5].parse::<f64>().ok(), mean, "{row:?}");
    }
    // 100 corrections at L = 0.99 are gone within the first epoch.
    assert!(
        rows.iter()
            .any(|r| &r[1] == "corrections-100" && &r[2] == "0.99" && &r[4] == "3" && &r[5] == "1"),
        "{rows:?}"
    );
}

/// `fig-capacity`: runs that measure their networks keep the measures per epoch in their
/// records, and the analysis reads them at each agent's best and last epoch.
#[test]
fn capacity_runs_keep_their_measures_and_are_read_per_agent() {
    let scratch = Scratch::new("capacity");
    let results = scratch.path().join("results");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/fig-capacity.toml");
    reproduce(&spec, &results, &["--scale", "quick"]);
    let dir = results.join("fig-capacity/quick");
    // Every epoch of every record has the measures.
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("nao2/L0.99/seed2.json")).unwrap())
            .unwrap();
    let epochs = record["epochs"].as_array().unwrap();
    assert_eq!(epochs.len(), 4);
    for e in epochs {
        let c = &e["capacity"];
        for net in ["actor", "critic"] {
            let rank = c[net]["feature_rank"].as_u64().unwrap();
            assert!(
                rank >= 1 && rank <= c[net]["feature_width"].as_u64().unwrap(),
                "{c}"
            );
            let dormant = c[net]["dormant_tau"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&dormant), "{c}");
        }
        assert!(c["td_variance"].as_f64().unwrap() > 0.0);
    }
    // One row per agent (2 L x 3 seeds) and measure (8).
    let mut reader = csv::Reader::from_path(dir.join("fig-capacity-capacity.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2 * 3 * 8);
    assert!(dir.join("fig-capacity-capacity.md").exists());
}
