//! `cargo xtask reproduce table2` (spec `experiments/table2.toml`, kind `search-space`): the search
//! space of the paper's Table 2 and the values each condition of the spec runs with, with where
//! they come from.

use anyhow::Result;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_hpo::Distribution;
use feedfreq_report::output::Writer;
use feedfreq_tuning::table2_space;
use std::fmt::Write as _;
use std::path::Path;

pub fn run(spec: &Spec, out_dir: &Path, written: &mut Writer) -> Result<()> {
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
    let mut csv = String::from(
        "condition,file,actor_learning_rate,critic_learning_rate,exploration_rate,discount,zeta,initial_variance,actor_hidden,actor_activation,critic_hidden,critic_activation\n",
    );
    let net = |n: &feedfreq_cacla::NetworkSpec| format!("{:?} {}", n.hidden, n.activation.name());
    let widths = |n: &feedfreq_cacla::NetworkSpec| {
        n.hidden
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("-")
    };
    for plan in &spec.conditions {
        let (c, h) = (&plan.name, &plan.hyperparams);
        let file = plan.hyperparam_file.display().to_string();
        let values = [
            h.actor_learning_rate,
            h.critic_learning_rate,
            h.exploration_rate,
            h.discount,
            h.zeta,
            h.initial_variance,
        ]
        .map(|v| v.to_string());
        let _ = writeln!(
            csv,
            "{c},{file},{},{},{},{},{}",
            values.join(","),
            widths(&h.actor),
            h.actor.activation.name(),
            widths(&h.critic),
            h.critic.activation.name()
        );
        let _ = writeln!(
            s,
            "| {c} | {} | {} | {} | {} |",
            values.join(" | "),
            net(&h.actor),
            net(&h.critic),
            h.provenance
        );
    }
    print!("{s}");
    written.write(&out_dir.join(format!("{}.md", spec.name)), &s)?;
    written.write(&out_dir.join(format!("{}.csv", spec.name)), &csv)?;
    Ok(())
}
