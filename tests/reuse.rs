//! Specs share identical runs: a run another spec saved under the same run hash is copied, not
//! retrained, and the copy gives the same files as training it.

use crate::common::{Scratch, files, reproduce_report, sources};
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

/// Where `reproduce` took its runs from: (already finished, other specs, archive, trained).
fn reproduce_sources(spec_file: &Path, results: &Path, extra: &[&str]) -> (u64, u64, u64, u64) {
    sources(&reproduce_report(spec_file, results, extra))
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

    assert_eq!(reproduce_sources(&a, &shared, &[]), (0, 0, 0, 4));
    assert_eq!(reproduce_sources(&b, &shared, &[]), (0, 2, 0, 4));
    // Rerunning finds everything finished.
    assert_eq!(reproduce_sources(&b, &shared, &[]), (6, 0, 0, 0));

    // B on its own, and B refusing to reuse, give the same files as B with two runs copied.
    assert_eq!(reproduce_sources(&b, &alone, &[]), (0, 0, 0, 6));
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
    reproduce_sources(&a, &never, &[]);
    assert_eq!(reproduce_sources(&b, &never, &["--no-reuse"]), (0, 0, 0, 6));
    same(&never, &alone);

    // The same schedule under another label is the same run.
    let c = scratch.path().join("c.toml");
    std::fs::write(&c, spec("c", "[0.0]", Some("renamed"))).unwrap();
    assert_eq!(reproduce_sources(&c, &shared, &[]), (0, 4, 0, 0));
}
