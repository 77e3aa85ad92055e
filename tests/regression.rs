//! CI regression of effect sizes: the quick scale of `tests/regression.toml` (NAO 2 DoF, 10
//! agents, L in {0, 0.5, 0.99}, 10 epochs) end to end through `cargo xtask reproduce`, compared
//! with `tests/golden/regression.csv` (rewritten only by `cargo xtask bless`).
//!
//! Tolerances: runs are bit-identical on one build and machine, so the bands only absorb
//! floating-point differences between platforms: each effect within ±2 percentage points, each
//! reference step count within 5 %, each p-value within a factor of 10^0.5, the same rows, the
//! same cells present, and the significance and detrimental markers exactly.
//!
//! On the real study: the paper-scale effect tables of the fully archived figures (`archive/`),
//! analysed from their records (no training, seconds), compared byte for byte with
//! `tests/golden/paper/` (exact: the records are the numbers; `cargo xtask bless` rewrites them).

use crate::common::*;

fn parse(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

fn num(s: &str) -> Option<f64> {
    s.parse().ok()
}

#[test]
fn effect_sizes_stay_in_their_bands() {
    let scratch = Scratch::new("regression");
    run_ok(
        xtask()
            .args([
                "reproduce",
                "tests/regression.toml",
                "--scale",
                "quick",
                "--jobs",
                "2",
                "--results",
            ])
            .arg(scratch.path()),
    );
    let got =
        std::fs::read_to_string(scratch.path().join("regression/quick/regression.csv")).unwrap();
    let want = std::fs::read_to_string(root().join("tests/golden/regression.csv")).unwrap();
    let (got, want) = (parse(&got), parse(&want));
    assert_eq!(
        got.len(),
        want.len(),
        "rows differ:\n{got:?}\nvs golden\n{want:?}"
    );
    for (g, w) in got.iter().zip(&want) {
        let row = format!("{g:?} vs golden {w:?}");
        assert_eq!(&g[..2], &w[..2], "condition/threshold: {row}");
        assert_eq!(g[3], w[3], "L: {row}");
        match (num(&g[2]), num(&w[2])) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 0.05 * b, "reference steps: {row}"),
            (a, b) => assert_eq!(a.is_some(), b.is_some(), "reached: {row}"),
        }
        // A cell present on one side only is a failure, not a skip.
        match (num(&g[4]), num(&w[4])) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 2.0, "effect: {row}"),
            (a, b) => assert_eq!(
                a.is_some(),
                b.is_some(),
                "effect present on one side: {row}"
            ),
        }
        match (num(&g[5]), num(&w[5])) {
            (Some(a), Some(b)) => assert!((a.log10() - b.log10()).abs() <= 0.5, "p-value: {row}"),
            (a, b) => assert_eq!(
                a.is_some(),
                b.is_some(),
                "p-value present on one side: {row}"
            ),
        }
        // The markers exactly: a significance flip inside the p band still fails.
        assert_eq!(g[6..], w[6..], "significance / detrimental markers: {row}");
    }
}

/// The archived paper-scale specs whose effect tables are pinned, with their run counts: Table 3
/// itself, whose 1,100 runs are the five `fig-<condition>` grids (shared by run hash), so one
/// golden file pins every condition's table.
pub const PAPER_GOLDEN: [(&str, u64); 1] = [("table3", 1100)];

