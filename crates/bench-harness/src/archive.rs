//! The run archive: finished runs committed to the repository, so that a fresh clone analyses
//! the paper-scale study without training it.
//!
//! Layout: `archive/<spec>/<scale>-<n>.jsonl.gz`, one *batch* per file, written once and never
//! rewritten (a later addition is a new batch, so history grows by the new runs only). A batch
//! is gzip (deterministic: no name, mtime 0) of JSON Lines: first a [`BatchHeader`], then one
//! [`ArchivedRun`] per line, in run-key order. A record is exactly what a results folder's run
//! file holds ([`RunRecord`]: per-epoch metrics, the untrained evaluation, spec and run
//! identity, software and numerics versions), under its run hash.
//!
//! Use: [`crate::store::Store::with_archive`] makes a store take archived runs by run hash
//! exactly as it takes `shared-runs/`. Only batches of this build's
//! [`crate::NUMERICS_VERSION`] are indexed; older ones are listed in [`Archive::stale`] and never
//! reused. Invariants: a run hash maps to one record (two batches holding different records
//! under one hash is an error naming both files); a damaged batch is an error naming the file
//! and line, never a panic and never a silently shorter archive.

use crate::grid::RunKey;
use crate::store::RunRecord;
use flate2::Compression;
use flate2::read::GzDecoder;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// The `format` field of every batch header.
pub const FORMAT: &str = "feedfreq-run-archive";
/// Version of the batch layout (not of the numbers: see [`crate::NUMERICS_VERSION`]).
pub const FORMAT_VERSION: u32 = 1;

/// The first line of a batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchHeader {
    pub format: String,
    pub format_version: u32,
    /// Numerics version of every run in the batch.
    pub numerics: u32,
    pub spec: String,
    pub scale: String,
    /// The git commit the runs were added from (the code that trained them, checked by
    /// retraining a sample before they were added).
    pub commit: String,
    /// Number of run lines that follow.
    pub runs: usize,
}

/// One run line of a batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArchivedRun {
    pub run_hash: String,
    pub record: RunRecord,
}

#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{path}, line {line}: {message}")]
    Corrupt {
        path: String,
        line: usize,
        message: String,
    },
    #[error("run hash {hash} is archived twice with different records: {first} and {second}")]
    Conflict {
        hash: String,
        first: String,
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
    pub path: PathBuf,
    pub numerics: u32,
    pub runs: usize,
}

/// One indexed batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    pub path: PathBuf,
    pub header: BatchHeader,
}

/// Every archived run of this build's numerics version, by run hash.
#[derive(Clone, Debug, Default)]
pub struct Archive {
    dir: PathBuf,
    runs: BTreeMap<String, (RunRecord, usize)>,
    batches: Vec<Batch>,
    stale: Vec<StaleBatch>,
}

/// The batch files under `dir` (`*.jsonl.gz` one level down), sorted.
fn batch_files(dir: &Path) -> Result<Vec<PathBuf>, ArchiveError> {
    let mut files = Vec::new();
    let Ok(specs) = std::fs::read_dir(dir) else {
        return Ok(files);
    };
    for spec in specs {
        let spec = spec.map_err(|e| io(dir, e))?.path();
        if !spec.is_dir() {
            continue;
        }
        for entry in std::fs::read_dir(&spec).map_err(|e| io(&spec, e))? {
            let path = entry.map_err(|e| io(&spec, e))?.path();
            if path.to_string_lossy().ends_with(".jsonl.gz") {
                files.push(path);
            }
        }
    }
    files.sort();
    Ok(files)
}

/// Reads one batch: its header and, if it is of this build's numerics version, its runs.
pub fn read_batch(path: &Path) -> Result<(BatchHeader, Vec<ArchivedRun>), ArchiveError> {
    let file = std::fs::File::open(path).map_err(|e| io(path, e))?;
    let mut lines = BufReader::new(GzDecoder::new(file)).lines();
    let corrupt = |line: usize, message: String| ArchiveError::Corrupt {
        path: path.display().to_string(),
        line,
        message,
    };
    let first = lines
        .next()
        .ok_or_else(|| corrupt(1, "empty batch (no header)".into()))?
        .map_err(|e| corrupt(1, e.to_string()))?;
    let header: BatchHeader =
        serde_json::from_str(&first).map_err(|e| corrupt(1, format!("header: {e}")))?;
    if header.format != FORMAT || header.format_version != FORMAT_VERSION {
        return Err(corrupt(
            1,
            format!(
                "format {} version {}, this build reads {FORMAT} version {FORMAT_VERSION}",
                header.format, header.format_version
            ),
        ));
    }
    if header.numerics != crate::NUMERICS_VERSION {
        return Ok((header, Vec::new()));
    }
    let mut runs = Vec::with_capacity(header.runs);
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        let line = line.map_err(|e| corrupt(n, e.to_string()))?;
        let run: ArchivedRun =
            serde_json::from_str(&line).map_err(|e| corrupt(n, e.to_string()))?;
        if run.record.numerics != header.numerics {
            return Err(corrupt(
                n,
                format!(
                    "run of numerics version {} in a batch of version {}",
                    run.record.numerics, header.numerics
                ),
            ));
        }
        runs.push(run);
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
    Ok((header, runs))
}

