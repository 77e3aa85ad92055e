//! `cargo xtask reproduce <target>`: regenerate a paper table or figure from its spec.

use crate::{paths, table1, table2};
use anyhow::{Context, Result, bail};
use feedfreq_bench_harness::archive::Archive;
use feedfreq_bench_harness::grid::Shard;
use feedfreq_bench_harness::spec::{Kind, Scale, Spec};
use feedfreq_bench_harness::store::{Store, write_atomic};
use feedfreq_report::analysis;
use feedfreq_report::output::Writer;
use feedfreq_study::{RunOptions, Selection, Study};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// A spec name in experiments/ (`table1`, `table2`, `table3`, `fig-nao2`, ...), `all`, or a
    /// path to a spec file.
    target: String,
    /// `paper`: the spec as written; `quick`: the reduction its `[quick]` table declares.
    #[arg(long, default_value = "paper", value_parser = ["paper", "quick"])]
    scale: String,
    /// Worker threads (default: all cores).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Run only slice K of N (0-based K), e.g. for a Slurm job array.
    #[arg(long)]
    shard: Option<Shard>,
    /// Train only this condition's runs (repeatable): a condition of the spec, with all its
    /// sets and teachers (`nao2`), or one plan entry (`nao2~wrong-0.1`, `nao2@trial28`). The
    /// analysis waits until every run is there, as with `--shard`.
    #[arg(long = "condition", value_name = "NAME")]
    conditions: Vec<String>,
    /// Start afresh when the results folder holds results of a different spec (the old folder
    /// is kept under a new name).
    #[arg(long)]
    fresh: bool,
    /// Train every run, even one that another spec already saved with the same run hash
    /// (`results/shared-runs/`).
    #[arg(long)]
    no_reuse: bool,
    /// Only say what the command would do: per condition and L, the runs finished, those it
    /// would take from `shared-runs/`, and those it would train. Trains and writes nothing.
    #[arg(long)]
    status: bool,
    /// Trains nothing: analyses the runs finished so far (every L with at least two finished
    /// seeds in every condition) into `<results>/<spec>/<scale>/partial/`, for a look at a grid
    /// that is still running. Effect-table and curves specs.
    #[arg(long, conflicts_with_all = ["status", "fresh", "shard", "conditions"])]
    partial: bool,
    /// Results folder (default: `results` in the project root; a path given is relative to the
    /// current directory). Everything the command writes goes below it.
    #[arg(long)]
    results: Option<PathBuf>,
    /// The committed run archive whose runs are taken by run hash like `shared-runs/` (default:
    /// `archive` in the project root); `--no-reuse` trains them anyway.
    #[arg(long)]
    archive: Option<PathBuf>,
    /// Train nothing: take every run from the folder, `shared-runs/` or the archive and
    /// analyse, or fail before training or analysing anything, naming the conditions and L whose runs are
    /// missing (for regenerating figures and tables from the archive).
    #[arg(long, conflicts_with_all = ["no_reuse", "partial", "status"])]
    no_train: bool,
    /// Before anything else, retrain N of the spec's archived runs, drawn at random across
    /// conditions, L and seeds (see --verify-seed), or `all` of them, and fail unless each is
    /// bit for bit its archived record. N from 1 to the number archived.
    #[arg(long, value_name = "N|all", value_parser = parse_verify, conflicts_with_all = ["status", "partial"])]
    verify: Option<VerifyCount>,
    /// The seed of --verify's draw (default: from the clock; printed, so that a draw can be
    /// repeated). Needs --verify (so not with --status or --partial, which verify nothing).
    #[arg(long, value_name = "SEED", requires = "verify", conflicts_with_all = ["status", "partial"])]
    verify_seed: Option<u64>,
    /// Append what each spec's grid execution did to FILE as one JSON line (spec, scale, runs
    /// selected, already finished, taken from other specs, from the archive, trained now,
    /// failed, rejected, steps, seconds), for scripts; the log says the same in prose. A
    /// relative path is relative to the current directory.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["status", "partial"])]
    report_json: Option<PathBuf>,
}

