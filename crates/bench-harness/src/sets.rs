//! Hyperparameter sets as a dimension of a grid: one condition trained under many sets, to ask
//! how much of a conclusion belongs to the task and the teacher and how much to one draw of
//! the paper's search (Methods, "Hyperparameter Optimization": one set per condition, tuned
//! at L = 0 for 10 or 20 epochs).
//!
//! A spec names its sets per condition with `[[hyperparam_sets.<condition>]]` tables, each one
//! trial log of `cargo xtask tune` or one set file (a [`SetSource`]), so that a searched set can
//! stand beside a set that no search of ours found (the authors' nao4 and kuka7 sets). Resolving
//! the spec replaces the condition by one *set label* per set, `<condition>@<name><trial>`
//! (`nao2@trial28`) or, for a file, `<condition>@<name>` (`nao4@known`), and everything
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

/// One `[[hyperparam_sets.<condition>]]` table: sets read from a trial log (`log`), or one set
/// read from a hyperparameter file (`file`, with a `name`). Not part of any hash: a set is
/// covered by its label and its values.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetSource {
    /// A trial log written by `cargo xtask tune` (relative to the repository root).
    #[serde(default)]
    pub log: Option<PathBuf>,
    /// A hyperparameter file (as `[hyperparams]` takes): one set, labelled
    /// `<condition>@<name>`, with no search rank or objective.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// The `best` finished trials by the search's objective (ties: the earlier trial first).
    #[serde(default)]
    pub best: Option<usize>,
    /// Exactly these trials (the log's `trial` column), in this order.
    #[serde(default)]
    pub trials: Vec<usize>,
    /// Label prefix: sets are `<condition>@<name><trial>` (default `trial`); for a `file`,
    /// the set's name (required).
    #[serde(default)]
    pub name: Option<String>,
    /// The learner the log was searched with (a set belongs to its learner; default semi). A
    /// `file` names its own.
    #[serde(default)]
    pub critic_gradient: Option<CriticGradient>,
}

/// Where one set label's hyperparameters come from.
#[derive(Clone, Debug, PartialEq)]
pub struct SetInfo {
    /// The condition as the spec names it (`nao2`).
    pub condition: String,
    /// The trial log or the set file (as the spec gives it).
    pub source: PathBuf,
    /// The rest is the search's, `None` for a set from a file.
    pub trial: Option<usize>,
    /// The search's objective for the trial (validation positioning error at its horizon).
    pub objective: Option<f64>,
    /// 1 for the log's best finished trial.
    pub rank: Option<usize>,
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
    let push = |out: &mut Vec<(String, SetInfo, Hyperparams)>, key: &str, set| {
        let (label, _, _) = &set;
        if out.iter().any(|(l, _, _)| l == label) {
            return Err(format!(
                "{key}: set `{label}` appears twice (give the sources different `name`s)"
            ));
        }
        out.push(set);
        Ok(())
    };
    for (i, src) in sources.iter().enumerate() {
        let key = format!("hyperparam_sets.{condition}[{i}]");
        let name = src.name.as_deref().unwrap_or("trial");
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(format!(
                "{key}.name = {name:?}: allowed are ASCII letters, digits, - and _ (it names \
                 result folders)"
            ));
        }
        let resolve = |p: &Path| {
            if p.is_absolute() {
                p.to_path_buf()
            } else {
                root.join(p)
            }
        };
        let log = match (&src.log, &src.file) {
            (Some(_), Some(_)) => {
                return Err(format!("{key}: give `log` or `file`, not both"));
            }
            (None, None) => {
                return Err(format!(
                    "{key}: give `log` (a trial log of `cargo xtask tune`) or `file` (a \
                     hyperparameter file)"
                ));
            }
            (Some(log), None) => log,
            (None, Some(file)) => {
                push(
                    &mut out,
                    &key,
                    from_file(&key, condition, src, file, &resolve(file))?,
                )?;
                continue;
            }
        };
        let path = resolve(log);
        let text = feedfreq_kinematics::urdf::screen::read_file(&path, "the trial log")
            .map_err(|e| format!("{key}.log = {}: {e}", path.display()))?;
        let trials = read_log(&space, &text, &path.display().to_string())
            .map_err(|e| format!("{key}.log: {e}"))?;
        let mut finished: Vec<(usize, f64)> = trials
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
                return Err(if t >= trials.len() {
                    format!(
                        "{key}.trials holds {t}: {} holds trials 0 to {}",
                        path.display(),
                        trials.len().saturating_sub(1)
                    )
                } else {
                    format!(
                        "{key}.trials holds {t}, a trial that failed in the search \
                         (no objective), so it has no set to train"
                    )
                });
            };
            let objective = trials[t].loss.expect("finished");
            let label = format!("{condition}{SEPARATOR}{name}{t}");
            let mut hp = hyperparams_of(
                &space,
                &trials[t].point,
                src.critic_gradient.unwrap_or_default(),
            );
            hp.provenance = format!(
                "trial {t} of {} (rank {rank} of {} finished), objective {objective}",
                log.display(),
                finished.len()
            );
            hp.validate()
                .map_err(|e| format!("{key}: trial {t}: {e}"))?;
            let info = SetInfo {
                condition: condition.to_owned(),
                source: log.clone(),
                trial: Some(t),
                objective: Some(objective),
                rank: Some(rank),
            };
            push(&mut out, &key, (label, info, hp))?;
        }
    }
    Ok(out)
}

