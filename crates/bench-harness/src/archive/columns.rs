//! The columnar layout of a version-2 batch: the per-epoch metrics of all its runs stored
//! column by column as raw 64-bit values, the rest of each record as one JSON line.
//!
//! Why: a run record is mostly its epochs (100 rows of a dozen numbers), and as JSON text each
//! number is 16–17 decimal digits that gzip compresses poorly; the same numbers as 8-byte
//! values, one metric after another, compress about twice as well (measured on the 800 kuka2
//! advice-quality runs: 3.98 MiB as version 1, 1.88 MiB as version 2), which keeps the whole
//! study's archive under its 64 MiB budget.
//!
//! The codec knows no metric by name: the writer takes the records' JSON values, the reader is
//! a serde deserializer over the columns (each row a map of the column paths, nested where a
//! path has dots), so a metric added to [`feedfreq_cacla::EpochMetrics`] (or a nested one such
//! as `capacity.actor.dormant`) needs no change here, and a record decodes to exactly the value
//! it was encoded from: integers stay integers, every float keeps its bits, `null` and absent
//! fields stay what they were. Reading builds no JSON value per epoch: in one measured run on
//! the project's host, an archive of about 12,000 runs opened in 0.7 s, against 4.7 s through
//! JSON values and 1.5 s for 9,500 runs in the JSON Lines layout.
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
    /// Row after row: each row's 8 bytes together.
    Plain,
    /// As eight byte planes: every row's lowest byte, then every row's second byte, and so on.
    Shuffled,
}

/// One column of a batch: a field of the epochs (nested fields joined by `.`).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Column {
    /// The field's path in an epoch record (`capacity.actor.dormant`).
    pub path: String,
    /// How its values are laid out.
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
    /// The run's hash.
    pub run_hash: String,
    /// How many rows of the columns are its epochs.
    pub epochs: usize,
    /// The run record without its `epochs`.
    pub record: Value,
    /// Version 3: the run's [`digests`] (SHA-256 of its content), written with the batch and
    /// checked on every read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub digest: Option<String>,
}

/// A batch's runs in the columnar layout.
#[derive(Debug)]
pub struct Encoded {
    /// The columns, for the header.
    pub columns: Vec<Column>,
    /// One line per run.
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
            digest: None,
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

/// A column section split into its columns, ready to be read row by row.
struct Section<'a> {
    kinds: Vec<&'a [u8]>,
    values: Vec<Vec<u64>>,
    /// The epoch's fields as a tree of column paths.
    tree: Node,
}

/// A field of the epochs: a column or an object of fields.
enum Node {
    Leaf(usize),
    Object(Vec<(String, Node)>),
}

impl Node {
    fn insert(&mut self, path: &str, column: usize) {
        let Node::Object(fields) = self else {
            return;
        };
        let (head, rest) = match path.split_once('.') {
            Some((h, r)) => (h, Some(r)),
            None => (path, None),
        };
        let i = match fields.iter().position(|(k, _)| k == head) {
            Some(i) => i,
            None => {
                let node = match rest {
                    Some(_) => Node::Object(Vec::new()),
                    None => Node::Leaf(column),
                };
                fields.push((head.to_owned(), node));
                fields.len() - 1
            }
        };
        if let Some(rest) = rest {
            fields[i].1.insert(rest, column);
        }
    }

    /// Whether the field has a value in `row` (an object: any of its fields).
    fn present(&self, section: &Section<'_>, row: usize) -> bool {
        match self {
            Node::Leaf(c) => section.kinds[*c][row] != Kind::Absent as u8,
            Node::Object(fields) => fields.iter().any(|(_, n)| n.present(section, row)),
        }
    }
}

type DeError = serde::de::value::Error;

fn de_error(message: impl std::fmt::Display) -> DeError {
    <DeError as serde::de::Error>::custom(message)
}

/// One field of one row, as serde sees it: a number, `null` or an object.
struct Field<'s, 'a> {
    section: &'s Section<'a>,
    node: &'s Node,
    row: usize,
}

impl<'de> serde::Deserializer<'de> for Field<'_, '_> {
    type Error = DeError;

