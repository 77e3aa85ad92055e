//! Hyperparameter sets as a dimension of a grid: one condition trained under many sets, to ask
//! how much of a conclusion belongs to the task and the teacher and how much to one draw of
//! the paper's search (Methods, "Hyperparameter Optimization": one set per condition, tuned
//! at L = 0 for 10 or 20 epochs).
//!
//! A spec names its sets per condition with `[[hyperparam_sets.<condition>]]` tables, each one
//! trial log of `cargo xtask tune` (a [`SetSource`]). Resolving the spec replaces the condition
//! by one *set label* per set, `<condition>@<name><trial>` (`nao2@trial28`), and everything
//! downstream — run keys, result folders, run hashes, tables — treats a label as a condition of
//! its own; [`task_of`] gives back the task. The set's hyperparameters are part of each run's
//! hash, so a set that equals another spec's (the search's best trial is the condition's
//! shipped set) reuses its runs.
//!
//! The analysis across sets is `feedfreq_report::sets`.

use feedfreq_cacla::{CriticGradient, Hyperparams};
use feedfreq_tuning::{hyperparams_of, read_log, table2_space};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Separates a condition from its set in a set label.
pub const SEPARATOR: char = '@';

/// The task a condition, set label or teacher entry trains: `nao2@trial28` → `nao2`,
/// `nao2~wrong-0.1` → `nao2`.
pub fn task_of(label: &str) -> &str {
    label
        .split([SEPARATOR, crate::spec::TEACHER_SEPARATOR])
        .next()
        .unwrap_or(label)
}

/// One `[[hyperparam_sets.<condition>]]` table: sets read from a trial log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetSource {
    /// A trial log written by `cargo xtask tune` (relative to the repository root).
    pub log: PathBuf,
    /// The `best` finished trials by the search's objective (ties: the earlier trial first).
    #[serde(default)]
    pub best: Option<usize>,
    /// Exactly these trials (the log's `trial` column), in this order.
    #[serde(default)]
    pub trials: Vec<usize>,
    /// Label prefix: sets are `<condition>@<name><trial>`.
    #[serde(default = "default_name")]
    pub name: String,
    /// The learner the log was searched with (a set belongs to its learner).
    #[serde(default)]
    pub critic_gradient: CriticGradient,
}

fn default_name() -> String {
    "trial".into()
}

/// Where one set label's hyperparameters come from.
#[derive(Clone, Debug, PartialEq)]
pub struct SetInfo {
    /// The condition as the spec names it (`nao2`).
    pub condition: String,
    /// The trial log.
    pub log: PathBuf,
    pub trial: usize,
    /// The search's objective for the trial (validation positioning error at its horizon).
    pub objective: f64,
    /// 1 for the log's best finished trial.
    pub rank: usize,
}

