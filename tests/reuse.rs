//! Specs share identical runs: a run another spec saved under the same run hash is copied, not
//! retrained, and the copy gives the same files as training it.

mod common;

use common::{Scratch, files};
use std::path::Path;

fn spec(name: &str, ls: &str, label_of_schedule: Option<&str>) -> String {
    let schedules = label_of_schedule.map_or(String::new(), |label| {
        format!("[[schedules]]\nlabel = \"{label}\"\npieces = [[1, 0.0], [2, 0.99]]\n")
    });
    format!(
        r#"
name = "{name}"
kind = "effect-table"
conditions = ["nao2"]
ask_likelihoods = {ls}
seeds = 2
epochs = 3
[thresholds]
nao2 = [90]
{schedules}"#
    )
}

/// `reproduce`'s log (stderr).
fn reproduce_log(spec_file: &Path, results: &Path, extra: &[&str]) -> String {
    String::from_utf8_lossy(&common::reproduce(spec_file, results, extra).stderr).into_owned()
}

#[test]
fn identical_runs_are_taken_from_other_specs() {
    let scratch = Scratch::new("reuse");
    let (a, b) = (scratch.path().join("a.toml"), scratch.path().join("b.toml"));
    // A: L = 0 and 0.5. B: L = 0 (shared), 0.99 (new) and a schedule A does not have.
    std::fs::write(&a, spec("a", "[0.0, 0.5]", None)).unwrap();
    std::fs::write(&b, spec("b", "[0.0, 0.99]", Some("switch"))).unwrap();
    let shared = scratch.path().join("shared");
    let alone = scratch.path().join("alone");

    let log = reproduce_log(&a, &shared, &[]);
    assert!(
        log.contains("0 taken from other specs, 0 from the archive, 4 trained now"),
        "{log}"
    );
    let log = reproduce_log(&b, &shared, &[]);
    assert!(
        log.contains("2 taken from other specs, 0 from the archive, 4 trained now"),
        "{log}"
    );
    // Rerunning finds everything finished.
    let log = reproduce_log(&b, &shared, &[]);
    assert!(log.contains("6 already finished, 0 taken"), "{log}");

    // B on its own, and B refusing to reuse, give the same files as B with two runs copied.
    let log = reproduce_log(&b, &alone, &[]);
    assert!(
        log.contains("0 taken from other specs, 0 from the archive, 6 trained now"),
        "{log}"
    );
    let b_files = |root: &Path| files(&root.join("b/paper"));
    let same = |x: &Path, y: &Path| {
        let (fx, fy) = (b_files(x), b_files(y));
        let names = |f: &[(std::path::PathBuf, Vec<u8>)]| {
            f.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>()
        };
        assert_eq!(names(&fx), names(&fy));
        for ((p, a), (_, b)) in fx.iter().zip(&fy) {
            assert!(a == b, "{} differs", p.display());
        }
    };
    same(&shared, &alone);
    let never = scratch.path().join("never");
    reproduce_log(&a, &never, &[]);
    let log = reproduce_log(&b, &never, &["--no-reuse"]);
    assert!(
        log.contains("0 taken from other specs, 0 from the archive, 6 trained now"),
        "{log}"
    );
    same(&never, &alone);

    // The same schedule under another label is the same run.
    let c = scratch.path().join("c.toml");
    std::fs::write(&c, spec("c", "[0.0]", Some("renamed"))).unwrap();
    let log = reproduce_log(&c, &shared, &[]);
    assert!(
        log.contains("4 taken from other specs, 0 from the archive, 0 trained now"),
        "{log}"
    );
}
