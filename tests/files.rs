//! Outputs that cannot be written: refused before a run starts (a file in the way), or, when
//! a write fails mid-run (a full disk), the run stops with an error naming the file, how far
//! it got and how many rows it kept, and the file stays valid CSV up to its last whole row.

use proxemic::files::{RowFile, WriteStopped};
use proxemic::record::{RecordError, RunOptions, TraceWriter, columns, run_headless};
use proxemic::runner::{OnTick, Runner};
use proxemic::sim::Sim;
use proxemic::world::World;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A file that takes `limit_bytes` bytes, then fails as a full disk would (after a short
/// write, so half a row lands first).
struct FullAfter {
    data: Vec<u8>,
    limit_bytes: usize,
}

impl Write for FullAfter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let room = self.limit_bytes.saturating_sub(self.data.len());
        if room == 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::StorageFull,
                "no space left (test)",
            ));
        }
        let n = room.min(buf.len());
        self.data.extend_from_slice(&buf[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl RowFile for &mut FullAfter {
    fn truncate_to(&mut self, len_bytes: u64) -> std::io::Result<()> {
        self.data.truncate(len_bytes as usize);
        Ok(())
    }

    fn sync(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Records `world`'s trace into a file that fills up after `limit_bytes`; returns what the
/// file holds and the error.
fn trace_into_full_file(world: &str, limit_bytes: usize) -> (Vec<u8>, Vec<String>, WriteStopped) {
    let mut file = FullAfter {
        data: Vec::new(),
        limit_bytes,
    };
    let sim = Sim::new(World::load(world).unwrap());
    let header = columns(&sim);
    let partial = PathBuf::from("trace.csv.partial");
    let mut writer = TraceWriter::with_file(
        &mut file,
        partial.clone(),
        PathBuf::from("trace.csv"),
        &sim,
        0,
    )
    .unwrap();
    let mut failed = None;
    let mut runner = Runner::new(sim);
    runner
        .run_to_end(
            &mut [&mut OnTick(|sim: &Sim| {
                if failed.is_none()
                    && let Err(e) = writer.row(sim)
                {
                    failed = Some(e);
                }
            })],
            None,
        )
        .unwrap();
    let err = match failed {
        Some(e) => {
            drop(writer);
            e
        }
        None => match writer.sync(runner.sim().time_s()) {
            Err(e) => e,
            Ok(_) => panic!("the file of {limit_bytes} bytes did not fill up"),
        },
    };
    assert_eq!(err.path, partial);
    (file.data, header, err)
}

/// Every record of `bytes` has the header's fields; returns the data rows.
fn complete_rows(bytes: &[u8], header: &[String]) -> u64 {
    assert!(
        bytes.is_empty() || bytes.ends_with(b"\n"),
        "half a row at the end"
    );
    let mut reader = csv::Reader::from_reader(bytes);
    if !bytes.is_empty() {
        assert_eq!(reader.headers().unwrap().iter().collect::<Vec<_>>(), header);
    }
    let mut rows = 0;
    for r in reader.records() {
        assert_eq!(r.unwrap().len(), header.len());
        rows += 1;
    }
    rows
}

#[test]
fn a_trace_on_a_full_disk_ends_at_its_last_complete_row_and_says_how_far_it_got() {
    // Limits below the first chunk (nothing kept), inside later chunks, and just past one.
    for limit_bytes in [100, 70_000, 150_001, 200_000] {
        let (bytes, header, err) = trace_into_full_file("worlds/straight.toml", limit_bytes);
        let rows = complete_rows(&bytes, &header);
        assert_eq!(rows, err.rows, "limit {limit_bytes}");
        assert!(bytes.len() <= limit_bytes);
        assert!(err.at_s >= 0.0);
        let msg = err.to_string();
        assert!(msg.contains("trace.csv.partial"), "{msg}");
        assert!(msg.contains("no space left (test)"), "{msg}");
        assert!(msg.contains(&format!("first {rows} complete row")), "{msg}");
    }
}

/// Makes `dir/trace.csv.partial` a link to `/dev/full`, where every write fails with ENOSPC.
#[cfg(target_os = "linux")]
fn trace_on_dev_full(dir: &Path) -> bool {
    if !Path::new("/dev/full").exists() {
        eprintln!("no /dev/full; skipped");
        return false;
    }
    std::os::unix::fs::symlink("/dev/full", dir.join("trace.csv.partial")).unwrap();
    true
}

#[cfg(target_os = "linux")]
#[test]
fn a_run_whose_trace_hits_a_full_disk_stops_and_says_so_in_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    if !trace_on_dev_full(dir.path()) {
        return;
    }
    let world = World::load("worlds/straight.toml").unwrap();
    let err = run_headless(world, dir.path(), RunOptions::default()).unwrap_err();
    let RecordError::WriteStopped {
        stopped: source,
        summary_path,
    } = &err
    else {
        panic!("not a write failure: {err}");
    };
    assert_eq!(source.path, dir.path().join("trace.csv.partial"));
    assert_eq!(source.rows, 0);
    // The first chunk filled before the end of the 20 s run.
    assert!(source.at_s > 0.0 && source.at_s < 20.0, "{}", source.at_s);
    assert!(err.to_string().contains("No space left"), "{err}");
    // Nothing looks like a complete run: no trace.csv, and the summary says what happened.
    assert!(!dir.path().join("trace.csv").exists());
    let summary_path = summary_path.as_ref().expect("summary.json was written");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(summary_path).unwrap()).unwrap();
    assert_eq!(summary["outcome"], "write_failed");
    assert!(
        summary["error"]
            .as_str()
            .unwrap()
            .contains("trace.csv.partial")
    );
    assert_eq!(summary["duration_s"].as_f64(), Some(source.at_s));
}

#[cfg(target_os = "linux")]
#[test]
fn proxemic_run_on_a_full_disk_exits_with_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    if !trace_on_dev_full(dir.path()) {
        return;
    }
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", "worlds/straight.toml", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("trace.csv.partial"), "{stderr}");
    assert!(stderr.contains("No space left"), "{stderr}");
    assert!(stderr.contains("stopped at t ="), "{stderr}");
}

/// A path under a regular file: no one, not even root, can make a folder there.
fn blocked(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("a_file"), "in the way\n").unwrap();
    dir.join("a_file").join("out")
}

