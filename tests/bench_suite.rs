//! `proxemic bench suite`: its outputs are the same bytes with any number of threads, across
//! shards and a merge and across a SIGKILL and `--resume`; failed episodes are recorded and
//! the suite goes on; bad names list the valid ones; the report's PNGs are drawn; and the
//! three episodes of docs/benchmark.md rerun to the committed numbers.

use proxemic::bench::suite::Suite;
use proxemic::bench::suite::run::{Plan, run_episode};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The small suite of `tests/suites/tiny` (18 episodes of 2 s with two controllers).
fn tiny() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/suites/tiny")
        .display()
        .to_string()
}

fn proxemic() -> Command {
    Command::new(env!("CARGO_BIN_EXE_proxemic"))
}

/// Runs `bench suite` on the tiny suite into `out` with `extra` arguments.
fn suite(out: &Path, extra: &[&str]) -> std::process::Output {
    let out_arg = out.display().to_string();
    let mut args = vec![
        "bench",
        "suite",
        &tiny(),
        "--controllers",
        "impedance,pid",
        "--seeds",
        "3",
        "--out",
        &out_arg,
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = proxemic().args(&args).output().expect("the binary runs");
    assert!(
        o.status.success(),
        "bench suite {args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Every output file of a run, by name, with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

fn assert_same(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&fa),
        names(&fb),
        "{} and {}",
        a.display(),
        b.display()
    );
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{name} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn the_outputs_are_the_same_bytes_with_any_threads_and_across_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    suite(&one, &["--jobs", "1"]);
    suite(&two, &["--jobs", "2"]);
    assert_same(&one, &two);
    let (s0, s1, merged) = (
        tmp.path().join("s0"),
        tmp.path().join("s1"),
        tmp.path().join("all"),
    );
    suite(&s0, &["--shard", "0/2"]);
    suite(&s1, &["--shard", "1/2", "--jobs", "1"]);
    let o = proxemic()
        .args(["bench", "suite", "merge", "--suite", &tiny(), "--out"])
        .arg(&merged)
        .arg(&s0)
        .arg(&s1)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_same(&one, &merged);
    // A shard alone is not the suite: merging it alone is refused.
    let o = proxemic()
        .args(["bench", "suite", "merge", "--suite", &tiny(), "--out"])
        .arg(tmp.path().join("half"))
        .arg(&s0)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("a shard is missing"));
}