#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_archived_study_gives_the_golden_paper_scale_tables() {
    // `cargo xtask bless` rewrites every file of tests/golden/paper: they are this list.
    let mut files: Vec<String> = std::fs::read_dir(root().join("tests/golden/paper"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut want: Vec<String> = PAPER_GOLDEN
        .iter()
        .map(|(s, _)| format!("{s}.csv"))
        .collect();
    want.sort();
    assert_eq!(files, want, "tests/golden/paper against PAPER_GOLDEN");
    let scratch = Scratch::new("paper-golden");
    for (spec, runs) in PAPER_GOLDEN {
        let path = root().join(format!("experiments/{spec}.toml"));
        let report = reproduce_report(&path, scratch.path(), &["--jobs", "2"]);
        let (_, _, archived, trained) = sources(&report);
        assert_eq!((archived, trained), (runs, 0), "{spec}: {report}");
        let got = std::fs::read_to_string(scratch.path().join(format!("{spec}/paper/{spec}.csv")))
            .unwrap();
        let want =
            std::fs::read_to_string(root().join(format!("tests/golden/paper/{spec}.csv"))).unwrap();
        assert_eq!(got, want, "{spec}: the paper-scale effect table moved");
    }
}

/// The Python study's test grid (crates/py/tests/data/study-nao2.toml): what `cargo xtask
/// reproduce` writes for it is `tests/golden/study-nao2/`, which the pytest suite compares
/// `feedfreq.Study`'s files with, byte for byte (`cargo xtask bless` rewrites it).
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn python_studys_golden_is_the_clis() {
    let scratch = Scratch::new("python-study");
    let spec = root().join("crates/py/tests/data/study-nao2.toml");
    let report = reproduce_report(&spec, scratch.path(), &["--jobs", "2"]);
    let (_, _, archived, trained) = sources(&report);
    assert_eq!((archived, trained), (0, 4), "{report}");
    for file in [
        "study-nao2.csv",
        "study-nao2.md",
        "study-nao2-divergence.md",
        "runs.csv",
    ] {
        let got = std::fs::read(scratch.path().join("study-nao2/paper").join(file)).unwrap();
        let want = std::fs::read(root().join("tests/golden/study-nao2").join(file))
            .unwrap_or_else(|e| panic!("tests/golden/study-nao2/{file}: {e}"));
        assert!(
            got == want,
            "{file}: the CLI's output moved from the golden file"
        );
    }
}

/// `cargo xtask moves`: what re-reading fig-nao2's archived runs with free corrections moves
/// against Table 3, the count docs/FIDELITY.md's remaining disagreements cite (8 → 25 agreeing
/// cells, 18 gained and 1 lost; the 10 % row from L = 0.5 and the whole 5 % row come to agree).
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn moves_counts_the_cells_a_change_turns_against_the_paper() {
    let scratch = Scratch::new("moves");
    let out = crate::common::xtask()
        .args([
            "moves",
            "fig-nao2",
            "experiments/step-axis/fig-nao2-kept.toml",
            "--from-archive",
        ])
        .arg("--results")
        .arg(scratch.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.starts_with(
            "fig-nao2-kept against fig-nao2, cell by cell against Table 3: 50 cells in both, \
             agreeing 8 → 25 (18 gained, 1 lost)."
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("| only_paper | 16 | 0 | 21 | 0 | 0 | 0 |"),
        "{stdout}"
    );
    assert!(
        stdout.contains("| nao2 | 5 | 0.9 | opposite_sign | same_sign |"),
        "{stdout}"
    );
    // Unpairable grids are refused, not compared.
    let out = crate::common::xtask()
        .args(["moves", "fig-nao2", "fig-kuka2"])
        .arg("--results")
        .arg(scratch.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("fig-kuka2-vs-paper.csv"), "{stderr}");
}

/// The figures in docs/ are this code's drawing of the archived runs (`cargo xtask figures`
/// rewrites them; its manifest says where each comes from): checked for the cheap specs, a
/// few seconds each, so that a change to the analysis or the plots that moves a documented
/// figure cannot land without the figure. All of them (`cargo xtask figures --check`) take
/// about two minutes in the release build.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_docs_figures_are_the_archived_runs_drawn_by_this_code() {
    let scratch = Scratch::new("figures");
    let out = crate::common::xtask()
        .args([
            "figures",
            "--check",
            "--spec",
            "fig-nao2",
            "--spec",
            "fig-kuka2",
        ])
        .arg("--results")
        .arg(scratch.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("7 figures compared; 0 specs skipped"),
        "{stderr}"
    );
}

#[test]
fn figures_refuse_what_the_archive_cannot_give_and_say_which_runs_lack() {
    let scratch = Scratch::new("figures-missing");
    // A manifest naming a spec of which nothing is archived (fig-nao2 on another dataset
    // seed, so no run hash can be in the archive whatever it holds): skipped, named, exit
    // non-zero, and the documented figure is not touched.
    let fig_nao2 = std::fs::read_to_string(root().join("experiments/fig-nao2.toml")).unwrap();
    let unarchived = fig_nao2
        .replace("name = \"fig-nao2\"", "name = \"fig-nao2-unarchived\"")
        .replace("dataset_seed = 0", "dataset_seed = 987654321");
    assert_ne!(unarchived, fig_nao2);
    let spec = scratch.path().join("fig-nao2-unarchived.toml");
    std::fs::write(&spec, unarchived).unwrap();
    let manifest = scratch.path().join("figures.toml");
    std::fs::write(
        &manifest,
        format!(
            "[[figure]]\nfile = \"x.svg\"\nspec = {:?}\n",
            spec.display().to_string()
        ),
    )
    .unwrap();
    let out = crate::common::xtask()
        .args(["figures"])
        .arg("--manifest")
        .arg(&manifest)
        .arg("--results")
        .arg(scratch.path().join("results"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("--no-train: 220 of 220 runs of fig-nao2-unarchived are neither finished")
            && stderr.contains("nao2 L=0 (20)")
            && stderr.contains("1 specs could not be regenerated from the archive"),
        "{stderr}"
    );
    assert!(!scratch.path().join("x.svg").exists());
    // A malformed manifest names the file and what is allowed.
    std::fs::write(
        &manifest,
        "[[figure]]\nfile = \"a/x.png\"\nspec = \"fig-nao2\"\n",
    )
    .unwrap();
    let out = crate::common::xtask()
        .args(["figures", "--check"])
        .arg("--manifest")
        .arg(&manifest)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && stderr.contains("figures.toml: figure file \"a/x.png\" is not a plain .svg name"),
        "{stderr}"
    );
}

/// The first number after `prefix` in `text`.
fn number_after(text: &str, prefix: &str) -> Option<usize> {
    let rest = &text[text.find(prefix)? + prefix.len()..];
    let digits: String = rest
        .trim_start()
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().ok()
}

/// README's opening states the agreement `cargo xtask reproduce table3` prints (computed from
/// the archived runs here) and the conclusion counts of docs/RESULTS.md (which `cargo xtask
/// docs --check` holds to the archive in CI).
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_readme_states_the_verdict_the_code_computes() {
    let scratch = Scratch::new("readme-verdict");
    let out = run_ok(
        xtask()
            .args(["reproduce", "table3", "--no-train", "--results"])
            .arg(scratch.path()),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("in total:"))
        .unwrap_or_else(|| panic!("no total line in:\n{stdout}"));
    let agree = number_after(line, "in total:").expect("a count");
    let cells = number_after(line, "of").expect("a total");
    // One verdict line per conclusion the table can decide, in the paper's order.
    let verdicts: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("conclusion C"))
        .collect();
    assert_eq!(verdicts.len(), 10, "{stdout}");
    assert!(verdicts[0].starts_with("conclusion C1 ("), "{stdout}");
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let opening = &readme[..readme.find("## ").unwrap()];
    assert!(
        opening.contains(&format!("**{agree} of {cells} cells**")),
        "README's opening does not say {agree} of {cells} cells"
    );
    let results = std::fs::read_to_string(root().join("docs/RESULTS.md")).unwrap();
    assert!(
        results.contains(&format!("**Table 3: {agree} of {cells} cells agree**")),
        "docs/RESULTS.md does not say {agree} of {cells}"
    );
    // "holds H, partly P, does not hold D, untested U" in RESULTS.md; "H holds …, P hold in
    // part, D does not hold and U cannot be tested" in README.
    let counts: Vec<usize> = ["holds", "partly", "does not hold", "untested"]
        .iter()
        .map(|k| {
            number_after(&results, &format!("conclusions: {k}")).or_else(|| {
                let i = results.find("conclusions: holds")?;
                number_after(&results[i..], &format!("{k} "))
            })
        })
        .map(|n| n.expect("RESULTS.md counts its conclusions"))
        .collect();
    let said = format!(
        "of its {} conclusions {} holds wherever our runs can tell, {} hold in part, {} does not \
         hold and {} cannot be tested",
        counts.iter().sum::<usize>(),
        counts[0],
        counts[1],
        counts[2],
        counts[3]
    );
    let flat = opening.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains(&said),
        "README's opening does not say: {said}"
    );
}

