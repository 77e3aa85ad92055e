//! The columnar layout of a version-2 batch: the per-epoch metrics of all its runs stored
//! column by column as raw 64-bit values, the rest of each record as one JSON line.
//!
//! Why: a run record is mostly its epochs (100 rows of a dozen numbers), and as JSON text each
//! number is 16–17 decimal digits that gzip compresses poorly; the same numbers as 8-byte
//! values, one metric after another, compress about twice as well (measured on the 800 kuka2
//! advice-quality runs: 3.98 MiB as version 1, 1.88 MiB as version 2), which keeps the whole
//! study's archive well under its 64 MiB budget.
//!
//! The codec works on the records' JSON values, not on their Rust types, so a metric added to
//! [`feedfreq_cacla::EpochMetrics`] (or a nested one such as `capacity.actor.dormant`) needs no
//! change here, and a record decodes to exactly the value it was encoded from: integers stay
//! integers, every float keeps its bits, `null` and absent fields stay what they were.
//!
//! Layout after the header line (see [`super::BatchHeader::columns`]):
//! 1. one JSON line per run, a [`RunMeta`]: the run hash, its number of epochs and the record
//!    without its `epochs`;
//! 2. for each column in the header's order, over all rows (the runs' epochs in run order):
//!    one kind byte per row (0 absent, 1 null, 2 unsigned, 3 signed integer, 4 float), then
//!    one 8-byte little-endian value per row (zero for an absent or null field), either row
//!    after row (`plain`) or as eight byte planes
//!    (`shuffled`: every row's lowest byte, then every row's second byte, ...). The writer
//!    picks per column whichever deflates smaller, so the choice is deterministic.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Number, Value};
use std::io::Write;

/// How a column's values are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    Plain,
    Shuffled,
}

/// One column of a batch: a field of the epochs (nested fields joined by `.`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Column {
    pub path: String,
    pub layout: Layout,
}

/// A row's field in a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Kind {
    Absent = 0,
    Null = 1,
    Unsigned = 2,
    Signed = 3,
    Float = 4,
}

impl Kind {
    fn of(byte: u8) -> Option<Kind> {
        Some(match byte {
            0 => Kind::Absent,
            1 => Kind::Null,
            2 => Kind::Unsigned,
            3 => Kind::Signed,
            4 => Kind::Float,
            _ => return None,
        })
    }
}

/// One run's line: everything but its epochs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunMeta {
    pub run_hash: String,
    pub epochs: usize,
    pub record: Value,
}

/// A batch's runs in the columnar layout.
#[derive(Debug)]
pub struct Encoded {
    pub columns: Vec<Column>,
    pub metas: Vec<RunMeta>,
    /// The column section (item 2 of the layout).
    pub data: Vec<u8>,
}

/// Flattens one epoch object into `(path, value)` scalars, in field order.
fn flatten(
    prefix: &str,
    value: &Map<String, Value>,
    out: &mut Vec<(String, Value)>,
) -> Result<(), String> {
    for (k, v) in value {
        if k.contains('.') {
            return Err(format!(
                "epoch field {k:?} contains '.', which the column paths use"
            ));
        }
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Object(inner) => flatten(&path, inner, out)?,
            Value::Null | Value::Number(_) => out.push((path, v.clone())),
            other => {
                return Err(format!(
                    "epoch field {path} is {other}, not a number or null"
                ));
            }
        }
    }
    Ok(())
}

fn deflated_len(bytes: &[u8]) -> usize {
    let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(bytes).expect("writing to memory");
    z.finish().expect("writing to memory").len()
}

