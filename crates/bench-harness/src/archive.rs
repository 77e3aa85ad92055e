//! The run archive: finished runs committed to the repository, so that a fresh clone analyses
//! the paper-scale study without training it.
//!
//! Layout: `archive/<spec>/<scale>-<n>.columns.gz`, one *batch* per file, written once and
//! never rewritten (a later addition is a new batch, so history grows by the new runs only;
//! [`repack`] is the one exception: it rewrites batches of older layouts, record for record),
//! and `archive/manifest.json` ([`Manifest`]), every batch's run count and digest. A batch is
//! gzip (deterministic: no name, mtime 0) of a [`BatchHeader`] line, then the runs in run-key
//! order: version 3 (`.columns.gz`, written today) as the columnar layout of [`columns`] (a
//! JSON line per run without its epochs, then the epochs' metrics column by column as raw
//! 64-bit values, about half the size of version 1), each run line with the SHA-256 digest of
//! the run's content ([`columns::digests`]) and the header with the batch's digest of those
//! ([`batch_digest`]); version 2 (the same without digests) and version 1 (`.jsonl.gz`, one
//! [`ArchivedRun`] JSON line per run) are still read, for [`repack`], and not used. A record
//! is exactly what a results folder's run file holds ([`RunRecord`]: per-epoch metrics, the
//! untrained evaluation, spec and run identity, software and numerics versions), under its run
//! hash.
//!
//! Use: [`crate::store::Store::with_archive`] makes a store take archived runs by run hash
//! exactly as it takes `shared-runs/`. Only batches of this build's
//! [`crate::NUMERICS_VERSION`] are indexed; older ones are listed in [`Archive::stale`] and never
//! reused. Every read checks: a run whose content does not give its digest, every run of a
//! batch whose recorded digests do not give the manifest's digest (or that the manifest does
//! not list), and a run with impossible values ([`RunRecord::check_values`]) is listed in
//! [`Archive::damaged`] with the batch and the reason and never used, so a grid trains it.
//! Invariants: a run hash maps to one record (two intact batches holding different records
//! under one hash is an error naming both files); a batch that cannot be read, or a listed
//! batch that is missing, is an error naming the file (and line), never a panic and never a
//! silently shorter archive.

use crate::grid::RunKey;
use crate::store::RunRecord;
use flate2::Compression;
use flate2::read::GzDecoder;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

pub mod columns;

/// The `format` field of every batch header.
pub const FORMAT: &str = "feedfreq-run-archive";
/// Version of the batch layout written today (not of the numbers: see
/// [`crate::NUMERICS_VERSION`]): 3, columnar with a digest per run and per batch; versions 2
/// (columnar, no digests) and 1 (JSON Lines) are still read, for [`repack`], but their runs
/// are not used.
pub const FORMAT_VERSION: u32 = 3;
/// The first layout version whose runs and batches carry digests.
pub const DIGESTS_SINCE: u32 = 3;
/// The committed manifest of batch digests, `archive/manifest.json` (see [`Manifest`]).
pub const MANIFEST: &str = "manifest.json";
/// The `format` field of the manifest.
pub const MANIFEST_FORMAT: &str = "feedfreq-run-archive-manifest";
/// File name ending of a batch of each layout version.
pub const EXTENSION: &str = ".columns.gz";
/// File name ending of a version-1 (JSON Lines) batch.
pub const EXTENSION_V1: &str = ".jsonl.gz";

/// Whether `path` names a batch file (of either layout).
pub fn is_batch(path: &Path) -> bool {
    let name = path.to_string_lossy();
    name.ends_with(EXTENSION) || name.ends_with(EXTENSION_V1)
}

/// The first line of a batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchHeader {
    /// [`FORMAT`].
    pub format: String,
    /// The layout version ([`FORMAT_VERSION`] when written today).
    pub format_version: u32,
    /// Numerics version of every run in the batch.
    pub numerics: u32,
    /// The spec the runs were trained for.
    pub spec: String,
    /// Its scale, `paper` or `quick`.
    pub scale: String,
    /// The git commit the runs were added from (the code that trained them, checked by
    /// retraining a sample before they were added).
    pub commit: String,
    /// Number of runs that follow.
    pub runs: usize,
    /// Version 2: the epoch columns, in the order of the column section.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub columns: Vec<columns::Column>,
    /// Version 3: the batch's digest of its runs' digests ([`batch_digest`]), which the
    /// manifest repeats.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub digest: Option<String>,
}

/// `archive/manifest.json`: every batch of the archive (path relative to `archive/`, `/`
/// separated) with its run count and digest. Committed with the batches, written by
/// [`Archive::write_batch`] and [`repack`], and checked by [`Archive::open`]: a batch whose
/// runs' digests do not give the manifest's digest, or that the manifest does not list, has
/// none of its runs used.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// Every batch by its path below `archive/`.
    pub batches: BTreeMap<String, ManifestEntry>,
}

/// One batch of the [`Manifest`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestEntry {
    /// Its number of runs.
    pub runs: usize,
    /// [`batch_digest`] of the batch.
    pub digest: String,
}

impl Manifest {
    /// The manifest of the archive `dir`; an empty one if there is none.
    pub fn read(dir: &Path) -> Result<Manifest, ArchiveError> {
        let path = dir.join(MANIFEST);
        let text = match std::fs::read(&path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Manifest {
                    format: MANIFEST_FORMAT.into(),
                    batches: BTreeMap::new(),
                });
            }
            Err(e) => return Err(io(&path, e)),
        };
        let manifest: Manifest = serde_json::from_slice(&text).map_err(|e| io(&path, e))?;
        if manifest.format != MANIFEST_FORMAT {
            return Err(io(
                &path,
                format!(
                    "format `{}`, this build reads `{MANIFEST_FORMAT}`",
                    manifest.format
                ),
            ));
        }
        Ok(manifest)
    }

    fn write(&self, dir: &Path) -> Result<(), ArchiveError> {
        let path = dir.join(MANIFEST);
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serialises");
        text.push('\n');
        crate::store::write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))
    }
}

/// The name of `batch` in the manifest of `dir`: its path below `dir`, `/` separated.
fn manifest_key(dir: &Path, batch: &Path) -> String {
    let relative = batch.strip_prefix(dir).unwrap_or(batch);
    relative
        .components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The digest of a batch: SHA-256 (hex) of its header's numerics version, spec, scale, commit
/// and run count and of the digests its runs record, in order.
pub fn batch_digest(header: &BatchHeader, run_digests: &[String]) -> String {
    use sha2::Digest;
    let mut h = sha2::Sha256::new();
    h.update(format!(
        "feedfreq-run-batch\0{}\n{}\n{}\n{}\n{}\n",
        header.numerics,
        header.spec,
        header.scale,
        header.commit,
        run_digests.len()
    ));
    for d in run_digests {
        h.update(d.as_bytes());
        h.update(b"\n");
    }
    columns::hex(&h.finalize())
}

/// One run line of a batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArchivedRun {
    /// The run's hash (its identity across specs).
    pub run_hash: String,
    /// The run's record, as the store saved it.
    pub record: RunRecord,
}

