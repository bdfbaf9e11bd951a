//! The one error for a file that could not be read or written: what was being done, to which
//! file, and the operating system's reason. Recorders and experiments share it.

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