/// The sets of `sources` for `condition`, in source order: `(label, where from, set)`. Logs
/// are read relative to `root`; an error names the key, the value and what is allowed.
pub fn expand(
    root: &Path,
    condition: &str,
    sources: &[SetSource],
) -> Result<Vec<(String, SetInfo, Hyperparams)>, String> {
    let space = table2_space();
    let mut out: Vec<(String, SetInfo, Hyperparams)> = Vec::new();
    for (i, src) in sources.iter().enumerate() {
        let key = format!("hyperparam_sets.{condition}[{i}]");
        let path = if src.log.is_absolute() {
            src.log.clone()
        } else {
            root.join(&src.log)
        };
        if src.name.is_empty()
            || !src
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(format!(
                "{key}.name = {:?}: allowed are ASCII letters, digits, - and _ (it names \
                 result folders)",
                src.name
            ));
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("{key}.log = {}: {e}", path.display()))?;
        let log = read_log(&space, &text, &path.display().to_string())
            .map_err(|e| format!("{key}.log: {e}"))?;
        let mut finished: Vec<(usize, f64)> = log
            .iter()
            .enumerate()
            .filter_map(|(t, trial)| trial.loss.map(|l| (t, l)))
            .collect();
        finished.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let rank_of = |t: usize| finished.iter().position(|&(u, _)| u == t).map(|r| r + 1);
        let chosen: Vec<usize> = match (src.best, src.trials.is_empty()) {
            (Some(_), false) => {
                return Err(format!("{key}: give `best` or `trials`, not both"));
            }
            (Some(0), true) => {
                return Err(format!("{key}.best = 0: allowed is 1 or more"));
            }
            (Some(n), true) if n > finished.len() => {
                return Err(format!(
                    "{key}.best = {n}: {} holds {} finished trials",
                    path.display(),
                    finished.len()
                ));
            }
            (Some(n), true) => finished[..n].iter().map(|&(t, _)| t).collect(),
            (None, true) => finished.iter().map(|&(t, _)| t).collect(),
            (None, false) => src.trials.clone(),
        };
        for t in chosen {
            let Some(rank) = rank_of(t) else {
                return Err(if t >= log.len() {
                    format!(
                        "{key}.trials holds {t}: {} holds trials 0 to {}",
                        path.display(),
                        log.len().saturating_sub(1)
                    )
                } else {
                    format!(
                        "{key}.trials holds {t}, a trial that failed in the search \
                         (no objective), so it has no set to train"
                    )
                });
            };
            let objective = log[t].loss.expect("finished");
            let label = format!("{condition}{SEPARATOR}{}{t}", src.name);
            if out.iter().any(|(l, _, _)| *l == label) {
                return Err(format!(
                    "{key}: set `{label}` appears twice (give the sources different \
                     `name`s)"
                ));
            }
            let mut hp = hyperparams_of(&space, &log[t].point, src.critic_gradient);
            hp.provenance = format!(
                "trial {t} of {} (rank {rank} of {} finished), objective {objective}",
                src.log.display(),
                finished.len()
            );
            hp.validate()
                .map_err(|e| format!("{key}: trial {t}: {e}"))?;
            let info = SetInfo {
                condition: condition.to_owned(),
                log: src.log.clone(),
                trial: t,
                objective,
                rank,
            };
            out.push((label, info, hp));
        }
    }
    Ok(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::spec::{Scale, Spec};

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn source(extra: &str) -> Vec<SetSource> {
        let text = format!("log = \"experiments/hyperparams/nao2-trials-tpe.csv\"\n{extra}");
        vec![toml::from_str(&text).unwrap()]
    }

    #[test]
    fn the_best_trials_come_first_with_their_ranks() {
        let sets = expand(&root(), "nao2", &source("best = 3")).unwrap();
        let labels: Vec<&str> = sets.iter().map(|(l, _, _)| l.as_str()).collect();
        // The committed nao2 search: trials 28, 30, 52 have the three lowest objectives.
        assert_eq!(labels, ["nao2@trial28", "nao2@trial30", "nao2@trial52"]);
        assert_eq!(
            sets.iter().map(|(_, i, _)| i.rank).collect::<Vec<_>>(),
            [1, 2, 3]
        );
        assert_eq!(sets[0].1.objective, 0.4751938922252117);
        // Trial 28 is the set the search chose: the shipped nao2.toml, value for value.
        let shipped = Hyperparams::load(&root().join("experiments/hyperparams/nao2.toml")).unwrap();
        assert_eq!(
            Hyperparams {
                provenance: String::new(),
                ..sets[0].2.clone()
            },
            Hyperparams {
                provenance: String::new(),
                ..shipped
            }
        );
        assert!(sets[0].2.provenance.contains("trial 28"));
        let all = expand(&root(), "nao2", &source("")).unwrap();
        assert_eq!(all.len(), 100, "the nao2 search has no failed trial");
    }

    #[test]
    fn chosen_trials_keep_their_order_and_the_learner() {
        let sets = expand(
            &root(),
            "nao2",
            &source("trials = [5, 28]\nname = \"s0-\"\ncritic_gradient = \"residual\""),
        )
        .unwrap();
        assert_eq!(sets[0].0, "nao2@s0-5");
        assert_eq!(sets[1].0, "nao2@s0-28");
        assert_eq!(sets[1].1.rank, 1);
        assert!(
            sets.iter()
                .all(|(_, _, h)| h.critic_gradient == CriticGradient::Residual)
        );
    }

    #[test]
    fn bad_sources_name_the_key_and_what_is_allowed() {
        let e = |extra: &str| expand(&root(), "nao2", &source(extra)).unwrap_err();
        assert!(e("best = 2\ntrials = [1]").contains("give `best` or `trials`, not both"));
        assert!(e("best = 0").contains("best = 0: allowed is 1 or more"));
        assert!(e("best = 101").contains("holds 100 finished trials"));
        assert!(e("trials = [100]").contains("holds trials 0 to 99"));
        assert!(e("trials = [3, 3]").contains("appears twice"));
        assert!(e("name = \"a/b\"").contains("allowed are ASCII letters"));
        let kuka2: Vec<SetSource> = vec![
            toml::from_str("log = \"experiments/hyperparams/kuka2-trials-tpe.csv\"\ntrials = [16]")
                .unwrap(),
        ];
        // Trial 16 of the kuka2 search ran out of its actor-update budget.
        assert!(
            expand(&root(), "kuka2", &kuka2)
                .unwrap_err()
                .contains("a trial that failed in the search")
        );
        let missing: Vec<SetSource> =
            vec![toml::from_str("log = \"experiments/hyperparams/none.csv\"").unwrap()];
        assert!(
            expand(&root(), "nao2", &missing)
                .unwrap_err()
                .starts_with("hyperparam_sets.nao2[0].log = ")
        );
    }

    pub(crate) const SPEC: &str = r#"
        name = "sets-test"
        kind = "effect-table"
        conditions = ["nao2", "kuka2"]
        ask_likelihoods = [0.0, 0.5]
        seeds = 2
        epochs = 3

        [[hyperparam_sets.nao2]]
        log = "experiments/hyperparams/nao2-trials-tpe.csv"
        best = 3

        [[hyperparam_sets.nao2]]
        log = "experiments/hyperparams/nao2-trials-tpe.csv"
        trials = [0]
        name = "again"

        [thresholds]
        nao2 = [10]
        kuka2 = [20]

        [quick]
        sets = 2
    "#;

    #[test]
    fn a_spec_trains_each_set_as_a_condition_of_its_own() {
        let spec = Spec::from_toml(SPEC, "sets-test.toml", Scale::Paper, &root()).unwrap();
        let names = |s: &Spec| s.condition_names().map(str::to_owned).collect::<Vec<_>>();
        assert_eq!(
            names(&spec),
            [
                "nao2@trial28",
                "nao2@trial30",
                "nao2@trial52",
                "nao2@again0",
                "kuka2"
            ]
        );
        let plan = |label: &str| spec.condition(label).unwrap();
        assert_eq!(plan("nao2@again0").thresholds, [0.1]);
        assert_eq!(plan("nao2@again0").task(), "nao2");
        assert_eq!(
            spec.conditions.iter().filter(|c| c.set.is_some()).count(),
            4
        );
        assert!(plan("kuka2").set.is_none());
        assert_ne!(
            plan("nao2@trial28").hyperparams,
            plan("nao2@again0").hyperparams
        );
        assert!(spec.condition("nao2").is_none());
        // Every run trains a set label or a plain condition, never the condition of sets.
        assert_eq!(spec.runs().len(), 5 * 2 * 2);
        assert!(spec.runs().iter().all(|k| k.condition != "nao2"));
        // `[quick] sets = 2` keeps the first two of each condition's sets.
        let quick = Spec::from_toml(SPEC, "sets-test.toml", Scale::Quick, &root()).unwrap();
        assert_eq!(names(&quick), ["nao2@trial28", "nao2@trial30", "kuka2"]);
        // Another set is another spec.
        let fewer = SPEC.replace("best = 3", "best = 2");
        let other = Spec::from_toml(&fewer, "sets-test.toml", Scale::Paper, &root()).unwrap();
        assert_ne!(spec.hash(), other.hash());
    }

    #[test]
    fn a_spec_refuses_sets_it_cannot_train() {
        let e = |text: &str| match Spec::from_toml(text, "sets-test.toml", Scale::Paper, &root()) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        };
        let both = SPEC.replace(
            "[thresholds]",
            "[hyperparams]\nnao2 = \"experiments/hyperparams/nao2.toml\"\n[thresholds]",
        );
        assert!(e(&both).contains("nao2 is in both [hyperparams] and [hyperparam_sets]"));
        let unknown = SPEC.replace(
            "hyperparam_sets.nao2]]\n        log",
            "hyperparam_sets.kuka4]]\n        log",
        );
        assert!(e(&unknown).contains("`kuka4` in [hyperparam_sets] is not one of"));
        assert!(e(&SPEC.replace("sets = 2", "sets = 0")).contains("[quick] sets = 0"));
        assert!(
            e(&SPEC.replace("best = 3", "best = 3\nepochs = 3")).starts_with("sets-test.toml: ")
        );
    }
}