/// Why the archive cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("{path}: {message}")]
    /// A file could not be read or written.
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// A batch that does not decode.
    #[error("{path}, line {line}: {message}")]
    Corrupt {
        /// The batch.
        path: String,
        /// The line (or run) that does not decode.
        line: usize,
        /// Why.
        message: String,
    },
    /// A run (or a batch, named by its first run) whose content does not match its digest.
    #[error("{path}, run {run_hash}: {message}")]
    Damaged {
        /// The batch.
        path: String,
        /// The run.
        run_hash: String,
        /// Why.
        message: String,
    },
    /// Two batches hold different records under one run hash.
    #[error("run hash {hash} is archived twice with different records: {first} and {second}")]
    Conflict {
        /// The run hash.
        hash: String,
        /// The first batch that holds it.
        first: String,
        /// The other.
        second: String,
    },
}

fn io(path: &Path, e: impl std::fmt::Display) -> ArchiveError {
    ArchiveError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// A batch of another numerics version: kept in the repository, never reused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StaleBatch {
    /// The batch file.
    pub path: PathBuf,
    /// Its runs' numerics version.
    pub numerics: u32,
    /// Runs in it.
    pub runs: usize,
}

/// A batch of this numerics version whose runs are not taken as a whole: unlisted in the
/// manifest, changed after it was archived, or of a layout without digests. Its runs are
/// [`DamagedRun`]s unless an intact batch holds them too (an unlisted copy of a batch), so this
/// list is where such a copy shows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IgnoredBatch {
    /// The batch file.
    pub path: PathBuf,
    /// Runs in it.
    pub runs: usize,
    /// Why none of its runs is used.
    pub reason: String,
}

/// One indexed batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    /// The batch file.
    pub path: PathBuf,
    /// Its header.
    pub header: BatchHeader,
}

/// An archived run that is not used: its content does not match its digest, its batch's
/// digest is not the manifest's, or its values are impossible ([`RunRecord::check_values`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DamagedRun {
    /// The batch that holds it.
    pub batch: PathBuf,
    /// Its run hash.
    pub run_hash: String,
    /// The key the record names (that of the spec it was archived from).
    pub key: RunKey,
    /// Why it is not used.
    pub reason: String,
}

/// Every archived run of this build's numerics version, by run hash.
#[derive(Clone, Debug, Default)]
pub struct Archive {
    dir: PathBuf,
    runs: BTreeMap<String, (RunRecord, usize)>,
    batches: Vec<Batch>,
    stale: Vec<StaleBatch>,
    ignored: Vec<IgnoredBatch>,
    /// Runs found damaged, by run hash (only those no intact batch also holds).
    damaged: BTreeMap<String, DamagedRun>,
}

/// The batch files under `dir` (`*.columns.gz` and `*.jsonl.gz` one level down), sorted.
fn batch_files(dir: &Path) -> Result<Vec<PathBuf>, ArchiveError> {
    let mut files = Vec::new();
    let Ok(specs) = std::fs::read_dir(dir) else {
        return Ok(files);
    };
    // Symlinks are not followed: the archive is the folders and files committed under it.
    for spec in specs {
        let spec = spec.map_err(|e| io(dir, e))?;
        if !spec.file_type().map_err(|e| io(dir, e))?.is_dir() {
            continue;
        }
        let spec = spec.path();
        for entry in std::fs::read_dir(&spec).map_err(|e| io(&spec, e))? {
            let entry = entry.map_err(|e| io(&spec, e))?;
            let path = entry.path();
            if !entry.file_type().map_err(|e| io(&path, e))?.is_file() {
                continue;
            }
            if is_batch(&path) {
                files.push(path);
            } else if path.to_string_lossy().ends_with(".gz") {
                // A batch of a layout this build does not know (a newer build wrote it): an
                // error, not a silently smaller archive whose runs would be trained again.
                return Err(io(
                    &path,
                    format!(
                        "not a batch of a layout this build reads (versions 1 to \
                         {FORMAT_VERSION}: *{EXTENSION_V1}, *{EXTENSION}); written by a newer \
                         build?"
                    ),
                ));
            }
        }
    }
    files.sort();
    Ok(files)
}

/// A batch as read, with each run's digests (empty before layout version 3 or for another
/// numerics version).
struct BatchContents {
    header: BatchHeader,
    runs: Vec<ArchivedRun>,
    digests: Vec<columns::DigestPair>,
}

/// Reads one batch: its header and, if it is of this build's numerics version, its runs. A run
/// of a version-3 batch whose content does not match its digest, or a batch whose runs do not
/// give its header's digest, is an error naming the batch (and the run).
pub fn read_batch(path: &Path) -> Result<(BatchHeader, Vec<ArchivedRun>), ArchiveError> {
    let contents = read_contents(path)?;
    if let Some((run, why)) = digest_mismatch(&contents) {
        return Err(ArchiveError::Damaged {
            path: path.display().to_string(),
            run_hash: run,
            message: why,
        });
    }
    Ok((contents.header, contents.runs))
}

/// The first run of `contents` whose digest does not match its content, or the batch's own
/// digest mismatch (named by its first run).
fn digest_mismatch(contents: &BatchContents) -> Option<(String, String)> {
    for (run, pair) in contents.runs.iter().zip(&contents.digests) {
        if pair.stored.as_deref() != Some(pair.computed.as_str()) {
            return Some((
                run.run_hash.clone(),
                format!(
                    "its content does not match its digest (recorded {}, content gives {}): \
                     changed after it was archived",
                    pair.stored.as_deref().unwrap_or("none"),
                    pair.computed
                ),
            ));
        }
    }
    if contents.header.format_version >= DIGESTS_SINCE
        && contents.header.numerics == crate::NUMERICS_VERSION
    {
        let computed = batch_digest(&contents.header, &stored_digests(contents));
        if contents.header.digest.as_deref() != Some(computed.as_str()) {
            return Some((
                contents
                    .runs
                    .first()
                    .map_or_else(String::new, |r| r.run_hash.clone()),
                format!(
                    "the batch's runs give digest {computed}, its header records {}",
                    contents.header.digest.as_deref().unwrap_or("none")
                ),
            ));
        }
    }
    None
}

/// [`read_contents`] of each file, in order. Reading (decompressing, decoding, digesting) is
/// most of opening an archive, and batches are independent: they are read on up to as many
/// threads as the machine offers, each taking the next unread file. What `Archive::open` does
/// with them happens afterwards, in file order, so the archive is the same for any number of
/// threads.
fn read_all(files: &[PathBuf]) -> Vec<Result<BatchContents, ArchiveError>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let threads = std::thread::available_parallelism()
        .map_or(1, std::num::NonZero::get)
        .clamp(1, files.len().max(1));
    let next = AtomicUsize::new(0);
    let mut read: Vec<(usize, Result<BatchContents, ArchiveError>)> = std::thread::scope(|s| {
        let readers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(path) = files.get(i) else { break };
                        mine.push((i, read_contents(path)));
                    }
                    mine
                })
            })
            .collect();
        readers
            .into_iter()
            .flat_map(|r| {
                r.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    });
    read.sort_unstable_by_key(|(i, _)| *i);
    read.into_iter().map(|(_, contents)| contents).collect()
}