    fn deserialize_any<V: serde::de::Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let c = match self.node {
            Node::Object(fields) => {
                return visitor.visit_map(Fields {
                    section: self.section,
                    fields,
                    row: self.row,
                    next: 0,
                });
            }
            Node::Leaf(c) => *c,
        };
        let bits = self.section.values[c][self.row];
        match Kind::of(self.section.kinds[c][self.row]) {
            Some(Kind::Null) => visitor.visit_unit(),
            Some(Kind::Unsigned) => visitor.visit_u64(bits),
            Some(Kind::Signed) => visitor.visit_i64(bits as i64),
            Some(Kind::Float) => visitor.visit_f64(f64::from_bits(bits)),
            Some(Kind::Absent) => Err(de_error("an absent field was read")),
            None => Err(de_error(format!(
                "kind byte {} unknown",
                self.section.kinds[c][self.row]
            ))),
        }
    }

    fn deserialize_option<V: serde::de::Visitor<'de>>(
        self,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        if let Node::Leaf(c) = self.node
            && self.section.kinds[*c][self.row] == Kind::Null as u8
        {
            return visitor.visit_none();
        }
        visitor.visit_some(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct newtype_struct seq tuple
        tuple_struct map struct enum identifier ignored_any
    }
}

/// The present fields of an object in one row.
struct Fields<'s, 'a> {
    section: &'s Section<'a>,
    fields: &'s [(String, Node)],
    row: usize,
    next: usize,
}

impl<'de> serde::de::MapAccess<'de> for Fields<'_, '_> {
    type Error = DeError;

    fn next_key_seed<K: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        while let Some((key, node)) = self.fields.get(self.next) {
            if node.present(self.section, self.row) {
                return seed
                    .deserialize(serde::de::value::StrDeserializer::new(key))
                    .map(Some);
            }
            self.next += 1;
        }
        Ok(None)
    }

    fn next_value_seed<V: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, DeError> {
        let node = &self.fields[self.next].1;
        self.next += 1;
        seed.deserialize(Field {
            section: self.section,
            node,
            row: self.row,
        })
    }
}

/// Per column, its kind bytes and its values.
type Split<'a> = (Vec<&'a [u8]>, Vec<Vec<u64>>);

/// A decoded run: its hash, its record without the epochs, its epochs.
pub type DecodedRun<T> = (String, Value, Vec<T>);

/// The kind bytes and values of each column of a section of `rows` rows, checking its size
/// first (so that no length read from the file sizes an allocation).
fn split<'a>(columns: &[Column], rows: usize, data: &'a [u8]) -> Result<Split<'a>, String> {
    let want = columns
        .len()
        .checked_mul(rows)
        .and_then(|n| n.checked_mul(9))
        .ok_or_else(|| format!("{} columns of {rows} epochs overflow", columns.len()))?;
    if columns.is_empty() && rows > 0 {
        return Err(format!("{rows} epochs but no columns"));
    }
    if data.len() != want {
        return Err(format!(
            "the column section holds {} bytes, {} columns of {rows} epochs need {want}",
            data.len(),
            columns.len()
        ));
    }
    let mut kinds = Vec::with_capacity(columns.len());
    let mut values = Vec::with_capacity(columns.len());
    for (c, column) in columns.iter().enumerate() {
        let base = c * rows * 9;
        kinds.push(&data[base..base + rows]);
        let bytes = &data[base + rows..base + rows * 9];
        values.push(match column.layout {
            Layout::Plain => bytes
                .chunks_exact(8)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
                .collect(),
            Layout::Shuffled => (0..rows)
                .map(|r| {
                    let mut b = [0u8; 8];
                    for (i, byte) in b.iter_mut().enumerate() {
                        *byte = bytes[i * rows + r];
                    }
                    u64::from_le_bytes(b)
                })
                .collect(),
        });
    }
    Ok((kinds, values))
}

/// Per run, the SHA-256 (lower-case hex) of its content: its run hash, its record without the
/// epochs (as JSON), its number of epochs, and for each column it has a value in (by path
/// order, so that neither the batch's column order, the other runs of the batch nor the
/// plain or shuffled layout enter it) the path, each row's kind byte and each row's 64 bits.
/// The same run gives the same digest in any batch of layout version 3.
pub fn digests(columns: &[Column], metas: &[RunMeta], data: &[u8]) -> Result<Vec<String>, String> {
    let rows: usize = metas.iter().map(|m| m.epochs).sum();
    let (kinds, values) = split(columns, rows, data)?;
    Ok(digests_of(columns, metas, &kinds, &values))
}

