//! `cargo xtask reproduce table2` (spec `experiments/table2.toml`, kind `search-space`): the search
//! space of the paper's Table 2 and the values each condition of the spec runs with, with where
//! they come from (rendered by `feedfreq_report::search_space`).

use anyhow::Result;
use feedfreq_bench_harness::spec::Spec;
use feedfreq_report::output::Writer;
use feedfreq_report::search_space;
use feedfreq_tuning::table2_space;
use std::path::Path;

pub fn run(spec: &Spec, out_dir: &Path, written: &mut Writer) -> Result<()> {
    let md = search_space::to_markdown(&table2_space(), &spec.conditions);
    print!("{md}");
    written.write(&out_dir.join(format!("{}.md", spec.name)), &md)?;
    written.write(
        &out_dir.join(format!("{}.csv", spec.name)),
        &search_space::to_csv(&spec.conditions),
    )?;
    Ok(())
}