/// Reads one batch without checking its digests.
fn read_contents(path: &Path) -> Result<BatchContents, ArchiveError> {
    let file = std::fs::File::open(path).map_err(|e| io(path, e))?;
    let mut reader = BufReader::new(GzDecoder::new(file));
    let corrupt = |line: usize, message: String| ArchiveError::Corrupt {
        path: path.display().to_string(),
        line,
        message,
    };
    // Lines are read one by one (not with `lines()`), so that a column section can follow the
    // JSON lines in the same stream. A line longer than any run's is refused before it is
    // read whole.
    const LONGEST_LINE: u64 = 1 << 24;
    let mut read_line = |n: usize| -> Result<Option<String>, ArchiveError> {
        let mut line = Vec::new();
        match (&mut reader)
            .take(LONGEST_LINE)
            .read_until(b'\n', &mut line)
        {
            Ok(0) => Ok(None),
            Ok(_) if line.last() != Some(&b'\n') && line.len() as u64 == LONGEST_LINE => Err(
                corrupt(n, format!("a line longer than {LONGEST_LINE} bytes")),
            ),
            Ok(_) => {
                if line.last() == Some(&b'\n') {
                    line.pop();
                }
                String::from_utf8(line)
                    .map(Some)
                    .map_err(|e| corrupt(n, format!("not UTF-8: {e}")))
            }
            Err(e) => Err(corrupt(n, e.to_string())),
        }
    };
    let first = read_line(1)?.ok_or_else(|| corrupt(1, "empty batch (no header)".into()))?;
    let header: BatchHeader =
        serde_json::from_str(&first).map_err(|e| corrupt(1, format!("header: {e}")))?;
    if header.format != FORMAT || !(1..=FORMAT_VERSION).contains(&header.format_version) {
        return Err(corrupt(
            1,
            format!(
                "format {} version {}, this build reads {FORMAT} versions 1 to {FORMAT_VERSION}",
                header.format, header.format_version
            ),
        ));
    }
    if header.numerics != crate::NUMERICS_VERSION {
        return Ok(BatchContents {
            header,
            runs: Vec::new(),
            digests: Vec::new(),
        });
    }
    // Capacities from the file are capped: a damaged count must not size an allocation.
    let announced = header.runs.min(1 << 16);
    let (runs, digests) = if header.format_version == 1 {
        let mut runs = Vec::with_capacity(announced);
        let mut n = 2;
        while let Some(line) = read_line(n)? {
            let run: ArchivedRun =
                serde_json::from_str(&line).map_err(|e| corrupt(n, e.to_string()))?;
            runs.push(run);
            n += 1;
        }
        (runs, Vec::new())
    } else {
        let mut metas = Vec::with_capacity(announced);
        for n in 2..header.runs.saturating_add(2) {
            let line = read_line(n)?.ok_or_else(|| {
                corrupt(
                    n,
                    format!(
                        "the header announces {} runs, the batch holds {}",
                        header.runs,
                        n - 2
                    ),
                )
            })?;
            let meta: columns::RunMeta =
                serde_json::from_str(&line).map_err(|e| corrupt(n, e.to_string()))?;
            metas.push(meta);
        }
        let mut data = Vec::new();
        reader
            .read_to_end(&mut data)
            .map_err(|e| corrupt(header.runs + 2, e.to_string()))?;
        let section = |e: String| corrupt(header.runs + 2, format!("column section: {e}"));
        let (decoded, digests) =
            columns::decode_with_digests(&header.columns, metas, &data).map_err(section)?;
        let runs = decoded
            .into_iter()
            .map(|(run_hash, mut record, epochs)| {
                // The record without its epochs, then the epochs read from the columns.
                record["epochs"] = serde_json::Value::Array(Vec::new());
                let mut record: RunRecord =
                    serde_json::from_value(record).map_err(|e| section(e.to_string()))?;
                record.epochs = epochs;
                Ok(ArchivedRun { run_hash, record })
            })
            .collect::<Result<Vec<_>, ArchiveError>>()?;
        let digests = if header.format_version >= DIGESTS_SINCE {
            digests
        } else {
            Vec::new()
        };
        (runs, digests)
    };
    for (i, run) in runs.iter().enumerate() {
        let n = i + 2;
        if run.record.numerics != header.numerics {
            return Err(corrupt(
                n,
                format!(
                    "run of numerics version {} in a batch of version {}",
                    run.record.numerics, header.numerics
                ),
            ));
        }
    }
    if runs.len() != header.runs {
        return Err(corrupt(
            runs.len() + 2,
            format!(
                "the header announces {} runs, the batch holds {}",
                header.runs,
                runs.len()
            ),
        ));
    }
    Ok(BatchContents {
        header,
        runs,
        digests,
    })
}

/// The run digests a batch records (a missing one as empty): the batch digest is of these, so
/// that a run changed without its digest fails alone, and a digest changed with it fails the
/// batch.
fn stored_digests(contents: &BatchContents) -> Vec<String> {
    contents
        .digests
        .iter()
        .map(|d| d.stored.clone().unwrap_or_default())
        .collect()
}

/// Why none of the runs of batch `path` may be used, if so: written before digests, its runs
/// not giving its header's digest, not listed in the manifest, or listed with another digest.
fn batch_damage(
    dir: &Path,
    path: &Path,
    contents: &BatchContents,
    manifest: &Manifest,
) -> Option<String> {
    let header = &contents.header;
    if header.format_version < DIGESTS_SINCE {
        return Some(format!(
            "its batch is of layout version {}, written before runs carried digests; `cargo \
             xtask archive repack` rewrites it with them",
            header.format_version
        ));
    }
    let computed = batch_digest(header, &stored_digests(contents));
    let name = manifest_key(dir, path);
    match manifest.batches.get(&name) {
        None => Some(format!(
            "its batch is not listed in {} (batches are added with `cargo xtask archive add`)",
            dir.join(MANIFEST).display()
        )),
        Some(entry) if entry.digest != computed || entry.runs != contents.runs.len() => {
            Some(format!(
                "its batch's runs give digest {computed} ({} runs), {} records {} ({} runs): \
                 the batch was changed after it was archived",
                contents.runs.len(),
                MANIFEST,
                entry.digest,
                entry.runs
            ))
        }
        Some(_) if header.digest.as_deref() != Some(computed.as_str()) => Some(format!(
            "its batch's runs give digest {computed}, its header records {}",
            header.digest.as_deref().unwrap_or("none")
        )),
        Some(_) => None,
    }
}

