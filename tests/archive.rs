//! The run archive end to end: runs added from a results folder are taken by a fresh folder
//! instead of trained, `--verify` retrains them bit for bit and fails on a record that differs
//! by one ulp, batches of another numerics version are never used, and a damaged run file in a
//! results folder is set aside and retrained instead of counted as finished.

use crate::common::*;
use feedfreq_bench_harness::archive::{Archive, ArchivedRun, BatchHeader, FORMAT, FORMAT_VERSION};
use feedfreq_bench_harness::runner::run_hash;
use feedfreq_bench_harness::spec::{Scale, Spec};
use feedfreq_bench_harness::store::parse_run_file;
use std::path::Path;

const SPEC: &str = "experiments/fig-nao2.toml";

fn quick(results: &Path, archive: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["--scale", "quick", "--jobs", "2", "--archive"];
    let archive = archive.to_str().unwrap();
    args.push(archive);
    args.extend_from_slice(extra);
    reproduce(&root().join(SPEC), results, &args)
}

/// [`quick`], returning where its runs came from (already finished, other specs, archive,
/// trained).
fn quick_sources(results: &Path, archive: &Path, extra: &[&str]) -> (u64, u64, u64, u64) {
    let mut args = vec!["--scale", "quick", "--jobs", "2", "--archive"];
    args.push(archive.to_str().unwrap());
    args.extend_from_slice(extra);
    sources(&reproduce_report(&root().join(SPEC), results, &args))
}

fn add(results: &Path, archive: &Path) -> std::process::Output {
    run_ok(
        xtask()
            .args([
                "archive",
                "add",
                SPEC,
                "--scale",
                "quick",
                "--allow-dirty",
                "--results",
            ])
            .arg(results)
            .arg("--archive")
            .arg(archive),
    )
}

fn run_files(results: &Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    files(&results.join("fig-nao2/quick"))
        .into_iter()
        .filter(|(p, _)| p.to_string_lossy().contains("seed"))
        .collect()
}

fn batches(archive: &Path) -> Vec<std::path::PathBuf> {
    files(archive).into_iter().map(|(p, _)| p).collect()
}