/// Encodes runs (each `(run hash, record as a JSON value)`) column by column.
pub fn encode(runs: &[(String, Value)]) -> Result<Encoded, String> {
    let mut paths: Vec<String> = Vec::new();
    let mut rows: Vec<Vec<(String, Value)>> = Vec::new();
    let mut metas = Vec::with_capacity(runs.len());
    for (run_hash, record) in runs {
        let mut record = record.clone();
        let epochs = match record.as_object_mut().and_then(|r| r.remove("epochs")) {
            Some(Value::Array(e)) => e,
            _ => return Err(format!("run {run_hash}: the record has no epochs array")),
        };
        for epoch in &epochs {
            let Value::Object(fields) = epoch else {
                return Err(format!("run {run_hash}: an epoch is not an object"));
            };
            let mut flat = Vec::new();
            flatten("", fields, &mut flat).map_err(|e| format!("run {run_hash}: {e}"))?;
            for (p, _) in &flat {
                if !paths.contains(p) {
                    paths.push(p.clone());
                }
            }
            rows.push(flat);
        }
        metas.push(RunMeta {
            run_hash: run_hash.clone(),
            epochs: epochs.len(),
            record,
        });
    }
    let mut columns = Vec::with_capacity(paths.len());
    let mut data = Vec::new();
    for path in &paths {
        let mut kinds = Vec::with_capacity(rows.len());
        let mut values: Vec<u64> = Vec::with_capacity(rows.len());
        for row in &rows {
            let (kind, bits) = match row.iter().find(|(p, _)| p == path).map(|(_, v)| v) {
                None => (Kind::Absent, 0),
                Some(Value::Null) => (Kind::Null, 0),
                Some(Value::Number(n)) => number_bits(n),
                Some(_) => unreachable!("flatten keeps numbers and nulls only"),
            };
            kinds.push(kind as u8);
            values.push(bits);
        }
        let plain: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let shuffled: Vec<u8> = (0..8)
            .flat_map(|b| values.iter().map(move |v| v.to_le_bytes()[b]))
            .collect();
        let (layout, bytes) = if deflated_len(&shuffled) < deflated_len(&plain) {
            (Layout::Shuffled, shuffled)
        } else {
            (Layout::Plain, plain)
        };
        data.extend_from_slice(&kinds);
        data.extend_from_slice(&bytes);
        columns.push(Column {
            path: path.clone(),
            layout,
        });
    }
    Ok(Encoded {
        columns,
        metas,
        data,
    })
}

fn number_bits(n: &Number) -> (Kind, u64) {
    if n.is_f64() {
        (Kind::Float, n.as_f64().expect("a float").to_bits())
    } else if let Some(u) = n.as_u64() {
        (Kind::Unsigned, u)
    } else {
        (Kind::Signed, n.as_i64().expect("an integer") as u64)
    }
}

/// Inserts `value` at the dotted `path` of `object`.
fn insert(object: &mut Map<String, Value>, path: &str, value: Value) {
    match path.split_once('.') {
        None => {
            object.insert(path.to_owned(), value);
        }
        Some((head, rest)) => {
            let inner = object
                .entry(head.to_owned())
                .or_insert_with(|| Value::Object(Map::new()));
            if let Value::Object(inner) = inner {
                insert(inner, rest, value);
            }
        }
    }
}

