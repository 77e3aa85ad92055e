//! A learner that trains outside (as Python's `feedfreq.Study.run(learner=...)` does): its runs
//! name it, never mix with CACLA+Var's, and a study opened later on the folder (as `cargo
//! xtask reproduce --no-train --results <folder>` opens it) analyses them.

use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::learner::LearnerId;
use feedfreq_bench_harness::runner::{self, run_hash};
use feedfreq_bench_harness::spec::{Scale, Spec};
use feedfreq_kinematics::{Condition, Datasets};
use feedfreq_study::{RunOptions, Selection, Study, StudyError};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const SPEC: &str = r#"
name = "outside"
kind = "effect-table"
conditions = ["kuka2"]
ask_likelihoods = [0.0, 0.5]
seeds = 2
epochs = 1
[thresholds]
kuka2 = [90]
"#;

fn root(tag: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("feedfreq-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("experiments/hyperparams")).unwrap();
    std::fs::write(
        root.join("experiments/hyperparams/kuka2.toml"),
        "actor_learning_rate = 0.001\ncritic_learning_rate = 0.001\nexploration_rate = 0.3\n\
         discount = 0.9\nzeta = 0.01\ninitial_variance = 1.0\n[actor]\nhidden = [10]\n\
         activation = \"relu\"\n[critic]\nhidden = [10]\nactivation = \"relu\"\n",
    )
    .unwrap();
    std::fs::write(root.join("outside.toml"), SPEC).unwrap();
    root
}

fn open(root: &Path) -> Study {
    let archive = Arc::new(Archive::open(&root.join("archive")).unwrap());
    Study::open(
        &root.join("outside.toml"),
        Scale::Paper,
        root,
        &root.join("results"),
        archive,
    )
    .unwrap()
}

#[test]
fn an_outside_learners_runs_name_it_and_a_reopened_study_analyses_them() {
    let root = root("outside");
    let probe = LearnerId::new("probe", "1").unwrap();
    let study = open(&root).with_learner(Some(probe.clone()));
    let spec: Spec = study.spec().clone();
    let mut cacla = spec.clone();
    cacla.learner = None;
    let data = Datasets::generate(&Condition::by_name("kuka2").unwrap(), 0);
    {
        let trainer = study.trainer(&Selection::all(), false).unwrap();
        assert_eq!(trainer.to_train().len(), 4);
        // The run hashes of another learner are never CACLA's.
        for key in trainer.to_train() {
            assert_ne!(run_hash(&spec, key), run_hash(&cacla, key));
        }
        // Leave the last run out: the folder is incomplete.
        for key in &trainer.to_train()[..3] {
            let trained = runner::train_run(&cacla, key, &data, |_| {}).unwrap();
            trainer.save(key, trained).unwrap();
        }
        // A record without every epoch is refused, and nothing is written.
        let last = trainer.to_train()[3].clone();
        let mut short = runner::train_run(&cacla, &last, &data, |_| {}).unwrap();
        short.epochs.clear();
        assert!(matches!(
            trainer.save(&last, short),
            Err(StudyError::Learner(_))
        ));
        assert_eq!(trainer.missing(), 1);
    }
    let text =
        std::fs::read_to_string(root.join("results/outside/paper/kuka2/L0/seed1.json")).unwrap();
    assert!(
        text.contains(r#""learner":{"name":"probe","version":"1"}"#),
        "{text}"
    );

    // Reopened without a learner, the study takes the manifest's, refuses to train its missing
    // run with the built-in learner, and analyses once it is in.
    let reopened = open(&root);
    assert_eq!(reopened.learner(), Some(&probe));
    assert_eq!(reopened.status(&Selection::all()).unwrap().to_train(), 1);
    match reopened.run(&RunOptions::default()) {
        Err(StudyError::Learner(why)) => assert!(why.contains("probe 1"), "{why}"),
        other => panic!("{other:?}"),
    }
    {
        let trainer = reopened.trainer(&Selection::all(), false).unwrap();
        let last = trainer.to_train()[0].clone();
        let trained = runner::train_run(&cacla, &last, &data, |_| {}).unwrap();
        trainer.save(&last, trained).unwrap();
    }
    // As `cargo xtask reproduce` opens it: a loaded spec, the folder's learner taken.
    let archive = Arc::new(Archive::open(&root.join("archive")).unwrap());
    let of = Study::of(cacla.clone(), &root.join("results"), archive);
    assert_eq!(of.learner(), Some(&probe));
    let outcome = of
        .run(&RunOptions {
            no_train: true,
            ..RunOptions::default()
        })
        .unwrap();
    assert!(outcome.outputs.unwrap().table.is_some());

    // A study of the built-in learner sees another spec's folder there.
    let cacla_study = open(&root).with_learner(None);
    assert_eq!(cacla_study.spec().hash(), cacla.hash());
    assert!(
        cacla_study
            .status(&Selection::all())
            .unwrap()
            .other_spec
            .is_some()
    );
    std::fs::remove_dir_all(&root).unwrap();
}