impl Archive {
    /// Reads every batch under `dir`; a missing folder is an empty archive. A batch that cannot
    /// be read, or that the manifest lists but is missing, is an error; a run that fails its
    /// checks (its digest, its batch's digest against the manifest, its values) is listed in
    /// [`Archive::damaged`] and not used.
    pub fn open(dir: &Path) -> Result<Archive, ArchiveError> {
        let mut archive = Archive {
            dir: dir.to_path_buf(),
            ..Archive::default()
        };
        let manifest = Manifest::read(dir)?;
        let files = batch_files(dir)?;
        for name in manifest.batches.keys() {
            if !files.iter().any(|f| manifest_key(dir, f) == *name) {
                return Err(io(
                    &dir.join(name),
                    format!("listed in {MANIFEST} but missing"),
                ));
            }
        }
        for (path, contents) in files.iter().cloned().zip(read_all(&files)) {
            let contents = contents?;
            let header = contents.header.clone();
            if header.numerics != crate::NUMERICS_VERSION {
                archive.stale.push(StaleBatch {
                    path,
                    numerics: header.numerics,
                    runs: header.runs,
                });
                continue;
            }
            let whole = batch_damage(dir, &path, &contents, &manifest);
            if let Some(reason) = &whole {
                archive.ignored.push(IgnoredBatch {
                    path: path.clone(),
                    runs: contents.runs.len(),
                    reason: reason.clone(),
                });
            }
            let index = archive.batches.len();
            for (i, run) in contents.runs.into_iter().enumerate() {
                let reason = whole.clone().or_else(|| {
                    let pair = &contents.digests[i];
                    if pair.stored.as_deref() != Some(pair.computed.as_str()) {
                        return Some(format!(
                            "its content does not match its digest (recorded {}, content \
                             gives {}): changed after it was archived",
                            pair.stored.as_deref().unwrap_or("none"),
                            pair.computed
                        ));
                    }
                    run.record.check_values().err()
                });
                if let Some(reason) = reason {
                    if !archive.runs.contains_key(&run.run_hash) {
                        archive.damaged.insert(
                            run.run_hash.clone(),
                            DamagedRun {
                                batch: path.clone(),
                                run_hash: run.run_hash,
                                key: run.record.key,
                                reason,
                            },
                        );
                    }
                    continue;
                }
                match archive.runs.get(&run.run_hash) {
                    Some((known, _))
                        if known.initial == run.record.initial
                            && known.epochs == run.record.epochs => {}
                    Some((_, other)) => {
                        return Err(ArchiveError::Conflict {
                            hash: run.run_hash,
                            first: archive.batches[*other].path.display().to_string(),
                            second: path.display().to_string(),
                        });
                    }
                    None => {
                        archive.damaged.remove(&run.run_hash);
                        archive.runs.insert(run.run_hash, (run.record, index));
                    }
                }
            }
            archive.batches.push(Batch { path, header });
        }
        Ok(archive)
    }

    /// Runs of this numerics version that are archived but not used (see [`DamagedRun`]).
    pub fn damaged(&self) -> impl Iterator<Item = &DamagedRun> {
        self.damaged.values()
    }

    /// The damaged archived run with hash `run_hash`, if it is one.
    pub fn damaged_run(&self, run_hash: &str) -> Option<&DamagedRun> {
        self.damaged.get(run_hash)
    }

    /// The archive's folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The archived run with hash `run_hash`.
    pub fn get(&self, run_hash: &str) -> Option<&RunRecord> {
        self.runs.get(run_hash).map(|(r, _)| r)
    }

    /// Whether run `run_hash` is archived.
    pub fn contains(&self, run_hash: &str) -> bool {
        self.runs.contains_key(run_hash)
    }

    /// The batch that holds run `run_hash`.
    pub fn batch_of(&self, run_hash: &str) -> Option<&Batch> {
        self.runs.get(run_hash).map(|(_, b)| &self.batches[*b])
    }

    /// Number of archived runs of this numerics version.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether no run of this numerics version is archived.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The batches of this numerics version, in path order.
    pub fn batches(&self) -> &[Batch] {
        &self.batches
    }

    /// Batches of other numerics versions, not reused.
    pub fn stale(&self) -> &[StaleBatch] {
        &self.stale
    }

    /// Batches of this numerics version none of whose runs is used (see [`IgnoredBatch`]), in
    /// file order.
    pub fn ignored(&self) -> &[IgnoredBatch] {
        &self.ignored
    }

    /// Writes `runs` (run hash, record; every record of this numerics version) as a new batch
    /// of `spec` at `scale`, `archive/<spec>/<scale>-<n>.columns.gz` with the next free `n`, and
    /// returns its path. Runs already archived must not be passed again (see
    /// [`Archive::contains`]); an empty list writes nothing and returns `None`.
    pub fn write_batch(
        dir: &Path,
        spec: &str,
        scale: &str,
        commit: &str,
        mut runs: Vec<ArchivedRun>,
    ) -> Result<Option<PathBuf>, ArchiveError> {
        if runs.is_empty() {
            return Ok(None);
        }
        runs.sort_by(|a, b| a.record.key.cmp(&b.record.key));
        let folder = dir.join(spec);
        std::fs::create_dir_all(&folder).map_err(|e| io(&folder, e))?;
        let taken = |n: usize| {
            [EXTENSION, EXTENSION_V1]
                .iter()
                .any(|ext| folder.join(format!("{scale}-{n}{ext}")).exists())
        };
        let n = (1..).find(|&n| !taken(n)).expect("some number is free");
        let path = folder.join(format!("{scale}-{n}{EXTENSION}"));
        let mut manifest = Manifest::read(dir)?;
        let (bytes, digest) = encode_batch(spec, scale, commit, &runs).map_err(|e| io(&path, e))?;
        crate::store::write_atomic(&path, &bytes).map_err(|e| io(&path, e))?;
        manifest.batches.insert(
            manifest_key(dir, &path),
            ManifestEntry {
                runs: runs.len(),
                digest,
            },
        );
        manifest.write(dir)?;
        Ok(Some(path))
    }
}