/// Decodes the runs of a column section: each `(run hash, record as a JSON value)`.
pub fn decode(
    columns: &[Column],
    metas: Vec<RunMeta>,
    data: &[u8],
) -> Result<Vec<(String, Value)>, String> {
    let rows: usize = metas.iter().map(|m| m.epochs).sum();
    let want = columns.len() * rows * 9;
    if data.len() != want {
        return Err(format!(
            "the column section holds {} bytes, {} columns of {rows} epochs need {want}",
            data.len(),
            columns.len()
        ));
    }
    let mut epochs: Vec<Map<String, Value>> = vec![Map::new(); rows];
    for (c, column) in columns.iter().enumerate() {
        let base = c * rows * 9;
        let kinds = &data[base..base + rows];
        let values = &data[base + rows..base + rows * 9];
        for (r, epoch) in epochs.iter_mut().enumerate() {
            let mut bytes = [0u8; 8];
            for (b, byte) in bytes.iter_mut().enumerate() {
                *byte = match column.layout {
                    Layout::Plain => values[r * 8 + b],
                    Layout::Shuffled => values[b * rows + r],
                };
            }
            let bits = u64::from_le_bytes(bytes);
            let kind = Kind::of(kinds[r])
                .ok_or_else(|| format!("column {}: kind byte {} unknown", column.path, kinds[r]))?;
            let value = match kind {
                Kind::Absent => continue,
                Kind::Null => Value::Null,
                Kind::Unsigned => Value::Number(bits.into()),
                Kind::Signed => Value::Number((bits as i64).into()),
                Kind::Float => {
                    Value::Number(Number::from_f64(f64::from_bits(bits)).ok_or_else(|| {
                        format!("column {}: a float that is not finite", column.path)
                    })?)
                }
            };
            insert(epoch, &column.path, value);
        }
    }
    let mut epochs = epochs.into_iter();
    let mut out = Vec::with_capacity(metas.len());
    for meta in metas {
        let mut record = meta.record;
        let run: Vec<Value> = epochs
            .by_ref()
            .take(meta.epochs)
            .map(Value::Object)
            .collect();
        match record.as_object_mut() {
            Some(r) => {
                r.insert("epochs".into(), Value::Array(run));
            }
            None => {
                return Err(format!(
                    "run {}: the record is not an object",
                    meta.run_hash
                ));
            }
        }
        out.push((meta.run_hash, record));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn columns_give_back_every_value_kind_and_bit() {
        let runs = vec![
            (
                "a".to_owned(),
                json!({"spec": "x", "epochs": [
                    {"epoch": 1, "rate": 0.1 + 0.2, "v": null, "cap": {"n": 3, "d": -0.0}},
                    {"epoch": 2, "rate": f64::MIN_POSITIVE, "v": 1.5, "i": -7},
                ]}),
            ),
            ("b".to_owned(), json!({"spec": "x", "epochs": []})),
            (
                "c".to_owned(),
                json!({"spec": "y", "epochs": [{"epoch": 1, "rate": 1.0, "v": null}]}),
            ),
        ];
        let enc = encode(&runs).unwrap();
        let paths: Vec<&str> = enc.columns.iter().map(|c| c.path.as_str()).collect();
        assert_eq!(paths, ["cap.d", "cap.n", "epoch", "rate", "v", "i"]);
        let back = decode(&enc.columns, enc.metas.clone(), &enc.data).unwrap();
        assert_eq!(back, runs);
        // Bits, not just values: 1.0 stays a float, -0.0 keeps its sign.
        let text = serde_json::to_string(&back[0].1).unwrap();
        assert!(text.contains("\"d\":-0.0"), "{text}");
        assert_eq!(
            serde_json::to_string(&back[2].1).unwrap(),
            serde_json::to_string(&runs[2].1).unwrap()
        );
        // A truncated or padded section is refused.
        assert!(decode(&enc.columns, enc.metas.clone(), &enc.data[1..]).is_err());
        let mut bad = enc.data.clone();
        bad[0] = 9;
        assert!(
            decode(&enc.columns, enc.metas, &bad)
                .unwrap_err()
                .contains("kind byte 9")
        );
        // Strings or arrays in an epoch are not columns.
        assert!(encode(&[("s".into(), json!({"epochs": [{"x": "text"}]}))]).is_err());
        assert!(encode(&[("s".into(), json!({"epochs": [{"a.b": 1}]}))]).is_err());
        assert!(encode(&[("s".into(), json!({"spec": "no epochs"}))]).is_err());
    }

    #[test]
    fn each_column_takes_the_layout_that_deflates_smaller() {
        // Counts that grow by one: their high bytes are all zero, which byte planes gather.
        let epochs: Vec<Value> = (0..500u64)
            .map(|i| json!({"steps": 1_000_000 + 977 * i, "rate": (i % 7) as f64 / 7.0}))
            .collect();
        let enc = encode(&[("a".into(), json!({"epochs": epochs}))]).unwrap();
        let steps = enc.columns.iter().find(|c| c.path == "steps").unwrap();
        assert_eq!(steps.layout, Layout::Shuffled);
        let back = decode(&enc.columns, enc.metas, &enc.data).unwrap();
        assert_eq!(back[0].1["epochs"], Value::Array(epochs));
    }
}
