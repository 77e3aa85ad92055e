//! The one writer of a spec's files: it writes a file only in the formats the spec's `outputs`
//! asks for (`bench_harness::spec::Format`), atomically, and remembers what it wrote, so that the
//! analyses here and the table targets of `xtask` (Tables 1 and 2) report their files alike.

use feedfreq_bench_harness::spec::{Format, Spec};
use feedfreq_bench_harness::store::{StoreError, write_replaceable};
use std::path::{Path, PathBuf};

/// Writes a spec's files, each only in the formats its `outputs` asks for, and remembers what it
/// wrote.
#[derive(Debug, Default)]
pub struct Writer {
    /// The spec's `outputs`: files of other formats are not written.
    wanted: Vec<Format>,
    files: Vec<PathBuf>,
}

impl Writer {
    /// A writer for `spec`'s outputs.
    pub fn for_spec(spec: &Spec) -> Writer {
        Writer {
            wanted: spec.outputs.clone(),
            files: Vec::new(),
        }
    }

    /// Whether the spec asks for `path`'s format.
    pub fn wants(&self, path: &Path) -> bool {
        Format::selects(&self.wanted, path)
    }

    /// Writes `text` to `path` (through a temporary file and a rename) if the spec asks for its
    /// format.
    pub fn write(&mut self, path: &Path, text: &str) -> Result<(), StoreError> {
        if self.wants(path) {
            write_replaceable(path, text.as_bytes())?;
            self.files.push(path.to_path_buf());
        }
        Ok(())
    }

    /// Runs `draw` on `path` if the spec asks for its format (figures write themselves).
    pub fn draw<E>(
        &mut self,
        path: &Path,
        draw: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<(), E> {
        if self.wants(path) {
            draw(path)?;
            self.files.push(path.to_path_buf());
        }
        Ok(())
    }

    /// The files written so far, in order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }
}
