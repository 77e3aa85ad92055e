//! `cargo xtask predict`: the pre-registered prediction of the task family, written from the
//! archived complexity runs alone.
//!
//! The family comes in stages, each a folder (`experiments/tasks/`, then
//! `experiments/tasks/above-4-dof/` for the tasks whose searches take longest) holding
//! `complexity.toml` (untrained agents under each L), `predictions.toml` (this command's
//! output) and `sweep.toml` (the L sweep the prediction is judged on). Per task of the
//! complexity spec: the L the paper's heuristic picks ([`feedfreq_report::heuristic::pick`])
//! and the threshold it is judged at (the early level of `threshold_rule = "halfway"`, set from
//! the task's L = 0 sweep runs). The file is written once and committed before any run of the
//! stage's sweep is archived; the command refuses to change an existing file, and `--check`
//! fails unless each stage's file is what the archive gives and, where git history is there,
//! unless it is byte for byte the version its first commit added (so a rule changed after the
//! sweep, with the file regenerated and committed again, fails) and that commit precedes every
//! commit that added or modified a batch of its sweep.

use crate::{docs, paths, reproduce};
use anyhow::{Context, Result, bail};
use feedfreq_bench_harness::grid::ScheduleKey;
use feedfreq_bench_harness::spec::{Scale, Spec, ThresholdRule};
use feedfreq_report::analysis::ComplexityRow;
use feedfreq_report::heuristic;
use feedfreq_report::paper::COMPLEXITY_BAND;
use feedfreq_teacher::AskLikelihood;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The first stage's folder; later stages are its subfolders.
pub const TASKS: &str = "experiments/tasks";

#[derive(clap::Args, Debug)]
pub struct PredictArgs {
    /// The stage folder (holding complexity.toml and sweep.toml; default: experiments/tasks;
    /// relative to the current directory).
    #[arg(long)]
    stage: Option<PathBuf>,
    /// Compare each stage's predictions.toml (or --stage's) with what the archive gives and
    /// check its place in git history, instead of writing.
    #[arg(long)]
    check: bool,
    /// Results folder the complexity specs are analysed into (default: `results/predict`; its
    /// runs come from the archive only).
    #[arg(long)]
    results: Option<PathBuf>,
}

/// One stage's files, relative to the project root.
struct Stage {
    complexity: String,
    predictions: String,
    sweep: String,
}

impl Stage {
    fn of(dir: &Path) -> Result<Stage> {
        let root = paths::root();
        let rel = dir.strip_prefix(&root).unwrap_or(dir).display().to_string();
        let stage = Stage {
            complexity: format!("{rel}/complexity.toml"),
            predictions: format!("{rel}/predictions.toml"),
            sweep: format!("{rel}/sweep.toml"),
        };
        for f in [&stage.complexity, &stage.sweep] {
            if !root.join(f).is_file() {
                bail!(
                    "stage {rel}: {f} does not exist (a stage holds complexity.toml and sweep.toml)"
                );
            }
        }
        Ok(stage)
    }

    /// The stages of the project: experiments/tasks and each subfolder with a complexity spec.
    fn all() -> Result<Vec<Stage>> {
        let dir = paths::root().join(TASKS);
        let mut dirs = vec![dir.clone()];
        let mut subs: Vec<PathBuf> = std::fs::read_dir(&dir)
            .with_context(|| dir.display().to_string())?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.join("complexity.toml").is_file())
            .collect();
        subs.sort();
        dirs.extend(subs);
        dirs.iter().map(|d| Stage::of(d)).collect()
    }
}

/// One task's prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The task (a condition of the complexity spec).
    pub task: String,
    /// The heuristic's L.
    pub ask_likelihood: AskLikelihood,
    /// Its relative task complexity.
    pub relative: f64,
    /// Every L of the grid with its relative complexity, in grid order.
    pub complexities: Vec<(ScheduleKey, f64)>,
}

/// The heuristic's L per condition of a complexity table, in table order.
pub fn predictions(rows: &[ComplexityRow]) -> Result<Vec<Prediction>> {
    let mut tasks: Vec<&str> = Vec::new();
    for r in rows {
        if !tasks.contains(&r.condition.as_str()) {
            tasks.push(&r.condition);
        }
    }
    tasks
        .into_iter()
        .map(|task| {
            let complexities: Vec<(ScheduleKey, f64)> = rows
                .iter()
                .filter(|r| r.condition == task)
                .map(|r| (r.schedule.clone(), r.relative))
                .collect();
            let candidates = complexities.iter().filter_map(|(k, r)| {
                k.fixed()
                    .filter(|l| *l != AskLikelihood::ZERO)
                    .map(|l| (l, *r))
            });
            let (ask_likelihood, relative) = heuristic::pick(COMPLEXITY_BAND, candidates)
                .with_context(|| format!("{task}: no L other than 0 in the complexity runs"))?;
            Ok(Prediction {
                task: task.to_owned(),
                ask_likelihood,
                relative,
                complexities,
            })
        })
        .collect()
}