/// The agreement of each step-axis reading with Table 3 that docs/STEP-AXIS.md states (its
/// table "runs, step axis"), as the code computes it from the archived runs.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_step_axis_agreement_table_is_the_archives() {
    let doc = std::fs::read_to_string(root().join("docs/STEP-AXIS.md")).unwrap();
    // Row label → the specs (nao2, kuka2, kuka4, kuka7) it reads; none: not run ("—").
    let specs: [(&str, [Option<&str>; 4]); 5] = [
        (
            "default runs, `executed`",
            [
                Some("fig-nao2"),
                Some("fig-kuka2"),
                Some("fig-kuka4"),
                Some("fig-kuka7"),
            ],
        ),
        (
            "default runs, `kept`",
            [
                Some("experiments/step-axis/fig-nao2-kept.toml"),
                Some("experiments/step-axis/fig-kuka2-kept.toml"),
                Some("experiments/step-axis/fig-kuka4-kept.toml"),
                Some("experiments/step-axis/fig-kuka7-kept.toml"),
            ],
        ),
        (
            "default runs, `undo-as-step`",
            [
                Some("experiments/step-axis/fig-nao2-undo-as-step.toml"),
                Some("experiments/step-axis/fig-kuka2-undo-as-step.toml"),
                Some("experiments/step-axis/fig-kuka4-undo-as-step.toml"),
                Some("experiments/step-axis/fig-kuka7-undo-as-step.toml"),
            ],
        ),
        (
            "trained `kept`, `kept`",
            [
                Some("experiments/steps-max/fig-nao2-kept.toml"),
                Some("experiments/steps-max/fig-kuka2-kept.toml"),
                None,
                None,
            ],
        ),
        (
            "trained `undo-as-step`, `undo-as-step`",
            [
                Some("experiments/steps-max/fig-nao2-undo-as-step.toml"),
                Some("experiments/steps-max/fig-kuka2-undo-as-step.toml"),
                None,
                None,
            ],
        ),
    ];
    let scratch = Scratch::new("step-axis-doc");
    // "agree (same + neither)" and "opposite" as the terminal's total line gives them.
    let computed = |spec: Option<&str>| -> String {
        let Some(spec) = spec else {
            return "— | —".to_owned();
        };
        let out = run_ok(
            xtask()
                .args(["reproduce", spec, "--no-train", "--results"])
                .arg(scratch.path()),
        );
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with("in total:"))
            .unwrap_or_else(|| panic!("{spec}: no total in\n{stdout}"))
            .to_owned();
        let n = |prefix: &str| number_after(&line, prefix).unwrap();
        format!(
            "{} ({} + {}) | {}",
            n("in total:"),
            n("same sign"),
            n("neither significant"),
            n("opposite signs")
        )
    };
    for (label, row_specs) in specs {
        let cells: Vec<String> = row_specs.into_iter().map(computed).collect();
        let want = format!("| {label} | {} |", cells.join(" | "));
        let row = doc
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("docs/STEP-AXIS.md has no row {label}"));
        assert_eq!(row, want, "docs/STEP-AXIS.md");
    }
}

