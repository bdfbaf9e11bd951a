//! The `proxemic` command line: thin, it parses arguments and calls the library.

use clap::{Parser, Subcommand, ValueEnum};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::bench::compare_neighbour_search;
use proxemic::capture::FrameCapture;
use proxemic::record::{RunOptions, RunReport, run_headless, run_headless_with};
use proxemic::render::{self, Camera, FrameRecorder, Layers, Offscreen, RecorderOutputs};
use proxemic::runner::{self, Runner};
use proxemic::view::{self, Traces};
use proxemic::world::{PlantKind, World, WorldError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Parser)]
#[command(
    name = "proxemic",
    version,
    about = "A 2D sandbox for human-following robots that respect proxemics"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate world files and print a one-screen summary of each.
    Check {
        /// World files (TOML).
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
    /// Run a world headless to its end, writing trace.csv and summary.json.
    Run {
        /// The world file.
        world: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Render a PNG every EVERY control ticks into OUT/frames/ (needs a GPU adapter; Mesa's
        /// software ones do).
        #[arg(long, value_name = "EVERY", value_parser = clap::value_parser!(u64).range(1..))]
        frames: Option<u64>,
        /// Write OUT/animation.gif of the run, one frame every --frames ticks (5 without it).
        #[arg(long)]
        animation: bool,
        /// Image size of frames and animation, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: [u32; 2],
        /// Centre frames on the robot at this zoom (pixels per metre) instead of fitting the
        /// arena.
        #[arg(long, value_name = "PX_PER_M", value_parser = positive_px_per_m)]
        follow: Option<f64>,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Render one moment of a world to a PNG.
    Snapshot {
        /// The world file.
        world: PathBuf,
        /// Simulation time to show, seconds (the run is simulated up to it).
        #[arg(long, default_value_t = 0.0)]
        at: f64,
        /// The PNG file to write.
        #[arg(long)]
        out: PathBuf,
        /// Image size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: [u32; 2],
        /// Centre on the robot at this zoom (pixels per metre) instead of fitting the arena.
        #[arg(long, value_name = "PX_PER_M", value_parser = positive_px_per_m)]
        follow: Option<f64>,
        /// Seconds of path history drawn behind everyone (traces fade with age).
        #[arg(long, default_value_t = 10.0, value_parser = positive_seconds)]
        trace_s: f64,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Run one world with several controllers and compare their metrics side by side.
    Compare {
        /// The world file.
        world: PathBuf,
        /// Controllers, comma-separated (open_loop, impedance, pid, potential_field, ...).
        #[arg(long, value_delimiter = ',', required = true)]
        controllers: Vec<String>,
        /// Output folder: one sub-folder per controller, compare.csv and compare.png.
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Run a grid of world edits in parallel, one CSV row of metrics per run.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The world file.
        world: Option<PathBuf>,
        /// PATH=VALUES, e.g. controller.impedance.stiffness_npm=0.1:0.5:5, seed=1..20 or
        /// plant=physics,model; several give the grid (the last varies fastest).
        #[arg(long = "set", value_name = "PATH=VALUES")]
        set: Vec<String>,
        /// Run only every N-th job starting at I (I/N), e.g. one task of a Slurm job array.
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// The CSV to write.
        #[arg(long, default_value = "sweep.csv")]
        out: PathBuf,
        /// Keep each run's trace.csv and summary.json under this folder.
        #[arg(long)]
        keep_runs: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Open the interactive viewer on a world (default worlds/s_curve.toml).
    View {
        /// The world file.
        #[arg(default_value = "worlds/s_curve.toml")]
        world: PathBuf,
        /// Write a PNG of the window (read back from its surface texture) after N frames.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        screenshot_after: Option<u64>,
        /// The screenshot file, for --screenshot-after and the panel's button.
        #[arg(long, value_name = "FILE", default_value = "screenshot.png")]
        screenshot: PathBuf,
        /// Close the window once the --screenshot-after PNG is written.
        #[arg(long, requires = "screenshot_after")]
        exit: bool,
        /// Window size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "1280x800", value_parser = parse_size)]
        size: [u32; 2],
        /// Folder whose world files the picker lists (default: the world's own folder).
        #[arg(long)]
        worlds_dir: Option<PathBuf>,
        /// Start with the side and bottom panels hidden, the scene filling the window (the
        /// H key shows and hides them).
        #[arg(long)]
        hide_panels: bool,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: Bench,
    },
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the CSVs of a sweep's shards into one, sorted by job.
    Merge {
        /// The CSV to write.
        #[arg(long)]
        out: PathBuf,
        /// The shards' CSVs.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

#[derive(clap::Args, Clone)]
struct Overrides {
    /// Override the world's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override the world's duration, seconds.
    #[arg(long, value_parser = positive_seconds)]
    duration: Option<f64>,
    /// Override the world's plant.
    #[arg(long, value_enum)]
    plant: Option<PlantArg>,
}

#[derive(Subcommand)]
enum Bench {
    /// Time headless runs of a world (trace written) and report the median real-time factor.
    Run {
        /// The world file.
        #[arg(default_value = "worlds/straight.toml")]
        world: PathBuf,
        /// How many timed runs.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Time the crowd in a 40 m x 40 m walled room (dt 0.01 s, random goals, the robot in the
    /// middle following a target through the crowd with the paper's follower and its lidar):
    /// agent-steps per second, real-time factor and peak memory, on one core.
    Crowd {
        /// Crowd sizes to measure, in order.
        #[arg(long, value_delimiter = ',', default_values_t = [100, 1000, 5000])]
        sizes: Vec<u32>,
        /// Physics steps per timed run.
        #[arg(long, default_value_t = 300)]
        steps: u64,
        /// Timed runs per size.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
    },
    /// Time offscreen frames (build, draw, readback) of crowds of several sizes and report the
    /// median frame time of each.
    Render {
        /// Crowd sizes to time, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "10,100,1000")]
        people: Vec<usize>,
        /// Image size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: [u32; 2],
        /// Timed frames per crowd size.
        #[arg(long, default_value_t = 30)]
        repeats: usize,
    },
}

fn positive_px_per_m(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "expected a positive zoom in pixels per metre, got {s:?}"
        )),
    }
}

/// Follows the robot at `follow` pixels per metre, else fits the arena.
fn camera_for(follow: Option<f64>) -> Camera {
    match follow {
        Some(px_per_m) => Camera::Follow { px_per_m },
        None => Camera::default(),
    }
}

fn parse_size(s: &str) -> std::result::Result<[u32; 2], String> {
    let parsed = s
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some([w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?]));
    match parsed {
        Some([w, h]) if (1..=8192).contains(&w) && (1..=8192).contains(&h) => Ok([w, h]),
        _ => Err(format!(
            "expected WIDTHxHEIGHT with each between 1 and 8192, got {s:?}"
        )),
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum PlantArg {
    Physics,
    Model,
}

fn positive_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number of seconds, got {s:?}")),
    }
}

/// A world error as miette renders it: the core's diagnostic, with a snippet and a caret.
fn world_report(err: WorldError) -> miette::Report {
    miette::Report::new(err)
}

fn load(path: &Path, overrides: &Overrides) -> Result<World> {
    let mut world = World::load(path).map_err(world_report)?;
    if let Some(seed) = overrides.seed {
        world.spec.run.seed = seed;
    }
    if let Some(d) = overrides.duration {
        world.spec.run.duration_s = d;
    }
    if let Some(p) = overrides.plant {
        world.spec.plant = match p {
            PlantArg::Physics => PlantKind::Physics,
            PlantArg::Model => PlantKind::Model,
        };
    }
    Ok(world)
}

static STOP: AtomicBool = AtomicBool::new(false);

fn main() -> Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    match cli.command {
        Command::Check { worlds } => {
            let mut failed = 0;
            for path in &worlds {
                match World::load(path) {
                    Ok(world) => println!("{}", proxemic::world::summary::describe(&world)),
                    Err(e) => {
                        failed += 1;
                        eprintln!("{:?}", world_report(e));
                    }
                }
            }
            if failed > 0 {
                return Err(miette::miette!(
                    "{failed} of {} world file(s) failed the check",
                    worlds.len()
                ));
            }
            Ok(())
        }
        Command::Run {
            world,
            out,
            frames,
            animation,
            size,
            follow,
            overrides,
        } => {
            let world = load(&world, &overrides)?;
            ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed))
                .into_diagnostic()
                .wrap_err("cannot install the Ctrl-C handler")?;
            let options = RunOptions {
                progress: true,
                stop: Some(&STOP),
                ..RunOptions::default()
            };
            if frames.is_none() && !animation {
                // Headless runs never touch the GPU unless frames are asked for.
                let report = run_headless(world, &out, options).into_diagnostic()?;
                print_run(&report);
                return Ok(());
            }
            let every = frames.unwrap_or(5);
            let outputs = RecorderOutputs {
                png_dir: frames.map(|_| out.join("frames")),
                gif: animation.then(|| out.join("animation.gif")),
                frame_interval_s: every as f64 / world.spec.run.control_hz,
            };
            std::fs::create_dir_all(&out)
                .into_diagnostic()
                .wrap_err_with(|| format!("cannot create {}", out.display()))?;
            let offscreen = Offscreen::new(size).into_diagnostic()?;
            tracing::info!("rendering on {}", offscreen.gpu().describe());
            let mut recorder = FrameRecorder::new(offscreen, outputs).into_diagnostic()?;
            recorder.camera = camera_for(follow);
            let mut recorder = FrameCapture::new(recorder, every);
            let report =
                run_headless_with(world, &out, options, &mut [&mut recorder]).into_diagnostic()?;
            let written = recorder.finish().into_diagnostic()?;
            print_run(&report);
            if frames.is_some() {
                println!(
                    "  wrote {written} frame(s) into {}",
                    out.join("frames").display()
                );
            }
            if animation {
                println!("  wrote {}", out.join("animation.gif").display());
            }
            Ok(())
        }
        Command::Snapshot {
            world,
            at,
            out,
            size,
            follow,
            trace_s,
            overrides,
        } => {
            let world = load(&world, &overrides)?;
            let mut traces = Traces::new(trace_s);
            let sim = runner::simulate_to(world, at, &mut [&mut traces])
                .map_err(|e| miette::miette!("{e}"))?;
            let frame = view::build_frame(&sim, &Layers::default(), Some(&traces));
            let camera = camera_for(follow);
            let mut offscreen = Offscreen::new(size).into_diagnostic()?;
            let image = offscreen.render(&frame, &camera).into_diagnostic()?;
            image.save_png(&out).into_diagnostic()?;
            println!(
                "wrote {} ({}x{}, t = {:.3} s, {})",
                out.display(),
                size[0],
                size[1],
                sim.time_s(),
                offscreen.gpu().describe()
            );
            Ok(())
        }
        Command::Compare {
            world,
            controllers,
            out,
            overrides,
        } => compare_cmd(&world, &controllers, out, &overrides),
        Command::Sweep {
            merge: Some(SweepCommand::Merge { out, inputs }),
            ..
        } => {
            let n = proxemic::experiment::merge_csv(&inputs, &out).into_diagnostic()?;
            println!(
                "merged {n} rows from {} file(s) into {}",
                inputs.len(),
                out.display()
            );
            Ok(())
        }
        Command::Sweep {
            merge: None,
            world,
            set,
            shard,
            out,
            keep_runs,
            jobs,
        } => {
            let world =
                world.ok_or_else(|| miette::miette!("sweep needs a WORLD (or `sweep merge`)"))?;
            sweep_cmd(&world, &set, &shard, &out, keep_runs, jobs)
        }
        Command::View {
            world,
            screenshot_after,
            screenshot,
            exit,
            size,
            worlds_dir,
            hide_panels,
            overrides,
        } => {
            let worlds_dir = worlds_dir.or_else(|| {
                world
                    .parent()
                    .map(|p| {
                        if p.as_os_str().is_empty() {
                            Path::new(".")
                        } else {
                            p
                        }
                    })
                    .map(Path::to_path_buf)
            });
            let world = load(&world, &overrides)?;
            if !world.spec.external_robots().is_empty() {
                return Err(miette::miette!(
                    "{}",
                    proxemic::app::session::external_message(&world)
                ));
            }
            let options = proxemic::app::ViewOptions {
                size_px: size,
                screenshot_after_frames: screenshot_after,
                screenshot_path: screenshot,
                exit_after_screenshot: exit,
                worlds_dir,
                hide_panels,
            };
            let report = proxemic::app::run(world, options).into_diagnostic()?;
            println!(
                "view: {} frames at {:.1} fps mean on {}, t = {:.2} s simulated",
                report.frames, report.mean_fps, report.adapter, report.sim_time_s
            );
            if let Some(p) = report.screenshot {
                println!("  wrote {}", p.display());
            }
            Ok(())
        }
        Command::Bench {
            what:
                Bench::Run {
                    world,
                    repeats,
                    overrides,
                },
        } => bench_run(&world, repeats.max(1), &overrides),
        Command::Bench {
            what:
                Bench::Crowd {
                    sizes,
                    steps,
                    repeats,
                },
        } => bench_crowd(&sizes, steps.max(1), repeats.max(1)),
        Command::Bench {
            what:
                Bench::Render {
                    people,
                    size,
                    repeats,
                },
        } => bench_render(&people, size, repeats.max(1)),
    }
}

