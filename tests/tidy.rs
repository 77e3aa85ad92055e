//! Tidy checks that keep the docs true to the code (in the manner of rust-analyzer's tidy test):
//! every Rust file opens with a `//!` module doc, every repository path the docs and doc
//! comments cite exists, the dependency sentences of docs/ARCHITECTURE.md are the
//! `feedfreq-*` dependencies the Cargo.toml files declare, and nothing is dated by counted work
//! periods (a commit, a numerics version or a spec says when instead).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Files under `dir` (recursively) whose name ends in `suffix`, skipping build outputs and
/// results.
fn files(dir: &Path, suffix: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !matches!(name.as_str(), "target" | "results" | ".git" | "__pycache__") {
                files(&path, suffix, out);
            }
        } else if name.ends_with(suffix) {
            out.push(path);
        }
    }
}

fn rust_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for dir in ["crates", "xtask", "tests"] {
        files(&root().join(dir), ".rs", &mut out);
    }
    out.sort();
    assert!(out.len() > 50, "found only {} Rust files", out.len());
    out
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

#[test]
fn every_rust_file_opens_with_a_module_doc() {
    let missing: Vec<String> = rust_files()
        .into_iter()
        .filter(|f| !std::fs::read_to_string(f).unwrap().starts_with("//!"))
        .map(|f| relative(&f))
        .collect();
    assert!(missing.is_empty(), "no `//!` module doc: {missing:?}");
}

/// Folders a cited path may start with.
const TOP: [&str; 8] = [
    "crates/",
    "experiments/",
    "docs/",
    "tests/",
    "xtask/",
    "archive/",
    "examples/",
    ".ci/",
];

/// Repository paths cited between backticks in `text`: tokens starting with one of [`TOP`] and
/// holding no placeholder (`<spec>`), glob or option syntax. Another repository's paths are
/// cited as `owner/name:path` and so not checked.
fn cited_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, chunk) in text.split('`').enumerate() {
        if i % 2 == 0 {
            continue;
        }
        let token = chunk.split_whitespace().next().unwrap_or("");
        let token = token.split(':').next().unwrap_or("");
        let token = token.trim_end_matches([',', '.', ')']);
        if !TOP.iter().any(|t| token.starts_with(t)) {
            continue;
        }
        if token.contains(['<', '>', '*', '{', '}', '[', '|', '…', '$']) || token.contains("...")
        {
            continue;
        }
        out.push(token.to_owned());
    }
    out
}

#[test]
fn every_path_the_docs_cite_exists() {
    let mut sources = vec![root().join("README.md")];
    files(&root().join("docs"), ".md", &mut sources);
    sources.extend(rust_files());
    let mut missing = BTreeMap::<String, BTreeSet<String>>::new();
    let mut cited = 0;
    for source in &sources {
        let text = std::fs::read_to_string(source).unwrap();
        // In Rust files only the doc comments count.
        let text: String = if source.extension().is_some_and(|e| e == "rs") {
            text.lines()
                .map(str::trim_start)
                .filter(|l| l.starts_with("//!") || l.starts_with("///"))
                .map(|l| format!("{l}\n"))
                .collect()
        } else {
            text
        };
        // A crate's files may cite paths relative to the crate (`tests/data/`).
        let krate = source
            .strip_prefix(root().join("crates"))
            .ok()
            .and_then(|p| p.components().next())
            .map(|c| root().join("crates").join(c.as_os_str()));
        for path in cited_paths(&text) {
            cited += 1;
            let exists = root().join(&path).exists()
                || krate.as_ref().is_some_and(|k| k.join(&path).exists());
            if !exists {
                missing.entry(relative(source)).or_default().insert(path);
            }
        }
    }
    assert!(
        cited > 50,
        "found only {cited} cited paths: is the scan broken?"
    );
    assert!(
        missing.is_empty(),
        "cited paths that do not exist: {missing:#?}"
    );
}

/// `feedfreq-*` dependencies of a crate's `[dependencies]` table, by short name.
fn declared(manifest: &Path) -> BTreeSet<String> {
    let doc: toml::Table = std::fs::read_to_string(manifest).unwrap().parse().unwrap();
    doc.get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| {
            d.keys()
                .filter_map(|k| k.strip_prefix("feedfreq-"))
                .map(str::to_owned)
                .collect()
        })
        .unwrap_or_default()
}