/// Every spec of `experiments/` (but the hyperparameter files, tasks, robots and benchmarks)
/// by its `name`, to the path `cargo xtask reproduce` takes.
fn specs_by_name() -> std::collections::BTreeMap<String, std::path::PathBuf> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![root().join("experiments")];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            let skip = ["hyperparams", "tasks", "robots", "bench"];
            if p.is_dir() {
                if !skip.iter().any(|s| p.ends_with(s)) {
                    stack.push(p);
                }
            } else if p.extension().is_some_and(|x| x == "toml") {
                let spec: toml::Table = toml::from_str(&std::fs::read_to_string(&p).unwrap())
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                if let Some(name) = spec.get("name").and_then(|n| n.as_str()) {
                    let rel = p.strip_prefix(root()).unwrap().to_path_buf();
                    assert!(
                        out.insert(name.to_owned(), rel).is_none(),
                        "two specs {name}"
                    );
                }
            }
        }
    }
    out
}

/// The specs whose outputs `spec`'s analysis reads from the same results folder, by name: a
/// complexity spec's `marks` (default: table3's), a schedules spec's `complexity_band`
/// (fig-complexity's).
fn spec_inputs(path: &std::path::Path) -> Vec<String> {
    let spec: toml::Table =
        toml::from_str(&std::fs::read_to_string(root().join(path)).unwrap()).unwrap();
    let kind = spec.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    match (kind, spec.get("marks")) {
        ("complexity", Some(marks)) => marks
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m.as_str().unwrap().to_owned())
            .collect(),
        ("complexity", None) => vec!["table3".to_owned()],
        ("schedules", _) if spec.contains_key("complexity_band") => {
            vec!["fig-complexity".to_owned()]
        }
        // A tasks spec analyses the learning and complexity specs its [tasks] table names.
        ("tasks", _) => ["learning", "complexity"]
            .iter()
            .flat_map(|key| spec["tasks"][key].as_array().unwrap())
            .map(|s| s.as_str().unwrap().to_owned())
            .collect(),
        _ => Vec::new(),
    }
}