fn crowd_room(count: u32) -> String {
    format!(
        r#"
[run]
dt_s = 0.01
control_hz = 50.0
duration_s = 3600.0
seed = 1

[arena]
walls = [
  {{ from = [0, 0], to = [40, 0] }}, {{ from = [40, 0], to = [40, 40] }},
  {{ from = [40, 40], to = [0, 40] }}, {{ from = [0, 40], to = [0, 0] }},
]

[[crowd.groups]]
id = "walker"
count = {count}
region = {{ min = [0.3, 0.3], max = [39.7, 39.7] }}

[[people]]
id = "target"
role = "target"
start = {{ x_m = 21.5, y_m = 20.0 }}
motion = "crowd"
route = [
  {{ walk_to = {{ to = [35.0, 20.0] }} }}, {{ walk_to = {{ to = [35.0, 35.0] }} }},
  {{ walk_to = {{ to = [5.0, 35.0] }} }}, {{ walk_to = {{ to = [5.0, 5.0] }} }},
]

[robot]
start = {{ x_m = 20.0, y_m = 20.0 }}

[controller]
kind = "impedance"

[controller.impedance]
max_speed_mps = 1.5
max_turn_rate_radps = 5.0
"#
    )
}

/// Peak resident memory of this process so far, MiB (Linux), if known.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn bench_crowd(sizes: &[u32], steps: u64, repeats: usize) -> Result<()> {
    println!(
        "bench crowd: 40 m x 40 m room, dt 0.01 s, {steps} steps per run, median of {repeats}, one thread"
    );
    for &n in sizes {
        let world = World::from_source(format!("bench-crowd-{n}.toml"), &crowd_room(n))
            .map_err(world_report)?;
        let mut rates = Vec::with_capacity(repeats);
        let mut placed = 0;
        let mut search = None;
        for _ in 0..repeats {
            let sim = proxemic::sim::Sim::new(world.clone());
            // Everyone the crowd model moves: the group and the target walking among them.
            placed = sim.crowd().len() + sim.people().len();
            let mut runner = Runner::new(sim);
            // Let the crowd get going before timing it.
            for _ in 0..50 {
                runner.step(&mut []).map_err(|e| miette::miette!("{e}"))?;
            }
            let started = std::time::Instant::now();
            for _ in 0..steps {
                runner.step(&mut []).map_err(|e| miette::miette!("{e}"))?;
            }
            rates.push(started.elapsed().as_secs_f64());
            search = Some(compare_neighbour_search(runner.sim_mut()));
        }
        rates.sort_by(f64::total_cmp);
        let wall_s = rates[rates.len() / 2];
        let agents = placed as f64;
        let s = search.expect("at least one run");
        println!(
            "  N = {placed:>5}: {:>9.0} agent-steps/s, {:>6.1}x real time, {:.3} ms/step; \
             neighbour search grid {:.3} ms vs broad phase {:.3} ms ({} / {} pairs); peak RSS {}",
            agents * steps as f64 / wall_s,
            steps as f64 * 0.01 / wall_s,
            1e3 * wall_s / steps as f64,
            1e3 * s.grid_s,
            1e3 * s.broad_phase_s,
            s.grid_pairs,
            s.broad_phase_pairs,
            peak_rss_mib().map_or("n/a".to_string(), |m| format!("{m:.0} MiB")),
        );
    }
    Ok(())
}

