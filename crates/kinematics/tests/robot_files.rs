//! The shipped robot files (`experiments/robots/`) state every task's episode bounds, so that
//! looking a task up measures nothing; these are the bounds Table 1's rules derive for it
//! ([`Task::derived_bounds`]), except where a file's comment says whose bounds it copies.

use feedfreq_kinematics::robot::{self, Task};
use std::path::PathBuf;

/// Tasks whose bounds are another condition's on purpose, with that condition's.
const COPIED: &[(&str, (usize, usize))] = &[
    // The paper's kuka7 through the URDF path, bounds and all (Table 1: 60 and 2600).
    ("iiwa7", (60, 2600)),
];

#[test]
fn every_shipped_task_states_the_bounds_table_1s_rules_derive() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../experiments/robots");
    let names = robot::register_dir(&dir).unwrap();
    let tasks: Vec<Task> = robot::registered()
        .into_iter()
        .filter(|t| names.contains(&t.name().to_owned()))
        .collect();
    assert!(tasks.len() >= 13, "{names:?}");
    for t in &tasks {
        let (Some(steps_max), Some(n_train)) = t.stated_bounds() else {
            panic!(
                "{} ({}) leaves its bounds to be derived",
                t.name(),
                t.source()
            );
        };
        if let Some((_, copied)) = COPIED.iter().find(|(n, _)| *n == t.name()) {
            assert_eq!((steps_max, n_train), *copied, "{}", t.name());
        }
    }
    // The derivation measures each reachable set (seconds for a 3-D task): two threads.
    let derive: Vec<&Task> = tasks
        .iter()
        .filter(|t| !COPIED.iter().any(|(n, _)| *n == t.name()))
        .collect();
    let derived: Vec<(usize, usize)> = std::thread::scope(|s| {
        let halves: Vec<_> = derive
            .chunks(derive.len().div_ceil(2))
            .map(|chunk| {
                s.spawn(move || chunk.iter().map(|t| t.derived_bounds()).collect::<Vec<_>>())
            })
            .collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    for (t, want) in derive.iter().zip(derived) {
        let (steps_max, n_train) = t.stated_bounds();
        assert_eq!(
            (steps_max.unwrap(), n_train.unwrap()),
            want,
            "{} in {}: the file's Steps_max and N_train against Table 1's rules",
            t.name(),
            t.source()
        );
    }
}