/// The tables of the hand-written documents (docs/*.md but the generated RESULTS.md, the README)
/// that quote the analyses of archived runs, each marked by the line before it. After
/// `<!-- output: SPEC FILE -->` its header and every row (or every line `> LINE` of a block of
/// such lines) are lines of FILE, which `cargo xtask reproduce SPEC --no-train` writes (SPEC by
/// its `name` or path; FILE in the spec's paper-scale folder, or in its own for a table that has
/// no scale). With SPEC `*` each row's first cell names its spec in backticks, the rest of the
/// row is a line of FILE with `{spec}` read as that name, and the header is the document's own.
/// After `<!-- output: SPEC FILE | LABEL -->` each row is `` | `COLUMN` | VALUE | ``: VALUE is
/// the cell of FILE's row LABEL under the heading COLUMN, in whichever of its tables has that
/// column. A number of such a table cannot outlive the archive or the analysis that gave it.
/// Before the quotes, docs/RESULTS.md is checked (`cargo xtask docs --check`), into the same
/// folder: the quoted specs it did not analyse are analysed once each, by depth of what they
/// read, on parallel threads.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_results_document_and_the_quoted_tables_are_the_archives() {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::PathBuf;
    let specs = specs_by_name();
    let scratch = Scratch::new("doc-tables");
    // docs/RESULTS.md first (`cargo xtask docs` rewrites it): a change to a check, the analysis
    // or the archive that moves a number of it cannot land without the document. Its analyses
    // of every spec, into this folder, are the quoted tables' too.
    let out = xtask()
        .args(["docs", "--check", "--results"])
        .arg(scratch.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("is the archive's verdict"), "{stderr}");
    // A spec as a marker or a row names it (a `name` or a path) → its path and `name`.
    let resolve = |spec: &str| -> (PathBuf, String) {
        let path = if spec.ends_with(".toml") {
            PathBuf::from(spec)
        } else {
            specs
                .get(spec)
                .unwrap_or_else(|| panic!("no spec named {spec} in experiments/"))
                .clone()
        };
        let table: toml::Table =
            toml::from_str(&std::fs::read_to_string(root().join(&path)).unwrap()).unwrap();
        (path, table["name"].as_str().unwrap().to_owned())
    };
    let cells = |line: &str| -> Vec<String> {
        line.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_owned())
            .collect()
    };

    // 1. The quoted tables: where, which spec's file, the label (if any) and the rows.
    struct Quote {
        where_: String,
        spec: String,
        file: String,
        label: Option<String>,
        rows: Vec<String>,
    }
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md") && !p.ends_with("RESULTS.md"))
        .collect();
    docs.push(root().join("README.md"));
    docs.sort();
    let mut quotes = Vec::new();
    for doc in docs {
        let text = std::fs::read_to_string(&doc).unwrap();
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(marker) = line
                .strip_prefix("<!-- output:")
                .and_then(|m| m.strip_suffix("-->"))
            else {
                continue;
            };
            let where_ = format!("{}:{}", doc.display(), i + 1);
            let (marker, label) = match marker.split_once('|') {
                Some((m, l)) => (m, Some(l.trim().to_owned())),
                None => (marker, None),
            };
            let [spec, file] = marker.split_whitespace().collect::<Vec<_>>()[..] else {
                panic!("{where_}: want <!-- output: SPEC FILE [| LABEL] -->");
            };
            // A block of quoted lines (`> LINE`, each a line of FILE), or a table.
            let said: Vec<String> = lines[i + 1..]
                .iter()
                .map_while(|l| l.strip_prefix("> "))
                .map(str::to_owned)
                .collect();
            let rows: Vec<String> = lines[i + 1..]
                .iter()
                .take_while(|l| l.starts_with('|'))
                .map(|l| (*l).to_owned())
                .collect();
            assert!(
                rows.len() > 2 || !said.is_empty(),
                "{where_}: no table and no quoted line after the marker"
            );
            assert!(
                said.is_empty() || (spec != "*" && label.is_none()),
                "{where_}: quoted lines name one spec and no label"
            );
            quotes.push(Quote {
                where_,
                spec: spec.to_owned(),
                file: file.to_owned(),
                label,
                rows: if said.is_empty() { rows } else { said },
            });
        }
    }
    assert!(
        !quotes.is_empty(),
        "no document quotes a table of the archive"
    );
    // Per quoted line: the spec it quotes and the line it must be of that spec's file. With
    // spec `*`, each row's first cell names its spec.
    let rows_of = |q: &Quote| -> Vec<(String, String)> {
        if q.spec == "*" {
            q.rows[2..]
                .iter()
                .map(|row| {
                    let (name, rest) = row
                        .strip_prefix("| `")
                        .and_then(|r| r.split_once("` |"))
                        .unwrap_or_else(|| {
                            panic!("{}: row names no spec in its first cell: {row}", q.where_)
                        });
                    (name.to_owned(), format!("|{rest}"))
                })
                .collect()
        } else {
            q.rows.iter().map(|r| (q.spec.clone(), r.clone())).collect()
        }
    };

    // 2. Every quoted spec and the specs its analysis reads, each analysed once into one
    // results folder: by depth (a spec after the specs it reads), each depth's specs on
    // parallel threads, since the analyses are separate processes and folders.
    let mut depth: BTreeMap<String, (usize, PathBuf)> = BTreeMap::new();
    fn depth_of(
        spec: &str,
        resolve: &dyn Fn(&str) -> (PathBuf, String),
        depth: &mut BTreeMap<String, (usize, PathBuf)>,
    ) -> usize {
        let (path, name) = resolve(spec);
        if let Some((d, _)) = depth.get(&name) {
            return *d;
        }
        let d = spec_inputs(&path)
            .iter()
            .map(|input| depth_of(input, resolve, depth) + 1)
            .max()
            .unwrap_or(0);
        depth.insert(name, (d, path));
        d
    }
    let mut quoted: BTreeSet<String> = BTreeSet::new();
    for q in &quotes {
        for (spec, _) in rows_of(q) {
            quoted.insert(spec);
        }
    }
    for spec in &quoted {
        depth_of(spec, &resolve, &mut depth);
    }
    let deepest = depth.values().map(|(d, _)| *d).max().unwrap_or(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    for level in 0..=deepest {
        // A spec `docs --check` analysed above has its outputs there already.
        let paths: Vec<&PathBuf> = depth
            .iter()
            .filter(|(name, (d, _))| {
                *d == level && !scratch.path().join(name).join("paper/runs.csv").is_file()
            })
            .map(|(_, (_, p))| p)
            .collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        std::thread::scope(|s| {
            for _ in 0..threads.min(paths.len()) {
                s.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(path) = paths.get(i) else { break };
                        run_ok(
                            xtask()
                                .arg("reproduce")
                                .arg(path)
                                .args(["--no-train", "--jobs", "1", "--results"])
                                .arg(scratch.path()),
                        );
                    }
                });
            }
        });
    }
    // The lines of file `file` (`{spec}` read as the spec's name) that `spec`'s analysis wrote:
    // in its paper-scale folder, or in its own for a spec that has no scale.
    let output = |where_: &str, spec: &str, file: &str| -> Vec<String> {
        let (_, name) = resolve(spec);
        let dir = scratch.path().join(&name);
        let dir = if dir.join("paper").is_dir() {
            dir.join("paper")
        } else {
            dir
        };
        let path = dir.join(file.replace("{spec}", &name));
        std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{where_}: {}: {e}", path.display()))
            .lines()
            .map(str::to_owned)
            .collect()
    };

    // 3. Each quoted line against the file.
    for q in &quotes {
        let where_ = &q.where_;
        let (spec, file) = (&q.spec, &q.file);
        if let Some(label) = &q.label {
            // Heading → the cell of row `label` under it, over the file's tables.
            let out = output(where_, spec, file);
            let mut found = BTreeMap::new();
            let mut header: Vec<String> = Vec::new();
            for l in &out {
                if !l.starts_with('|') {
                    header.clear();
                } else if header.is_empty() {
                    header = cells(l);
                } else {
                    let row = cells(l);
                    if row[0] == *label {
                        for (h, c) in header.iter().zip(&row) {
                            found.insert(h.clone(), c.clone());
                        }
                    }
                }
            }
            for row in &q.rows[2..] {
                let [column, value] = &cells(row)[..] else {
                    panic!("{where_}: want | `COLUMN` | VALUE |: {row}");
                };
                let column = column.trim_matches('`');
                assert_eq!(
                    found.get(column),
                    Some(value),
                    "{where_}: `{spec}`'s {file}, row {label}, column {column}"
                );
            }
            continue;
        }
        for (name, row) in rows_of(q) {
            let out = output(where_, &name, file);
            assert!(
                out.contains(&row),
                "{where_}: `{name}`'s {file} has no line\n{row}"
            );
        }
    }
}

