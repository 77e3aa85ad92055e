//! `cargo xtask reproduce fig-tasks` (kind `tasks`): the paper's heuristic across every task.
//!
//! The spec's `[tasks]` table names the learning specs (each task's L sweep: `table3` for the
//! paper's five, the family's sweeps), the complexity specs (`fig-complexity`, the family's)
//! and the prediction files. Each named spec runs as `reproduce` runs it (taken from the
//! archive, trained where missing unless `--no-train`, analysed into its own folder); then
//! their runs are read together by `feedfreq_report::tasks` into
//! `<results>/<spec>/<scale>/`: `<spec>.md` (the answer first), `<spec>.csv` (a row per task),
//! `<spec>-complexity.svg` (relative complexity of the best early and the detrimental L per
//! task, the paper's Figure 10 over every task) and `<spec>-prediction.svg` (the heuristic's L
//! against the best per task).

use crate::reproduce::{self, ReproduceArgs};
use anyhow::{Context, Result, bail};
use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::spec::{Spec, TasksSection};
use feedfreq_report::analysis::{self, ComplexityRow};
use feedfreq_report::heuristic;
use feedfreq_report::output::Writer;
use feedfreq_report::tasks::{self, Origin, TaskInput};
use feedfreq_study::Study;
use feedfreq_teacher::AskLikelihood;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn section(spec: &Spec) -> Result<&TasksSection> {
    spec.tasks
        .as_ref()
        .context("a tasks spec has a [tasks] table (checked when loaded)")
}

/// Every spec the tasks spec reads: learning specs, then complexity specs.
pub(crate) fn referenced(spec: &Spec) -> Result<Vec<PathBuf>> {
    let t = section(spec)?;
    t.learning
        .iter()
        .chain(&t.complexity)
        .map(|name| {
            reproduce::project_spec_path(name)
                .with_context(|| format!("{}: [tasks] names `{name}`", spec.name))
        })
        .collect()
}

/// `--status`: each referenced spec's status; the runs they would train.
pub fn status(
    spec: &Spec,
    args: &ReproduceArgs,
    results: &Path,
    archive: &Arc<Archive>,
) -> Result<usize> {
    let mut to_train = 0;
    for path in referenced(spec)? {
        let s = Spec::load(&path, spec.scale, &crate::paths::root())?;
        to_train += reproduce::status(&s, args, results, archive)?;
    }
    println!(
        "{} ({} scale): reads {} specs, {to_train} runs to train",
        spec.name,
        spec.scale.name(),
        referenced(spec)?.len()
    );
    Ok(to_train)
}