#[test]
fn archived_runs_are_taken_verified_and_never_reused_across_numerics() {
    let scratch = Scratch::new("archive");
    let (trained, fresh) = (scratch.path().join("trained"), scratch.path().join("fresh"));
    let archive = scratch.path().join("archive");
    quick(&trained, &archive, &[]);
    let reference = run_files(&trained);
    assert_eq!(reference.len(), 9);

    // Added once; a second add finds nothing new and writes no second batch.
    add(&trained, &archive);
    assert_eq!(
        batches(&archive),
        [
            Path::new("fig-nao2/quick-1.columns.gz"),
            Path::new("manifest.json")
        ]
    );
    add(&trained, &archive);
    assert_eq!(batches(&archive).len(), 2);
    let index = Archive::open(&archive).unwrap();
    assert_eq!(index.len(), 9);
    // The batch names the commit (marked `-dirty` when the code had uncommitted changes).
    let commit = &index.batches()[0].header.commit;
    let sha = commit.strip_suffix("-dirty").unwrap_or(commit);
    assert!(
        sha.len() == 40 && sha.chars().all(|c| c.is_ascii_hexdigit()),
        "{commit}"
    );

    // A fresh folder takes all nine from the archive, after retraining two bit for bit, and
    // ends with the same run files and analysis.
    assert_eq!(
        quick_sources(&fresh, &archive, &["--verify", "2"]),
        (0, 0, 9, 0)
    );
    assert_eq!(run_files(&fresh), reference);
    assert_eq!(
        std::fs::read(fresh.join("fig-nao2/quick/fig-nao2.csv")).ok(),
        std::fs::read(trained.join("fig-nao2/quick/fig-nao2.csv")).ok()
    );

    // One ulp changed in one archived metric: --verify over all nine fails, naming the run.
    let tampered = scratch.path().join("tampered");
    let spec = Spec::load(&root().join(SPEC), Scale::Quick, &root()).unwrap();
    let mut runs: Vec<ArchivedRun> = Vec::new();
    for (i, (_, bytes)) in reference.iter().enumerate() {
        let mut record = parse_run_file(std::str::from_utf8(bytes).unwrap()).unwrap();
        let hash = run_hash(&spec, &record.key);
        assert!(index.contains(&hash));
        if i == 4 {
            let e = &mut record.epochs[1];
            e.positioning_error = f64::from_bits(e.positioning_error.to_bits() + 1);
        }
        runs.push(ArchivedRun {
            run_hash: hash,
            record,
        });
    }
    Archive::write_batch(&tampered, "fig-nao2", "quick", "test", runs).unwrap();
    let out = xtask()
        .args([
            "reproduce",
            SPEC,
            "--scale",
            "quick",
            "--verify",
            "9",
            "--results",
        ])
        .arg(scratch.path().join("r3"))
        .arg("--archive")
        .arg(&tampered)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains("epoch 2 differs"), "{log}");
    assert!(
        !scratch.path().join("r3/fig-nao2").exists(),
        "nothing trained or taken"
    );
    // --verify 1 finds it with a seed whose draw is that run (any seed of any L can be drawn).
    let victim = parse_run_file(std::str::from_utf8(&reference[4].1).unwrap()).unwrap();
    let keys =
        feedfreq_bench_harness::runner::archived_runs(&spec, &Archive::open(&tampered).unwrap());
    let seed = (0..1000u64)
        .find(|&s| feedfreq_bench_harness::archive::sample(&keys, 1, s)[0] == victim.key)
        .unwrap();
    let verify = |n: &str, seed: u64| {
        xtask()
            .args([
                "reproduce",
                SPEC,
                "--scale",
                "quick",
                "--jobs",
                "100000",
                "--verify",
                n,
            ])
            .args(["--verify-seed", &seed.to_string(), "--results"])
            .arg(scratch.path().join("r5"))
            .arg("--archive")
            .arg(&tampered)
            .output()
            .unwrap()
    };
    let out = verify("1", seed);
    assert!(!out.status.success());
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(log.contains(&format!("--verify-seed {seed}")), "{log}");
    assert!(
        log.contains(&format!("NOT REPRODUCED {}", victim.key)),
        "{log}"
    );
    // 0 and more than archived are refused before anything trains.
    for (n, says) in [
        ("0", "0 retrains nothing"),
        ("10", "holds 9 of fig-nao2's runs"),
    ] {
        let out = verify(n, 1);
        assert!(!out.status.success());
        let log = String::from_utf8_lossy(&out.stderr);
        assert!(log.contains(says), "{log}");
        assert!(!log.contains("verified"), "{log}");
    }

    // A batch of another numerics version is listed, never used: everything trains.
    let stale = scratch.path().join("stale");
    let header = BatchHeader {
        format: FORMAT.into(),
        format_version: FORMAT_VERSION,
        numerics: feedfreq_bench_harness::NUMERICS_VERSION + 1,
        spec: "fig-nao2".into(),
        scale: "quick".into(),
        commit: "test".into(),
        runs: 0,
        columns: Vec::new(),
        digest: None,
    };
    std::fs::create_dir_all(stale.join("fig-nao2")).unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut gz, serde_json::to_string(&header).unwrap().as_bytes()).unwrap();
    std::fs::write(
        stale.join("fig-nao2/quick-1.columns.gz"),
        gz.finish().unwrap(),
    )
    .unwrap();
    assert_eq!(
        quick_sources(&scratch.path().join("r4"), &stale, &[]),
        (0, 0, 0, 9)
    );
}