fn proxemic(args: &[&str], out_flag: &str, out: &Path) -> (Option<i32>, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(args)
        .arg(out_flag)
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn an_out_folder_that_cannot_be_made_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = blocked(dir.path());
    let world = World::load("worlds/straight.toml").unwrap();
    let err = run_headless(world, &out, RunOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains(&out.display().to_string()), "{msg}");
    assert!(msg.contains("cannot create"), "{msg}");

    let (code, stderr) = proxemic(&["run", "worlds/straight.toml"], "--out", &out);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("a_file"), "{stderr}");
    assert!(
        stderr.to_lowercase().contains("not a directory"),
        "{stderr}"
    );
    // The file in the way is untouched.
    assert_eq!(
        std::fs::read_to_string(dir.path().join("a_file")).unwrap(),
        "in the way\n"
    );
}

#[test]
fn sweep_and_compare_refuse_outputs_that_cannot_be_written_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let blocked = blocked(dir.path());
    let csv = blocked.join("sweep.csv");
    let ok = dir.path().join("ok.csv");
    let cases: Vec<(Vec<&str>, &str, &Path)> = vec![
        (
            vec!["sweep", "worlds/straight.toml", "--set", "seed=1..2"],
            "--out",
            &csv,
        ),
        (
            vec![
                "sweep",
                "worlds/straight.toml",
                "--set",
                "seed=1..2",
                "--out",
                ok.to_str().unwrap(),
            ],
            "--keep-runs",
            &blocked,
        ),
        (
            vec!["compare", "worlds/straight.toml", "--controllers", "pid"],
            "--out",
            &blocked,
        ),
    ];
    for (args, flag, out) in cases {
        let (code, stderr) = proxemic(&args, flag, out);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("a_file"), "{args:?}: {stderr}");
        assert!(
            stderr.to_lowercase().contains("not a directory"),
            "{args:?}: {stderr}"
        );
    }
    // No sweep CSV (complete or partial) appeared for the runs refused.
    assert!(!ok.exists());
}

#[test]
fn sweep_out_naming_a_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr) = proxemic(
        &["sweep", "worlds/straight.toml", "--set", "seed=1..2"],
        "--out",
        dir.path(),
    );
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("it is a folder"), "{stderr}");
}