fn print_run(report: &RunReport) {
    let s = &report.summary;
    println!(
        "{}{}: {:.2} s simulated in {:.3} s wall ({:.0}x real time), {} physics steps, {} trace rows",
        s.world.name,
        if s.interrupted { " (INTERRUPTED)" } else { "" },
        s.duration_s,
        s.wall_time_s,
        s.real_time_factor,
        s.physics_steps,
        s.trace_rows
    );
    println!(
        "  plant {}, controller {}, seed {}",
        s.plant, s.controller, s.seed
    );
    for m in &s.metrics.min_distance {
        println!(
            "  closest to {:<12} {:.3} m at t = {:.2} s",
            m.id, m.min_distance_m, m.at_s
        );
    }
    let z = &s.metrics.target_zone_time;
    if s.metrics.min_distance.iter().any(|_| true) {
        println!(
            "  time in the target's zones: intimate {:.2} s, personal {:.2} s, social {:.2} s, public {:.2} s",
            z.intimate_s, z.personal_s, z.social_s, z.public_s
        );
    }
    println!("  collisions: {}", collisions_line(&s.metrics));
    for r in &s.robots {
        let f = r.metrics.following.as_ref();
        println!(
            "  robot {}{} ({}): min rho {}, intimate-zone entries {}, collisions: {}; in {}",
            r.id,
            if r.ghost { " (ghost)" } else { "" },
            r.controller,
            f.map_or("-".to_string(), |f| format!("{:.3} m", f.min_rho_m)),
            f.map_or("-".to_string(), |f| f.intimate_zone_entries.to_string()),
            collisions_line(&r.metrics),
            r.trace
        );
    }
    println!(
        "  wrote {} and {}",
        report.trace.display(),
        report.summary_path.display()
    );
}

