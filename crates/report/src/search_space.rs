//! The `search-space` kind: the paper's Table 2 (Methods, "Hyperparameter Optimization") as
//! the search runs it (`feedfreq_tuning::table2_space`, held to the paper's printed rows in
//! [`crate::paper::table2`]), and the values each condition of a spec runs with, with their
//! provenance.

use feedfreq_bench_harness::spec::ConditionPlan;
use feedfreq_cacla::NetworkSpec;
use feedfreq_hpo::{Distribution, Space};
use std::fmt::Write as _;

/// `table2.md`: the search space, then per condition its values and where they come from.
pub fn to_markdown(space: &Space, conditions: &[ConditionPlan]) -> String {
    let mut s = String::from(
        "# Table 2: search space (actor and critic network parameters separately)\n\n| hyperparameter | range |\n|---|---|\n",
    );
    for p in &space.params {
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
    let net = |n: &NetworkSpec| format!("{:?} {}", n.hidden, n.activation.name());
    for plan in conditions {
        let h = &plan.hyperparams;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            plan.name,
            values(plan).join(" | "),
            net(&h.actor),
            net(&h.critic),
            h.provenance
        );
    }
    s
}

/// `table2.csv`: per condition its file and values.
pub fn to_csv(conditions: &[ConditionPlan]) -> String {
    let mut csv = String::from(
        "condition,file,actor_learning_rate,critic_learning_rate,exploration_rate,discount,zeta,initial_variance,actor_hidden,actor_activation,critic_hidden,critic_activation\n",
    );
    let widths = |n: &NetworkSpec| {
        n.hidden
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("-")
    };
    for plan in conditions {
        let h = &plan.hyperparams;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            plan.name,
            plan.hyperparam_file.display(),
            values(plan).join(","),
            widths(&h.actor),
            h.actor.activation.name(),
            widths(&h.critic),
            h.critic.activation.name()
        );
    }
    csv
}

/// The six scalar hyperparameters, as written.
fn values(plan: &ConditionPlan) -> [String; 6] {
    let h = &plan.hyperparams;
    [
        h.actor_learning_rate,
        h.critic_learning_rate,
        h.exploration_rate,
        h.discount,
        h.zeta,
        h.initial_variance,
    ]
    .map(|v| v.to_string())
}