#[test]
fn a_killed_suite_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    suite(&whole, &["--jobs", "1"]);
    let killed = tmp.path().join("killed");
    let mut child = proxemic()
        .args([
            "bench",
            "suite",
            &tiny(),
            "--controllers",
            "impedance,pid",
            "--seeds",
            "3",
        ])
        .arg("--out")
        .arg(&killed)
        .args(["--jobs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = killed.join("episodes.jobs");
    // Kill it (SIGKILL) once the journal holds a few finished episodes, mid-run.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let lines = std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count());
        if lines >= 4 {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the journal never grew"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(journal.exists(), "the killed run left its journal");
    assert!(
        !killed.join("episodes.jsonl").exists(),
        "the run was killed before its end"
    );
    let o = suite(&killed, &["--resume"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("done before"));
    assert!(
        !journal.exists(),
        "the journal is removed once the outputs are written"
    );
    assert_same(&whole, &killed);
}

#[test]
fn failed_episodes_are_recorded_and_the_suite_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    suite(&out, &[]);
    let text = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 18);
    let failed: Vec<&serde_json::Value> =
        lines.iter().filter(|l| l["outcome"] == "failed").collect();
    assert_eq!(failed.len(), 6, "the broken scenario's six episodes");
    for f in &failed {
        assert_eq!(f["scenario"], "broken");
        assert!(
            f["error"]
                .as_str()
                .unwrap()
                .contains("desired_speed_mps must be greater than 0")
        );
    }
    let ok = lines.iter().find(|l| l["outcome"] == "ok").unwrap();
    assert_eq!(ok["schema_version"], 1);
    assert_eq!(ok["suite"], "tiny-v1");
    assert_eq!(ok["suite_sha256"].as_str().unwrap().len(), 64);
    assert_eq!(ok["world_sha256"].as_str().unwrap().len(), 64);
    assert!(ok["metrics"]["rho_error_rms_m"].is_number());
    // pandas-style reading: one header, every row as wide.
    for name in ["episodes.csv", "summary.csv"] {
        let mut r = csv::Reader::from_path(out.join(name)).unwrap();
        let width = r.headers().unwrap().len();
        assert!(r.records().all(|x| x.unwrap().len() == width), "{name}");
    }
    // The broken scenario's success rate is 0 of 6 with Wilson's interval.
    let mut r = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let row = r
        .records()
        .map(|x| x.unwrap())
        .find(|x| &x[2] == "broken" && &x[4] == "pid" && &x[5] == "success")
        .unwrap();
    assert_eq!(
        (&row[6], &row[7], &row[8], &row[10]),
        ("3", "0", "0", "wilson")
    );
}

#[test]
fn unknown_suites_and_controllers_list_the_valid_ones() {
    // miette wraps and frames the message: compare its words.
    let words = |o: &std::process::Output| {
        String::from_utf8_lossy(&o.stderr)
            .replace(['│', '×'], " ")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    let tmp = tempfile::tempdir().unwrap();
    let o = proxemic()
        .args(["bench", "suite", "follow-v9", "--out"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = words(&o);
    assert!(
        err.contains("unknown suite \"follow-v9\"") && err.contains("follow-v1"),
        "{err}"
    );
    let o = proxemic()
        .args(["bench", "suite", "--controllers", "pid,dwa", "--out"])
        .arg(tmp.path())
        .output()
        .unwrap();
    let err = words(&o);
    assert!(
        err.contains("unknown controller \"dwa\": this suite runs impedance, impedance_plus, pid, potential_field"),
        "{err}"
    );
}

/// The pixels of a PNG, RGB.
fn pixels(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn the_report_has_its_charts_and_they_are_not_blank() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    suite(&out, &[]);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let charts: Vec<PathBuf> = report
        .lines()
        .filter_map(|l| l.strip_prefix("![").and_then(|l| l.split("](").nth(1)))
        .map(|l| out.join(l.trim_end_matches(')')))
        .collect();
    assert_eq!(charts.len(), 7, "six bar charts and the heatmap");
    for chart in &charts {
        let (w, h, rgb) = pixels(chart);
        assert!(w >= 600 && h >= 200, "{}", chart.display());
        let mut colours: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let white = colours.iter().filter(|c| **c == [255, 255, 255]).count();
        colours.sort();
        colours.dedup();
        // Bars, text, axes: many colours, and well over 1% of the image is not background.
        assert!(
            colours.len() > 20,
            "{}: {} colours",
            chart.display(),
            colours.len()
        );
        assert!(
            white < (w * h) as usize * 99 / 100,
            "{} is blank",
            chart.display()
        );
    }
    // One sentence per family.
    assert!(
        report.contains("- walk: ") && report.contains("- broken: "),
        "{report}"
    );
}

#[test]
fn the_three_episodes_of_docs_benchmark_md_rerun_byte_for_byte() {
    let page =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/benchmark.md"))
            .expect("docs/benchmark.md");
    let section = page
        .split("## Three episodes, byte for byte")
        .nth(1)
        .and_then(|rest| rest.split("\n## ").next())
        .expect("the page's three episodes");
    let rows: Vec<&str> = section
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| scenario"))
        .collect();
    assert_eq!(rows.len(), 3, "{section}");
    // The page names its suite in its title.
    let name = page
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# Benchmark: "))
        .expect("the page's title names its suite");
    let suite = Suite::find(name).unwrap();
    let plan = Plan {
        controllers: suite.controllers.clone(),
        seeds: 100,
    };
    for row in rows {
        let cols: Vec<&str> = row.split('|').map(str::trim).collect();
        let (scenario, seed, controller) = (cols[1], cols[2].parse::<u64>().unwrap(), cols[3]);
        let s = suite.scenario_index(scenario).unwrap();
        let job = plan.job_of(s, seed, controller).unwrap();
        let record = run_episode(&suite, &plan, job, None);
        assert_eq!(proxemic::suite_report::episode_row(&record), row);
    }
}

#[test]
fn a_suite_with_the_line_of_sight_tracker_scores_perception() {
    // The tiny suite again, as a new suite that names the line-of-sight tracker.
    let dir = tempfile::tempdir().unwrap();
    let suite_dir = dir.path().join("tiny-los");
    std::fs::create_dir(&suite_dir).unwrap();
    for f in ["suite.toml", "walk.toml", "controllers.toml"] {
        let text = std::fs::read_to_string(Path::new(&tiny()).join(f)).unwrap();
        let text = text
            .replace("name = \"tiny-v1\"", "name = \"tiny-los-v1\"")
            .replace("tracker = \"oracle\"", "tracker = \"line_of_sight\"");
        std::fs::write(suite_dir.join(f), text).unwrap();
    }
    let read = |out: &Path| {
        let mut r = csv::Reader::from_path(out.join("episodes.csv")).unwrap();
        let h = r.headers().unwrap().clone();
        let i = h.iter().position(|c| c == "visible_fraction").unwrap();
        let s = h.iter().position(|c| c == "outcome").unwrap();
        r.records()
            .map(|x| x.unwrap())
            .filter(|x| &x[s] == "ok")
            .map(|x| x[i].to_string())
            .collect::<Vec<_>>()
    };
    let out = dir.path().join("out");
    let o = proxemic()
        .args(["bench", "suite"])
        .arg(&suite_dir)
        .args(["--controllers", "impedance", "--seeds", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let seen = read(&out);
    assert!(!seen.is_empty());
    for v in &seen {
        let v: f64 = v
            .parse()
            .unwrap_or_else(|_| panic!("visible_fraction {v:?}"));
        assert!((0.0..=1.0).contains(&v), "{v}");
    }
    // The oracle tracker scores none: the column is empty.
    let oracle = dir.path().join("oracle");
    suite(&oracle, &[]);
    assert!(read(&oracle).iter().all(|v| v.is_empty()));
}
