//! `cargo xtask reproduce table1` (spec `experiments/table1.toml`, kind `episode-bounds`): episode
//! bounds of the paper's Table 1, as used, as derived from the chains, and as printed in the
//! paper (for the conditions the paper has).

use anyhow::Result;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_kinematics::Condition;
use feedfreq_kinematics::boundary::{self, Derived, MeasureSettings, Table1Column};
use feedfreq_report::output::Writer;
use std::fmt::Write as _;
use std::path::Path;

struct Row {
    cond: Condition,
    derived: Derived,
    paper: Option<&'static Table1Column>,
}

pub fn run(spec: &Spec, out_dir: &Path, written: &mut Writer) -> Result<()> {
    let conditions = spec
        .conditions
        .iter()
        .map(|c| Condition::by_name(&c.name))
        .collect::<Result<Vec<_>, _>>()?;
    eprintln!(
        "measuring the reachable sets of {} conditions ...",
        conditions.len()
    );
    // One thread per condition: the measurements are independent and deterministic.
    let rows: Vec<Row> = std::thread::scope(|s| {
        let handles: Vec<_> = conditions
            .into_iter()
            .map(|cond| {
                s.spawn(move || {
                    let derived = boundary::derive(&cond, MeasureSettings::for_table(&cond));
                    let paper = boundary::paper_row(cond.name());
                    Row {
                        cond,
                        derived,
                        paper,
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("measurement thread"))
            .collect()
    });
    let md = markdown(&rows);
    print!("{md}");
    written.write(&out_dir.join(format!("{}.md", spec.name)), &md)?;
    written.write(&out_dir.join(format!("{}.csv", spec.name)), &csv(&rows))?;
    Ok(())
}

/// A paper value, or `missing` for a condition the paper does not have.
fn paper<T: std::fmt::Display>(
    row: Option<&Table1Column>,
    field: impl Fn(&Table1Column) -> T,
    missing: &str,
) -> String {
    row.map_or_else(|| missing.to_owned(), |r| field(r).to_string())
}

fn markdown(rows: &[Row]) -> String {
    let mut s = String::new();
    s.push_str("# Table 1: episode bounds (used / derived / paper)\n\n");
    s.push_str("| condition | GZR (mm) | Steps_min (derived, exact) | Steps_max | G_min (derived, paper) | N_train |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for r in rows {
        let d = &r.derived;
        let _ = writeln!(
            s,
            "| {} | {} | {} ({:.2}) / paper {} | {} / {} / {} | {} ({:.1}) / {} | {} / {} / {} |",
            r.cond.name(),
            r.cond.goal_radius() * 1000.0,
            d.steps_min,
            d.steps_min_exact,
            paper(r.paper, |p| p.steps_min, "–"),
            r.cond.steps_max(),
            d.steps_max,
            paper(r.paper, |p| p.steps_max, "–"),
            d.g_min,
            d.measure.measure / d.zone,
            paper(r.paper, |p| p.g_min, "–"),
            r.cond.n_train(),
            d.n_train,
            paper(r.paper, |p| p.n_train, "–"),
        );
    }
    s.push_str("\nThe experiments use the paper's Steps_max and N_train. Rules: Steps_min = largest \
                range of the moving joints / (pi/10), ceil; Steps_max = 3 x Steps_min up to the next ten; \
                G_min = reachable measure / goal zone, truncated; N_train = 10 x G_min to two digits.\n\n");
    s.push_str("Differences from the paper:\n\n");
    for r in rows {
        let Some(p) = r.paper else {
            let _ = writeln!(s, "- {}: not in the paper's Table 1", r.cond.name());
            continue;
        };
        for remark in r.derived.remarks(&r.cond, p) {
            let _ = writeln!(s, "- {}: {remark}", r.cond.name());
        }
    }
    s
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "condition,gzr_mm,steps_min_exact,steps_min_derived,steps_min_paper,steps_max_used,steps_max_derived,steps_max_paper,measure,zone,g_min_derived,g_min_paper,n_train_used,n_train_derived,n_train_paper\n",
    );
    for r in rows {
        let d = &r.derived;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.cond.name(),
            r.cond.goal_radius() * 1000.0,
            d.steps_min_exact,
            d.steps_min,
            paper(r.paper, |p| p.steps_min, ""),
            r.cond.steps_max(),
            d.steps_max,
            paper(r.paper, |p| p.steps_max, ""),
            d.measure.measure,
            d.zone,
            d.g_min,
            paper(r.paper, |p| p.g_min, ""),
            r.cond.n_train(),
            d.n_train,
            paper(r.paper, |p| p.n_train, "")
        );
    }
    s
}