/// How many archived runs `--verify` retrains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VerifyCount {
    Some(usize),
    All,
}

fn parse_verify(text: &str) -> Result<VerifyCount, String> {
    if text == "all" {
        return Ok(VerifyCount::All);
    }
    match text.parse::<usize>() {
        Ok(0) => {
            Err("0 retrains nothing: allowed are 1 to the number of archived runs, or `all`".into())
        }
        Ok(n) => Ok(VerifyCount::Some(n)),
        Err(_) => Err(format!(
            "`{text}`: allowed are a whole number from 1 to the number of archived runs, or `all`"
        )),
    }
}

/// One line of `--report-json`.
#[derive(serde::Serialize)]
struct ExecutionReport<'a> {
    spec: &'a str,
    scale: &'a str,
    selected: usize,
    already_finished: usize,
    from_other_specs: usize,
    from_archive: usize,
    trained: usize,
    /// Of those trained, the runs whose learner failed (kept, analysed as failing).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    stopped: Vec<String>,
    failed: Vec<String>,
    rejected: Vec<&'a str>,
    /// Damaged copies in shared-runs/ (set aside) or the archive, not taken.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    not_taken: Vec<&'a str>,
    steps: u64,
    seconds: f64,
}

fn append_report(
    path: &Path,
    spec: &Spec,
    report: &feedfreq_bench_harness::runner::GridReport,
) -> Result<()> {
    use std::io::Write;
    let line = ExecutionReport {
        spec: &spec.name,
        scale: spec.scale.name(),
        selected: report.selected,
        already_finished: report.skipped,
        from_other_specs: report.reused,
        from_archive: report.archived,
        trained: report.completed,
        stopped: report.stopped.iter().map(|(k, _)| k.to_string()).collect(),
        failed: report.failed.iter().map(|(k, _)| k.to_string()).collect(),
        rejected: report.rejected.iter().map(|(p, _)| p.as_str()).collect(),
        not_taken: report.not_taken.iter().map(|r| r.what.as_str()).collect(),
        steps: report.steps,
        seconds: report.seconds,
    };
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("--report-json {}", path.display()))?;
    writeln!(file, "{}", serde_json::to_string(&line)?)
        .with_context(|| format!("--report-json {}", path.display()))
}

/// The archive of `args`, read once per command.
pub fn open_archive(dir: &Path) -> Result<Arc<Archive>> {
    let archive = Archive::open(dir).context("reading the run archive")?;
    for stale in archive.stale() {
        eprintln!(
            "note: {} holds {} runs of numerics version {}; this build trains version {}, so they are not used",
            stale.path.display(),
            stale.runs,
            stale.numerics,
            feedfreq_bench_harness::NUMERICS_VERSION
        );
    }
    Ok(Arc::new(archive))
}

/// The run archive of a command, read the first time the command needs it, then kept: a spec
/// that fails to load is reported before the archive's batches are read and checked (most of
/// a failing command's time), and Tables 1 and 2, which take no runs, never read it.
pub struct ArchiveOnce {
    dir: PathBuf,
    archive: std::sync::OnceLock<Arc<Archive>>,
}

impl ArchiveOnce {
    pub fn new(dir: PathBuf) -> ArchiveOnce {
        ArchiveOnce {
            dir,
            archive: std::sync::OnceLock::new(),
        }
    }

    /// The archive, read on the first call.
    pub fn get(&self) -> Result<&Arc<Archive>> {
        if let Some(archive) = self.archive.get() {
            return Ok(archive);
        }
        let archive = open_archive(&self.dir)?;
        Ok(self.archive.get_or_init(|| archive))
    }
}

/// Spec names in `experiments/`, sorted.
fn available_specs() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(paths::root().join("experiments"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".toml").map(str::to_owned)
        })
        .collect();
    names.sort();
    names
}

