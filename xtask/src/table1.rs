//! `cargo xtask reproduce table1`: episode bounds of the paper's Table 1, as used, as derived from
//! the chains, and as printed in the paper.

use anyhow::{Context, Result};
use feedfreq_kinematics::Condition;
use feedfreq_kinematics::boundary::{self, Derived, MeasureSettings, PaperRow};
use std::fmt::Write as _;
use std::path::Path;

struct Row {
    cond: Condition,
    derived: Derived,
    paper: &'static PaperRow,
}

pub fn run(out_dir: &Path) -> Result<()> {
    eprintln!("measuring the reachable sets of the five conditions ...");
    // One thread per condition: the measurements are independent and deterministic.
    let rows: Vec<Row> = std::thread::scope(|s| {
        let handles: Vec<_> = Condition::paper()
            .into_iter()
            .map(|cond| {
                s.spawn(move || {
                    let derived = boundary::derive(&cond, MeasureSettings::for_table(&cond));
                    let paper =
                        boundary::paper_row(cond.name()).expect("paper conditions have a row");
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
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let md_path = out_dir.join("table1.md");
    let csv_path = out_dir.join("table1.csv");
    std::fs::write(&md_path, &md).with_context(|| format!("writing {}", md_path.display()))?;
    std::fs::write(&csv_path, csv(&rows))
        .with_context(|| format!("writing {}", csv_path.display()))?;
    eprintln!("wrote {} and {}", md_path.display(), csv_path.display());
    Ok(())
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
            r.paper.steps_min,
            r.cond.steps_max(),
            d.steps_max,
            r.paper.steps_max,
            d.g_min,
            d.measure.measure / d.zone,
            r.paper.g_min,
            r.cond.n_train(),
            d.n_train,
            r.paper.n_train,
        );
    }
    s.push_str("\nThe experiments use the paper's Steps_max and N_train. Rules: Steps_min = largest \
                range of the moving joints / (pi/10), ceil; Steps_max = 3 x Steps_min up to the next ten; \
                G_min = reachable measure / goal zone, truncated; N_train = 10 x G_min to two digits.\n\n");
    s.push_str("Differences from the paper:\n\n");
    for r in rows {
        for remark in r.derived.remarks(&r.cond, r.paper) {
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
            r.paper.steps_min,
            r.cond.steps_max(),
            d.steps_max,
            r.paper.steps_max,
            d.measure.measure,
            d.zone,
            d.g_min,
            r.paper.g_min,
            r.cond.n_train(),
            d.n_train,
            r.paper.n_train
        );
    }
    s
}
