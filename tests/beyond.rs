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
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../experiments/fig-auto-l.toml");
    reproduce(&spec, &results, &["--scale", "quick"]);
    let dir = results.join("fig-auto-l/quick");
    let table = std::fs::read_to_string(dir.join("fig-auto-l.md")).unwrap();
    for row in [
        "| nao2 | proficiency |",
        "| kuka2 | proficiency |",
        "| kuka2 | 0.99 |",
    ] {
        assert!(table.contains(row), "{row} in\n{table}");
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
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let mut checked = 0;
    for pair in rows.windows(2) {
        let (prev, this) = (&pair[0], &pair[1]);
        if &this[schedule] != "proficiency" || &this[epoch] == "0" {
            continue;
        }
        let got: f64 = this[l].parse().unwrap();
        let want = if &this[epoch] == "1" {
            0.0
        } else {
            0.99 * (1.0 - prev[train].parse::<f64>().unwrap())
        };
        assert!((got - want).abs() < 1e-12, "{this:?}: L {got}, want {want}");
        checked += 1;
    }
    // 2 conditions × 3 agents × 5 epochs.
    assert_eq!(checked, 30);
}