/// One epoch value of an archived run changed and the batch re-gzipped: `--no-train` fails
/// naming the batch and the run, a normal run trains that run into the results folder (bit for
/// bit what the archive held before) and says so, and takes the others.
#[test]
fn a_tampered_archive_batch_is_refused_by_no_train_and_retrained_otherwise() {
    let scratch = Scratch::new("tampered-batch");
    let (trained, archive) = (
        scratch.path().join("trained"),
        scratch.path().join("archive"),
    );
    quick(&trained, &scratch.path().join("none"), &[]);
    let reference = run_files(&trained);
    add(&trained, &archive);
    let batch = archive.join("fig-nao2/quick-1.columns.gz");

    // An unlisted copy of the batch: its runs are the listed batch's, so nothing is damaged,
    // and `archive list` still names it as ignored and fails.
    let copy = archive.join("fig-nao2/quick-2.columns.gz");
    std::fs::copy(&batch, &copy).unwrap();
    let out = xtask()
        .args(["archive", "list", "--archive"])
        .arg(&archive)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let ignored: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("ignored: "))
        .collect();
    assert_eq!(ignored.len(), 1, "{stdout}");
    assert!(
        ignored[0].contains("quick-2.columns.gz: 9 runs, none used")
            && ignored[0].contains("is not listed in"),
        "{stdout}"
    );
    assert!(!stdout.contains("damaged: "), "{stdout}");
    std::fs::remove_file(&copy).unwrap();

    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::GzDecoder::new(std::fs::File::open(&batch).unwrap()),
        &mut bytes,
    )
    .unwrap();
    // The last byte of the column section: the highest byte of the last run's last value.
    *bytes.last_mut().unwrap() ^= 0x40;
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    std::io::Write::write_all(&mut gz, &bytes).unwrap();
    std::fs::write(&batch, gz.finish().unwrap()).unwrap();

    let out = xtask()
        .args([
            "reproduce",
            SPEC,
            "--scale",
            "quick",
            "--no-train",
            "--archive",
        ])
        .arg(&archive)
        .arg("--results")
        .arg(scratch.path().join("r1"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        log.contains("quick-1.columns.gz") && log.contains("does not match its digest"),
        "{log}"
    );
    assert!(log.contains("1 of 9 runs"), "{log}");

    let results = scratch.path().join("r2");
    let mut args = vec!["--scale", "quick", "--jobs", "2", "--archive"];
    args.push(archive.to_str().unwrap());
    let report = reproduce_report(&root().join(SPEC), &results, &args);
    assert_eq!(sources(&report), (0, 0, 8, 1), "{report}");
    assert_eq!(
        report["not_taken"].as_array().map(Vec::len),
        Some(1),
        "{report}"
    );
    assert_eq!(run_files(&results), reference);
    let out = xtask()
        .args([
            "reproduce",
            SPEC,
            "--scale",
            "quick",
            "--status",
            "--archive",
        ])
        .arg(&archive)
        .arg("--results")
        .arg(scratch.path().join("r3"))
        .output()
        .unwrap();
    let status = String::from_utf8_lossy(&out.stdout);
    assert!(
        status.contains("8 in the archive") && status.contains("1 to train"),
        "{status}"
    );
    assert!(status.contains("not taken: archived run"), "{status}");
}

#[test]
fn a_damaged_run_file_is_set_aside_and_retrained() {
    let scratch = Scratch::new("damaged");
    let (results, archive) = (scratch.path().join("r"), scratch.path().join("none"));
    quick(&results, &archive, &[]);
    let reference = run_files(&results);
    let victim = results.join("fig-nao2/quick").join(&reference[3].0);
    std::fs::write(&victim, "{\"broken\": ").unwrap();
    let mut args = vec!["--scale", "quick", "--jobs", "2", "--archive"];
    args.push(archive.to_str().unwrap());
    let report = reproduce_report(&root().join(SPEC), &results, &args);
    // Its identical copy in shared-runs/ replaces it.
    assert_eq!(sources(&report), (8, 1, 0, 0));
    assert_eq!(
        report["rejected"].as_array().map(Vec::len),
        Some(1),
        "{report}"
    );
    // The run is back, bit for bit, and the damaged file is kept beside it.
    assert_eq!(std::fs::read(&victim).unwrap(), reference[3].1);
    let kept: Vec<_> = files(victim.parent().unwrap())
        .into_iter()
        .filter(|(p, _)| p.to_string_lossy().contains(".rejected-"))
        .collect();
    assert_eq!(kept.len(), 1);
    assert_eq!(kept[0].1, b"{\"broken\": ");

    // One epoch's failure rate raised in the file, which still parses to possible values:
    // `--status` counts it as damaged, the run is set aside and taken again (bit for bit), and
    // the table is the one before the edit.
    let table = results.join("fig-nao2/quick/fig-nao2.csv");
    let table_before = std::fs::read(&table).unwrap();
    let text = String::from_utf8(reference[3].1.clone()).unwrap();
    let mut record = feedfreq_bench_harness::store::parse_run_file(&text).unwrap();
    record.epochs[0].failure_rate = (record.epochs[0].failure_rate + 0.25).min(1.0);
    let digest_at = text.rfind(",\"digest\":").unwrap();
    let edited = format!(
        "{}{}",
        serde_json::to_string(&record)
            .unwrap()
            .trim_end_matches('}'),
        &text[digest_at..]
    );
    assert_ne!(edited, text);
    std::fs::write(&victim, &edited).unwrap();
    let status = run_ok(
        xtask()
            .args([
                "reproduce",
                SPEC,
                "--status",
                "--scale",
                "quick",
                "--archive",
            ])
            .arg(&archive)
            .arg("--results")
            .arg(&results),
    );
    let status = String::from_utf8_lossy(&status.stdout);
    assert!(status.contains("8 finished, 1 damaged"), "{status}");
    let report = reproduce_report(&root().join(SPEC), &results, &args);
    assert_eq!(sources(&report), (8, 1, 0, 0), "{report}");
    assert_eq!(std::fs::read(&victim).unwrap(), reference[3].1);
    assert_eq!(std::fs::read(&table).unwrap(), table_before);

    // One byte that is not UTF-8: set aside too (not an error on every rerun).
    std::fs::write(&victim, b"{\"spec\": \"\xff\"}").unwrap();
    let report = reproduce_report(&root().join(SPEC), &results, &args);
    assert_eq!(sources(&report), (8, 1, 0, 0), "{report}");
    assert_eq!(std::fs::read(&victim).unwrap(), reference[3].1);

    // An unreadable copy in shared-runs/ (here a folder under its name) does not stop a grid
    // under --no-reuse, which never reads it; with reuse it is set aside and the run trains.
    let spec = Spec::load(&root().join(SPEC), Scale::Quick, &root()).unwrap();
    let record = parse_run_file(std::str::from_utf8(&reference[3].1).unwrap()).unwrap();
    let shared = results.join(format!("shared-runs/{}.json", run_hash(&spec, &record.key)));
    std::fs::remove_file(&shared).unwrap();
    std::fs::create_dir_all(&shared).unwrap();
    std::fs::remove_file(&victim).unwrap();
    let mut no_reuse = args.clone();
    no_reuse.push("--no-reuse");
    let report = reproduce_report(&root().join(SPEC), &results, &no_reuse);
    assert_eq!(sources(&report), (8, 0, 0, 1), "{report}");
    std::fs::remove_file(&victim).unwrap();
    let report = reproduce_report(&root().join(SPEC), &results, &args);
    assert_eq!(sources(&report), (8, 0, 0, 1), "{report}");
    assert_eq!(
        report["not_taken"].as_array().map(Vec::len),
        Some(1),
        "{report}"
    );
    assert_eq!(std::fs::read(&victim).unwrap(), reference[3].1);
}

