//! `cargo xtask reproduce table1` (spec `experiments/table1.toml`, kind `episode-bounds`): episode
//! bounds of the paper's Table 1, as used, as derived from the chains, and as printed in the
//! paper (for the conditions the paper has; rendered by `feedfreq_report::episode_bounds`).

use anyhow::Result;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_kinematics::Condition;
use feedfreq_kinematics::boundary::{self, MeasureSettings};
use feedfreq_report::episode_bounds::{self, BoundsRow};
use feedfreq_report::output::Writer;
use std::path::Path;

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
    let rows: Vec<BoundsRow> = std::thread::scope(|s| {
        let handles: Vec<_> = conditions
            .into_iter()
            .map(|cond| {
                s.spawn(move || {
                    let derived = boundary::derive(&cond, MeasureSettings::for_table(&cond));
                    BoundsRow::new(cond, derived)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("measurement thread"))
            .collect()
    });
    let md = episode_bounds::to_markdown(&rows);
    print!("{md}");
    written.write(&out_dir.join(format!("{}.md", spec.name)), &md)?;
    written.write(
        &out_dir.join(format!("{}.csv", spec.name)),
        &episode_bounds::to_csv(&rows),
    )?;
    Ok(())
}
