//! The report of a benchmark suite run (`proxemic bench suite`): `report.md` with its tables,
//! a bar chart per headline metric with the 95% intervals (by scenario and controller) and a
//! success heatmap, drawn with plotters' bitmap backend and the embedded DejaVu Sans; and the
//! results page `docs/benchmark.md`. Everything here is a function of the episodes, so equal
//! runs write equal files; only the results page says when, where and how long.

use plotters::prelude::*;
use plotters::style::FontTransform;
use proxemic_core::bench::suite::Suite;
use proxemic_core::bench::suite::output::Manifest;
use proxemic_core::bench::suite::run::Plan;
use proxemic_core::bench::suite::stats::Cell;
use proxemic_core::experiment::JobRecord;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The metrics the report charts and the results page tabulate, with their labels.
pub const HEADLINE: [(&str, &str); 6] = [
    ("success", "success rate"),
    ("rho_error_rms_m", "following error rho RMS, m"),
    ("min_person_distance_m", "minimum distance to a person, m"),
    (
        "personal_intrusions_robot",
        "personal-zone intrusions by the robot",
    ),
    ("jerk_mean_mps3", "mean |jerk| (filtered), m/s^3"),
    ("stalled_s", "stalled time, s"),
];

/// The headline metrics added where the suite's tracker can lose the target (all but the
/// oracle, which always sees it).
pub const PERCEPTION_HEADLINE: [(&str, &str); 2] = [
    ("visible_fraction", "share of time the target is seen"),
    ("losses", "times the target is lost"),
];

/// The headline metrics of `suite`: [`HEADLINE`], then [`PERCEPTION_HEADLINE`] unless its
/// tracker is the oracle.
pub fn headline(suite: &Suite) -> Vec<(&'static str, &'static str)> {
    let mut h = HEADLINE.to_vec();
    if suite.tracker != "oracle" {
        h.extend(PERCEPTION_HEADLINE);
    }
    h
}

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A chart could not be drawn (plotters' message).
    #[error("drawing {}: {why}", path.display())]
    Draw {
        /// The chart's file.
        path: PathBuf,
        /// Plotters' message.
        why: String,
    },
}

/// What a run did, for the report's and the page's first lines.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFacts {
    /// Episodes in all.
    pub episodes: usize,
    /// Episodes that failed.
    pub failed: usize,
    /// Episodes that diverged.
    pub diverged: usize,
    /// Simulated seconds over all episodes.
    pub simulated_s: f64,
    /// Wall-clock seconds of the run.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
}

impl RunFacts {
    /// The facts of `records`, run in `wall_s` on `threads`.
    pub fn of(records: &[JobRecord], wall_s: f64, threads: usize) -> RunFacts {
        let status = |s: &str| records.iter().filter(|r| r.lead[5] == s).count();
        let simulated_s = records
            .iter()
            .filter_map(|r| r.metrics.iter().find(|(k, _)| k == "simulated_s"))
            .filter_map(|(_, v)| v.parse::<f64>().ok())
            .sum();
        RunFacts {
            episodes: records.len(),
            failed: status("failed"),
            diverged: status("diverged"),
            simulated_s,
            wall_s,
            threads,
        }
    }
}

const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
    });
}

/// One colour per controller, in plan order (Okabe-Ito, readable by the colour-blind).
const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];

fn cell<'a>(
    cells: &'a [Cell],
    scenario: usize,
    controller: &str,
    metric: &str,
) -> Option<&'a Cell> {
    cells
        .iter()
        .find(|c| c.scenario == scenario && c.controller == controller && c.metric == metric)
}

/// `mean [low, high]` to three significant places, or `-`.
fn show(c: Option<&Cell>) -> String {
    match c.and_then(|c| c.value) {
        Some([m, lo, hi]) => format!("{} [{}, {}]", num(m), num(lo), num(hi)),
        None => "-".into(),
    }
}

fn num(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 0.01 && x.abs() < 1000.0) {
        let s = format!("{x:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.to_string() }
    } else {
        format!("{x:.2e}")
    }
}

