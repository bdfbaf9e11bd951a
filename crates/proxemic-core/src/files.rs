//! The one error for a file that could not be read or written: what was being done, to which
//! file, and the operating system's reason. Recorders and experiments share it.

use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file or folder operation that failed.
#[derive(Debug, thiserror::Error)]
#[error("{action} {}: {source}", path.display())]
pub struct FileError {
    /// What was being done ("cannot write", "cannot rename", ...).
    pub action: &'static str,
    /// The file or folder.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: std::io::Error,
}

/// Names the action and the file of an I/O result's error.
pub trait FileContext<T> {
    /// The result, its error a [`FileError`] saying `action` on `path`.
    fn file_context(self, action: &'static str, path: &Path) -> Result<T, FileError>;
}

impl<T> FileContext<T> for std::io::Result<T> {
    fn file_context(self, action: &'static str, path: &Path) -> Result<T, FileError> {
        self.map_err(|source| FileError {
            action,
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Makes `dir` (and its parents) if missing and checks that a file can be made in it, so a
/// run or a sweep fails before it starts rather than hours in. The probe file is removed.
pub fn ensure_writable_dir(dir: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(dir).file_context("cannot create the folder", dir)?;
    let probe = dir.join(format!(".proxemic-write-probe-{}", std::process::id()));
    let written = std::fs::File::create_new(&probe).and_then(|mut f| {
        f.write_all(b"probe\n")?;
        f.sync_all()
    });
    // Remove it even when the write failed half way; a probe that cannot be removed is
    // harmless and says nothing about the folder.
    let _ = std::fs::remove_file(&probe);
    written.file_context("cannot write into", dir)
}

/// Checks that the file `path` can be written: not a folder, its folder made and writable
/// (see [`ensure_writable_dir`]). Writes nothing at `path` itself.
pub fn ensure_writable_file(path: &Path) -> Result<(), FileError> {
    if path.is_dir() {
        return Err(FileError {
            action: "cannot write",
            path: path.to_path_buf(),
            source: std::io::Error::other("it is a folder; name a file"),
        });
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) => ensure_writable_dir(parent),
        None => ensure_writable_dir(Path::new(".")),
    }
}

/// A run stopped because one of its files could not be written (a full disk, an I/O error):
/// which file, how far the run got, and how much of the file is kept.
#[derive(Debug, thiserror::Error)]
#[error(
    "cannot write {}: {source}; the run stopped at t = {at_s:.3} s simulated, and the file \
     keeps its first {rows} complete row(s) under its .partial name",
    path.display()
)]
pub struct WriteStopped {
    /// The file (its `.partial` name).
    pub path: PathBuf,
    /// Simulated time when the write failed, s.
    pub at_s: f64,
    /// Complete data rows the file keeps (the header not counted).
    pub rows: u64,
    /// The cause.
    #[source]
    pub source: std::io::Error,
}

/// Where [`RowSink`] writes: a file that can be cut back to a length after a failed write.
pub trait RowFile: Write {
    /// Cuts the file to its first `len_bytes` bytes and writes on from there.
    fn truncate_to(&mut self, len_bytes: u64) -> std::io::Result<()>;
    /// Makes what was written durable (`fsync` for a file).
    fn sync(&mut self) -> std::io::Result<()>;
}

impl RowFile for std::fs::File {
    fn truncate_to(&mut self, len_bytes: u64) -> std::io::Result<()> {
        self.set_len(len_bytes)?;
        self.seek(SeekFrom::Start(len_bytes)).map(|_| ())
    }

    fn sync(&mut self) -> std::io::Result<()> {
        self.sync_all()
    }
}

/// Bytes of whole rows gathered before they go to the file in one write.
const CHUNK_BYTES: usize = 64 * 1024;

/// The writer under a `csv::Writer` that keeps its file valid CSV: the CSV writer is flushed
/// after every record, and each flush marks a row boundary. Whole rows go to the file in
/// chunks; when a write fails, the file is cut back to the last row boundary it held, so it
/// never ends in half a row, and every later write fails.
pub struct RowSink<F: RowFile> {
    file: F,
    /// Bytes of the record being formatted (not yet a whole row).
    pending: Vec<u8>,
    /// Whole rows not yet on the file.
    whole: Vec<u8>,
    whole_records: u64,
    /// Bytes on the file; always a row boundary.
    file_bytes: u64,
    file_records: u64,
    failed: bool,
    /// Set through a shared reference (a `csv::Writer` lends only that): the next flush also
    /// writes every whole row and syncs.
    sync_requested: std::cell::Cell<bool>,
}

impl<F: RowFile> RowSink<F> {
    /// A sink writing to `file` (empty, at its start).
    pub fn new(file: F) -> RowSink<F> {
        RowSink {
            file,
            pending: Vec::new(),
            whole: Vec::with_capacity(CHUNK_BYTES),
            whole_records: 0,
            file_bytes: 0,
            file_records: 0,
            failed: false,
            sync_requested: std::cell::Cell::new(false),
        }
    }

    /// A sink writing on after the first `file_bytes` bytes of `file`, which hold
    /// `file_records` whole records (the header included) and where `file` stands now: a
    /// recording resumed from a checkpoint.
    pub fn resume(file: F, file_bytes: u64, file_records: u64) -> RowSink<F> {
        RowSink {
            file_bytes,
            file_records,
            ..RowSink::new(file)
        }
    }

    /// Records (the header included) that are on the file.
    pub fn records_on_file(&self) -> u64 {
        self.file_records
    }

    /// Bytes on the file, always a row boundary.
    pub fn bytes_on_file(&self) -> u64 {
        self.file_bytes
    }

    /// Asks the next flush to write every whole row gathered so far and make the file
    /// durable, keeping it open: a checkpoint's mark of where the file stands.
    pub fn request_sync(&self) {
        self.sync_requested.set(true);
    }

    /// Writes the whole rows gathered so far to the file; on failure cuts the file back to
    /// the last row boundary it held and fails from then on.
    pub fn write_whole_rows(&mut self) -> std::io::Result<()> {
        if self.failed {
            return Err(std::io::Error::other(
                "an earlier write to this file failed",
            ));
        }
        if self.whole.is_empty() {
            return Ok(());
        }
        match self.file.write_all(&self.whole) {
            Ok(()) => {
                self.file_bytes += self.whole.len() as u64;
                self.file_records += self.whole_records;
                self.whole.clear();
                self.whole_records = 0;
                Ok(())
            }
            Err(e) => {
                self.failed = true;
                // Best effort: where even the cut fails (a device), the write error is the
                // one worth reporting.
                let _ = self.file.truncate_to(self.file_bytes);
                Err(e)
            }
        }
    }

    /// Writes the rest of the whole rows, syncs, and returns the file; half a row still
    /// pending is dropped.
    pub fn finish(mut self) -> std::io::Result<F> {
        self.write_whole_rows()?;
        self.file.sync()?;
        Ok(self.file)
    }
}

impl<F: RowFile> Write for RowSink<F> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.failed {
            return Err(std::io::Error::other(
                "an earlier write to this file failed",
            ));
        }
        self.pending.extend_from_slice(buf);
        Ok(buf.len())
    }

    /// A row boundary: what was written since the last flush is one whole record.
    fn flush(&mut self) -> std::io::Result<()> {
        if !self.pending.is_empty() {
            self.whole.append(&mut self.pending);
            self.whole_records += 1;
        }
        if self.sync_requested.take() {
            self.write_whole_rows()?;
            return self.file.sync();
        }
        if self.whole.len() >= CHUNK_BYTES {
            self.write_whole_rows()?;
        }
        Ok(())
    }
}
