//! `cargo xtask archive`: add a spec's finished runs to the committed run archive, list it, or
//! repack its version-1 batches in the columnar layout.
//! The format and its invariants are `feedfreq_bench_harness::archive`'s.

use crate::{paths, reproduce};
use anyhow::{Context, Result, bail};
use feedfreq_bench_harness::archive::{Archive, ArchivedRun};
use feedfreq_bench_harness::runner::{run_hash, verify_records};
use feedfreq_bench_harness::spec::{Scale, Spec};
use feedfreq_bench_harness::store::Store;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(clap::Args, Debug)]
pub struct ArchiveArgs {
    #[command(subcommand)]
    command: ArchiveCommand,
}

#[derive(clap::Subcommand, Debug)]
enum ArchiveCommand {
    /// Add the finished runs of a spec's results folder that the archive lacks, as a new batch
    /// `archive/<spec>/<scale>-<n>.columns.gz`. Refuses unless the code is committed (the batch
    /// names the commit) and a sample of the runs retrains bit for bit.
    Add(AddArgs),
    /// List the archive's batches: spec, scale, runs, numerics version, commit.
    List {
        /// The archive (default: `archive` in the project root).
        #[arg(long)]
        archive: Option<PathBuf>,
    },
    /// Rewrite every version-1 batch (`*.jsonl.gz`, JSON Lines) in the columnar version-2
    /// layout (`*.columns.gz`, about half the size), record for record: each new batch is read
    /// back and compared with the old one before the old file is removed.
    Repack {
        /// The archive (default: `archive` in the project root).
        #[arg(long)]
        archive: Option<PathBuf>,
    },
}

#[derive(clap::Args, Debug)]
struct AddArgs {
    /// A spec name in experiments/ or a path to a spec file.
    target: String,
    #[arg(long, default_value = "paper", value_parser = ["paper", "quick"])]
    scale: String,
    /// Results folder holding the spec's finished runs (default: `results` in the project root).
    #[arg(long)]
    results: Option<PathBuf>,
    /// The archive (default: `archive` in the project root).
    #[arg(long)]
    archive: Option<PathBuf>,
    /// Retrain this many of the runs to add (spread across conditions and L) and refuse to add
    /// any unless each is bit for bit its file.
    #[arg(long, default_value_t = 2)]
    check: usize,
    /// Worker threads for the check (default: all cores).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Add even with uncommitted code changes; the batch then names `<commit>-dirty` (for
    /// tests and experiments, not for the committed archive).
    #[arg(long)]
    allow_dirty: bool,
}

pub fn run(args: &ArchiveArgs) -> Result<()> {
    match &args.command {
        ArchiveCommand::Add(add_args) => add(add_args),
        ArchiveCommand::List { archive } => list(&paths::or_root(archive.as_deref(), "archive")),
        ArchiveCommand::Repack { archive } => {
            repack(&paths::or_root(archive.as_deref(), "archive"))
        }
    }
}

fn repack(dir: &Path) -> Result<()> {
    let done = feedfreq_bench_harness::archive::repack(dir)?;
    let (mut before, mut after, mut runs) = (0, 0, 0);
    for r in &done {
        eprintln!(
            "repacked {} -> {} ({} runs, {:.2} -> {:.2} MiB)",
            r.from.strip_prefix(dir).unwrap_or(&r.from).display(),
            r.to.strip_prefix(dir).unwrap_or(&r.to).display(),
            r.runs,
            r.bytes_before as f64 / 1048576.0,
            r.bytes_after as f64 / 1048576.0
        );
        before += r.bytes_before;
        after += r.bytes_after;
        runs += r.runs;
    }
    eprintln!(
        "{} batches, {runs} runs repacked: {:.1} -> {:.1} MiB",
        done.len(),
        before as f64 / 1048576.0,
        after as f64 / 1048576.0
    );
    Ok(())
}

fn list(dir: &Path) -> Result<()> {
    let archive = reproduce::open_archive(dir)?;
    println!("| batch | spec | scale | runs | numerics | commit |");
    println!("|---|---|---|---|---|---|");
    for b in archive.batches() {
        let h = &b.header;
        println!(
            "| {} | {} | {} | {} | {} | {} |",
            b.path.strip_prefix(dir).unwrap_or(&b.path).display(),
            h.spec,
            h.scale,
            h.runs,
            h.numerics,
            h.commit
        );
    }
    println!(
        "{} runs of numerics version {} in {} batches ({} batches of other versions, unused)",
        archive.len(),
        feedfreq_bench_harness::NUMERICS_VERSION,
        archive.batches().len(),
        archive.stale().len()
    );
    // A batch whose runs are not used as a whole (unlisted, changed, without digests) gets one
    // line, whether or not an intact batch also holds its runs (an unlisted copy).
    for b in archive.ignored() {
        println!(
            "ignored: {}: {} runs, none used: {}",
            b.path.display(),
            b.runs,
            b.reason
        );
    }
    let damaged: Vec<_> = archive.damaged().collect();
    if !damaged.is_empty() {
        // One line per batch and reason: a batch-wide reason would repeat for every run.
        let mut lines: std::collections::BTreeMap<(String, &str), usize> = Default::default();
        for d in damaged
            .iter()
            .filter(|d| !archive.ignored().iter().any(|b| b.path == d.batch))
        {
            *lines
                .entry((d.batch.display().to_string(), d.reason.as_str()))
                .or_default() += 1;
        }
        for ((batch, reason), n) in &lines {
            println!("damaged: {batch}: {n} runs not used: {reason}");
        }
        bail!(
            "{} archived runs are damaged and not used (listed above); a run that needs one \
             trains it, `--no-train` refuses",
            damaged.len()
        );
    }
    if !archive.ignored().is_empty() {
        bail!(
            "{} batches are ignored (listed above): their runs are used from other batches, or \
             not at all",
            archive.ignored().len()
        );
    }
    Ok(())
}