/// Writes `report.md`, `chart_<metric>.png` per headline metric and `success_heatmap.png`
/// into `dir`.
pub fn write_report(
    dir: &Path,
    suite: &Suite,
    plan: &Plan,
    manifest: &Manifest,
    cells: &[Cell],
    records: &[JobRecord],
) -> Result<(), ReportError> {
    register_font();
    let facts = RunFacts::of(records, 0.0, 0);
    let mut md = String::new();
    let _ = writeln!(md, "# {}: report\n", suite.name);
    let _ = writeln!(
        md,
        "Suite `{}` (SHA-256 `{}`), controllers {}, {} seeds per scenario: {} episodes ({} failed, \
         {} diverged), {:.0} simulated seconds. Shard {}.\n",
        suite.name,
        suite.sha256,
        plan.controllers.join(", "),
        plan.seeds,
        facts.episodes,
        facts.failed,
        facts.diverged,
        facts.simulated_s,
        manifest.shard
    );
    let _ = writeln!(
        md,
        "Each number is the mean over the episodes with a 95% interval: a percentile bootstrap \
         of 1000 seeded resamples, and Wilson's score interval for the success rate. \
         `episodes.csv` holds every episode, `summary.csv` every mean and interval.\n"
    );
    let _ = writeln!(md, "## Differences\n");
    for sentence in family_sentences(suite, plan, cells) {
        let _ = writeln!(md, "- {sentence}");
    }
    let _ = writeln!(
        md,
        "\n## Success\n\n![success by scenario and controller](success_heatmap.png)\n"
    );
    let path = dir.join("success_heatmap.png");
    heatmap(&path, suite, plan, cells)?;
    for (metric, label) in headline(suite) {
        let file = format!("chart_{metric}.png");
        let _ = writeln!(md, "## {label}\n\n![{label}]({file})\n");
        table(&mut md, suite, plan, cells, metric);
        bars(&dir.join(&file), suite, plan, cells, metric, label)?;
    }
    let path = dir.join("report.md");
    std::fs::write(&path, md).map_err(|source| ReportError::Write { path, source })
}

fn table(md: &mut String, suite: &Suite, plan: &Plan, cells: &[Cell], metric: &str) {
    let _ = writeln!(md, "| scenario | {} |", plan.controllers.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(plan.controllers.len()));
    for (i, s) in suite.scenarios.iter().enumerate() {
        let row: Vec<String> = plan
            .controllers
            .iter()
            .map(|c| show(cell(cells, i, c, metric)))
            .collect();
        let _ = writeln!(md, "| {} | {} |", s.name, row.join(" | "));
    }
    md.push('\n');
}

/// One sentence per family naming, for each headline metric, the pairs of controllers whose
/// intervals do not overlap and in which scenarios.
pub fn family_sentences(suite: &Suite, plan: &Plan, cells: &[Cell]) -> Vec<String> {
    let mut families: Vec<&str> = Vec::new();
    for s in &suite.scenarios {
        if !families.contains(&s.family.as_str()) {
            families.push(&s.family);
        }
    }
    let mut out = Vec::new();
    for fam in families {
        let mut clauses = Vec::new();
        for (metric, _) in headline(suite) {
            for (ai, a) in plan.controllers.iter().enumerate() {
                for b in &plan.controllers[ai + 1..] {
                    let mut above = Vec::new();
                    let mut below = Vec::new();
                    for (i, s) in suite
                        .scenarios
                        .iter()
                        .enumerate()
                        .filter(|(_, s)| s.family == fam)
                    {
                        let (Some([_, alo, ahi]), Some([_, blo, bhi])) = (
                            cell(cells, i, a, metric).and_then(|c| c.value),
                            cell(cells, i, b, metric).and_then(|c| c.value),
                        ) else {
                            continue;
                        };
                        if alo > bhi {
                            above.push(s.name.as_str());
                        } else if ahi < blo {
                            below.push(s.name.as_str());
                        }
                    }
                    if !above.is_empty() {
                        clauses.push(format!(
                            "{a}'s `{metric}` is above {b}'s in {}",
                            above.join(", ")
                        ));
                    }
                    if !below.is_empty() {
                        clauses.push(format!(
                            "{a}'s `{metric}` is below {b}'s in {}",
                            below.join(", ")
                        ));
                    }
                }
            }
        }
        out.push(if clauses.is_empty() {
            format!("{fam}: no two controllers' intervals are apart on a headline metric.")
        } else {
            format!("{fam}: {}.", clauses.join("; "))
        });
    }
    out
}