/// The prediction file's text.
pub fn render(
    predictions: &[Prediction],
    complexity: &str,
    spec_hash: &str,
    sweep: &str,
    archive: &str,
) -> String {
    let [lo, hi] = COMPLEXITY_BAND;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Pre-registered prediction of the task family, written by `cargo xtask predict` from the\n\
         # archived runs of {complexity} (paper scale) alone, and committed before\n\
         # any run of {sweep} is archived. Never edited: `cargo xtask predict --check`\n\
         # fails unless this file is what those runs give and its commit precedes every batch\n\
         # of {archive}.\n\
         #\n\
         # Heuristic (the paper's Discussion): per task, the L other than 0 whose relative task\n\
         # complexity lies in [{lo}, {hi}] nearest its middle; none inside: the L nearest the\n\
         # band; ties: the lower L (feedfreq_report::heuristic::pick).\n\
         #\n\
         # Judged at the early threshold: level 2 of threshold_rule = \"halfway\"\n\
         # (feedfreq_report::heuristic::thresholds), (u + f)/2 rounded to 5 points, u and f the\n\
         # mean test failure rates of the task's L = 0 sweep agents untrained and at epoch 100.\n\
         # At that threshold's time point (Table 3's), a hit is an L whose thresholded failure\n\
         # rate is not significantly worse than the best L's (two-sided rank-sum, p >= 0.05; the\n\
         # best L itself is a hit). Baseline: L drawn uniformly from {{0.2, ..., 0.8}}, its hit\n\
         # probability the share of those seven L that are hits. Across tasks: the heuristic's\n\
         # number of hits against the baseline's Poisson-binomial distribution, exact one-sided\n\
         # p = P(X >= hits)."
    );
    let _ = writeln!(s, "complexity_spec = \"{complexity}\"");
    let _ = writeln!(s, "complexity_spec_hash = \"{spec_hash}\"");
    let _ = writeln!(s, "sweep_spec = \"{sweep}\"");
    let _ = writeln!(s, "band = [{lo}, {hi}]");
    let _ = writeln!(s, "threshold_rule = \"{}\"", ThresholdRule::Halfway.name());
    let _ = writeln!(s, "threshold_level = {}", heuristic::EARLY + 1);
    for p in predictions {
        let _ = writeln!(s, "\n[[task]]");
        let _ = writeln!(s, "task = \"{}\"", p.task);
        let _ = writeln!(s, "ask_likelihood = {}", p.ask_likelihood);
        let _ = writeln!(s, "relative_complexity = {}", p.relative);
        let labels: Vec<String> = p
            .complexities
            .iter()
            .map(|(k, _)| format!("\"{k}\""))
            .collect();
        let values: Vec<String> = p.complexities.iter().map(|(_, r)| r.to_string()).collect();
        let _ = writeln!(s, "complexity_l = [{}]", labels.join(", "));
        let _ = writeln!(s, "complexity = [{}]", values.join(", "));
    }
    s
}

pub fn run(args: &PredictArgs) -> Result<()> {
    let results = paths::or_root(args.results.as_deref(), "results/predict");
    let archive = reproduce::open_archive(&paths::root().join("archive"))?;
    let stages = match &args.stage {
        Some(dir) => vec![Stage::of(&paths::resolve(dir))?],
        None if args.check => Stage::all()?,
        None => vec![Stage::of(&paths::root().join(TASKS))?],
    };
    for stage in &stages {
        let root = paths::root();
        if args.check && !root.join(&stage.predictions).is_file() {
            // A stage not predicted yet is in order as long as none of its sweep is archived.
            let name = sweep_name(&root.join(&stage.sweep))?;
            let dir = root.join("archive").join(&name);
            if dir.is_dir() && std::fs::read_dir(&dir)?.next().is_some() {
                bail!(
                    "{} holds runs of {}, but {} does not exist: a sweep is archived only after \
                     its prediction is committed",
                    dir.display(),
                    stage.sweep,
                    stage.predictions
                );
            }
            eprintln!(
                "{}: not predicted yet, and none of its sweep is archived",
                stage.predictions
            );
            continue;
        }
        let complexity = Spec::load(&root.join(&stage.complexity), Scale::Paper, &root)?;
        let sweep = Spec::load(&root.join(&stage.sweep), Scale::Paper, &root)?;
        let archived = format!("archive/{}", sweep.name);
        let outputs = docs::from_archive(&root.join(&stage.complexity), &results, &archive)
            .with_context(|| format!("the complexity runs of {}", stage.complexity))?;
        let table = outputs
            .complexity
            .as_ref()
            .context("the complexity spec gave no complexity table")?;
        let text = render(
            &predictions(&table.rows)?,
            &stage.complexity,
            &complexity.hash(),
            &stage.sweep,
            &archived,
        );
        let file = root.join(&stage.predictions);
        let now = std::fs::read_to_string(&file).ok();
        if args.check {
            // History first: a file edited and committed again, even one that today's code
            // gives (a rule changed after the sweep, the file regenerated), is refused.
            if now.is_some() {
                check_history(&root, &stage.predictions, &archived)?;
            }
            match now {
                None => bail!(
                    "{} does not exist; `cargo xtask predict` writes it",
                    file.display()
                ),
                Some(now) if now != text => bail!(
                    "{} is not what the archived complexity runs give; a prediction is never \
                     edited after its commit: restore it from git",
                    file.display()
                ),
                Some(_) => {}
            }
            eprintln!("{} is the archive's prediction", file.display());
            continue;
        }
        match now {
            Some(now) if now == text => eprintln!("{} unchanged", file.display()),
            Some(_) => bail!(
                "{} exists and differs from what the archive gives now: a prediction is never \
                 edited after its commit, so it is not rewritten (`--check` says more)",
                file.display()
            ),
            None => {
                feedfreq_bench_harness::store::write_atomic(&file, text.as_bytes())?;
                eprintln!("wrote {}", file.display());
            }
        }
        print!("{text}");
    }
    Ok(())
}