/// The order `all` runs the specs in: the tables first, so that table3 trains each condition's
/// runs once and the figures take them from `shared-runs`; then the other specs; then the ones
/// that read other specs' results of the same scale, each after what it reads: `fig-complexity`
/// (its marks come from table3 or the `fig-<condition>` specs), `fig-auto-l`, `fig-tasks`.
fn all_order(mut names: Vec<String>) -> Vec<String> {
    // fig-complexity reads the learning grids' effect tables; fig-auto-l reads fig-complexity's
    // relative complexities (its `complexity_band`); fig-tasks reads table3 and fig-complexity
    // with the task family's specs.
    let rank = |n: &str| match n {
        _ if n.starts_with("table") => 0,
        "fig-complexity" => 2,
        "fig-auto-l" => 3,
        "fig-tasks" => 4,
        _ => 1,
    };
    names.sort_by(|a, b| rank(a).cmp(&rank(b)).then_with(|| a.cmp(b)));
    names
}

/// [`spec_path`] for a target a project file names (a manifest's spec): a relative path is
/// relative to the project root, not the current directory.
pub fn project_spec_path(target: &str) -> Result<PathBuf> {
    if (target.ends_with(".toml") || target.contains('/')) && Path::new(target).is_relative() {
        return spec_path(&paths::root().join(target).display().to_string());
    }
    spec_path(target)
}

pub fn spec_path(target: &str) -> Result<PathBuf> {
    if target.ends_with(".toml") || target.contains('/') {
        let p = paths::resolve(Path::new(target));
        if !p.exists() {
            bail!("spec file {} does not exist", p.display());
        }
        return Ok(p);
    }
    let p = paths::root()
        .join("experiments")
        .join(format!("{target}.toml"));
    if !p.exists() {
        bail!(
            "unknown target `{target}`: allowed are all, a spec file path, or one of: {}",
            available_specs().join(", ")
        );
    }
    Ok(p)
}

/// `cargo xtask reproduce <spec> --no-train --fresh --results <results>` at paper scale with
/// the committed archive, for commands that regenerate outputs from it (`cargo xtask
/// figures`). `--fresh`: everything in such a folder comes from the archive, so a spec that
/// changed since the folder was written (a condition added) starts afresh instead of being
/// refused; the old folder is kept under a new name, as `--fresh` always does.
pub fn regenerate(spec: &Path, results: &Path) -> Result<()> {
    let args = ReproduceArgs {
        target: spec.display().to_string(),
        scale: "paper".into(),
        jobs: 0,
        shard: None,
        conditions: Vec::new(),
        fresh: true,
        no_reuse: false,
        status: false,
        partial: false,
        results: Some(results.to_path_buf()),
        archive: None,
        no_train: true,
        verify: None,
        verify_seed: None,
        report_json: None,
    };
    run(&args)
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let results = paths::or_root(args.results.as_deref(), "results");
    let archive = ArchiveOnce::new(paths::or_root(args.archive.as_deref(), "archive"));
    let run_spec =
        |p: &Path, args: &ReproduceArgs, results: &Path| run_spec(p, args, results, &archive);
    match args.target.as_str() {
        "all" if args.status => {
            let scale = Scale::of_name(&args.scale).map_err(anyhow::Error::msg)?;
            let names = all_order(available_specs());
            let mut to_train = 0;
            for name in &names {
                eprintln!("=== {name}");
                let spec = Spec::load(&spec_path(name)?, scale, &paths::root())?;
                to_train += status(&spec, args, &results, archive.get()?)?;
            }
            println!(
                "all ({} scale): {} targets, {to_train} runs to train",
                scale.name(),
                names.len()
            );
            Ok(())
        }
        "all" => {
            // One failing target (say, a run whose update explodes) does not stop the others:
            // their runs and outputs are what a long `all` is for. The failures are listed at
            // the end and make the command exit non-zero.
            let mut failed = Vec::new();
            for name in all_order(available_specs()) {
                eprintln!("=== {name}");
                if let Err(e) = spec_path(&name).and_then(|p| run_spec(&p, args, &results)) {
                    eprintln!("error: {name}: {e:#}");
                    failed.push(name);
                }
            }
            if !failed.is_empty() {
                bail!(
                    "{} target(s) failed: {}; the other targets' results are written",
                    failed.len(),
                    failed.join(", ")
                );
            }
            Ok(())
        }
        target => run_spec(&spec_path(target)?, args, &results),
    }
}