const CHART_W: u32 = 1400;
const CHART_H: u32 = 620;

fn draw_err(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |why| ReportError::Draw {
        path: path.to_path_buf(),
        why,
    }
}

fn save_png(path: &Path, rgb: &[u8], w: u32, h: u32) -> Result<(), ReportError> {
    let write = |source| ReportError::Write {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(write)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let io = |e: png::EncodingError| write(std::io::Error::other(e));
    let mut writer = enc.write_header().map_err(io)?;
    writer.write_image_data(rgb).map_err(io)?;
    writer.finish().map_err(io)
}

/// A bar chart of `metric`: scenarios along x, one bar per controller with its interval.
fn bars(
    path: &Path,
    suite: &Suite,
    plan: &Plan,
    cells: &[Cell],
    metric: &str,
    label: &str,
) -> Result<(), ReportError> {
    let mut buf = vec![255u8; (CHART_W * CHART_H * 3) as usize];
    draw_bars(&mut buf, suite, plan, cells, metric, label).map_err(draw_err(path))?;
    save_png(path, &buf, CHART_W, CHART_H)
}

fn draw_bars(
    buf: &mut [u8],
    suite: &Suite,
    plan: &Plan,
    cells: &[Cell],
    metric: &str,
    label: &str,
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let root = BitMapBackend::with_buffer(buf, (CHART_W, CHART_H)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let n = suite.scenarios.len();
    let values: Vec<[f64; 3]> = cells
        .iter()
        .filter(|c| c.metric == metric)
        .filter_map(|c| c.value)
        .collect();
    let lo = values.iter().map(|v| v[1]).fold(0.0f64, f64::min);
    let mut hi = values.iter().map(|v| v[2]).fold(0.0f64, f64::max);
    if hi <= lo {
        hi = lo + 1.0;
    }
    let pad = 0.08 * (hi - lo);
    let mut chart = ChartBuilder::on(&root)
        .caption(label, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(130)
        .y_label_area_size(70)
        .build_cartesian_2d(
            0f64..n as f64,
            (lo.min(0.0) - if lo < 0.0 { pad } else { 0.0 })..(hi + pad),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(metric)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|x| e(&x))?;
    let k = plan.controllers.len().max(1) as f64;
    let width = 0.8 / k;
    for (ci, c) in plan.controllers.iter().enumerate() {
        let colour = COLOURS[ci % COLOURS.len()];
        let mut first = true;
        for i in 0..n {
            let Some([m, l, h]) = cell(cells, i, c, metric).and_then(|c| c.value) else {
                continue;
            };
            let x0 = i as f64 + 0.1 + ci as f64 * width;
            let x1 = x0 + width * 0.9;
            let xm = (x0 + x1) / 2.0;
            let series = chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, 0.0), (x1, m)],
                    colour.filled(),
                )))
                .map_err(|x| e(&x))?;
            if first {
                series.label(c.as_str()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
                first = false;
            }
            let black = BLACK.stroke_width(1);
            chart
                .draw_series([
                    PathElement::new(vec![(xm, l), (xm, h)], black),
                    PathElement::new(vec![(x0 + width * 0.2, l), (x1 - width * 0.2, l)], black),
                    PathElement::new(vec![(x0 + width * 0.2, h), (x1 - width * 0.2, h)], black),
                ])
                .map_err(|x| e(&x))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|x| e(&x))?;
    // Scenario names under their group, turned to read upwards.
    let style = ("sans-serif", 14)
        .into_font()
        .transform(FontTransform::Rotate270)
        .color(&BLACK);
    let y0 = chart.y_range().start;
    for (i, s) in suite.scenarios.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64 + 0.5, y0));
        root.draw(&Text::new(
            s.name.clone(),
            (px - 7, py + 8 + 7 * s.name.len() as i32),
            style.clone(),
        ))
        .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