/// "a, b and c" → {a, b, c}.
fn names(list: &str) -> BTreeSet<String> {
    list.replace(" and ", ", ")
        .split(',')
        .map(|s| s.trim().trim_matches('`').to_owned())
        .filter(|s| !s.is_empty())
        .collect()
}

#[test]
fn architecture_states_the_dependencies_the_manifests_declare() {
    let text = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let start = text
        .find("Dependencies point one way:")
        .expect("ARCHITECTURE.md has the paragraph `Dependencies point one way:`");
    let paragraph: String = text[start..]
        .split("\n\n")
        .next()
        .unwrap()
        .replace('\n', " ");
    let body = paragraph["Dependencies point one way:".len()..].to_owned();
    let mut stated = BTreeMap::<String, BTreeSet<String>>::new();
    for clause in body.split(';') {
        let clause = clause.trim();
        if let Some(list) = clause.strip_suffix("depend on nothing of ours") {
            for name in names(list) {
                stated.insert(name, BTreeSet::new());
            }
        } else if let Some((who, deps)) = clause.split_once(" uses ") {
            let deps = deps.split(" and nothing uses it").next().unwrap();
            let deps = deps.split(" (").next().unwrap().trim_end_matches('.');
            let who = who.trim().trim_matches('`').trim_start_matches("crates/");
            stated.insert(who.to_owned(), names(deps));
        }
    }
    let mut actual = BTreeMap::new();
    for dir in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = dir.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        actual.insert(name, declared(&dir.join("Cargo.toml")));
    }
    let all: BTreeSet<String> = actual.keys().cloned().collect();
    actual.insert("xtask".into(), declared(&root().join("xtask/Cargo.toml")));
    // "xtask uses all" names the library crates the workspace builds (not the Python one).
    if stated.get("xtask").is_some_and(|s| s.contains("all")) {
        let workspace: BTreeSet<String> = all.iter().filter(|c| *c != "py").cloned().collect();
        stated.insert("xtask".into(), workspace);
    }
    assert_eq!(
        stated, actual,
        "docs/ARCHITECTURE.md \"Dependencies point one way\" (left) vs the Cargo.toml files (right)"
    );
}

/// Every figure in docs/figures has a source in its manifest (`cargo xtask figures`), every
/// manifest entry is a figure there, and every figure the docs show is one of them.
#[test]
fn every_figure_of_the_docs_has_its_source_in_the_figure_manifest() {
    let dir = root().join("docs/figures");
    let manifest: toml::Table = std::fs::read_to_string(dir.join("figures.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let listed: BTreeSet<String> = manifest["figure"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["file"].as_str().unwrap().to_owned())
        .collect();
    let mut svgs = Vec::new();
    files(&dir, ".svg", &mut svgs);
    let present: BTreeSet<String> = svgs
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(listed, present, "docs/figures and figures.toml disagree");
    let mut docs = vec![root().join("README.md")];
    files(&root().join("docs"), ".md", &mut docs);
    let mut shown = BTreeSet::new();
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        for (i, _) in text.match_indices("figures/") {
            let rest = &text[i + "figures/".len()..];
            if let Some(end) = rest.find(".svg") {
                let name = &rest[..end + 4];
                if !name.contains(['/', ' ', ')', '(']) {
                    shown.insert(name.to_owned());
                }
            }
        }
    }
    assert!(
        shown.len() > 10,
        "found only {} figures shown: is the scan broken?",
        shown.len()
    );
    let unlisted: Vec<&String> = shown.difference(&listed).collect();
    assert!(
        unlisted.is_empty(),
        "figures shown in the docs but not in figures.toml: {unlisted:?}"
    );
}

/// The project's text files: docs, specs and hyperparameter files, code, scripts, CI.
fn text_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    for suffix in [".md", ".toml", ".rs", ".py", ".sh"] {
        files(&root(), suffix, &mut out);
    }
    for entry in std::fs::read_dir(root().join(".ci")).unwrap() {
        out.push(entry.unwrap().path());
    }
    out.retain(|p| !relative(p).starts_with("archive/"));
    out.sort();
    out
}

