//! Tidy exports for analysis outside feedfreq (`pandas.read_csv`, R): every stored run in long
//! format (`runs.csv`: one row per spec, condition, schedule, seed and epoch, epoch 0 being the
//! untrained agent), and the values behind figure (b) (`<spec>-b-thresholded.csv`). Written
//! with the `csv` crate, so schedule labels with commas or quotes stay one field; floats are
//! written in Rust's shortest round-trip form, so reading them back gives the stored bits.

use crate::grid::RunKey;
use crate::store::RunRecord;
use serde::Serialize;

/// One row of `runs.csv`.
#[derive(Debug, Serialize)]
struct RunRow<'a> {
    spec: &'a str,
    condition: &'a str,
    schedule: &'a str,
    seed: u64,
    run_hash: &'a str,
    epoch: u32,
    cumulative_steps: u64,
    failure_rate: f64,
    positioning_error: f64,
    test_mean_episode_length: f64,
    ask_likelihood: Option<f64>,
    train_failure_rate: Option<f64>,
    train_mean_episode_length: Option<f64>,
    consultations: Option<u64>,
    mistakes: Option<u64>,
    undone_fraction: Option<f64>,
    validation_failure_rate: Option<f64>,
    validation_positioning_error: Option<f64>,
}

fn finish(w: csv::Writer<Vec<u8>>) -> String {
    let bytes = w.into_inner().expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("csv of UTF-8 fields is UTF-8")
}

/// `runs.csv` of `records` (each with its run hash), in the order given. Training-only columns
/// are empty on the epoch-0 row (the untrained agent's test evaluation).
pub fn runs_csv<'a>(
    spec: &str,
    records: impl IntoIterator<Item = (&'a RunRecord, String)>,
) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for (record, hash) in records {
        let RunKey {
            condition,
            schedule,
            seed,
        } = &record.key;
        let schedule = schedule.label();
        let base = |epoch, steps, rate, error, length| RunRow {
            spec,
            condition,
            schedule: &schedule,
            seed: *seed,
            run_hash: &hash,
            epoch,
            cumulative_steps: steps,
            failure_rate: rate,
            positioning_error: error,
            test_mean_episode_length: length,
            ask_likelihood: None,
            train_failure_rate: None,
            train_mean_episode_length: None,
            consultations: None,
            mistakes: None,
            undone_fraction: None,
            validation_failure_rate: None,
            validation_positioning_error: None,
        };
        let i = &record.initial;
        w.serialize(base(
            0,
            0,
            i.failure_rate,
            i.positioning_error,
            i.mean_episode_length,
        ))
        .expect("in memory");
        for e in &record.epochs {
            w.serialize(RunRow {
                ask_likelihood: Some(e.ask_likelihood),
                train_failure_rate: Some(e.train_failure_rate),
                train_mean_episode_length: Some(e.train_mean_episode_length),
                consultations: Some(e.consultations),
                mistakes: Some(e.mistakes),
                undone_fraction: Some(e.undone_fraction),
                validation_failure_rate: e.validation_failure_rate,
                validation_positioning_error: e.validation_positioning_error,
                ..base(
                    e.epoch,
                    e.cumulative_steps,
                    e.failure_rate,
                    e.positioning_error,
                    e.test_mean_episode_length,
                )
            })
            .expect("in memory");
        }
    }
    finish(w)
}

/// One bar of figure (b): the mean best failure rate of one L up to one threshold's reference
/// steps ("best": over the whole run), with its comparison against L = 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThresholdRow {
    /// The condition (plan entry).
    pub condition: String,
    /// The threshold in percent (`50`), or `best`.
    pub threshold: String,
    /// Steps at which the fastest L's mean curve reached the threshold (empty for "best").
    pub reference_steps: Option<f64>,
    /// The L (or schedule) label.
    pub schedule: String,
    /// Mean over the agents of their best failure rate up to the reference steps.
    pub mean_best_failure_rate: f64,
    /// Standard error of that mean.
    pub sem: f64,
    /// Rank-sum p-value against L = 0 (empty for L = 0 itself).
    pub p_value: Option<f64>,
    /// Significantly worse than L = 0 (p < 0.05 and a higher mean).
    pub detrimental: Option<bool>,
}

/// `<spec>-b-thresholded.csv`.
pub fn thresholded_csv(rows: &[ThresholdRow]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("in memory");
    }
    finish(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use feedfreq_cacla::{EpochMetrics, Evaluation};

    fn record(schedule: &str) -> RunRecord {
        RunRecord {
            spec: "s".into(),
            spec_hash: "h".into(),
            version: "v".into(),
            numerics: crate::NUMERICS_VERSION,
            key: RunKey {
                condition: "nao2".into(),
                schedule: schedule.into(),
                seed: 3,
            },
            initial: Evaluation {
                failure_rate: 0.1 + 0.2,
                positioning_error: 2.0,
                mean_episode_length: 20.0,
            },
            epochs: vec![EpochMetrics {
                epoch: 1,
                cumulative_steps: 4000,
                failure_rate: 0.5,
                positioning_error: 1.0,
                test_mean_episode_length: 15.0,
                ask_likelihood: 0.5,
                train_failure_rate: 0.6,
                train_mean_episode_length: 16.0,
                consultations: 2000,
                mistakes: 700,
                undone_fraction: 0.175,
                validation_failure_rate: None,
                validation_positioning_error: None,
                capacity: None,
            }],
            stopped: None,
            learner: None,
        }
    }

    #[test]
    fn runs_read_back_as_one_row_per_epoch_with_exact_floats_and_quoted_labels() {
        let tricky = "step \"0.2,0.8\"";
        let recs = [record("0.5"), record(tricky)];
        let text = runs_csv("fig-x", recs.iter().map(|r| (r, "abc".to_owned())));
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let header = reader.headers().unwrap().clone();
        assert_eq!(&header[0], "spec");
        assert_eq!(header.len(), 18);
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 4, "epoch 0 and epoch 1 of two runs");
        assert_eq!(
            &rows[2][2], tricky,
            "a label with a comma and quotes stays one field"
        );
        assert_eq!(rows[0][7].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(&rows[0][10], "", "no L on the untrained row");
        assert_eq!(&rows[1][14], "700");
        assert_eq!(&rows[1][16], "", "no validation set");
    }

    #[test]
    fn thresholded_rows_round_trip() {
        let row = ThresholdRow {
            condition: "kuka2".into(),
            threshold: "best".into(),
            reference_steps: None,
            schedule: "0.99".into(),
            mean_best_failure_rate: 0.0123,
            sem: 0.001,
            p_value: Some(0.04),
            detrimental: Some(true),
        };
        let text = thresholded_csv(std::slice::from_ref(&row));
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let back: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(back.len(), 1);
        assert_eq!(&back[0][2], "");
        assert_eq!(&back[0][7], "true");
        assert_eq!(back[0][4].parse::<f64>().unwrap(), 0.0123);
    }
}
