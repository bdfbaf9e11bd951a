//! Writing to stdout and stderr the way Unix tools do: when the reader of a pipe has gone
//! (`proxemic check worlds/*.toml | head -1`), the process ends at once, quietly, instead of
//! panicking as `println!` does ("failed printing to stdout: Broken pipe", exit 101).
//!
//! Rust ignores SIGPIPE, so a write to a closed pipe is an `io::ErrorKind::BrokenPipe` error.
//! Setting SIGPIPE back to its default would end the process in the kernel instead, but also
//! on a write to the pipe into `ffmpeg` (`proxemic lesson`), whose failure the lesson reports;
//! so the command line writes through [`stdout`] and [`stderr`] (the `outln!`, `out!` and
//! `errln!` macros of `cli`) and only those end the process on a closed pipe.

use std::fmt;
use std::io::{self, Write};
use std::sync::Mutex;

/// The exit status after a write to a closed pipe: 128 + SIGPIPE (13), what a shell reports
/// for a tool that SIGPIPE ended, so `set -o pipefail` sees it as it sees `yes | head -1`.
pub const EXIT_BROKEN_PIPE: i32 = 141;

/// The private runtime folder `main` may have made, removed before a quiet exit (an exit
/// runs no destructor).
static RUNTIME_DIR: Mutex<Option<tempfile::TempDir>> = Mutex::new(None);

/// Keeps `dir` until the process ends: [`release`] at the end of `main`, or a quiet exit.
pub fn keep_until_exit(dir: tempfile::TempDir) {
    *RUNTIME_DIR.lock().unwrap_or_else(|e| e.into_inner()) = Some(dir);
}

/// Removes the folder given to [`keep_until_exit`], if any.
pub fn release() {
    drop(RUNTIME_DIR.lock().unwrap_or_else(|e| e.into_inner()).take());
}

/// Writes `args` to stdout; ends the process if stdout cannot be written.
pub fn stdout(args: fmt::Arguments<'_>) {
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        gone(&e, "stdout");
    }
}

/// Writes `args` to stderr; ends the process if stderr cannot be written.
pub fn stderr(args: fmt::Arguments<'_>) {
    if let Err(e) = io::stderr().lock().write_fmt(args) {
        gone(&e, "stderr");
    }
}

/// Ends the process after a failed write to `stream`: quietly with [`EXIT_BROKEN_PIPE`] when
/// the pipe's reader has gone, else (say, stdout redirected to a full disk) with status 1 and
/// a line on stderr, if stderr is still there.
fn gone(err: &io::Error, stream: &str) -> ! {
    release();
    if err.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(EXIT_BROKEN_PIPE);
    }
    if stream == "stdout" {
        let _ = writeln!(io::stderr(), "proxemic: cannot write to stdout: {err}");
    }
    std::process::exit(1)
}
