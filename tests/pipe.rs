//! The command line in a pipe: when the reader has gone (`proxemic check worlds/*.toml |
//! head -1`), a subcommand ends quietly with status 141, as Unix tools do, instead of
//! panicking ("failed printing to stdout: Broken pipe", status 101).
//!
//! Each case runs the binary with stdout (or stderr) the write end of a pipe whose read end is
//! closed before the binary starts, so its first write fails, every time.

use std::path::Path;
use std::process::{Command, Output, Stdio};

/// `cli::out::EXIT_BROKEN_PIPE`: 128 + SIGPIPE.
const EXIT_BROKEN_PIPE: i32 = 141;

/// Which of the binary's streams goes to a closed pipe.
#[derive(Clone, Copy, Debug)]
enum Closed {
    Stdout,
    Stderr,
}

/// Runs `proxemic args` from the repository root with `closed` a pipe nobody reads; the other
/// stream is captured.
fn run_into_closed_pipe(args: &[&str], closed: Closed) -> Output {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_proxemic"));
    cmd.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null());
    match closed {
        Closed::Stdout => cmd.stdout(writer).stderr(Stdio::piped()),
        Closed::Stderr => cmd.stderr(writer).stdout(Stdio::piped()),
    };
    cmd.output().expect("the binary runs")
}

/// Asserts that `proxemic args` ended quietly on its closed `closed` stream.
fn assert_quiet(args: &[&str], closed: Closed) {
    let out = run_into_closed_pipe(args, closed);
    let other = match closed {
        Closed::Stdout => String::from_utf8_lossy(&out.stderr).into_owned(),
        Closed::Stderr => String::from_utf8_lossy(&out.stdout).into_owned(),
    };
    assert_ne!(
        out.status.code(),
        Some(101),
        "proxemic {args:?} panicked with {closed:?} closed: {other}"
    );
    assert!(
        !other.contains("panicked"),
        "proxemic {args:?} with {closed:?} closed: {other}"
    );
    assert_eq!(
        out.status.code(),
        Some(EXIT_BROKEN_PIPE),
        "proxemic {args:?} with {closed:?} closed should end at its first write: {other}"
    );
}

/// The shipped world files, as arguments.
fn shipped_worlds() -> Vec<String> {
    let mut worlds: Vec<String> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds"))
            .expect("worlds/")
            .map(|e| e.expect("an entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .map(|p| {
                format!(
                    "worlds/{}",
                    p.file_name().expect("a name").to_string_lossy()
                )
            })
            .collect();
    worlds.sort();
    worlds
}

#[test]
fn check_ends_quietly_when_stdout_is_closed() {
    let mut args = vec!["check".to_string()];
    args.extend(shipped_worlds());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_quiet(&args, Closed::Stdout);
}

#[test]
fn check_of_a_broken_world_ends_quietly_when_stderr_is_closed() {
    // The diagnostic goes to stderr; the failure at the end too.
    let broken =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken_worlds"))
            .expect("tests/broken_worlds/")
            .map(|e| e.expect("an entry").path())
            .find(|p| p.extension().is_some_and(|x| x == "toml"))
            .expect("a broken world");
    let broken = broken.to_string_lossy().into_owned();
    assert_quiet(&["check", &broken], Closed::Stderr);
}

#[test]
fn run_and_resume_end_quietly_when_stdout_is_closed() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let out = dir.path().join("run");
    let out = out.to_string_lossy().into_owned();
    let world = "worlds/straight.toml";
    assert_quiet(
        &["run", world, "--out", &out, "--duration", "0.2"],
        Closed::Stdout,
    );
    // A checkpoint to resume from, written with stdout read as usual.
    let status = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", world, "--out", &out, "--duration", "0.4"])
        .args(["--checkpoint-every", "0.2"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .status()
        .expect("the binary runs");
    assert!(status.success());
    let checkpoint = format!("{out}/checkpoint.bin");
    assert_quiet(&["resume", &checkpoint, "--out", &out], Closed::Stdout);
}

#[test]
fn compare_sweep_and_the_benchmarks_end_quietly_when_stdout_is_closed() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let world = "worlds/straight.toml";
    let (cmp, csv, merged) = (path("cmp"), path("sweep.csv"), path("merged.csv"));
    assert_quiet(
        &[
            "compare",
            world,
            "--controllers",
            "pid,open_loop",
            "--duration",
            "0.2",
            "--out",
            &cmp,
        ],
        Closed::Stdout,
    );
    let sweep = [
        "sweep",
        world,
        "--set",
        "seed=1..2",
        "--set",
        "run.duration_s=0.2",
        "--out",
        &csv,
    ];
    assert_quiet(&sweep, Closed::Stdout);
    // A sweep prints once its CSV is written, so the CSV is there to merge.
    assert!(Path::new(&csv).is_file(), "the sweep wrote no {csv}");
    assert_quiet(&["sweep", "merge", "--out", &merged, &csv], Closed::Stdout);
    assert_quiet(
        &["bench", "run", world, "--repeats", "1", "--duration", "0.2"],
        Closed::Stdout,
    );
    assert_quiet(
        &[
            "bench",
            "crowd",
            "--sizes",
            "10",
            "--steps",
            "5",
            "--repeats",
            "1",
        ],
        Closed::Stdout,
    );
    assert_quiet(
        &["bench", "soak", "--duration", "1", "--crowd", "10"],
        Closed::Stdout,
    );
}

#[test]
fn help_and_version_end_quietly_when_stdout_is_closed() {
    // clap prints them; it ignores a failed write and exits 0.
    for args in [&["--help"][..], &["--version"], &["run", "--help"]] {
        let out = run_into_closed_pipe(args, Closed::Stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_ne!(out.status.code(), Some(101), "{args:?}: {stderr}");
    }
}

#[test]
fn the_command_line_prints_only_through_the_pipe_safe_writer() {
    // `println!` and friends panic on a closed pipe; `src/cli/out.rs` is the one writer.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut offenders = Vec::new();
    let mut stack = vec![src];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("a folder") {
            let path = e.expect("an entry").path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("a source file");
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                let bare = ["println!", "print!", "eprintln!", "eprint!", "dbg!"]
                    .iter()
                    .any(|m| {
                        code.match_indices(m).any(|(i, _)| {
                            i == 0
                                || !code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_')
                        })
                    });
                if bare {
                    offenders.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "print through outln!/out!/errln! (src/cli/out.rs), which end quietly on a closed pipe:\n{}",
        offenders.join("\n")
    );
}