/// Runs every referenced spec, then the analysis across tasks.
pub fn run(
    spec: &Spec,
    args: &ReproduceArgs,
    results: &Path,
    archive: &reproduce::ArchiveOnce,
) -> Result<()> {
    for path in referenced(spec)? {
        eprintln!("--- {} reads {}", spec.name, path.display());
        reproduce::run_spec(&path, args, results, archive)?;
    }
    let analysis = analyse(spec, results, archive.get()?)?;
    let dir = results.join(&spec.name).join(spec.scale.name());
    let mut written = Writer::for_spec(spec);
    let md = analysis.to_markdown();
    written.write(&dir.join(format!("{}.md", spec.name)), &md)?;
    written.write(&dir.join(format!("{}.csv", spec.name)), &analysis.to_csv())?;
    let labels: Vec<String> = analysis.tasks.iter().map(|t| t.task.clone()).collect();
    written
        .draw(&dir.join(format!("{}-complexity.svg", spec.name)), |p| {
            feedfreq_report::plot::tasks_complexity(p, &labels, &analysis)
        })
        .map_err(anyhow::Error::msg)?;
    written
        .draw(&dir.join(format!("{}-prediction.svg", spec.name)), |p| {
            feedfreq_report::plot::tasks_prediction(p, &labels, &analysis)
        })
        .map_err(anyhow::Error::msg)?;
    print!("{md}");
    for f in written.files() {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}

/// The analysis across tasks, from the referenced specs' runs and analyses already in
/// `results` (each referenced spec run or analysed there first).
pub(crate) fn analyse(
    spec: &Spec,
    results: &Path,
    archive: &Arc<Archive>,
) -> Result<tasks::TasksAnalysis> {
    let root = crate::paths::root();
    let t = section(spec)?;
    // Relative complexity per task and L.
    let mut complexity: BTreeMap<String, Vec<(AskLikelihood, f64)>> = BTreeMap::new();
    for name in &t.complexity {
        let s = Spec::load(&reproduce::project_spec_path(name)?, spec.scale, &root)?;
        let outputs = Study::of(s, results, Arc::clone(archive))
            .analyse()
            .with_context(|| name.clone())?;
        let table = outputs
            .complexity
            .with_context(|| format!("{name}: not a complexity spec"))?;
        for ComplexityRow {
            condition,
            schedule,
            relative,
            ..
        } in table.rows
        {
            if let Some(l) = schedule.fixed() {
                complexity.entry(condition).or_default().push((l, relative));
            }
        }
    }
    // The pre-registered L, at paper scale only (they were read off paper-scale runs).
    let mut predicted: BTreeMap<String, AskLikelihood> = BTreeMap::new();
    if spec.scale == feedfreq_bench_harness::spec::Scale::Paper {
        for file in &t.predictions {
            for (task, l) in read_predictions(&root.join(file))? {
                predicted.insert(task, l);
            }
        }
    }
    let mut inputs: Vec<TaskInput> = Vec::new();
    for name in &t.learning {
        let s = Spec::load(&reproduce::project_spec_path(name)?, spec.scale, &root)?;
        let study = Study::of(s.clone(), results, Arc::clone(archive));
        for cr in study.load().with_context(|| s.name.clone())? {
            let task = cr.condition.clone();
            if !spec.conditions.iter().any(|c| c.name == task)
                || inputs.iter().any(|i| i.task == task)
            {
                continue;
            }
            let thresholds = analysis::thresholds_of(&s, &cr)?;
            let listed = !s.condition(&task).is_some_and(|c| c.thresholds.is_empty());
            let (origin, early) = match t.early_thresholds.get(&task) {
                Some(&pct) if listed => (Origin::Paper, pct / 100.0),
                Some(_) => bail!(
                    "{}: tasks.early_thresholds.{task} is given, but {} sets {task}'s thresholds by its threshold_rule",
                    spec.name,
                    s.name
                ),
                None if listed => bail!(
                    "{}: {task}'s thresholds are listed in {}, so tasks.early_thresholds.{task} must say which is the early one (allowed: {:?})",
                    spec.name,
                    s.name,
                    thresholds.iter().map(|v| v * 100.0).collect::<Vec<_>>()
                ),
                None => (
                    Origin::Family,
                    *thresholds.get(heuristic::EARLY).with_context(|| {
                        format!("{task}: the threshold rule gave fewer than two levels")
                    })?,
                ),
            };
            if !thresholds.iter().any(|v| (v - early).abs() < 1e-12) {
                bail!(
                    "{}: {task}'s early threshold {} is not one of its thresholds {:?} (percent)",
                    spec.name,
                    early * 100.0,
                    thresholds.iter().map(|v| v * 100.0).collect::<Vec<_>>()
                );
            }
            let groups = cr.curve_groups(s.step_axis)?;
            let schedules = cr
                .groups
                .iter()
                .map(|(k, _)| k.fixed().context("a learning spec of fixed L"))
                .collect::<Result<Vec<_>>>()?;
            let stopped = cr.records().filter(|r| r.stopped.is_some()).count();
            inputs.push(TaskInput {
                stopped,
                complexity: complexity.get(&task).cloned().unwrap_or_default(),
                prediction: predicted.get(&task).copied(),
                task,
                origin,
                groups,
                schedules,
                thresholds,
                early,
            });
        }
    }
    let missing: Vec<&str> = spec
        .conditions
        .iter()
        .map(|c| c.name.as_str())
        .filter(|c| !inputs.iter().any(|i| i.task == *c))
        .collect();
    if !missing.is_empty() {
        bail!(
            "{}: no learning spec of [tasks] has {}",
            spec.name,
            missing.join(", ")
        );
    }
    // The spec's order, not the learning specs'.
    inputs.sort_by_key(|i| spec.conditions.iter().position(|c| c.name == i.task));
    Ok(tasks::analyse(&inputs)?)
}

#[derive(serde::Deserialize)]
struct PredictionFile {
    task: Vec<PredictedTask>,
}

#[derive(serde::Deserialize)]
struct PredictedTask {
    task: String,
    ask_likelihood: f64,
}

/// `(task, L)` of a prediction file.
fn read_predictions(path: &Path) -> Result<Vec<(String, AskLikelihood)>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: the prediction file [tasks] names", path.display()))?;
    let file: PredictionFile =
        toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
    file.task
        .into_iter()
        .map(|t| {
            let l = AskLikelihood::new(t.ask_likelihood).map_err(|e| {
                anyhow::anyhow!("{}: task {}: ask_likelihood: {e}", path.display(), t.task)
            })?;
            Ok((t.task, l))
        })
        .collect()
}