/// `"none"`, or each kind of partner touched with its count and time.
fn collisions_line(m: &proxemic::metrics::Metrics) -> String {
    let hits: Vec<String> = m
        .collisions
        .iter()
        .filter(|c| c.count > 0)
        .map(|c| format!("{} x{} ({:.2} s)", c.with, c.count, c.duration_s))
        .collect();
    if hits.is_empty() {
        "none".to_string()
    } else {
        hits.join(", ")
    }
}

fn bench_run(path: &Path, repeats: usize, overrides: &Overrides) -> Result<()> {
    let world = load(path, overrides)?;
    let dir = tempfile::tempdir().into_diagnostic()?;
    let mut factors = Vec::with_capacity(repeats);
    let mut steps = 0;
    // One untimed run warms caches and the allocator.
    for i in 0..=repeats {
        let report =
            run_headless(world.clone(), dir.path(), RunOptions::default()).into_diagnostic()?;
        if i > 0 {
            factors.push(report.summary.real_time_factor);
            steps = report.summary.physics_steps;
        }
    }
    factors.sort_by(f64::total_cmp);
    let median = factors[factors.len() / 2];
    let sim_s = world.spec.run.duration_s;
    println!(
        "bench run {}: plant {}, dt {:.6} s, {} steps, {repeats} runs: median {:.0}x real time \
         ({:.0} steps/s; min {:.0}x, max {:.0}x), trace written",
        path.display(),
        world.spec.plant.as_str(),
        world.spec.run.dt_s,
        steps,
        median,
        median * steps as f64 / sim_s,
        factors[0],
        factors[factors.len() - 1]
    );
    Ok(())
}