/// The commit HEAD names, refusing if the code that trains runs has uncommitted changes (unless
/// `allow_dirty`: then `<commit>-dirty`).
fn clean_commit(allow_dirty: bool) -> Result<String> {
    let root = paths::root();
    let git = |args: &[&str]| -> Result<String> {
        let out = Command::new("git")
            .current_dir(&root)
            .args(args)
            .output()
            .context("running git")?;
        if !out.status.success() {
            bail!(
                "git {}: {}",
                args.join(" "),
                String::from_utf8_lossy(&out.stderr).trim()
            );
        }
        Ok(String::from_utf8_lossy(&out.stdout).trim().to_owned())
    };
    let dirty = git(&[
        "status",
        "--porcelain",
        "--untracked-files=no",
        "--",
        "crates",
        "xtask",
        "experiments",
        "Cargo.toml",
        "Cargo.lock",
    ])?;
    let head = git(&["rev-parse", "HEAD"])?;
    if !dirty.is_empty() && allow_dirty {
        return Ok(format!("{head}-dirty"));
    }
    if !dirty.is_empty() {
        bail!(
            "the code has uncommitted changes ({} files); commit first: a batch names the \
             commit whose code reproduces its runs (--allow-dirty marks it `-dirty`)",
            dirty.lines().count()
        );
    }
    Ok(head)
}

fn add(args: &AddArgs) -> Result<()> {
    let scale = Scale::of_name(&args.scale).map_err(anyhow::Error::msg)?;
    let spec = Spec::load(&reproduce::spec_path(&args.target)?, scale, &paths::root())?;
    if !spec.kind.trains() {
        bail!(
            "{}: trains nothing, so it has no runs to archive",
            spec.name
        );
    }
    let commit = clean_commit(args.allow_dirty)?;
    let dir = paths::or_root(args.archive.as_deref(), "archive");
    let archive = reproduce::open_archive(&dir)?;
    let (store, other) = Store::peek(&paths::or_root(args.results.as_deref(), "results"), &spec)?;
    if let Some(found) = other {
        bail!(
            "{} holds another spec's results (hash {found}, this spec {}): nothing to archive",
            store.dir().display(),
            store.spec_hash()
        );
    }
    let (mut new, mut known, mut missing) = (Vec::new(), 0, 0);
    for key in spec.runs() {
        match store.check(key, spec.epochs)? {
            None => missing += 1,
            Some(Err(why)) => bail!(
                "{}: {why}; rerun `cargo xtask reproduce` (which sets such a file aside and \
                 retrains it) before archiving",
                store.path(key).display()
            ),
            Some(Ok(())) => {
                let hash = run_hash(&spec, key);
                if archive.contains(&hash) {
                    known += 1;
                } else {
                    let record = store.load(key)?.expect("checked present");
                    new.push(ArchivedRun {
                        run_hash: hash,
                        record,
                    });
                }
            }
        }
    }
    eprintln!(
        "{} ({} scale): {} runs to add, {known} already archived, {missing} not finished",
        spec.name,
        spec.scale.name(),
        new.len()
    );
    if new.is_empty() {
        return Ok(());
    }
    let keys: Vec<_> = new.iter().map(|r| r.record.key.clone()).collect();
    let sample = feedfreq_bench_harness::archive::spread(&keys, args.check);
    let records = sample
        .iter()
        .map(|k| {
            let r = new.iter().find(|r| r.record.key == *k).expect("sampled");
            (k.clone(), &r.record)
        })
        .collect();
    let checked = verify_records(&spec, records, args.jobs);
    for v in &checked {
        if let Err(e) = &v.outcome {
            bail!(
                "{} was not reproduced bit for bit by this build ({e}); nothing added",
                v.key
            );
        }
        eprintln!("checked {}: retrained bit for bit", v.key);
    }
    let path = Archive::write_batch(&dir, &spec.name, spec.scale.name(), &commit, new)?
        .expect("runs to add");
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "wrote {} ({:.2} MiB); commit it to keep the runs",
        path.display(),
        bytes as f64 / (1024.0 * 1024.0)
    );
    Ok(())
}