impl Archive {
    /// Reads every batch under `dir`; a missing folder is an empty archive.
    pub fn open(dir: &Path) -> Result<Archive, ArchiveError> {
        let mut archive = Archive {
            dir: dir.to_path_buf(),
            ..Archive::default()
        };
        for path in batch_files(dir)? {
            let (header, runs) = read_batch(&path)?;
            if header.numerics != crate::NUMERICS_VERSION {
                archive.stale.push(StaleBatch {
                    path,
                    numerics: header.numerics,
                    runs: header.runs,
                });
                continue;
            }
            let index = archive.batches.len();
            for run in runs {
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
                        archive.runs.insert(run.run_hash, (run.record, index));
                    }
                }
            }
            archive.batches.push(Batch { path, header });
        }
        Ok(archive)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The archived run with hash `run_hash`.
    pub fn get(&self, run_hash: &str) -> Option<&RunRecord> {
        self.runs.get(run_hash).map(|(r, _)| r)
    }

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

    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    pub fn batches(&self) -> &[Batch] {
        &self.batches
    }

    /// Batches of other numerics versions, not reused.
    pub fn stale(&self) -> &[StaleBatch] {
        &self.stale
    }

    /// Writes `runs` (run hash, record; every record of this numerics version) as a new batch
    /// of `spec` at `scale`, `archive/<spec>/<scale>-<n>.jsonl.gz` with the next free `n`, and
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
        let path = (1..)
            .map(|n| folder.join(format!("{scale}-{n}.jsonl.gz")))
            .find(|p| !p.exists())
            .expect("some number is free");
        let header = BatchHeader {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            numerics: crate::NUMERICS_VERSION,
            spec: spec.into(),
            scale: scale.into(),
            commit: commit.into(),
            runs: runs.len(),
        };
        let mut text = serde_json::to_string(&header).expect("header serialises");
        text.push('\n');
        for run in &runs {
            text.push_str(&serde_json::to_string(run).expect("run serialises"));
            text.push('\n');
        }
        let mut gz = flate2::GzBuilder::new()
            .mtime(0)
            .write(Vec::new(), Compression::best());
        gz.write_all(text.as_bytes()).map_err(|e| io(&path, e))?;
        let bytes = gz.finish().map_err(|e| io(&path, e))?;
        crate::store::write_atomic(&path, &bytes).map_err(|e| io(&path, e))?;
        Ok(Some(path))
    }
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
            epochs: Vec::new(),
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
        assert!(p1.ends_with("fig-x/paper-1.jsonl.gz"));
        let archive = Archive::open(&dir).unwrap();
        assert_eq!(archive.len(), 2);
        assert_eq!(archive.get("a"), Some(&runs[1].record));
        assert_eq!(archive.get("b").unwrap().initial.failure_rate, 0.1 + 0.2);
        assert_eq!(archive.batch_of("a").unwrap().header.commit, "abc");
        // The same runs again make a byte-identical second batch (no time stamps inside).
        let p2 = Archive::write_batch(&dir, "fig-x", "paper", "abc", runs)
            .unwrap()
            .unwrap();
        assert!(p2.ends_with("fig-x/paper-2.jsonl.gz"));
        assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
        // ... and identical duplicates are no conflict.
        assert_eq!(Archive::open(&dir).unwrap().len(), 2);
        assert_eq!(
            Archive::write_batch(&dir, "fig-x", "paper", "abc", Vec::new()).unwrap(),
            None
        );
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
        serde_json::to_string(&BatchHeader {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            numerics,
            spec: "fig-x".into(),
            scale: "paper".into(),
            commit: "abc".into(),
            runs,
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
        // Two batches, one hash, different numbers.
        write_raw(
            &path,
            &format!("{}\n{good}\n", header(crate::NUMERICS_VERSION, 1)),
        );
        let other = serde_json::to_string(&ArchivedRun {
            run_hash: "a".into(),
            record: record(key("nao2", "0", 1), 0.25),
        })
        .unwrap();
        write_raw(
            &dir.join("fig-x/paper-2.jsonl.gz"),
            &format!("{}\n{other}\n", header(crate::NUMERICS_VERSION, 1)),
        );
        assert!(matches!(
            Archive::open(&dir),
            Err(ArchiveError::Conflict { .. })
        ));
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