pub(crate) fn run_spec(
    path: &Path,
    args: &ReproduceArgs,
    results: &Path,
    archive: &ArchiveOnce,
) -> Result<()> {
    let scale = Scale::of_name(&args.scale).map_err(anyhow::Error::msg)?;
    let spec = Spec::load(path, scale, &paths::root())?;
    if args.status {
        return status(&spec, args, results, archive.get()?).map(|_| ());
    }
    if spec.kind == Kind::Tasks {
        return crate::tasks::run(&spec, args, results, archive);
    }
    if args.partial {
        return partial(&spec, results);
    }
    if !spec.kind.trains() {
        // Tables 1 and 2 train nothing: no store, no scale, no grid.
        let dir = results.join(&spec.name);
        let mut written = Writer::for_spec(&spec);
        match spec.kind {
            Kind::EpisodeBounds => table1::run(&spec, &dir, &mut written)?,
            _ => table2::run(&spec, &dir, &mut written)?,
        }
        report_written(written.files());
        return Ok(());
    }
    let study = Study::of(spec, results, Arc::clone(archive.get()?));
    let spec = study.spec();
    if let Some(n) = args.verify {
        verify(&study, n, args.verify_seed, args.jobs)?;
    }
    eprintln!(
        "{} ({} scale): {} conditions x {} schedules x {} seeds = {} runs of {} epochs -> {}",
        spec.name,
        scale.name(),
        spec.conditions.len(),
        spec.schedules.len(),
        spec.seeds,
        spec.runs().len(),
        spec.epochs,
        results.join(&spec.name).join(scale.name()).display()
    );
    if let Some(learner) = study.learner() {
        eprintln!(
            "the folder holds the runs of learner {} (trained outside this command, e.g. by \
             feedfreq.Study in Python): they are analysed as such, and only that learner \
             trains its missing runs",
            learner.label()
        );
    }
    let progress = std::env::var_os("CI").is_none() && std::io::stderr().is_terminal();
    let outcome = study.run(&RunOptions {
        jobs: args.jobs,
        selection: selection(args),
        fresh: args.fresh,
        no_reuse: args.no_reuse,
        no_train: args.no_train,
        progress,
        log_every: (!progress).then_some(std::time::Duration::from_secs(60)),
    })?;
    let report = &outcome.report;
    let dir = results.join(&spec.name).join(scale.name());
    for (path, reason) in &report.rejected {
        eprintln!(
            "rejected a stored run file, kept as {path}: it {reason}; the run is taken again from shared runs or the archive, or retrained"
        );
    }
    for r in &report.not_taken {
        eprintln!(
            "not taken: {}: {}; the run is taken from elsewhere or retrained into {}",
            r.what,
            r.reason,
            dir.display()
        );
    }
    if let Some(path) = &args.report_json {
        append_report(&paths::resolve(path), spec, report)?;
    }
    eprintln!(
        "{} runs selected: {} already finished, {} taken from other specs, {} from the archive, {} trained now ({} steps in {:.1} s, {:.0} steps/s)",
        report.selected,
        report.skipped,
        report.reused,
        report.archived,
        report.completed,
        report.steps,
        report.seconds,
        report.steps as f64 / report.seconds.max(1e-9)
    );
    for (key, stopped) in &report.stopped {
        eprintln!(
            "run {key} stopped in epoch {}: {} (kept: the failure is deterministic)",
            stopped.epoch, stopped.message
        );
    }
    if !report.failed.is_empty() {
        for (key, e) in &report.failed {
            eprintln!("run {key} failed: {e}");
        }
        bail!(
            "{} of {} runs failed; the others are saved, rerun to retry the failed ones",
            report.failed.len(),
            report.selected
        );
    }
    let Some(outputs) = &outcome.outputs else {
        eprintln!(
            "selection done; {} runs of other shards or conditions missing, analysis skipped",
            outcome.missing
        );
        return Ok(());
    };
    let manifest = dir.join(format!("{}-manifest.json", spec.name));
    write_atomic(&manifest, provenance(spec).as_bytes())?;
    print_analysis(outputs);
    eprintln!("wrote {}", manifest.display());
    Ok(())
}