/// The committed archive is the study's data release: every CI run retrains two of its cheap
/// paper-scale runs and fails unless they come out bit for bit, so a change that moves a bit of
/// the learner without a numerics bump cannot land.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_committed_archive_reproduces_bit_for_bit() {
    let archive = Archive::open(&root().join("archive")).unwrap();
    let scratch = Scratch::new("committed");
    for spec in ["fig-nao2", "fig-kuka2"] {
        let held = archive
            .batches()
            .iter()
            .filter(|b| b.header.spec == spec && b.header.scale == "paper")
            .map(|b| b.header.runs)
            .sum::<usize>();
        assert_eq!(
            held, 220,
            "{spec}: the archive should hold its whole paper-scale grid"
        );
        let report = reproduce_report(
            Path::new(spec),
            scratch.path(),
            &["--verify", "2", "--jobs", "2"],
        );
        assert_eq!(sources(&report), (0, 0, 220, 0), "{spec}");
    }
}

/// The data release is complete: every target of `reproduce all` finds each of its paper-scale
/// runs in the committed archive, so on a fresh clone the whole study trains nothing. A new
/// target lands together with its archived runs.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn every_paper_scale_target_is_archived() {
    let scratch = Scratch::new("all-status");
    let out = run_ok(
        xtask()
            .args(["reproduce", "all", "--status", "--results"])
            .arg(scratch.path()),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Per spec: "... N runs, F finished, D damaged (...), S in shared-runs, A in the archive (...), T to train".
    let specs: Vec<(u64, u64)> = stdout
        .lines()
        .filter(|l| l.contains(" in the archive ("))
        .map(|l| {
            let number_before = |word: &str| -> u64 {
                let head = &l[..l.find(word).unwrap()];
                head.rsplit(' ').next().unwrap().parse().unwrap()
            };
            (number_before(" runs,"), number_before(" in the archive"))
        })
        .collect();
    assert!(specs.len() >= 12, "{stdout}");
    for (line, (runs, archived)) in stdout
        .lines()
        .filter(|l| l.contains(" in the archive ("))
        .zip(&specs)
    {
        assert_eq!(runs, archived, "{line}");
    }
    let last = stdout.lines().last().unwrap();
    assert!(last.ends_with(", 0 runs to train"), "{stdout}");
}