/// A batch of `runs` (in the order given) in today's layout as gzip bytes, and its digest.
fn encode_batch(
    spec: &str,
    scale: &str,
    commit: &str,
    runs: &[ArchivedRun],
) -> Result<(Vec<u8>, String), String> {
    let values: Vec<(String, serde_json::Value)> = runs
        .iter()
        .map(|r| {
            let record = serde_json::to_value(&r.record).expect("a record serialises");
            (r.run_hash.clone(), record)
        })
        .collect();
    let mut encoded = columns::encode(&values)?;
    let digests = columns::digests(&encoded.columns, &encoded.metas, &encoded.data)?;
    for (meta, digest) in encoded.metas.iter_mut().zip(&digests) {
        meta.digest = Some(digest.clone());
    }
    let mut header = BatchHeader {
        format: FORMAT.into(),
        format_version: FORMAT_VERSION,
        numerics: crate::NUMERICS_VERSION,
        spec: spec.into(),
        scale: scale.into(),
        commit: commit.into(),
        runs: runs.len(),
        columns: encoded.columns,
        digest: None,
    };
    let digest = batch_digest(&header, &digests);
    header.digest = Some(digest.clone());
    let mut text = serde_json::to_string(&header).expect("header serialises");
    text.push('\n');
    for meta in &encoded.metas {
        text.push_str(&serde_json::to_string(meta).expect("a run line serialises"));
        text.push('\n');
    }
    let mut gz = flate2::GzBuilder::new()
        .mtime(0)
        .write(Vec::new(), Compression::best());
    gz.write_all(text.as_bytes()).map_err(|e| e.to_string())?;
    gz.write_all(&encoded.data).map_err(|e| e.to_string())?;
    Ok((gz.finish().map_err(|e| e.to_string())?, digest))
}

/// What [`repack`] did to one batch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Repacked {
    /// The version-1 batch.
    pub from: PathBuf,
    /// The version-2 batch that replaced it.
    pub to: PathBuf,
    /// Runs in it.
    pub runs: usize,
    /// Size of the old file.
    pub bytes_before: u64,
    /// Size of the new one.
    pub bytes_after: u64,
}

/// Rewrites every batch under `dir` of this build's numerics version written before runs
/// carried digests (layout versions 1 and 2) in today's layout, with a digest per run and per
/// batch, keeping its header (spec, scale, commit) and its runs in their order, and lists it in
/// the manifest. A version-1 batch becomes `*.columns.gz` and the old file is removed; a
/// version-2 one is rewritten in place. Each new batch is read back and compared record for
/// record with the old one before the old one goes; a run whose values are impossible
/// ([`RunRecord::check_values`]) stops the repack, naming it. Batches of other numerics
/// versions are left as they are (they stay readable, and are never reused anyway).
pub fn repack(dir: &Path) -> Result<Vec<Repacked>, ArchiveError> {
    let mut done = Vec::new();
    let mut manifest = Manifest::read(dir)?;
    for from in batch_files(dir)? {
        let contents = read_contents(&from)?;
        let BatchContents { header, runs, .. } = contents;
        if header.numerics != crate::NUMERICS_VERSION || header.format_version >= DIGESTS_SINCE {
            continue;
        }
        for run in &runs {
            if let Err(why) = run.record.check_values() {
                return Err(ArchiveError::Damaged {
                    path: from.display().to_string(),
                    run_hash: run.run_hash.clone(),
                    message: format!("{why}; not repacked"),
                });
            }
        }
        let to = PathBuf::from(
            from.to_string_lossy()
                .replace(EXTENSION_V1, EXTENSION)
                .to_string(),
        );
        if to != from && to.exists() {
            return Err(io(&to, "exists already; not overwritten"));
        }
        let original = std::fs::read(&from).map_err(|e| io(&from, e))?;
        let (bytes, digest) = encode_batch(&header.spec, &header.scale, &header.commit, &runs)
            .map_err(|e| io(&from, e))?;
        crate::store::write_atomic(&to, &bytes).map_err(|e| io(&to, e))?;
        let same = read_batch(&to)
            .is_ok_and(|(back_header, back)| back == runs && back_header.commit == header.commit);
        if !same {
            if to == from {
                crate::store::write_atomic(&from, &original).map_err(|e| io(&from, e))?;
            } else {
                let _ = std::fs::remove_file(&to);
            }
            return Err(io(
                &from,
                "the repacked batch does not read back record for record; left as it was",
            ));
        }
        if to != from {
            std::fs::remove_file(&from).map_err(|e| io(&from, e))?;
            manifest.batches.remove(&manifest_key(dir, &from));
        }
        manifest.batches.insert(
            manifest_key(dir, &to),
            ManifestEntry {
                runs: runs.len(),
                digest,
            },
        );
        manifest.write(dir)?;
        done.push(Repacked {
            from,
            to,
            runs: runs.len(),
            bytes_before: original.len() as u64,
            bytes_after: bytes.len() as u64,
        });
    }
    Ok(done)
}

/// `n` of `keys` drawn at random with `seed` (the same seed, the same draw), spread across
/// conditions and schedules: the keys are grouped by (condition, schedule); the groups and
/// each group's seeds are shuffled; picks go round-robin over the shuffled groups, each taking
/// its group's next seed. So any run can be drawn (any seed of any L of any condition), and
/// `n` picks cover `n` groups before a group is drawn twice. For `--verify`.
pub fn sample(keys: &[RunKey], n: usize, seed: u64) -> Vec<RunKey> {
    // SplitMix64: a small, fixed generator (the draw must not depend on a library version).
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    fn shuffle<T>(v: &mut [T], next: &mut impl FnMut() -> u64) {
        for i in (1..v.len()).rev() {
            let j = (next() % (i as u64 + 1)) as usize;
            v.swap(i, j);
        }
    }
    let mut groups: BTreeMap<(&str, &crate::grid::ScheduleKey), Vec<&RunKey>> = BTreeMap::new();
    for key in keys {
        groups
            .entry((key.condition.as_str(), &key.schedule))
            .or_default()
            .push(key);
    }
    let mut groups: Vec<Vec<&RunKey>> = groups.into_values().collect();
    for g in &mut groups {
        shuffle(g, &mut next);
    }
    let mut order: Vec<usize> = (0..groups.len()).collect();
    shuffle(&mut order, &mut next);
    let total: usize = groups.iter().map(Vec::len).sum();
    let n = n.min(total);
    let mut out = Vec::with_capacity(n);
    let mut round = 0;
    while out.len() < n {
        for &g in &order {
            if out.len() == n {
                break;
            }
            if let Some(k) = groups[g].get(round) {
                out.push((*k).clone());
            }
        }
        round += 1;
    }
    out
}

