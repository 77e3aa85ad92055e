//! Screening a URDF before it is trusted: the checks that run before `urdf-rs` parses the
//! text, so that no file can exhaust the stack, the memory or the time of a command, and no
//! number is read other than as written.
//!
//! `urdf-rs` recurses once per nesting level (a file nested 30,000 elements deep overflows the
//! stack), keeps every element (100,000 joints take about a minute and a gigabyte before any
//! cap on the chain applies), and reads a vector attribute by dropping the tokens it cannot
//! parse (`xyz="1 foo 2 3"` becomes (1, 2, 3)). One linear pass over the text, here, bounds
//! the nesting depth and the number of links and joints, requires the root element to be
//! `<robot>`, and holds every `xyz`, `rpy` and joint-limit value to exactly the numbers it must
//! have, finite and within [`MAX_COORDINATE`]. Reading a file is bounded too: only regular files
//! (a FIFO would block, `/dev/zero` never ends), at most [`max_file_bytes`] bytes.

use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Deepest element nesting accepted. A URDF's deepest element (a mesh inside a geometry inside
/// a visual inside a link inside the robot) lies at depth 5.
pub const MAX_DEPTH: usize = 32;
/// Most `<link>` elements, and most `<joint>` elements, a URDF may hold (the largest robot
/// descriptions in common use hold a few hundred).
pub const MAX_ELEMENTS: usize = 4096;
/// Largest magnitude of a coordinate: an origin's `xyz` (metres) and `rpy` (radians), an axis,
/// a joint limit, a tool offset.
pub const MAX_COORDINATE: f64 = 1.0e3;
/// The default of [`max_file_bytes`]: the shipped URDFs are 10 to 40 kB.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 16 << 20;

static MAX_FILE_BYTES: AtomicU64 = AtomicU64::new(DEFAULT_MAX_FILE_BYTES);

/// The largest robot file or URDF read, in bytes ([`DEFAULT_MAX_FILE_BYTES`] unless raised).
pub fn max_file_bytes() -> u64 {
    MAX_FILE_BYTES.load(Ordering::Relaxed)
}

/// Sets [`max_file_bytes`] for the process (`cargo xtask --max-robot-file-bytes`).
pub fn set_max_file_bytes(bytes: u64) {
    MAX_FILE_BYTES.store(bytes, Ordering::Relaxed);
}

/// Reads the text of `path` (`what` names it in errors): a regular file, symlinks followed, of
/// at most [`max_file_bytes`] bytes, read with that bound whatever its metadata says.
pub fn read_file(path: &Path, what: &str) -> Result<String, String> {
    read_capped(path, what, max_file_bytes())
}

/// [`read_file`] with the cap `cap`.
fn read_capped(path: &Path, what: &str, cap: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    if !meta.is_file() {
        return Err(format!(
            "cannot read {what}: not a regular file (a folder, FIFO or device is not read)"
        ));
    }
    let too_big = |n: u64| {
        format!(
            "cannot read {what}: {n} bytes or more, above the {cap} allowed (raise the cap with \
             --max-robot-file-bytes)"
        )
    };
    if meta.len() > cap {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    let mut bytes = Vec::new();
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {what}: {e}"))?;
    if bytes.len() as u64 > cap {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| format!("cannot read {what}: not UTF-8 text ({e})"))
}

/// Screens URDF text before it is parsed (see the module doc). The error says what is wrong,
/// with the element and the allowed values.
pub fn screen(text: &str) -> Result<(), String> {
    let mut depth = 0usize;
    let mut root: Option<&str> = None;
    let (mut links, mut joints) = (0usize, 0usize);
    let mut at = 0usize;
    while let Some(offset) = text[at..].find('<') {
        let start = at + offset;
        let rest = &text[start..];
        // Comments, processing instructions, CDATA and declarations hold no elements.
        let skip = [
            ("<!--", "-->"),
            ("<?", "?>"),
            ("<![CDATA[", "]]>"),
            ("<!", ">"),
        ]
        .iter()
        .find(|(open, _)| rest.starts_with(open));
        if let Some((open, close)) = skip {
            let end = rest[open.len()..]
                .find(close)
                .ok_or_else(|| format!("a `{open}` that is never closed"))?;
            at = start + open.len() + end + close.len();
            continue;
        }
        let len = tag_len(rest).ok_or("an element tag that is never closed (no `>`)")?;
        let tag = &rest[1..len - 1];
        at = start + len;
        if tag.starts_with('/') {
            depth = depth.saturating_sub(1);
            continue;
        }
        let self_closing = tag.ends_with('/');
        let body = tag.strip_suffix('/').unwrap_or(tag);
        let name_len = body
            .find(|c: char| c.is_ascii_whitespace())
            .unwrap_or(body.len());
        let name = &body[..name_len];
        if depth == 0 {
            if let Some(first) = root {
                return Err(format!(
                    "a second top-level element <{name}> after <{first}>: a URDF has one <robot>"
                ));
            }
            if name != "robot" {
                return Err(format!(
                    "not a URDF: its top-level element is <{name}>, a URDF's is <robot>"
                ));
            }
            root = Some(name);
        }
        depth += 1;
        if depth > MAX_DEPTH {
            return Err(format!(
                "elements nested more than {MAX_DEPTH} deep (at <{name}>); a URDF's nest about 5"
            ));
        }
        if depth == 2 {
            let count = match name {
                "link" => &mut links,
                "joint" => &mut joints,
                _ => &mut 0,
            };
            *count += 1;
            if *count > MAX_ELEMENTS {
                return Err(format!(
                    "more than {MAX_ELEMENTS} <{name}> elements; allowed are at most {MAX_ELEMENTS}"
                ));
            }
        }
        check_attributes(name, &body[name_len..])?;
        if self_closing {
            depth -= 1;
        }
    }
    if root.is_none() {
        return Err("not a URDF: it holds no <robot> element".into());
    }
    Ok(())
}

/// The length of the tag at the start of `text` (from `<` through its `>`), quotes respected.
fn tag_len(text: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in text.char_indices().skip(1) {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '>') => return Some(i + 1),
            _ => {}
        }
    }
    None
}

