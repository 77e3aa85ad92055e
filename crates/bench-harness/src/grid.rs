//! The grid of a spec: one independent run per (condition, schedule, seed), in a fixed order,
//! and its deterministic slices for cluster job arrays.

use crate::spec::Spec;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Identifies one run of a grid.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RunKey {
    pub condition: String,
    /// Schedule label: `0.5` or a named schedule's label.
    pub schedule: String,
    pub seed: u64,
}

impl RunKey {
    /// `<condition>/L<label>/seed<seed>.json`, relative to the store.
    pub fn relative_path(&self) -> PathBuf {
        let label: String = self
            .schedule
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        PathBuf::from(&self.condition)
            .join(format!("L{label}"))
            .join(format!("seed{}.json", self.seed))
    }
}

impl std::fmt::Display for RunKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} L={} seed {}",
            self.condition, self.schedule, self.seed
        )
    }
}

/// Every run of `spec`: conditions in spec order, then schedules, then seeds 1..=seeds.
pub fn expand(spec: &Spec) -> Vec<RunKey> {
    let mut runs = Vec::new();
    for c in &spec.conditions {
        for s in &spec.schedules {
            for seed in 1..=u64::from(spec.seeds) {
                runs.push(RunKey {
                    condition: c.clone(),
                    schedule: s.label.clone(),
                    seed,
                });
            }
        }
    }
    runs
}

/// Slice `index` of `count` (0-based, as `SLURM_ARRAY_TASK_ID` with `--array=0-(count-1)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad =
            || format!("--shard `{s}`: allowed is K/N with 0 <= K < N, e.g. 0/4 (K is 0-based)");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// Runs `i` with `i % count == index`: interleaved, so every shard gets a similar mix of
    /// cheap and expensive conditions.
    pub fn select(&self, runs: &[RunKey]) -> Vec<RunKey> {
        runs.iter()
            .enumerate()
            .filter(|(i, _)| i % self.count == self.index)
            .map(|(_, r)| r.clone())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(n: u64) -> Vec<RunKey> {
        (1..=n)
            .map(|seed| RunKey {
                condition: "nao2".into(),
                schedule: "0.5".into(),
                seed,
            })
            .collect()
    }

    #[test]
    fn shards_partition_the_grid() {
        let runs = keys(10);
        let mut all: Vec<RunKey> = (0..3)
            .flat_map(|k| Shard { index: k, count: 3 }.select(&runs))
            .collect();
        all.sort();
        let mut want = runs.clone();
        want.sort();
        assert_eq!(all, want);
        assert_eq!(
            "1/3".parse::<Shard>().unwrap(),
            Shard { index: 1, count: 3 }
        );
        for bad in ["3/3", "1", "a/b", "0/0"] {
            assert!(bad.parse::<Shard>().unwrap_err().contains("0 <= K < N"));
        }
    }

    #[test]
    fn paths_are_safe() {
        let k = RunKey {
            condition: "kuka2".into(),
            schedule: "0@1,0.5@14".into(),
            seed: 3,
        };
        assert_eq!(
            k.relative_path(),
            PathBuf::from("kuka2/L0_1_0.5_14/seed3.json")
        );
    }
}
