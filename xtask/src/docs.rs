//! `cargo xtask docs`: write `docs/RESULTS.md`, the study's verdict, from the run archive. Each
//! spec it summarises ([`SPECS`]) is analysed at paper scale with every run taken from the
//! archive (it trains nothing: a spec with runs missing is named and the command fails), and
//! `feedfreq_report::verdict::Study` renders what the analyses computed. `--check` compares
//! instead of writing and fails on any difference (CI).

use crate::{paths, reproduce};
use anyhow::{Context, Result, bail};
use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::spec::{Scale, Spec};
use feedfreq_bench_harness::store::write_atomic;
use feedfreq_report::analysis::Outputs;
use feedfreq_report::verdict::Study;
use feedfreq_study::RunOptions;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct DocsArgs {
    /// Compare the regenerated document with docs/RESULTS.md and fail where they differ,
    /// instead of writing it.
    #[arg(long)]
    check: bool,
    /// Results folder the specs are analysed into (default: `results/docs` in the project
    /// root; a path given is relative to the current directory); its runs come from the archive.
    #[arg(long)]
    results: Option<PathBuf>,
    /// The document (default: `docs/RESULTS.md` in the project root).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The specs the document reads, in the order they are analysed: `fig-complexity` reads
/// table3's effect table beside it, `fig-auto-l` fig-complexity's, `sets-complexity` the
/// sets' (the figures' `all` order).
pub const SPECS: [&str; 10] = [
    "table3",
    "fig-complexity",
    "experiments/fidelity/readings.toml",
    "experiments/sets/conclusions.toml",
    "experiments/sets/complexity.toml",
    "fig-adaptive",
    "fig-advice-quality",
    "fig-budget",
    "fig-auto-l",
    "fig-capacity",
];

/// The analysis across tasks, after [`SPECS`] (it reads table3 and fig-complexity).
pub const TASKS: &str = "fig-tasks";

pub fn run(args: &DocsArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let results = paths::or_root(args.results.as_deref(), "results/docs");
    let archive = reproduce::open_archive(&paths::root().join("archive"))?;
    let mut outputs = Vec::new();
    let mut analysed = Vec::new();
    for target in SPECS {
        eprintln!("=== {target}");
        let path = reproduce::project_spec_path(target)?;
        let out = from_archive(&path, &results, &archive).with_context(|| target.to_owned())?;
        outputs.push(out);
        analysed.push(path);
    }
    // The analysis across tasks reads the learning and complexity specs it names (table3 and
    // fig-complexity among them, analysed above).
    eprintln!("=== {TASKS}");
    let tasks_spec = Spec::load(
        &reproduce::project_spec_path(TASKS)?,
        Scale::Paper,
        &paths::root(),
    )?;
    for path in crate::tasks::referenced(&tasks_spec)? {
        if !analysed.contains(&path) {
            from_archive(&path, &results, &archive)
                .with_context(|| format!("{TASKS} reads {}", path.display()))?;
        }
    }
    let tasks = crate::tasks::analyse(&tasks_spec, &results, &archive).context(TASKS)?;
    let [
        table3,
        complexity,
        readings,
        sets,
        complexity_sets,
        adaptive,
        advice,
        budgets,
        auto_l,
        capacity,
    ] = &outputs[..]
    else {
        unreachable!("one output per spec");
    };
    let study = Study {
        table3: table3.effects.as_ref(),
        readings: readings.effects.as_ref(),
        sets: sets.effects.as_ref(),
        adaptive: adaptive.schedules.as_ref(),
        complexity: complexity.complexity.as_ref(),
        complexity_sets: complexity_sets.complexity.as_ref(),
        advice: advice.effects.as_ref(),
        budgets: budgets.effects.as_ref(),
        auto_l: auto_l.schedules.as_ref(),
        capacity: capacity.effects.as_ref(),
        tasks: Some(&tasks),
    };
    let text = study.to_markdown();
    let to = paths::or_root(args.out.as_deref(), "docs/RESULTS.md");
    if args.check {
        let now = std::fs::read_to_string(&to).unwrap_or_default();
        if now != text {
            let regenerated = results.join("RESULTS.md");
            write_atomic(&regenerated, text.as_bytes())?;
            bail!(
                "{} differs from what the archive gives (regenerated: {}); `cargo xtask docs` rewrites it",
                to.display(),
                regenerated.display()
            );
        }
        eprintln!(
            "{} is the archive's verdict ({:.1} s)",
            to.display(),
            start.elapsed().as_secs_f64()
        );
    } else {
        write_atomic(&to, text.as_bytes())?;
        eprintln!(
            "wrote {} ({:.1} s)",
            to.display(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// Analyses the spec at `path` at paper scale in `results`, every run taken from the archive;
/// fails, naming what is missing, before analysing anything if some run is not there.
pub(crate) fn from_archive(path: &Path, results: &Path, archive: &Arc<Archive>) -> Result<Outputs> {
    let spec = Spec::load(path, Scale::Paper, &paths::root())?;
    let study = feedfreq_study::Study::of(spec, results, Arc::clone(archive));
    // Everything in this folder comes from the archive: a changed spec starts afresh.
    let outcome = study
        .run(&RunOptions {
            fresh: true,
            no_train: true,
            ..RunOptions::default()
        })
        .with_context(|| {
            format!(
                "{} needs runs the archive does not hold: train them with `cargo xtask \
                 reproduce` and `cargo xtask archive add`",
                study.spec().name
            )
        })?;
    outcome
        .outputs
        .context("every run of the grid was selected, so it is analysed")
}