fn digests_of(
    columns: &[Column],
    metas: &[RunMeta],
    kinds: &[&[u8]],
    values: &[Vec<u64>],
) -> Vec<String> {
    use sha2::Digest;
    let mut order: Vec<usize> = (0..columns.len()).collect();
    order.sort_by(|&a, &b| columns[a].path.cmp(&columns[b].path));
    let mut start = 0;
    let mut out = Vec::with_capacity(metas.len());
    let mut buffer = Vec::new();
    for meta in metas {
        let rows = start..start + meta.epochs;
        let mut h = sha2::Sha256::new();
        h.update(b"feedfreq-run-record\0");
        h.update(meta.run_hash.as_bytes());
        h.update([0]);
        h.update(serde_json::to_string(&meta.record).expect("a value serialises"));
        h.update([0]);
        h.update((meta.epochs as u64).to_le_bytes());
        for &c in &order {
            let k = &kinds[c][rows.clone()];
            if k.iter().all(|&b| b == Kind::Absent as u8) {
                continue;
            }
            buffer.clear();
            buffer.extend_from_slice(columns[c].path.as_bytes());
            buffer.push(0);
            buffer.extend_from_slice(k);
            for v in &values[c][rows.clone()] {
                buffer.extend_from_slice(&v.to_le_bytes());
            }
            h.update(&buffer);
        }
        out.push(hex(&h.finalize()));
        start = rows.end;
    }
    out
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    bytes
        .iter()
        .fold(String::with_capacity(bytes.len() * 2), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
}

/// Decodes the runs of a column section: per run its hash, its record without the epochs (as
/// written) and its epochs as `T` (the record's epoch type, or [`Value`]), read straight from
/// the columns without building JSON values.
pub fn decode<T: serde::de::DeserializeOwned>(
    columns: &[Column],
    metas: Vec<RunMeta>,
    data: &[u8],
) -> Result<Vec<(String, Value, Vec<T>)>, String> {
    decode_with_digests(columns, metas, data).map(|(runs, _)| runs)
}

/// A run's digest as its line gives it (`None` before layout version 3) and as its content
/// gives it ([`digests`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DigestPair {
    /// The digest its line records.
    pub stored: Option<String>,
    /// The digest its content gives.
    pub computed: String,
}

/// [`decode`], with each run's [`DigestPair`].
pub fn decode_with_digests<T: serde::de::DeserializeOwned>(
    columns: &[Column],
    metas: Vec<RunMeta>,
    data: &[u8],
) -> Result<(Vec<DecodedRun<T>>, Vec<DigestPair>), String> {
    let rows: usize = metas.iter().map(|m| m.epochs).sum();
    let (kinds, values) = split(columns, rows, data)?;
    let digests: Vec<DigestPair> = digests_of(columns, &metas, &kinds, &values)
        .into_iter()
        .zip(&metas)
        .map(|(computed, m)| DigestPair {
            stored: m.digest.clone(),
            computed,
        })
        .collect();
    let mut section = Section {
        kinds,
        values,
        tree: Node::Object(Vec::new()),
    };
    for (c, column) in columns.iter().enumerate() {
        section.tree.insert(&column.path, c);
    }
    let Node::Object(top) = &section.tree else {
        unreachable!("the tree's root is an object");
    };
    let mut row = 0;
    let mut out = Vec::with_capacity(metas.len());
    for meta in metas {
        let mut epochs = Vec::with_capacity(meta.epochs);
        for _ in 0..meta.epochs {
            let fields = Fields {
                section: &section,
                fields: top,
                row,
                next: 0,
            };
            let epoch = T::deserialize(serde::de::value::MapAccessDeserializer::new(fields))
                .map_err(|e| format!("run {}, epoch row {row}: {e}", meta.run_hash))?;
            epochs.push(epoch);
            row += 1;
        }
        if !meta.record.is_object() {
            return Err(format!(
                "run {}: the record is not an object",
                meta.run_hash
            ));
        }
        out.push((meta.run_hash, meta.record, epochs));
    }
    Ok((out, digests))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The decoded runs as whole JSON records again.
    fn values(runs: Vec<(String, Value, Vec<Value>)>) -> Vec<(String, Value)> {
        runs.into_iter()
            .map(|(hash, mut record, epochs)| {
                record["epochs"] = Value::Array(epochs);
                (hash, record)
            })
            .collect()
    }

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
        let back = values(decode(&enc.columns, enc.metas.clone(), &enc.data).unwrap());
        assert_eq!(back, runs);
        // Bits, not just values: 1.0 stays a float, -0.0 keeps its sign.
        let text = serde_json::to_string(&back[0].1).unwrap();
        assert!(text.contains("\"d\":-0.0"), "{text}");
        assert_eq!(
            serde_json::to_string(&back[2].1).unwrap(),
            serde_json::to_string(&runs[2].1).unwrap()
        );
        // A truncated or padded section is refused.
        assert!(decode::<Value>(&enc.columns, enc.metas.clone(), &enc.data[1..]).is_err());
        let mut bad = enc.data.clone();
        bad[0] = 9;
        let err = decode::<Value>(&enc.columns, enc.metas, &bad).unwrap_err();
        assert!(err.contains("kind byte 9"), "{err}");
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
        let back = values(decode(&enc.columns, enc.metas, &enc.data).unwrap());
        assert_eq!(back[0].1["epochs"], Value::Array(epochs));
    }
}