/// A world of `n` people (one target) walking across a 40 m x 24 m hall on a grid, for timing
/// frames of crowds of any size.
fn crowd_world(n: usize) -> Result<World> {
    use std::fmt::Write;
    let mut text = String::from(
        "name = \"bench_crowd\"\n[run]\nduration_s = 10.0\n[arena]\nwalls = [\n  \
         { from = [0, 0], to = [40, 0] }, { from = [40, 0], to = [40, 24] },\n  \
         { from = [40, 24], to = [0, 24] }, { from = [0, 24], to = [0, 0] },\n]\n\
         obstacles = [{ center = [20, 12], radius_m = 0.4 }]\n",
    );
    let columns = (n as f64).sqrt().ceil().max(1.0) as usize;
    let pitch_x = 36.0 / columns as f64;
    let rows = n.div_ceil(columns).max(1);
    let pitch_y = 20.0 / rows as f64;
    for i in 0..n {
        let (x, y) = (
            2.0 + pitch_x * (i % columns) as f64,
            2.0 + pitch_y * (i / columns) as f64,
        );
        let role = if i == 0 { "target" } else { "bystander" };
        let radius = (0.4 * pitch_x.min(pitch_y)).min(0.25);
        // Everyone walks 1 m right while turning, so traces and headings vary.
        writeln!(
            text,
            "[[people]]\nid = \"p{i}\"\nrole = \"{role}\"\nradius_m = {radius}\n\
             start = {{ x_m = {x}, y_m = {y}, theta_rad = {} }}\n\
             route = [{{ walk_to = {{ to = [{}, {}], speed_mps = 1.0 }} }}]",
            (i % 7) as f64 * 0.9,
            x + 1.0,
            y + 0.3,
        )
        .expect("writing to a String cannot fail");
    }
    text.push_str(
        "[robot]\nstart = { x_m = 1.0, y_m = 1.0 }\n[controller]\nkind = \"open_loop\"\n\
         open_loop = { v_mps = 0.5, w_radps = 0.1 }\n",
    );
    World::from_source(format!("bench_crowd_{n}.toml"), &text).map_err(world_report)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times `repeats` frames (each built by `frame`, drawn and read back) after one untimed
/// frame, which compiles shaders and grows buffers; milliseconds per frame.
fn time_frames(
    offscreen: &mut Offscreen,
    repeats: usize,
    camera: &Camera,
    mut frame: impl FnMut() -> render::Frame,
) -> Result<Vec<f64>> {
    let mut ms = Vec::with_capacity(repeats);
    for i in 0..=repeats {
        let t0 = std::time::Instant::now();
        let image = offscreen.render(&frame(), camera).into_diagnostic()?;
        std::hint::black_box(&image);
        if i > 0 {
            ms.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(ms)
}

fn bench_render(people: &[usize], size: [u32; 2], repeats: usize) -> Result<()> {
    use std::time::Instant;
    let started = Instant::now();
    let mut offscreen = Offscreen::new(size).into_diagnostic()?;
    println!(
        "bench render: {}x{} offscreen on {}, readback included, {repeats} frames per size \
         (GPU opened in {:.0} ms)",
        size[0],
        size[1],
        offscreen.gpu().describe(),
        started.elapsed().as_secs_f64() * 1e3
    );
    // The fixed cost: clearing and reading back an empty image.
    let empty = render::Frame {
        background: render::frame::palette::BACKGROUND,
        ..render::Frame::default()
    };
    let mut empty_ms = time_frames(&mut offscreen, repeats, &Camera::default(), || {
        empty.clone()
    })?;
    println!(
        "  empty frame (clear + readback): median {:.2} ms",
        median(&mut empty_ms)
    );
    let no_traces = Layers {
        traces: false,
        ..Layers::default()
    };
    for &n in people {
        let world = crowd_world(n)?;
        let mut traces = Traces::default();
        // One second of walking gives everyone a trace.
        let sim = runner::simulate_to(world, 1.0, &mut [&mut traces])
            .map_err(|e| miette::miette!("{e}"))?;
        for (what, layers) in [("all layers", Layers::default()), ("no traces", no_traces)] {
            let frame = view::build_frame(&sim, &layers, Some(&traces));
            let started = Instant::now();
            for _ in 0..repeats {
                std::hint::black_box(view::build_frame(&sim, &layers, Some(&traces)));
            }
            let build_ms = started.elapsed().as_secs_f64() * 1e3 / repeats as f64;
            let mut frame_ms = time_frames(&mut offscreen, repeats, &Camera::default(), || {
                view::build_frame(&sim, &layers, Some(&traces))
            })?;
            let f = median(&mut frame_ms);
            println!(
                "  {n:>5} people, {what:<10}: {:>5} discs, {:>6} lines: median {f:.2} ms per \
                 frame (min {:.2}, max {:.2}; building the Frame takes {build_ms:.2} of it)",
                frame.discs.len(),
                frame.lines.len(),
                frame_ms[0],
                frame_ms[frame_ms.len() - 1]
            );
        }
    }
    Ok(())
}

/// How one cell of the comparison table is read from a run's metrics.
type MetricCell = fn(&proxemic::metrics::Metrics) -> String;

fn compare_cmd(
    path: &Path,
    names: &[String],
    out: Option<PathBuf>,
    overrides: &Overrides,
) -> Result<()> {
    use proxemic::world::ControllerKind;
    let world = load(path, overrides)?;
    let kinds = names
        .iter()
        .map(|n| {
            ControllerKind::from_name(n.trim()).ok_or_else(|| {
                let known: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.as_str()).collect();
                miette::miette!("unknown controller {n:?}; known: {}", known.join(", "))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(format!("compare-{}", world.name())));
    let runs = proxemic::experiment::compare(&world, &kinds, &out).into_diagnostic()?;
    let rows: [(&str, MetricCell); 9] = [
        ("settling time (s)", |m| {
            m.following
                .as_ref()
                .and_then(|f| f.settling_time_s)
                .map_or("never".into(), |t| format!("{t:.2}"))
        }),
        ("rho error RMS after settling (m)", |m| {
            m.following
                .as_ref()
                .and_then(|f| f.rho_error_rms_m)
                .map_or("-".into(), |v| format!("{v:.3}"))
        }),
        ("min rho (m)", |m| {
            m.following
                .as_ref()
                .map_or("-".into(), |f| format!("{:.3}", f.min_rho_m))
        }),
        ("intimate-zone entries", |m| {
            m.following
                .as_ref()
                .map_or("-".into(), |f| f.intimate_zone_entries.to_string())
        }),
        ("threshold-zone entries", |m| {
            m.following
                .as_ref()
                .map_or("-".into(), |f| f.threshold_zone_entries.to_string())
        }),
        ("collisions", |m| {
            m.collisions
                .iter()
                .map(|c| c.count)
                .sum::<u64>()
                .to_string()
        }),
        ("min obstacle clearance (m)", |m| {
            format!("{:.3}", m.motion.min_obstacle_clearance_m)
        }),
        ("peak |w| (rad/s)", |m| {
            format!("{:.2}", m.motion.peak_turn_rate_radps)
        }),
        ("peak jerk (m/s^3)", |m| {
            format!("{:.1}", m.motion.peak_jerk_mps3)
        }),
    ];
    print!("{:<34}", world.name());
    for r in &runs {
        print!("{:>16}", r.kind.as_str());
    }
    println!();
    for (label, value) in rows {
        print!("{label:<34}");
        for r in &runs {
            print!("{:>16}", value(&r.summary.metrics));
        }
        println!();
    }
    println!("wrote {}", out.join("compare.csv").display());
    match compare_image(&world, &runs, &out.join("compare.png")) {
        Ok(()) => println!("wrote {}", out.join("compare.png").display()),
        Err(e) => eprintln!("no compare.png: {e}"),
    }
    Ok(())
}

/// One image of the world at its end with every controller's robot path in its own colour.
fn compare_image(
    world: &World,
    runs: &[proxemic::experiment::CompareRun],
    file: &Path,
) -> std::result::Result<(), String> {
    use proxemic::render::frame::{Line, Rgba};
    let mut traces = Traces::new(f64::INFINITY);
    let end = world.spec.run.duration_s;
    let sim =
        runner::simulate_to(world.clone(), end, &mut [&mut traces]).map_err(|e| e.to_string())?;
    let layers = Layers::default();
    let mut frame = view::build_frame(&sim, &layers, Some(&traces));
    // Okabe-Ito, skipping the colours the scene already uses for people and the robot.
    let palette = [
        Rgba::rgb8(0xd5, 0x5e, 0x00),
        Rgba::rgb8(0x00, 0x9e, 0x73),
        Rgba::rgb8(0xcc, 0x79, 0xa7),
        Rgba::rgb8(0x56, 0xb4, 0xe9),
        Rgba::rgb8(0xf0, 0xe4, 0x42),
        Rgba::rgb8(0x00, 0x00, 0x00),
    ];
    for (run, color) in runs.iter().zip(palette.iter().cycle()) {
        let mut reader =
            csv::Reader::from_path(run.dir.join("trace.csv")).map_err(|e| e.to_string())?;
        let header = reader.headers().map_err(|e| e.to_string())?.clone();
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or(format!("no {name} column"))
        };
        let (ix, iy) = (col("robot_x_m")?, col("robot_y_m")?);
        let mut last: Option<[f64; 2]> = None;
        for r in reader.records() {
            let r = r.map_err(|e| e.to_string())?;
            let p = [
                r[ix].parse().unwrap_or(f64::NAN),
                r[iy].parse().unwrap_or(f64::NAN),
            ];
            if let Some(q) = last
                && (p[0] - q[0]).hypot(p[1] - q[1]) >= 0.05
            {
                frame.lines.push(Line {
                    from_in_world_m: q,
                    to_in_world_m: p,
                    width: 2.5,
                    width_in_m: false,
                    color: *color,
                    round: true,
                });
                last = Some(p);
            } else if last.is_none() {
                last = Some(p);
            }
        }
    }
    let mut offscreen = Offscreen::new([1280, 720]).map_err(|e| e.to_string())?;
    let image = offscreen
        .render(&frame, &Camera::default())
        .map_err(|e| e.to_string())?;
    image.save_png(file).map_err(|e| e.to_string())?;
    let legend: Vec<String> = runs
        .iter()
        .zip(
            [
                "vermillion",
                "bluish green",
                "reddish purple",
                "sky blue",
                "yellow",
                "black",
            ]
            .iter()
            .cycle(),
        )
        .map(|(r, c)| format!("{} = {c}", r.kind.as_str()))
        .collect();
    println!("compare.png paths: {}", legend.join(", "));
    Ok(())
}

fn sweep_cmd(
    path: &Path,
    set: &[String],
    shard: &str,
    out: &Path,
    keep_runs: Option<PathBuf>,
    jobs: Option<usize>,
) -> Result<()> {
    use proxemic::experiment::{Param, Shard, Sweep};
    // Validate the base world first, so a typo shows its line and column once.
    World::load(path).map_err(world_report)?;
    let params = set
        .iter()
        .map(|s| Param::parse(s))
        .collect::<std::result::Result<Vec<_>, _>>()
        .into_diagnostic()?;
    let shard = Shard::parse(shard).into_diagnostic()?;
    let text = std::fs::read_to_string(path).into_diagnostic()?;
    let sweep = Sweep {
        file: path.to_path_buf(),
        text,
        params,
        keep_runs_in: keep_runs,
    };
    let mine = (0..sweep.job_count()).filter(|&j| shard.holds(j)).count() as u64;
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = indicatif::ProgressBar::new(mine);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs (eta {eta})",
            )
            .expect("a valid template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .into_diagnostic()?;
    let rows = pool.install(|| sweep.run(shard, &|done| bar.set_position(done)));
    bar.finish_and_clear();
    sweep.write_csv(out, &rows).into_diagnostic()?;
    let failed = rows.iter().filter(|r| r.result.is_err()).count();
    println!(
        "sweep {}: {} of {} jobs (shard {}/{}), {failed} failed; wrote {}",
        path.display(),
        rows.len(),
        sweep.job_count(),
        shard.index,
        shard.count,
        out.display()
    );
    for r in rows.iter().filter(|r| r.result.is_err()).take(5) {
        if let Err(e) = &r.result {
            println!("  job {} failed: {}", r.job, e.lines().next().unwrap_or(""));
        }
    }
    Ok(())
}
