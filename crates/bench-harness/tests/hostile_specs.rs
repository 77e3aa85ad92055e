//! No spec aborts the process: generated mutations of the shipped specs (`experiments/*.toml`:
//! bytes cut, repeated, or replaced by hostile snippets such as repeated conditions, huge
//! numbers, NaN, unknown keys, unclosed strings and tables) each resolve to a [`Spec`] or a
//! [`SpecError`] naming the file, never a panic or more than a second. The number of cases is
//! bounded so that the test stays a few seconds long.

use feedfreq_bench_harness::spec::{Scale, Spec};
use proptest::prelude::*;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The shipped specs of `experiments/` (top level), as text.
fn shipped() -> Vec<String> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("experiments"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() > 10, "{paths:?}");
    paths
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

const SNIPPETS: [&str; 16] = [
    "conditions = [\"nao2\", \"nao2\"]\n",
    "seeds = 1000000000000\n",
    "epochs = nan\n",
    "ask_likelihoods = [1.0, -0.5, nan, inf]\n",
    "[[schedules]]\nlabel = \"x\"\npieces = [[0, 0.5]]\n",
    "\"",
    "[",
    "]",
    "=",
    "\n[quick]\nseeds = 0\n",
    "\n[thresholds]\nnao2 = [50, 50]\n",
    "name = \"../../etc\"\n",
    "kind = \"tasks\"\n",
    "\n[hyperparams]\nnao2 = \"/dev/zero\"\n",
    "1e308",
    "\u{0}",
];

fn edited(text: &str, at: usize, cut: usize, snippet: usize, times: usize) -> String {
    let boundary = |t: &str, at: usize| {
        let mut at = at % (t.len() + 1);
        while !t.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    let a = boundary(text, at);
    let b = boundary(text, (a + cut).min(text.len())).max(a);
    format!(
        "{}{}{}",
        &text[..a],
        SNIPPETS[snippet].repeat(times),
        &text[b..]
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn an_edited_spec_resolves_or_is_refused_naming_the_file(
        which in any::<usize>(),
        at in any::<usize>(),
        cut in 0usize..400,
        snippet in 0..SNIPPETS.len(),
        times in 1usize..4,
        quick in any::<bool>(),
    ) {
        let _ = feedfreq_kinematics::robot::register_dir(&root().join("experiments/robots"));
        let specs = shipped();
        let text = edited(&specs[which % specs.len()], at, cut, snippet, times);
        let scale = if quick { Scale::Quick } else { Scale::Paper };
        let started = Instant::now();
        let result = Spec::from_toml(&text, "fuzz.toml", scale, &root());
        prop_assert!(started.elapsed() < Duration::from_secs(1), "took {:?}", started.elapsed());
        if let Err(e) = result {
            prop_assert!(e.to_string().contains("fuzz.toml"), "{}", e);
        }
    }
}