/// The one set of a `file` source: `<condition>@<name>`, the file's values as they are.
fn from_file(
    key: &str,
    condition: &str,
    src: &SetSource,
    file: &Path,
    path: &Path,
) -> Result<(String, SetInfo, Hyperparams), String> {
    let given = [
        ("best", src.best.is_some()),
        ("trials", !src.trials.is_empty()),
        ("critic_gradient", src.critic_gradient.is_some()),
    ];
    if let Some((what, _)) = given.iter().find(|(_, g)| *g) {
        return Err(format!(
            "{key}: `{what}` is for a trial log; a `file` is one set with its own values \
             (critic_gradient included)"
        ));
    }
    let Some(name) = &src.name else {
        return Err(format!(
            "{key}: a `file` set needs a `name` (it is labelled {condition}{SEPARATOR}<name>)"
        ));
    };
    let hp =
        Hyperparams::load(path).map_err(|e| format!("{key}.file = {}: {e}", path.display()))?;
    let info = SetInfo {
        condition: condition.to_owned(),
        source: file.to_path_buf(),
        trial: None,
        objective: None,
        rank: None,
    };
    Ok((format!("{condition}{SEPARATOR}{name}"), info, hp))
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
            [Some(1), Some(2), Some(3)]
        );
        assert_eq!(sets[0].1.objective, Some(0.4751938922252117));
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
        assert_eq!(sets[1].1.rank, Some(1));
        assert!(
            sets.iter()
                .all(|(_, _, h)| h.critic_gradient == CriticGradient::Residual)
        );
    }

    #[test]
    fn a_file_is_one_named_set_beside_a_log() {
        let sources: Vec<SetSource> = vec![
            toml::from_str("file = \"experiments/hyperparams/nao2.toml\"\nname = \"shipped\"")
                .unwrap(),
            toml::from_str("log = \"experiments/hyperparams/nao2-trials-tpe.csv\"\nbest = 2")
                .unwrap(),
        ];
        let sets = expand(&root(), "nao2", &sources).unwrap();
        let labels: Vec<&str> = sets.iter().map(|(l, _, _)| l.as_str()).collect();
        assert_eq!(labels, ["nao2@shipped", "nao2@trial28", "nao2@trial30"]);
        let (_, info, hp) = &sets[0];
        assert_eq!((info.trial, info.rank, info.objective), (None, None, None));
        assert_eq!(info.source, Path::new("experiments/hyperparams/nao2.toml"));
        let shipped = Hyperparams::load(&root().join("experiments/hyperparams/nao2.toml")).unwrap();
        assert_eq!(*hp, shipped);
        // The file is the search's best trial: the same values as trial 28's set.
        assert_eq!(
            Hyperparams {
                provenance: String::new(),
                ..hp.clone()
            },
            Hyperparams {
                provenance: String::new(),
                ..sets[1].2.clone()
            }
        );
    }

    #[test]
    fn bad_file_sources_name_the_key_and_what_is_allowed() {
        let e = |text: &str| {
            let src: Vec<SetSource> = vec![toml::from_str(text).unwrap()];
            expand(&root(), "nao2", &src).unwrap_err()
        };
        let file = "file = \"experiments/hyperparams/nao2.toml\"\n";
        assert!(e(file).contains("a `file` set needs a `name`"));
        assert!(e(&format!("{file}name = \"a\"\nbest = 2")).contains("`best` is for a trial log"));
        assert!(
            e(&format!(
                "{file}name = \"a\"\ncritic_gradient = \"residual\""
            ))
            .contains("`critic_gradient` is for a trial log")
        );
        assert!(
            e(&format!("{file}name = \"a\"\nlog = \"x.csv\""))
                .contains("give `log` or `file`, not both")
        );
        assert!(e("name = \"a\"").contains("give `log` (a trial log"));
        assert!(
            e("file = \"experiments/hyperparams/none.toml\"\nname = \"a\"")
                .starts_with("hyperparam_sets.nao2[0].file = ")
        );
        let twice: Vec<SetSource> =
            vec![toml::from_str(&format!("{file}name = \"a\"")).unwrap(); 2];
        assert!(
            expand(&root(), "nao2", &twice)
                .unwrap_err()
                .contains("appears twice")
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
