//! `cargo xtask train` end to end: the learning-curve CSV carries the run's cumulative learned
//! steps and actor updates, and a residual-gradient set trains other numbers than the default.

use crate::common::{Scratch, run_ok, xtask};

/// Rows of the CSV as maps from column name to value.
fn rows(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .zip(r.iter())
                .map(|(h, v)| (h.to_owned(), v.to_owned()))
                .collect()
        })
        .collect()
}

fn train(
    dir: &std::path::Path,
    name: &str,
    hyperparams: Option<&std::path::Path>,
) -> std::path::PathBuf {
    let out = dir.join(format!("{name}.csv"));
    let mut cmd = xtask();
    cmd.args(["train", "--condition", "nao2", "--epochs", "2", "--out"])
        .arg(&out);
    if let Some(h) = hyperparams {
        cmd.arg("--hyperparams").arg(h);
    }
    run_ok(&mut cmd);
    out
}

#[test]
fn the_curve_counts_learned_steps_and_actor_updates() {
    let scratch = Scratch::new("train");
    let semi = rows(&train(scratch.path(), "semi", None));
    assert_eq!(semi.len(), 2);
    let num = |row: &std::collections::HashMap<String, String>, k: &str| -> f64 {
        row[k].parse().unwrap()
    };
    let mut previous = 0.0;
    for row in &semi {
        let (steps, learned, updates) = (
            num(row, "cumulative_steps"),
            num(row, "learned_steps"),
            num(row, "actor_updates"),
        );
        // L = 0: every executed step is learned from.
        assert_eq!(learned, steps);
        assert!(updates > previous, "{updates} after {previous}");
        previous = updates;
    }
    // The same set with the residual gradient: another learner, other numbers.
    let set = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../experiments/hyperparams/nao2.toml"
    ))
    .unwrap();
    let residual_set = scratch.path().join("nao2-residual.toml");
    std::fs::write(
        &residual_set,
        format!("critic_gradient = \"residual\"\n{set}"),
    )
    .unwrap();
    let residual = rows(&train(scratch.path(), "residual", Some(&residual_set)));
    assert_ne!(
        num(&residual[1], "actor_updates"),
        num(&semi[1], "actor_updates")
    );
}