/// The `name` of a spec file, read without resolving it (its conditions' sets may not exist
/// yet).
fn sweep_name(path: &Path) -> Result<String> {
    #[derive(serde::Deserialize)]
    struct Named {
        name: String,
    }
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let named: Named = toml::from_str::<toml::Value>(&text)
        .ok()
        .and_then(|v| v.try_into().ok())
        .with_context(|| format!("{}: no `name`", path.display()))?;
    Ok(named.name)
}

/// Where git history is there: the prediction file is byte for byte the version its first
/// commit added, and that commit is an ancestor of every commit that added or modified a file
/// under the sweep's archive folder.
fn check_history(root: &Path, predictions: &str, archived: &str) -> Result<()> {
    let git = |args: &[&str]| -> Option<String> {
        let out = std::process::Command::new("git")
            .current_dir(root)
            .args(args)
            .output()
            .ok()?;
        out.status
            .success()
            .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
    };
    let Some(added) = git(&[
        "log",
        "--format=%H",
        "--diff-filter=A",
        "--reverse",
        "--",
        predictions,
    ]) else {
        eprintln!("no git history here: the prediction's place in it is not checked");
        return Ok(());
    };
    let Some(prediction) = added.lines().next().map(str::to_owned) else {
        bail!("{predictions} is not committed: commit it before archiving any sweep run");
    };
    let first = std::process::Command::new("git")
        .current_dir(root)
        .args(["show", &format!("{prediction}:{predictions}")])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| o.stdout);
    let now = std::fs::read(root.join(predictions)).ok();
    if first.is_none() || first != now {
        bail!(
            "{predictions} differs from the version its first commit {prediction} added: a \
             prediction is never edited after its commit, not even to what today's code gives; \
             restore it with `git checkout {prediction} -- {predictions}`"
        );
    }
    let batches =
        git(&["log", "--format=%H", "--diff-filter=AM", "--", archived]).unwrap_or_default();
    for commit in batches.lines() {
        let ok = std::process::Command::new("git")
            .current_dir(root)
            .args(["merge-base", "--is-ancestor", &prediction, commit])
            .status()
            .is_ok_and(|s| s.success());
        if !ok || commit == prediction {
            bail!(
                "commit {commit} added or changed sweep runs under {archived} but does not come \
                 after {prediction}, the commit that added {predictions}"
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(condition: &str, l: f64, relative: f64) -> ComplexityRow {
        ComplexityRow {
            condition: condition.into(),
            schedule: ScheduleKey::Fixed(AskLikelihood::new(l).unwrap()),
            mean: relative / 2.0,
            sem: 0.01,
            relative,
            p_value: 0.5,
        }
    }

    #[test]
    fn each_task_gets_the_l_nearest_the_band_middle_and_never_l_0() {
        let rows = [
            row("a", 0.0, 1.0),
            row("a", 0.1, 0.97),
            row("a", 0.2, 0.9),
            row("a", 0.3, 0.84),
            row("b", 0.0, 1.0),
            row("b", 0.1, 0.99),
            row("b", 0.2, 0.98),
        ];
        let p = predictions(&rows).unwrap();
        assert_eq!(p.len(), 2);
        // 0.84 is 0.025 from 0.865, 0.9 is 0.035.
        assert_eq!(
            (p[0].task.as_str(), p[0].ask_likelihood.to_string()),
            ("a", "0.3".into())
        );
        // Nothing in the band: 0.98 is nearest it; L = 0 (1.0) is never picked.
        assert_eq!(p[1].ask_likelihood.to_string(), "0.2");
        assert_eq!(p[1].complexities.len(), 3);
        let text = render(&p, "c.toml", "abc", "s.toml", "archive/s");
        assert!(
            text.contains("task = \"a\"\nask_likelihood = 0.3\nrelative_complexity = 0.84\n"),
            "{text}"
        );
        // The file is TOML.
        let parsed: toml::Value = toml::from_str(&text).unwrap();
        assert_eq!(parsed["task"].as_array().unwrap().len(), 2);
        assert_eq!(parsed["threshold_level"].as_integer(), Some(2));
    }

    #[test]
    fn a_task_with_only_l_0_is_refused() {
        assert!(predictions(&[row("a", 0.0, 1.0)]).is_err());
    }
}