const HEAT_W: u32 = 900;

/// The success rate of each scenario (rows) and controller (columns), red 0 to green 1.
fn heatmap(path: &Path, suite: &Suite, plan: &Plan, cells: &[Cell]) -> Result<(), ReportError> {
    let h = 120 + 28 * suite.scenarios.len() as u32;
    let mut buf = vec![255u8; (HEAT_W * h * 3) as usize];
    draw_heatmap(&mut buf, h, suite, plan, cells).map_err(draw_err(path))?;
    save_png(path, &buf, HEAT_W, h)
}

fn draw_heatmap(
    buf: &mut [u8],
    h: u32,
    suite: &Suite,
    plan: &Plan,
    cells: &[Cell],
) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let root = BitMapBackend::with_buffer(buf, (HEAT_W, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (nc, ns) = (plan.controllers.len(), suite.scenarios.len());
    let mut chart = ChartBuilder::on(&root)
        .caption("success rate", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(150)
        .build_cartesian_2d(0f64..nc as f64, 0f64..ns as f64)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .draw()
        .map_err(|x| e(&x))?;
    for (ci, c) in plan.controllers.iter().enumerate() {
        for si in 0..ns {
            // Row 0 at the top.
            let y = (ns - 1 - si) as f64;
            let v = cell(cells, si, c, "success").and_then(|c| c.value);
            let colour = match v {
                Some([p, _, _]) => RGBColor(
                    (215.0 * (1.0 - p) + 26.0 * p) as u8,
                    (48.0 * (1.0 - p) + 152.0 * p) as u8,
                    (39.0 * (1.0 - p) + 80.0 * p) as u8,
                ),
                None => RGBColor(200, 200, 200),
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(ci as f64 + 0.02, y + 0.04), (ci as f64 + 0.98, y + 0.96)],
                    colour.filled(),
                )))
                .map_err(|x| e(&x))?;
            let text = v.map_or("-".to_string(), |[p, _, _]| format!("{p:.2}"));
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (ci as f64 + 0.42, y + 0.7),
                    ("sans-serif", 14).into_font().color(&WHITE),
                )))
                .map_err(|x| e(&x))?;
        }
    }
    let style = ("sans-serif", 14).into_font().color(&BLACK);
    for (si, s) in suite.scenarios.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(0.0, (ns - 1 - si) as f64 + 0.5));
        root.draw(&Text::new(
            s.name.clone(),
            (px - 140, py - 7),
            style.clone(),
        ))
        .map_err(|x| e(&x))?;
    }
    for (ci, c) in plan.controllers.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(ci as f64 + 0.1, 0.0));
        root.draw(&Text::new(c.clone(), (px, py + 8), style.clone()))
            .map_err(|x| e(&x))?;
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// The three episodes the results page lists and `tests/bench_suite.rs` reruns: the first
/// seed of three scenarios, each with another controller of the plan.
pub fn check_episodes(suite: &Suite, plan: &Plan) -> Vec<u64> {
    let picks = ["corridor-1.5", "doorway-0.9", "stop-step-back"];
    picks
        .iter()
        .enumerate()
        .filter_map(|(k, name)| {
            let s = suite.scenario_index(name)?;
            plan.job_of(s, 1, &plan.controllers[k % plan.controllers.len()])
        })
        .collect()
}

/// The metrics the results page lists for each checked episode.
pub const CHECKED: [&str; 8] = [
    "success",
    "rho_error_rms_m",
    "min_person_distance_m",
    "jerk_mean_mps3",
    "path_m",
    "simulated_s",
    "visible_fraction",
    "losses",
];