/// docs/SETS.md's tables after `<!-- rank bands -->`: per horizon spec (first cell) and band of
/// search ranks, what the spec's `-sets.csv` gives: the sets, those with a diverged learner, the
/// diverged learners of all agents, the agents at their best within the search's horizon that
/// rose later, the sets with a stuck agent, and the sets' mean failure rate at the horizon and
/// after the last epoch (percent).
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_rank_bands_of_the_horizon_specs_are_the_archives() {
    let doc = std::fs::read_to_string(root().join("docs/SETS.md")).unwrap();
    let lines: Vec<&str> = doc.lines().collect();
    let start = lines
        .iter()
        .position(|l| l.trim() == "<!-- rank bands -->")
        .expect("docs/SETS.md has a table of rank bands");
    let rows: Vec<&str> = lines[start + 1..]
        .iter()
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .copied()
        .collect();
    assert!(!rows.is_empty());
    let specs = specs_by_name();
    let scratch = Scratch::new("rank-bands");
    let mut csvs = std::collections::BTreeMap::new();
    for row in rows {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        let name = cells[0].trim_matches('`');
        let sets = csvs.entry(name.to_owned()).or_insert_with(|| {
            run_ok(
                xtask()
                    .arg("reproduce")
                    .arg(&specs[name])
                    .args(["--no-train", "--results"])
                    .arg(scratch.path()),
            );
            let text = std::fs::read_to_string(
                scratch.path().join(format!("{name}/paper/{name}-sets.csv")),
            )
            .unwrap();
            let mut lines = text.lines();
            let header: Vec<String> = lines
                .next()
                .unwrap()
                .split(',')
                .map(str::to_owned)
                .collect();
            lines
                .map(|l| {
                    header
                        .iter()
                        .cloned()
                        .zip(l.split(',').map(str::to_owned))
                        .collect::<std::collections::BTreeMap<_, _>>()
                })
                .collect::<Vec<_>>()
        });
        let (lo, hi) = cells[1].split_once('–').unwrap();
        let (lo, hi): (u32, u32) = (lo.parse().unwrap(), hi.parse().unwrap());
        let band: Vec<_> = sets
            .iter()
            .filter(|s| (lo..=hi).contains(&s["rank"].parse().unwrap()))
            .collect();
        let int = |s: &std::collections::BTreeMap<String, String>, k: &str| -> u64 {
            s[k].parse().unwrap()
        };
        let sum = |k: &str| band.iter().map(|s| int(s, k)).sum::<u64>();
        let count = |k: &str| band.iter().filter(|s| int(s, k) > 0).count();
        let mean = |k: &str| {
            100.0
                * band
                    .iter()
                    .map(|s| s[k].parse::<f64>().unwrap())
                    .sum::<f64>()
                / band.len() as f64
        };
        let want = format!(
            "| `{name}` | {lo}–{hi} | {} | {} | {} of {} | {} | {} | {:.1} | {:.1} |",
            band.len(),
            count("learned_diverged"),
            sum("learned_diverged"),
            sum("agents"),
            sum("early_best_then_diverged"),
            count("stuck"),
            mean("at_horizon"),
            mean("last"),
        );
        assert_eq!(row, want, "docs/SETS.md, rank bands");
    }
}