/// Whether `line` dates something by a counted work period: the word "session" (but for a Unix
/// session or pytest's fixture scope), "work period", or an ordinal from the eleventh up (the
/// counting of work periods; no threshold, epoch or L of the study is counted so far).
fn diary_dating(line: &str) -> Option<String> {
    let lower = line.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_alphanumeric() && c != '-')
        .filter(|w| !w.is_empty())
        .collect();
    let unix = lower.contains("unix session") || lower.contains("setsid");
    let pytest = lower.contains("scope=\"session\"");
    if !unix && !pytest && words.iter().any(|w| matches!(*w, "session" | "sessions")) {
        return Some("session".into());
    }
    if lower.contains("work period") {
        return Some("work period".into());
    }
    const ORDINALS: [&str; 10] = [
        "eleventh",
        "twelfth",
        "thirteenth",
        "fourteenth",
        "fifteenth",
        "sixteenth",
        "seventeenth",
        "eighteenth",
        "nineteenth",
        "twentieth",
    ];
    words
        .iter()
        .find(|w| {
            ORDINALS.contains(w)
                || w.starts_with("twenty-")
                    && ["first", "second", "third", "th"]
                        .iter()
                        .any(|end| w.ends_with(end))
        })
        .map(|w| (*w).to_owned())
}

#[test]
fn nothing_is_dated_by_counted_work_periods() {
    let files = text_files();
    assert!(files.len() > 100, "found only {} text files", files.len());
    let mut found = Vec::new();
    for path in files {
        // This file names what it forbids.
        if relative(&path) == "tests/tidy.rs" {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        for (i, line) in text.lines().enumerate() {
            if let Some(word) = diary_dating(line) {
                found.push(format!("{}:{}: \"{word}\"", relative(&path), i + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "dated by counted work periods (cite a commit, a numerics version or a spec instead):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_diary_rule_catches_counted_periods_and_spares_unix_sessions() {
    assert!(diary_dating("trained in the ninth session").is_some());
    assert!(diary_dating("since the eighteenth, all runs").is_some());
    assert!(diary_dating("archived in the twenty-first").is_some());
    assert!(diary_dating("over two sessions").is_some());
    assert!(diary_dating("a job in its own Unix session (`setsid`)").is_none());
    assert!(diary_dating("@pytest.fixture(scope=\"session\")").is_none());
    assert!(diary_dating("the second threshold of the twenty agents").is_none());
    assert!(diary_dating("twenty-eight condition-thresholds").is_none());
}

/// The reason every archive-tier test carries, which `cargo xtask check` runs.
const ARCHIVE_TIER: &str = "#[ignore = \"archive tier: cargo xtask check\"]";

/// Every ignored test of the workspace is an archive-tier test, which `cargo xtask check` (and
/// so CI) runs: a test ignored for any other reason would run nowhere. And docs/TESTING.md's
/// table of the archive tier names exactly those tests, so the document says where each check
/// runs.
#[test]
fn every_ignored_test_is_in_the_archive_tier_and_listed_in_the_testing_document() {
    let mut tier = BTreeSet::new();
    for file in rust_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let line = line.trim();
            if !line.starts_with("#[ignore") {
                continue;
            }
            assert_eq!(
                line,
                ARCHIVE_TIER,
                "{}:{}: an ignored test outside the archive tier runs nowhere",
                relative(&file),
                i + 1
            );
            let name = lines[i + 1..]
                .iter()
                .find_map(|l| l.trim().strip_prefix("fn "))
                .and_then(|l| l.split('(').next())
                .unwrap_or_else(|| panic!("{}:{}: no fn after #[ignore]", relative(&file), i + 1));
            let module = file.file_stem().unwrap().to_string_lossy();
            tier.insert(format!("{module}::{name}"));
        }
    }
    assert!(!tier.is_empty());
    let doc = std::fs::read_to_string(root().join("docs/TESTING.md")).unwrap();
    let listed: BTreeSet<String> = doc
        .lines()
        .skip_while(|l| l.trim() != "<!-- archive tier -->")
        .skip(3)
        .take_while(|l| l.starts_with('|'))
        .filter_map(|l| l.split('|').nth(1))
        .map(|c| c.trim().trim_matches('`').to_owned())
        .collect();
    assert_eq!(
        listed, tier,
        "docs/TESTING.md's archive-tier table (left) vs the tests marked {ARCHIVE_TIER} (right)"
    );
}
