//! `cargo xtask reproduce table2`: the search space of the paper's Table 2 and the values each
//! condition runs with, with where they come from.

use crate::paths;
use anyhow::{Context, Result};
use feedfreq_bench_harness::store::write_atomic;
use feedfreq_bench_harness::tuning::table2_space;
use feedfreq_cacla::Hyperparams;
use feedfreq_hpo::Distribution;
use std::fmt::Write as _;
use std::path::Path;

pub fn run(results: &Path) -> Result<()> {
    let mut s = String::from(
        "# Table 2: search space (actor and critic network parameters separately)\n\n| hyperparameter | range |\n|---|---|\n",
    );
    for p in &table2_space().params {
        let range = match p.dist {
            Distribution::Uniform { low, high } => format!("uniform [{low}, {high}]"),
            Distribution::LogUniform { low, high } => format!("log-uniform [{low:e}, {high:e}]"),
            Distribution::QUniform { low, high, q } => format!("[{low}, {high}] step {q}"),
            Distribution::Choice { n } if p.name.ends_with("layers") => {
                format!("{} choices: 1, 2 or 3", n)
            }
            Distribution::Choice { .. } => "ReLU, SELU or Softplus".into(),
        };
        let cond = if p.active_if.is_some() {
            " (if that many layers)"
        } else {
            ""
        };
        let _ = writeln!(s, "| {} | {range}{cond} |", p.name);
    }
    s.push_str("\n# Values used per condition\n\n| condition | actor lr | critic lr | exploration | discount | zeta | var0 | actor | critic | source |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for c in ["nao2", "nao4", "kuka2", "kuka4", "kuka7"] {
        let path = paths::default_hyperparams(c);
        let h = Hyperparams::load(&path)?;
        let net =
            |n: &feedfreq_cacla::NetworkSpec| format!("{:?} {}", n.hidden, n.activation.name());
        let _ = writeln!(
            s,
            "| {c} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            h.actor_learning_rate,
            h.critic_learning_rate,
            h.exploration_rate,
            h.discount,
            h.zeta,
            h.initial_variance,
            net(&h.actor),
            net(&h.critic),
            h.provenance
        );
    }
    print!("{s}");
    let out = results.join("table2.md");
    write_atomic(&out, s.as_bytes()).with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