/// The numbers of an element that the chain is computed from: how many each attribute holds.
fn expected(element: &str, attribute: &str) -> Option<usize> {
    match (element, attribute) {
        ("origin", "xyz" | "rpy") | ("axis", "xyz") => Some(3),
        ("limit", "lower" | "upper") => Some(1),
        _ => None,
    }
}

/// Checks the numeric attributes of one element (`attributes` is the tag after its name).
fn check_attributes(element: &str, attributes: &str) -> Result<(), String> {
    let mut rest = attributes;
    loop {
        rest = rest.trim_start();
        let Some(eq) = rest.find('=') else {
            return Ok(());
        };
        let attribute = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let Some(quote) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            return Err(format!(
                "<{element} {attribute}=...>: the value is not quoted"
            ));
        };
        let Some(close) = after[1..].find(quote) else {
            return Err(format!(
                "<{element} {attribute}=...>: the quoted value is never closed"
            ));
        };
        let value = &after[1..1 + close];
        rest = &after[close + 2..];
        let Some(count) = expected(element, attribute) else {
            continue;
        };
        let tokens: Vec<&str> = value.split_ascii_whitespace().collect();
        let numbers: Vec<f64> = tokens.iter().filter_map(|t| t.parse().ok()).collect();
        let good = tokens.len() == count
            && numbers.len() == count
            && numbers
                .iter()
                .all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE);
        if !good {
            return Err(format!(
                "<{element} {attribute}=\"{value}\">: allowed {} finite number{} of magnitude at \
                 most {MAX_COORDINATE}",
                if count == 1 { "is one" } else { "are three" },
                if count == 1 { "" } else { "s" }
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"<?xml version="1.0"?>
<!-- a comment with <tags> inside -->
<robot name="arm">
  <link name="base"><visual><geometry><box size="1 2 3"/></geometry></visual></link>
  <link name="l1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

    #[test]
    fn a_urdf_passes_and_each_hostile_shape_is_named() {
        assert_eq!(screen(ARM), Ok(()));
        let deep = format!(
            "<robot name=\"x\">{}{}</robot>",
            "<a>".repeat(30_000),
            "</a>".repeat(30_000)
        );
        let many = format!(
            "<robot name=\"x\">{}</robot>",
            "<joint name=\"j\"/>".repeat(MAX_ELEMENTS + 1)
        );
        for (text, want) in [
            (deep, "nested more than 32 deep"),
            (many, "more than 4096 <joint> elements"),
            ("<foo/>".to_owned(), "its top-level element is <foo>"),
            (String::new(), "holds no <robot> element"),
            ("<!-- only a comment -->".to_owned(), "holds no <robot>"),
            (
                "<robot name=\"x\"/><robot/>".to_owned(),
                "a second top-level",
            ),
            (ARM.replace("0 0 0.1", "1 foo 2 3"), "xyz=\"1 foo 2 3\""),
            (ARM.replace("0 0 0.1", "NaN 0 0"), "xyz=\"NaN 0 0\""),
            (ARM.replace("0 0 0.1", "inf 0 0"), "xyz=\"inf 0 0\""),
            (ARM.replace("0 0 0.1", "1e308 0 0"), "xyz=\"1e308 0 0\""),
            (ARM.replace("0 0 0.1", "0 0"), "are three finite numbers"),
            (ARM.replace("rpy=\"0 0 0\"", "rpy=\"0 0 x\""), "rpy="),
            (ARM.replace("lower=\"-3\"", "lower=\"-1e20\""), "lower="),
            ("<robot name=\"x\"><link".to_owned(), "never closed"),
        ] {
            let got = screen(&text).expect_err(want);
            assert!(got.contains(want), "want `{want}` in `{got}`");
        }
    }

    #[test]
    fn a_file_that_is_not_regular_or_too_large_is_not_read() {
        let dir = std::env::temp_dir().join(format!("feedfreq-screen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let got = read_file(&dir, "the folder").unwrap_err();
        assert!(got.contains("not a regular file"), "{got}");
        let big = dir.join("big.urdf");
        std::fs::write(&big, vec![b' '; 100]).unwrap();
        assert!(read_file(&big, "it").is_ok());
        let got = read_capped(&big, "it", 99).unwrap_err();
        assert!(got.contains("above the 99 allowed"), "{got}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