/// `n` of `keys` spread across conditions and schedules, deterministically: the keys are
/// grouped by (condition, schedule) in their order; picks go round-robin over groups at evenly
/// spaced positions, each taking the group's lowest seed not yet picked. For `--verify`.
pub fn spread(keys: &[RunKey], n: usize) -> Vec<RunKey> {
    let mut groups: Vec<Vec<&RunKey>> = Vec::new();
    for key in keys {
        match groups.last_mut() {
            Some(g) if g[0].condition == key.condition && g[0].schedule == key.schedule => {
                g.push(key);
            }
            _ => groups.push(vec![key]),
        }
    }
    for g in &mut groups {
        g.sort_by_key(|k| k.seed);
    }
    let total: usize = groups.iter().map(Vec::len).sum();
    let n = n.min(total);
    let mut taken = vec![0usize; groups.len()];
    let mut out = Vec::with_capacity(n);
    let mut round = 0;
    while out.len() < n {
        let open: Vec<usize> = (0..groups.len())
            .filter(|&g| taken[g] < groups[g].len())
            .collect();
        let want = (n - out.len()).min(open.len());
        for j in 0..want {
            // Evenly spaced over the groups still open, shifted each round.
            let g = open[(j * open.len() / want + round) % open.len()];
            out.push(groups[g][taken[g]].clone());
            taken[g] += 1;
        }
        round += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use feedfreq_cacla::Evaluation;

    fn key(c: &str, s: &str, seed: u64) -> RunKey {
        RunKey {
            condition: c.into(),
            schedule: s.into(),
            seed,
        }
    }

    fn record(k: RunKey, rate: f64) -> RunRecord {
        RunRecord {
            spec: "fig-x".into(),
            spec_hash: "0123456789abcdef".into(),
            version: crate::VERSION.into(),
            numerics: crate::NUMERICS_VERSION,
            key: k,
            initial: Evaluation {
                failure_rate: rate,
                positioning_error: 1.0 / 3.0,
                mean_episode_length: 20.0,
            },
            epochs: (1..=3)
                .map(|epoch| feedfreq_cacla::EpochMetrics {
                    epoch,
                    cumulative_steps: 1000 * u64::from(epoch),
                    failure_rate: rate / f64::from(epoch),
                    positioning_error: 1.0 / 7.0,
                    test_mean_episode_length: 50.0,
                    ask_likelihood: 0.5,
                    train_failure_rate: 0.25,
                    train_mean_episode_length: 12.5,
                    consultations: 10,
                    mistakes: 3,
                    undone_fraction: 0.003,
                    validation_failure_rate: (epoch == 2).then_some(0.1),
                    validation_positioning_error: None,
                    capacity: None,
                })
                .collect(),
            stopped: None,
            learner: None,
        }
    }

    fn temp(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("feedfreq-archive-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn batches_round_trip_exactly_and_are_deterministic() {
        let dir = temp("roundtrip");
        let runs = vec![
            ArchivedRun {
                run_hash: "b".into(),
                record: record(key("nao2", "0.5", 2), 0.1 + 0.2),
            },
            ArchivedRun {
                run_hash: "a".into(),
                record: record(key("nao2", "0", 1), f64::MIN_POSITIVE),
            },
        ];
        let p1 = Archive::write_batch(&dir, "fig-x", "paper", "abc", runs.clone())
            .unwrap()
            .unwrap();
        assert!(p1.ends_with("fig-x/paper-1.columns.gz"));
        let archive = Archive::open(&dir).unwrap();
        assert_eq!(archive.len(), 2);
        assert_eq!(archive.get("a"), Some(&runs[1].record));
        assert_eq!(archive.get("b").unwrap().initial.failure_rate, 0.1 + 0.2);
        assert_eq!(archive.batch_of("a").unwrap().header.commit, "abc");
        // The same runs again make a byte-identical second batch (no time stamps inside).
        let p2 = Archive::write_batch(&dir, "fig-x", "paper", "abc", runs)
            .unwrap()
            .unwrap();
        assert!(p2.ends_with("fig-x/paper-2.columns.gz"));
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
        // ... and identical duplicates are no conflict.
        assert_eq!(Archive::open(&dir).unwrap().len(), 2);
        assert_eq!(
            Archive::write_batch(&dir, "fig-x", "paper", "abc", Vec::new()).unwrap(),
            None
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_stopped_run_round_trips_with_its_stop_and_fewer_epochs() {
        use crate::store::{StopCause, Stopped};
        let dir = temp("stopped");
        let whole = record(key("nao2", "0", 1), 0.5);
        let mut stopped = record(key("nao2", "0", 2), 0.5);
        stopped.epochs.truncate(1);
        stopped.stopped = Some(Stopped {
            epoch: 2,
            cause: StopCause::ActorBudget,
            message: "actor-update budget exhausted in epoch 2".into(),
        });
        let mut at_once = record(key("nao2", "0", 3), 0.5);
        at_once.epochs.clear();
        at_once.stopped = Some(Stopped {
            epoch: 1,
            cause: StopCause::Diverged,
            message: "diverged".into(),
        });
        let runs: Vec<ArchivedRun> = [("w", whole), ("s", stopped), ("z", at_once)]
            .into_iter()
            .map(|(h, record)| ArchivedRun {
                run_hash: h.into(),
                record,
            })
            .collect();
        Archive::write_batch(&dir, "fig-x", "paper", "abc", runs.clone()).unwrap();
        let archive = Archive::open(&dir).unwrap();
        for run in &runs {
            assert_eq!(archive.get(&run.run_hash), Some(&run.record));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn write_raw(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let mut gz = flate2::GzBuilder::new()
            .mtime(0)
            .write(Vec::new(), Compression::fast());
        gz.write_all(text.as_bytes()).unwrap();
        std::fs::write(path, gz.finish().unwrap()).unwrap();
    }

    fn header(numerics: u32, runs: usize) -> String {
        // Version 1: JSON Lines, which these tests write by hand.
        serde_json::to_string(&BatchHeader {
            format: FORMAT.into(),
            format_version: 1,
            numerics,
            spec: "fig-x".into(),
            scale: "paper".into(),
            commit: "abc".into(),
            runs,
            columns: Vec::new(),
            digest: None,
        })
        .unwrap()
    }

    #[test]
    fn damage_is_an_error_naming_file_and_line() {
        let dir = temp("damage");
        let path = dir.join("fig-x/paper-1.jsonl.gz");
        let good = serde_json::to_string(&ArchivedRun {
            run_hash: "a".into(),
            record: record(key("nao2", "0", 1), 0.5),
        })
        .unwrap();
        write_raw(
            &path,
            &format!(
                "{}\n{good}\n{{\"broken\": \n",
                header(crate::NUMERICS_VERSION, 2)
            ),
        );
        match Archive::open(&dir) {
            Err(ArchiveError::Corrupt { path: p, line, .. }) => {
                assert!(p.ends_with("paper-1.jsonl.gz"));
                assert_eq!(line, 3);
            }
            other => panic!("expected a corrupt-line error, got {other:?}"),
        }
        // A truncated batch (fewer runs than announced).
        write_raw(
            &path,
            &format!("{}\n{good}\n", header(crate::NUMERICS_VERSION, 2)),
        );
        assert!(matches!(
            Archive::open(&dir),
            Err(ArchiveError::Corrupt { line: 3, .. })
        ));
        // Not gzip at all.
        std::fs::write(&path, "plain text").unwrap();
        assert!(matches!(
            Archive::open(&dir),
            Err(ArchiveError::Corrupt { line: 1, .. })
        ));
        // Two intact batches, one hash, different numbers.
        std::fs::remove_file(&path).unwrap();
        for rate in [0.5, 0.25] {
            let run = ArchivedRun {
                run_hash: "a".into(),
                record: record(key("nao2", "0", 1), rate),
            };
            Archive::write_batch(&dir, "fig-x", "paper", "abc", vec![run]).unwrap();
        }
        assert!(matches!(
            Archive::open(&dir),
            Err(ArchiveError::Conflict { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_batch_of_an_unknown_layout_is_an_error_not_a_smaller_archive() {
        let dir = temp("unknown-layout");
        write_raw(&dir.join("fig-x/paper-1.v9.gz"), "whatever\n");
        match Archive::open(&dir) {
            Err(ArchiveError::Io { path, message }) => {
                assert!(path.ends_with("paper-1.v9.gz"), "{path}");
                assert!(message.contains("newer build"), "{message}");
            }
            other => panic!("expected an unknown-layout error, got {other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn batches_of_other_numerics_versions_are_listed_not_used() {
        let dir = temp("stale");
        let old = crate::NUMERICS_VERSION + 1;
        write_raw(
            &dir.join("fig-x/paper-1.jsonl.gz"),
            &format!("{}\n", header(old, 220)),
        );
        let archive = Archive::open(&dir).unwrap();
        assert!(archive.is_empty());
        assert_eq!(archive.stale().len(), 1);
        assert_eq!(
            (archive.stale()[0].numerics, archive.stale()[0].runs),
            (old, 220)
        );
        std::fs::remove_dir_all(&dir).unwrap();
        // No folder at all: an empty archive.
        assert!(Archive::open(&dir).unwrap().is_empty());
    }

    #[test]
    fn a_damaged_column_section_is_an_error_naming_the_file() {
        let dir = temp("damage-v2");
        let runs = vec![ArchivedRun {
            run_hash: "a".into(),
            record: record(key("nao2", "0", 1), 0.5),
        }];
        let path = Archive::write_batch(&dir, "fig-x", "paper", "abc", runs)
            .unwrap()
            .unwrap();
        // Cut the decompressed stream short and recompress it.
        let mut text = Vec::new();
        GzDecoder::new(std::fs::File::open(&path).unwrap())
            .read_to_end(&mut text)
            .unwrap();
        let mut gz = flate2::GzBuilder::new()
            .mtime(0)
            .write(Vec::new(), Compression::fast());
        gz.write_all(&text[..text.len() - 5]).unwrap();
        std::fs::write(&path, gz.finish().unwrap()).unwrap();
        match Archive::open(&dir) {
            Err(ArchiveError::Corrupt {
                path: p,
                line,
                message,
            }) => {
                assert!(p.ends_with("paper-1.columns.gz"));
                assert_eq!(line, 3);
                assert!(message.contains("column section"), "{message}");
            }
            other => panic!("expected a corrupt-section error, got {other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn repack_rewrites_version_1_batches_record_for_record() {
        let dir = temp("repack");
        let runs = [
            ArchivedRun {
                run_hash: "a".into(),
                record: record(key("nao2", "0", 1), 0.1 + 0.2),
            },
            ArchivedRun {
                run_hash: "b".into(),
                record: record(key("nao2", "0.5", 1), 1.0 / 3.0),
            },
        ];
        let lines: Vec<String> = runs
            .iter()
            .map(|r| serde_json::to_string(r).unwrap())
            .collect();
        let v1 = dir.join("fig-x/paper-1.jsonl.gz");
        write_raw(
            &v1,
            &format!(
                "{}\n{}\n",
                header(crate::NUMERICS_VERSION, 2),
                lines.join("\n")
            ),
        );
        let stale = dir.join("fig-y/paper-1.jsonl.gz");
        write_raw(
            &stale,
            &format!("{}\n", header(crate::NUMERICS_VERSION + 1, 0)),
        );
        // Before: read, but not used (no digests), each run listed as damaged with the reason.
        let before = Archive::open(&dir).unwrap();
        assert!(before.is_empty());
        let damaged: Vec<_> = before.damaged().collect();
        assert_eq!(damaged.len(), 2);
        assert!(damaged[0].reason.contains("archive repack"), "{damaged:?}");
        let done = repack(&dir).unwrap();
        assert_eq!(done.len(), 1);
        assert_eq!(done[0].to, dir.join("fig-x/paper-1.columns.gz"));
        assert_eq!(done[0].runs, 2);
        assert!(!v1.exists() && stale.exists());
        let after = Archive::open(&dir).unwrap();
        for r in &runs {
            assert_eq!(after.get(&r.run_hash), Some(&r.record));
        }
        assert_eq!(after.damaged().count(), 0);
        let manifest = Manifest::read(&dir).unwrap();
        assert_eq!(
            manifest.batches.keys().collect::<Vec<_>>(),
            ["fig-x/paper-1.columns.gz"]
        );
        assert_eq!(after.batches()[0].header.commit, "abc");
        assert_eq!(after.batches()[0].header.format_version, FORMAT_VERSION);
        // Nothing left to repack.
        assert!(repack(&dir).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The decompressed bytes of a batch, changed by `edit`, recompressed in place.
    fn tamper(path: &Path, edit: impl FnOnce(&mut Vec<u8>)) {
        let mut bytes = Vec::new();
        GzDecoder::new(std::fs::File::open(path).unwrap())
            .read_to_end(&mut bytes)
            .unwrap();
        edit(&mut bytes);
        let mut gz = flate2::GzBuilder::new()
            .mtime(0)
            .write(Vec::new(), Compression::best());
        gz.write_all(&bytes).unwrap();
        std::fs::write(path, gz.finish().unwrap()).unwrap();
    }

    fn two_runs() -> Vec<ArchivedRun> {
        vec![
            ArchivedRun {
                run_hash: "a".into(),
                record: record(key("nao2", "0", 1), 0.5),
            },
            ArchivedRun {
                run_hash: "b".into(),
                record: record(key("nao2", "0", 2), 0.25),
            },
        ]
    }

    fn replace(bytes: &mut Vec<u8>, from: &[u8], to: &[u8]) {
        let at = bytes
            .windows(from.len())
            .position(|w| w == from)
            .expect("the bytes to replace");
        bytes.splice(at..at + from.len(), to.iter().copied());
    }

    #[test]
    fn a_changed_value_or_swapped_hashes_leave_the_run_unused_naming_batch_and_run() {
        let dir = temp("tamper");
        let path = Archive::write_batch(&dir, "fig-x", "paper", "abc", two_runs())
            .unwrap()
            .unwrap();
        assert_eq!(Archive::open(&dir).unwrap().len(), 2);
        // One bit of one epoch value of the column section (the last byte: a value of run b).
        tamper(&path, |b| *b.last_mut().unwrap() ^= 1);
        let archive = Archive::open(&dir).unwrap();
        assert_eq!(archive.len(), 1);
        let d = archive.damaged_run("b").expect("run b is damaged");
        assert_eq!(d.batch, path);
        assert!(
            d.reason.contains("does not match its digest"),
            "{}",
            d.reason
        );
        assert!(archive.get("a").is_some());
        match read_batch(&path) {
            Err(e @ ArchiveError::Damaged { .. }) => {
                let text = e.to_string();
                assert!(
                    text.contains("paper-1.columns.gz") && text.contains("run b"),
                    "{text}"
                );
            }
            other => panic!("expected a digest error, got {other:?}"),
        }
        // The untrained evaluation of the JSON line, then two run hashes swapped.
        let path = Archive::write_batch(&dir, "fig-y", "paper", "abc", two_runs())
            .unwrap()
            .unwrap();
        tamper(&path, |b| {
            replace(b, b"\"failure_rate\":0.25", b"\"failure_rate\":0.75")
        });
        let archive = Archive::open(&dir).unwrap();
        assert!(archive.damaged_run("b").is_some() && archive.get("a").is_some());
        std::fs::remove_dir_all(&dir).unwrap();
        let path = Archive::write_batch(&dir, "fig-z", "paper", "abc", two_runs())
            .unwrap()
            .unwrap();
        tamper(&path, |b| {
            replace(b, b"\"run_hash\":\"a\"", b"\"run_hash\":\"X\"");
            replace(b, b"\"run_hash\":\"b\"", b"\"run_hash\":\"a\"");
            replace(b, b"\"run_hash\":\"X\"", b"\"run_hash\":\"b\"");
        });
        let archive = Archive::open(&dir).unwrap();
        for h in ["a", "b"] {
            let d = archive.damaged_run(h).unwrap_or_else(|| panic!("{h} used"));
            assert!(
                d.reason.contains("does not match its digest"),
                "{}",
                d.reason
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_batch_changed_with_its_digests_is_caught_by_the_manifest() {
        let dir = temp("manifest");
        let path = Archive::write_batch(&dir, "fig-x", "paper", "abc", two_runs())
            .unwrap()
            .unwrap();
        // Rewritten whole with one run changed: every digest in the file is consistent, the
        // manifest's is not.
        let mut runs = two_runs();
        runs[1].record.epochs[0].failure_rate = 0.125;
        let (bytes, _) = encode_batch("fig-x", "paper", "abc", &runs).unwrap();
        std::fs::write(&path, bytes).unwrap();
        let archive = Archive::open(&dir).unwrap();
        assert!(archive.is_empty());
        let d = archive.damaged_run("a").unwrap();
        assert!(
            d.reason.contains(MANIFEST) && d.reason.contains("changed"),
            "{}",
            d.reason
        );
        // A batch the manifest does not list is not used either...
        std::fs::remove_file(dir.join(MANIFEST)).unwrap();
        let archive = Archive::open(&dir).unwrap();
        assert!(archive.is_empty());
        assert!(
            archive
                .damaged_run("a")
                .unwrap()
                .reason
                .contains("not listed")
        );
        // ... and a listed batch that is missing is an error naming it.
        Archive::write_batch(&dir, "fig-y", "paper", "abc", two_runs()).unwrap();
        std::fs::remove_file(dir.join("fig-y/paper-1.columns.gz")).unwrap();
        match Archive::open(&dir) {
            Err(ArchiveError::Io { path, message }) => {
                assert!(path.ends_with("fig-y/paper-1.columns.gz"), "{path}");
                assert!(message.contains("missing"), "{message}");
            }
            other => panic!("expected a missing-batch error, got {other:?}"),
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn impossible_values_in_an_intact_batch_are_not_used() {
        let dir = temp("values");
        // (A NaN or an infinity cannot be written through a record's JSON; one put into the
        // column bits fails the run's digest, and `check_values` refuses it too.)
        let mut runs = two_runs();
        runs[0].record.epochs[1].positioning_error = -1.0;
        runs[1].record.initial.failure_rate = -3.0;
        let mut short = record(key("nao2", "0", 3), 0.5);
        short.epochs[2].cumulative_steps = 10;
        runs.push(ArchivedRun {
            run_hash: "c".into(),
            record: short,
        });
        Archive::write_batch(&dir, "fig-x", "paper", "abc", runs).unwrap();
        let archive = Archive::open(&dir).unwrap();
        assert!(archive.is_empty());
        let reason = |h: &str| archive.damaged_run(h).unwrap().reason.clone();
        assert!(
            reason("a").contains("epochs[1].positioning_error = -1"),
            "{}",
            reason("a")
        );
        assert!(
            reason("b").contains("initial.failure_rate = -3"),
            "{}",
            reason("b")
        );
        assert!(reason("c").contains("cumulative_steps"), "{}", reason("c"));
        let mut nan = record(key("nao2", "0", 4), 0.5);
        nan.epochs[0].train_failure_rate = f64::NAN;
        let why = nan.check_values().unwrap_err();
        assert!(why.contains("epochs[0].train_failure_rate = NaN"), "{why}");
        nan.epochs[0].train_failure_rate = 0.5;
        nan.epochs[1].test_mean_episode_length = f64::INFINITY;
        assert!(nan.check_values().unwrap_err().contains("inf"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_seeded_sample_reaches_every_seed_and_covers_groups_before_repeating() {
        let mut keys = Vec::new();
        for c in ["kuka2", "nao2"] {
            for s in ["0", "0.5", "0.99"] {
                for seed in 1..=20 {
                    keys.push(key(c, s, seed));
                }
            }
        }
        let six = sample(&keys, 6, 7);
        assert_eq!(six, sample(&keys, 6, 7), "the same seed, the same draw");
        let groups: std::collections::BTreeSet<_> =
            six.iter().map(|k| (&k.condition, &k.schedule)).collect();
        assert_eq!(groups.len(), 6);
        assert_ne!(six, sample(&keys, 6, 8));
        // Over a few seeds, one pick reaches seeds other than 1 (the old spread never did).
        let firsts: std::collections::BTreeSet<u64> =
            (0..20).map(|s| sample(&keys, 1, s)[0].seed).collect();
        assert!(firsts.len() > 5, "{firsts:?}");
        let all = sample(&keys, 1000, 3);
        assert_eq!(all.len(), keys.len());
        let distinct: std::collections::BTreeSet<_> = all.iter().collect();
        assert_eq!(distinct.len(), keys.len());
    }

    #[test]
    fn spread_covers_conditions_and_schedules_before_repeating() {
        let mut keys = Vec::new();
        for c in ["kuka2", "nao2"] {
            for s in ["0", "0.5", "0.99"] {
                for seed in 1..=3 {
                    keys.push(key(c, s, seed));
                }
            }
        }
        let two = spread(&keys, 2);
        assert_eq!(two, [key("kuka2", "0", 1), key("nao2", "0", 1)]);
        let six = spread(&keys, 6);
        let groups: std::collections::BTreeSet<_> =
            six.iter().map(|k| (&k.condition, &k.schedule)).collect();
        assert_eq!(groups.len(), 6);
        assert!(six.iter().all(|k| k.seed == 1));
        let seven = spread(&keys, 7);
        assert_eq!(seven[..6], six[..]);
        assert_eq!(seven[6].seed, 2);
        assert_eq!(spread(&keys, 100).len(), keys.len());
        assert_eq!(spread(&keys, 5), spread(&keys, 5));
    }
}