/// The runs `args` selects.
fn selection(args: &ReproduceArgs) -> Selection {
    Selection {
        shard: args.shard,
        conditions: args.conditions.clone(),
    }
}

/// What produced an analysis, as JSON: the resolved spec (hyperparameter values included), the
/// numerics version, the code, compiler and SIMD path. (Where this command took its runs from
/// is printed, not stored: a resumed grid and an uninterrupted one write the same files.)
fn provenance(spec: &Spec) -> String {
    let commit = std::process::Command::new("git")
        .current_dir(paths::root())
        .args(["describe", "--always", "--dirty", "--abbrev=40"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map_or_else(|| "unknown (no git)".to_owned(), |c| c.trim().to_owned());
    let value = serde_json::json!({
        "spec": spec.identity(),
        "spec_hash": spec.hash(),
        "numerics": feedfreq_bench_harness::NUMERICS_VERSION,
        "version": feedfreq_bench_harness::VERSION,
        "commit": commit,
        "rustc": env!("FEEDFREQ_RUSTC_VERSION"),
        "simd": format!("{:?}", feedfreq_nn::simd::isa()),
    });
    serde_json::to_string_pretty(&value).expect("provenance serialises")
}

/// Prints an analysis' table and comparison with the paper, and where its files went.
fn print_analysis(outputs: &analysis::Outputs) {
    if let Some(md) = &outputs.table_markdown {
        print!("{md}");
    }
    if let Some(cmp) = &outputs.comparison {
        println!("{}", cmp.summary());
    }
    // The paper's conclusions on a grid of its conditions (not on sets or teachers, whose
    // own tables read them across sets).
    if let Some(effects) = outputs
        .effects
        .as_ref()
        .filter(|e| e.sets.is_none() && e.teachers.is_none() && outputs.comparison.is_some())
    {
        for line in feedfreq_report::verdict::verdict_lines(effects) {
            println!("{line}");
        }
    }
    for (key, stopped) in &outputs.stopped {
        println!(
            "run {key} stopped in epoch {} ({}): analysed as missing every goal from then on",
            stopped.epoch,
            stopped.cause.label()
        );
    }
    report_written(outputs.written.files());
}

/// `--partial`: the analysis of the runs finished so far, beside the full one's folder.
fn partial(spec: &Spec, results: &Path) -> Result<()> {
    if !spec.kind.trains() {
        bail!(
            "{}: trains nothing, so there is nothing partial to analyse",
            spec.name
        );
    }
    let (store, other) = Store::peek(results, spec)?;
    if let Some(found) = other {
        bail!(
            "{} holds another spec's results (hash {found}, this spec {}): nothing of this spec to analyse",
            store.dir().display(),
            store.spec_hash()
        );
    }
    let (outputs, info) = analysis::analyse_partial(spec, &store)?;
    eprintln!(
        "partial analysis of {} ({} scale): {} of {} runs finished and analysed{}",
        spec.name,
        spec.scale.name(),
        info.analysed,
        info.total,
        if info.dropped.is_empty() {
            String::new()
        } else {
            format!(
                "; left out (fewer than {} finished seeds somewhere): L = {}",
                analysis::PARTIAL_MIN_SEEDS,
                info.dropped.join(", ")
            )
        }
    );
    print_analysis(&outputs);
    Ok(())
}

/// `--status`: what the grid would do, read off the results folder without touching it;
/// returns the runs it would train.
pub(crate) fn status(
    spec: &Spec,
    args: &ReproduceArgs,
    results: &Path,
    archive: &Arc<Archive>,
) -> Result<usize> {
    if spec.kind == Kind::Tasks {
        return crate::tasks::status(spec, args, results, archive);
    }
    if !spec.kind.trains() {
        println!("{}: trains nothing (writes its table when run)", spec.name);
        return Ok(0);
    }
    let study = Study::of(spec.clone(), results, Arc::clone(archive));
    let st = study.status(&selection(args))?;
    println!(
        "{} ({} scale) -> {}: {} runs, {} finished, {} damaged (set aside when run, then taken or trained as counted next), {} in shared-runs, {} in the archive (both taken{}), {} to train",
        spec.name,
        spec.scale.name(),
        st.dir.display(),
        st.runs,
        st.sum(|g| g.finished),
        st.sum(|g| g.damaged),
        st.sum(|g| g.shared),
        st.sum(|g| g.archived),
        if args.no_reuse {
            " only without --no-reuse"
        } else {
            ", not trained"
        },
        st.to_train(),
    );
    if let Some(found) = &st.other_spec {
        println!(
            "  the folder holds another spec's results (hash {found}, this spec {}): the command \
             refuses to run until --fresh, which keeps them under a new name",
            st.spec_hash
        );
    }
    for g in st
        .groups
        .iter()
        .filter(|g| g.finished < g.shared + g.archived + g.finished + g.to_train)
    {
        println!(
            "  {} L={}: {} finished, {} damaged, {} shared, {} archived, {} to train",
            g.condition, g.schedule, g.finished, g.damaged, g.shared, g.archived, g.to_train
        );
    }
    for d in &st.damaged_archived {
        println!("  not taken: {}: {}", d.what, d.reason);
    }
    Ok(st.to_train())
}

/// `--verify N`: retrains N archived runs of the study (drawn with `seed`) and fails unless
/// each is bit for bit its record; N above the number archived is refused before anything
/// trains.
fn verify(study: &Study, n: VerifyCount, seed: Option<u64>, jobs: usize) -> Result<()> {
    let spec = study.spec();
    let n = match n {
        VerifyCount::All => None,
        VerifyCount::Some(n) => Some(n),
    };
    let seed = seed.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64)
    });
    let archived = study.archived();
    if n.is_none_or(|n| n <= archived) && archived > 0 {
        eprintln!(
            "verifying {} of {archived} archived runs of {} (--verify-seed {seed})",
            n.map_or_else(|| "all".to_owned(), |n| n.to_string()),
            spec.name
        );
    }
    let checked = study.verify(n, seed, jobs)?;
    for v in &checked {
        match &v.outcome {
            Ok(()) => eprintln!(
                "verified {} ({}): identical to its archived record",
                v.key, v.run_hash
            ),
            Err(e) => eprintln!("NOT REPRODUCED {} ({}): {e}", v.key, v.run_hash),
        }
    }
    let bad = checked.iter().filter(|v| v.outcome.is_err()).count();
    if bad > 0 {
        bail!(
            "{bad} of {} archived runs of {} were not reproduced bit for bit by this build: \
             its numerics differ from the archive's (bump NUMERICS_VERSION) or the archive is damaged",
            checked.len(),
            spec.name
        );
    }
    eprintln!("{} archived runs of {} verified", checked.len(), spec.name);
    Ok(())
}

/// Prints where each written file went.
fn report_written(files: &[PathBuf]) {
    for f in files {
        eprintln!("wrote {}", f.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_runs_tables_first_then_complexity_then_what_reads_it() {
        let names = available_specs();
        let order = all_order(names.clone());
        assert_eq!(order.len(), names.len());
        let pos = |n: &str| order.iter().position(|x| x == n).unwrap();
        assert_eq!(&order[..3], ["table1", "table2", "table3"]);
        assert_eq!(order.last().map(String::as_str), Some("fig-tasks"));
        for fig in [
            "fig-nao2",
            "fig-nao4",
            "fig-kuka2",
            "fig-kuka4",
            "fig-kuka7",
        ] {
            assert!(pos("table3") < pos(fig) && pos(fig) < pos("fig-complexity"));
            assert!(pos("fig-complexity") < pos("fig-auto-l"));
        }
        // fig-tasks comes after everything it reads.
        let named = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        assert_eq!(
            all_order(named(&[
                "fig-tasks",
                "fig-auto-l",
                "fig-nao2",
                "fig-complexity",
                "table3"
            ])),
            named(&[
                "table3",
                "fig-nao2",
                "fig-complexity",
                "fig-auto-l",
                "fig-tasks"
            ])
        );
    }
}