/// An episode's row in the results page: scenario, seed, controller, world SHA-256 (first 16
/// digits), outcome and [`CHECKED`], every float as the records keep it.
pub fn episode_row(r: &JobRecord) -> String {
    let value = |m: &str| {
        r.metrics
            .iter()
            .find(|(k, _)| k == m)
            .map_or("-".to_string(), |(_, v)| {
                if v.is_empty() { "-".into() } else { v.clone() }
            })
    };
    let metrics: Vec<String> = CHECKED.iter().map(|m| value(m)).collect();
    format!(
        "| {} | {} | {} | `{}` | {} | {} |",
        r.lead[0],
        r.lead[2],
        r.lead[3],
        r.lead[4].get(..16).unwrap_or(""),
        r.lead[5],
        metrics.join(" | ")
    )
}

/// The machine: the CPU model and the number of cores, from Linux's `/proc/cpuinfo`.
fn machine() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map_or_else(
            || std::env::consts::ARCH.to_string(),
            |m| m.trim().to_string(),
        );
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "n/a".into());
    format!("{model}, {cores} cores (load average {load} at the end)")
}

/// Today's date and time, UTC, from the system clock.
fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

/// The results page: how it was made (command, machine, date, wall time), the headline table
/// of every scenario and controller, and three episodes to rerun byte for byte.
pub fn benchmark_page(
    suite: &Suite,
    plan: &Plan,
    cells: &[Cell],
    records: &[JobRecord],
    facts: &RunFacts,
    command: &str,
) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Benchmark: {}\n", suite.name);
    let _ = writeln!(
        md,
        "This page is written by `proxemic bench suite` (`--benchmark-doc`); \
         [the suite](#the-suite) below says what it runs and how to run it.\n"
    );
    let _ = writeln!(md, "```sh\n{command}\n```\n");
    let _ = writeln!(
        md,
        "Run on {}, {}, {} build: {} episodes ({} failed, {} diverged), {:.0} simulated seconds \
         in {:.0} s of wall time on {} threads ({:.0}x real time). Suite SHA-256 `{}`.\n",
        machine(),
        now_utc(),
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        },
        facts.episodes,
        facts.failed,
        facts.diverged,
        facts.simulated_s,
        facts.wall_s,
        facts.threads,
        facts.simulated_s / facts.wall_s.max(1e-9),
        suite.sha256
    );
    let _ = writeln!(md, "## Results\n");
    let _ = writeln!(
        md,
        "Means over {} seeds with 95% intervals (bootstrap, 1000 seeded resamples; Wilson for \
         success). The metrics are defined in [metrics.md](metrics.md#benchmark-metrics).\n",
        plan.seeds
    );
    let heads: Vec<&str> = headline(suite).iter().map(|(m, _)| *m).collect();
    let _ = writeln!(md, "| scenario | controller | {} |", heads.join(" | "));
    let _ = writeln!(md, "|---|---|{}", "---|".repeat(heads.len()));
    for (i, s) in suite.scenarios.iter().enumerate() {
        for c in &plan.controllers {
            let row: Vec<String> = heads.iter().map(|m| show(cell(cells, i, c, m))).collect();
            let _ = writeln!(md, "| {} | {c} | {} |", s.name, row.join(" | "));
        }
    }
    let _ = writeln!(md, "\n## Differences\n");
    for sentence in family_sentences(suite, plan, cells) {
        let _ = writeln!(md, "- {sentence}");
    }
    let _ = writeln!(md, "\n## Three episodes, byte for byte\n");
    let _ = writeln!(
        md,
        "`tests/bench_suite.rs` reruns these three episodes and compares its rows with these, \
         character for character.\n"
    );
    let _ = writeln!(
        md,
        "| scenario | seed | controller | world SHA-256 | outcome | {} |",
        CHECKED.join(" | ")
    );
    let _ = writeln!(md, "|---|---|---|---|---|{}", "---|".repeat(CHECKED.len()));
    for job in check_episodes(suite, plan) {
        if let Some(r) = records.iter().find(|r| r.job == job) {
            let _ = writeln!(md, "{}", episode_row(r));
        }
    }
    md.push_str(SUITE_NOTES);
    md
}

/// The page's closing section: what the suite is and how to run it at scale.
const SUITE_NOTES: &str = include_str!("suite_report/notes.md");