/// The step counts the documents give for the paper-scale grids (README's set-up,
/// REPRODUCING's runtimes, PERFORMANCE's wall time) are the archived runs' last
/// `cumulative_steps`, summed: table3's total and each condition's grid.
#[test]
#[ignore = "archive tier: cargo xtask check"]
fn the_documented_step_counts_are_the_archives() {
    let scratch = Scratch::new("step-counts");
    run_ok(
        xtask()
            .args(["reproduce", "table3", "--no-train", "--results"])
            .arg(scratch.path()),
    );
    let text = std::fs::read_to_string(scratch.path().join("table3/paper/runs.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cond, sched, seed, epoch, steps) = (
        col("condition"),
        col("schedule"),
        col("seed"),
        col("epoch"),
        col("cumulative_steps"),
    );
    // (condition, schedule, seed) → (last epoch, its cumulative steps).
    let mut last = std::collections::BTreeMap::<(String, String, String), (u64, f64)>::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let e: u64 = f[epoch].parse().unwrap();
        let s: f64 = f[steps].parse().unwrap();
        let key = (f[cond].to_owned(), f[sched].to_owned(), f[seed].to_owned());
        let entry = last.entry(key).or_insert((e, s));
        if e >= entry.0 {
            *entry = (e, s);
        }
    }
    let total = |c: Option<&str>| -> f64 {
        last.iter()
            .filter(|((k, _, _), _)| c.is_none_or(|c| k == c))
            .map(|(_, (_, s))| s)
            .sum()
    };
    let runs = |c: &str| last.keys().filter(|(k, _, _)| k == c).count() as f64;
    let flat = |path: &str| -> String {
        std::fs::read_to_string(root().join(path))
            .unwrap()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    let (readme, reproducing, performance) = (
        flat("README.md"),
        flat("docs/REPRODUCING.md"),
        flat("docs/PERFORMANCE.md"),
    );
    let all = total(None) / 1e9;
    assert!(
        readme.contains(&format!("about {all:.1} × 10⁹ steps")),
        "README: {all:.1} × 10⁹"
    );
    assert!(
        reproducing.contains(&format!("the five grids, {all:.1} × 10⁹ steps")),
        "REPRODUCING: {all:.1} × 10⁹"
    );
    let split: Vec<String> = ["kuka7", "kuka4", "nao4", "kuka2", "nao2"]
        .iter()
        .map(|c| format!("{c} {:.2}", total(Some(c)) / 1e9))
        .collect();
    let want = format!("table3 is {all:.1} × 10⁹ steps ({})", split.join(", "));
    assert!(performance.contains(&want), "PERFORMANCE: {want}");
    for c in ["nao2", "nao4", "kuka2", "kuka7"] {
        let m = total(Some(c)) / 1e6;
        let m = if m >= 1000.0 {
            format!("{},{:05.1}", (m / 1000.0) as u64, m % 1000.0)
        } else {
            format!("{m:.1}")
        };
        let want = format!("`fig-{c}` {m} M steps");
        assert!(reproducing.contains(&want), "REPRODUCING: {want}");
    }
    for (c, digits) in [
        ("nao2", 3),
        ("kuka2", 2),
        ("kuka4", 2),
        ("kuka7", 2),
        ("nao4", 2),
    ] {
        let want = format!(
            "| {c} | 220 | {:.*} M",
            digits,
            total(Some(c)) / runs(c) / 1e6
        );
        assert!(performance.contains(&want), "PERFORMANCE: {want}");
    }
}
