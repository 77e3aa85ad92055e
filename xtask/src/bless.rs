//! `cargo xtask bless`: rerun the CI regression spec and the archived paper-scale figures and
//! rewrite their golden files (`tests/golden/`). Never run
//! automatically: a changed golden file is a reviewed change of the learner's behaviour.

use crate::paths;
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use std::process::Command;

pub fn run() -> Result<()> {
    let root = paths::root();
    let results = root.join("target/bless-results");
    if results.exists() {
        std::fs::remove_dir_all(&results)
            .with_context(|| format!("removing {}", results.display()))?;
    }
    let exe = std::env::current_exe()?;
    let status = Command::new(exe)
        .args([
            "reproduce",
            "tests/regression.toml",
            "--scale",
            "quick",
            "--results",
        ])
        .arg(&results)
        .status()?;
    if !status.success() {
        bail!("the regression spec failed; golden file unchanged");
    }
    let produced = results.join("regression/quick/regression.csv");
    let golden: PathBuf = root.join("tests/golden/regression.csv");
    std::fs::create_dir_all(golden.parent().expect("has parent"))?;
    std::fs::copy(&produced, &golden).with_context(|| format!("copying {}", produced.display()))?;
    eprintln!("blessed {}", golden.display());
    // The paper-scale tables of the archived figures: every golden file there is (the
    // regression test checks that they are its PAPER_GOLDEN list).
    let golden_dir = root.join("tests/golden/paper");
    let mut specs: Vec<String> = std::fs::read_dir(&golden_dir)
        .with_context(|| format!("reading {}", golden_dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            e.file_name()
                .to_str()
                .and_then(|n| n.strip_suffix(".csv"))
                .map(str::to_owned)
        })
        .collect();
    specs.sort();
    for spec in &specs {
        let status = Command::new(std::env::current_exe()?)
            .arg("reproduce")
            .arg(root.join(format!("experiments/{spec}.toml")))
            .arg("--results")
            .arg(&results)
            .status()?;
        if !status.success() {
            bail!("{spec} at paper scale failed; its golden file unchanged");
        }
        let produced = results.join(format!("{spec}/paper/{spec}.csv"));
        let golden = root.join(format!("tests/golden/paper/{spec}.csv"));
        std::fs::create_dir_all(golden.parent().expect("has parent"))?;
        std::fs::copy(&produced, &golden)
            .with_context(|| format!("copying {}", produced.display()))?;
        eprintln!("blessed {}", golden.display());
    }
    // The Python study's grid (crates/py/tests/test_study.py compares `feedfreq.Study`'s
    // files with these): trained, it is seconds.
    let status = Command::new(std::env::current_exe()?)
        .arg("reproduce")
        .arg(root.join(PYTHON_STUDY_SPEC))
        .arg("--results")
        .arg(&results)
        .status()?;
    if !status.success() {
        bail!("{PYTHON_STUDY_SPEC} failed; its golden files unchanged");
    }
    let golden_dir = root.join("tests/golden/study-nao2");
    std::fs::create_dir_all(&golden_dir)?;
    for file in PYTHON_STUDY_FILES {
        let produced = results.join("study-nao2/paper").join(file);
        std::fs::copy(&produced, golden_dir.join(file))
            .with_context(|| format!("copying {}", produced.display()))?;
        eprintln!("blessed {}", golden_dir.join(file).display());
    }
    Ok(())
}

/// The Python study's test grid and the files of it the golden folder keeps.
const PYTHON_STUDY_SPEC: &str = "crates/py/tests/data/study-nao2.toml";
const PYTHON_STUDY_FILES: [&str; 4] = [
    "study-nao2.csv",
    "study-nao2.md",
    "study-nao2-divergence.md",
    "runs.csv",
];
