//! The command line's arguments: the clap types the `proxemic` binary parses, here in the
//! library so that tests (`tests/docs.rs` parses every `proxemic ...` line of the docs) use the
//! binary's own parser. [`parse_args`] parses a command line without running it.
//!
//! Clap prints a `///` comment on a clap type as help: the types' own doc comments say only
//! what `--help` may print, and the notes for readers of the code are `//` comments.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Parses `args` (the program name first, as in `std::env::args`) as the `proxemic` binary
/// does, without running anything: a usage error comes back as clap's error, which the binary
/// would print before exiting with status 2.
pub fn parse_args<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    Cli::try_parse_from(args)
}

/// The whole command line of `proxemic`.
#[derive(Parser)]
#[command(
    name = "proxemic",
    version,
    about = "A 2D sandbox for human-following robots that respect proxemics"
)]
pub struct Cli {
    /// The subcommand and its arguments.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands (the binary runs each with a function of `src/cli/` of the same name).
#[derive(Subcommand)]
pub enum Command {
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
        /// `--frames`, `--animation`, `--size`, `--follow`, `--no-labels`.
        #[command(flatten)]
        frames: FrameArgs,
        /// Write OUT/checkpoint.bin every S simulated seconds (and when stopped with Ctrl-C):
        /// the whole simulation state, from which `proxemic resume` continues the run.
        #[arg(long, value_name = "S", value_parser = positive_seconds)]
        checkpoint_every: Option<f64>,
        /// Also write OUT/run.mcap for Foxglove: the scene, transforms and trace rows at every
        /// control tick (`proxemic resume` does not continue it).
        #[arg(long)]
        mcap: bool,
        /// Change the world before the run: a dotted path of the world file and one value,
        /// as `sweep --set` takes them (e.g. controller.impedance.rho_d_m=0.6); repeatable.
        #[arg(long, value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// `--seed`, `--duration`, `--plant`.
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Continue a run from its checkpoint (written by `run --checkpoint-every`): trace.csv,
    /// crowd.csv and the metrics come out byte-identical to a run that was never stopped.
    Resume {
        /// The checkpoint file (OUT/checkpoint.bin of the run).
        checkpoint: PathBuf,
        /// Output folder: the run's own (its files are cut back to the checkpoint and go on)
        /// or another (the rows up to the checkpoint are copied there first).
        #[arg(long)]
        out: PathBuf,
        /// Checkpoint every S simulated seconds from here on (default: the run's interval).
        #[arg(long, value_name = "S", value_parser = positive_seconds)]
        checkpoint_every: Option<f64>,
    },
    /// Render a lesson headless for a class: OUT/animation.mp4 (through ffmpeg on PATH, else
    /// OUT/animation.gif) with the captions, OUT/keyframes/*.png and OUT/handout.md with the
    /// questions and their measured answers.
    Lesson {
        // clap prints this line in `--help` as written: "[lesson]" is the TOML table, not a
        // link, and a `\[` would show.
        #[allow(rustdoc::broken_intra_doc_links)]
        /// The lesson file (a world with a [lesson] table; see docs/teaching.md).
        lesson: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Image size of the animation and key frames, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "960x540", value_parser = parse_size)]
        size: [u32; 2],
        /// Animation frames per simulated second.
        #[arg(long, default_value_t = 10.0, value_parser = positive_fps)]
        fps: f64,
        /// Render a variant: a dotted path of the world file and one value, as `sweep --set`
        /// takes them (a "try this"); repeatable. The stated answers are the shipped
        /// lesson's, so a disagreement is reported, not an error.
        #[arg(long, value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Also write OUT/worksheet.md (the handout without answers, for students) and
        /// OUT/answers.md (every question, pause and try-this with its measured answer).
        #[arg(long)]
        worksheet: bool,
        /// Add a strip of the run's plots under the arena of the animation and key frames
        /// (rho with the zones, beta, v and w, each drawn up to the frame's time): the images
        /// are a third taller.
        #[arg(long)]
        plots: bool,
        /// Text size as a multiple of the default (at least 2.1 % of the image height): 1.5 for the
        /// back of a large room.
        #[arg(long, default_value_t = 1.0, value_parser = font_scale)]
        font_scale: f64,
    },
    /// Draw a recorded run afterwards (also one driven from Python): frames and/or an
    /// animation, simulated again from its world, seed and recorded commands.
    Render {
        /// The run's output folder (its summary.json and trace files).
        run_dir: PathBuf,
        /// Output folder (default: RUN_DIR).
        #[arg(long)]
        out: Option<PathBuf>,
        /// `--frames`, `--animation` (the default without `--frames`), `--size`, `--follow`,
        /// `--no-labels`.
        #[command(flatten)]
        frames: FrameArgs,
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
        /// Leave out the labels layer (zone names and radii, ids, force values, the legend).
        #[arg(long)]
        no_labels: bool,
        /// Text size as a multiple of the default (at least 2.1 % of the image height): 1.5 for the
        /// back of a large room.
        #[arg(long, default_value_t = 1.0, value_parser = font_scale)]
        font_scale: f64,
        /// `--seed`, `--duration`, `--plant`.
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
        /// Run every controller on these many seeds (the world's seed and the next N - 1),
        /// and report each metric's mean with its 95% interval.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=10_000))]
        seeds: Option<u64>,
        /// Replay the target's walk of a reference run (the first controller's) for every
        /// controller, so that all follow the same person.
        #[arg(long)]
        fixed_target: bool,
        /// `--seed`, `--duration`, `--plant`.
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Run a grid of world edits in parallel, one CSV row of metrics per run.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        /// `sweep merge`, in place of a sweep.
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
        /// Continue a sweep that was stopped: skip the jobs its journal (OUT.jobs) lists as
        /// finished and run the rest; OUT comes out as an uninterrupted sweep's.
        #[arg(long)]
        resume: bool,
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
        /// `--seed`, `--duration`, `--plant`.
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Benchmarks.
    Bench {
        /// Which benchmark.
        #[command(subcommand)]
        what: Bench,
    },
}

/// `sweep merge`.
#[derive(Subcommand)]
pub enum SweepCommand {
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

/// `bench suite merge`.
#[derive(Subcommand)]
pub enum SuiteCommand {
    /// Join the folders of a suite's shards into one, as an unsharded run writes it.
    Merge {
        /// The folder to write.
        #[arg(long)]
        out: PathBuf,
        /// The suite's folder, for a suite that is not built in (default: the built-in suite
        /// the shards name).
        #[arg(long)]
        suite: Option<String>,
        /// The shards' folders.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

/// What a run draws besides its files: `run`'s and `render`'s frame options.
#[derive(clap::Args, Debug, Clone)]
pub struct FrameArgs {
    /// Render a PNG every EVERY control ticks into OUT/frames/ (needs a GPU adapter; Mesa's
    /// software ones do).
    #[arg(long, value_name = "EVERY", value_parser = clap::value_parser!(u64).range(1..))]
    pub frames: Option<u64>,
    /// Write OUT/animation.gif of the run, one frame every --frames ticks (5 without it).
    #[arg(long)]
    pub animation: bool,
    /// Image size of frames and animation, WIDTHxHEIGHT pixels.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: [u32; 2],
    /// Centre frames on the robot at this zoom (pixels per metre) instead of fitting the
    /// arena.
    #[arg(long, value_name = "PX_PER_M", value_parser = positive_px_per_m)]
    pub follow: Option<f64>,
    /// Leave out the labels layer (zone names and radii, ids, force values, the legend).
    #[arg(long)]
    pub no_labels: bool,
    /// Text size as a multiple of the default (at least 2.1 % of the image height): 1.5 for the
    /// back of a large room.
    #[arg(long, default_value_t = 1.0, value_parser = font_scale)]
    pub font_scale: f64,
}

/// World settings that most subcommands let the command line override.
#[derive(clap::Args, Clone)]
pub struct Overrides {
    /// Override the world's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the world's duration, seconds.
    #[arg(long, value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// Override the world's plant.
    #[arg(long, value_parser = plant_arg())]
    pub plant: Option<PlantArg>,
}

/// `bench run`, `bench crowd`, `bench render`, `bench crowd-validation`, `bench soak` and
/// `bench suite`.
#[derive(Subcommand)]
pub enum Bench {
    /// Time headless runs of a world (trace written) and report the median real-time factor.
    Run {
        /// The world file.
        #[arg(default_value = "worlds/straight.toml")]
        world: PathBuf,
        /// How many timed runs.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// `--seed`, `--duration`, `--plant`.
        #[command(flatten)]
        overrides: Overrides,
    },
    /// Time the crowd in a walled square room, 40 m by default (dt 0.01 s, random goals, the
    /// robot in the middle following a target through the crowd with the paper's follower and
    /// its lidar): agent-steps per CPU second, real-time factor and peak memory, on one core.
    Crowd {
        /// Crowd sizes to measure, in order.
        #[arg(long, value_delimiter = ',', default_values_t = [100, 1000, 5000])]
        sizes: Vec<u32>,
        /// The room's side, metres (126.5 holds 10 000 at the density of 1000 in 40 m).
        #[arg(long, default_value_t = 40.0, value_parser = room_side_m)]
        room_m: f64,
        /// Physics steps per timed run.
        #[arg(long, default_value_t = 300)]
        steps: u64,
        /// Timed runs per size.
        #[arg(long, default_value_t = 3)]
        repeats: usize,
        /// Also time each size with the line-of-sight tracker on (`[sensing.tracker]
        /// line_of_sight`, a sample every step), alternating with the runs without it, and
        /// print the two side by side.
        #[arg(long)]
        line_of_sight: bool,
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
    /// Check the crowd models against pedestrian data: a 4 m corridor at densities from 0.5 to
    /// 4 /m^2 (the fundamental diagram, count density) and 150 walkers leaving a 10 m room
    /// through exits of 0.8 to 1.6 m in 0.2 m walls (the specific flow), with both models;
    /// JuPedSim's runs of the same scenarios where --python imports jupedsim. Writes
    /// proxemic.csv, jupedsim.csv and crowd_validation.png (Weidmann's curve, the empirical
    /// flow range) into --out. docs/crowd.md describes the method.
    CrowdValidation {
        /// The folder to write into.
        #[arg(long)]
        out: PathBuf,
        /// Corridor densities, /m^2, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.5,2,2.5,3,3.5,4")]
        densities: Vec<f64>,
        /// Exit widths, m, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "0.8,1.0,1.2,1.4,1.6")]
        widths: Vec<f64>,
        /// The runs' seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// A Python interpreter with jupedsim (pip install jupedsim==1.4.2).
        #[arg(long, default_value = "python3")]
        python: PathBuf,
        /// Run nothing: redraw crowd_validation.png from the proxemic.csv and jupedsim.csv
        /// an earlier run wrote into --out.
        #[arg(long)]
        replot: bool,
    },
    /// Run a benchmark suite (follow-v1 by default): every scenario with every controller and
    /// seed, in parallel; writes episodes.jsonl, episodes.csv, summary.csv (means with 95%
    /// intervals) and report.md with its charts into --out. docs/benchmark.md describes it.
    #[command(args_conflicts_with_subcommands = true)]
    Suite {
        /// `bench suite merge`, in place of a run.
        #[command(subcommand)]
        merge: Option<SuiteCommand>,
        /// The suite: a built-in one's name (follow-v1) or a folder with a suite.toml.
        #[arg(default_value = "follow-v1")]
        suite: String,
        /// Controllers, comma-separated (the suite's controllers.toml lists those it runs).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "impedance,impedance_plus,pid,potential_field"
        )]
        controllers: Vec<String>,
        /// Seeds per scenario (episodes 1 to N, each drawn from its seed).
        #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..))]
        seeds: u64,
        /// The folder to write into (created if missing).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only every N-th episode starting at I (I/N), e.g. one task of a Slurm job
        /// array; `bench suite merge` joins the shards' folders.
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Continue a stopped run: skip the episodes its journal (OUT/episodes.jobs) lists as
        /// finished; the outputs come out as an uninterrupted run's.
        #[arg(long)]
        resume: bool,
        /// Also write this page (docs/benchmark.md): the table with the machine, the date and
        /// the wall time.
        #[arg(long, value_name = "FILE")]
        benchmark_doc: Option<PathBuf>,
    },
    /// Soak a closed room with a crowd (two groups, two flows), a target on laps and two
    /// followers with lidars: every simulated second nobody may be inside a wall or obstacle
    /// or outside the room, and the groups keep their head count; the state must stay finite
    /// and the peak memory flat (within 10% from 10 minutes to the end). Exits 1 on failure.
    Soak {
        /// Simulated duration, seconds.
        #[arg(long, default_value_t = 3600.0, value_parser = positive_seconds)]
        duration: f64,
        /// Crowd size: four fifths in two groups, one fifth as the cap of two flows.
        #[arg(long, default_value_t = 500)]
        crowd: u32,
        /// The world's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print a progress line every this many simulated seconds.
        #[arg(long, default_value_t = 300.0, value_parser = positive_seconds)]
        progress_every: f64,
    },
}

// The value parsers return `String` errors: clap shows them after "invalid value ... for ...".

/// A zoom, pixels per metre: finite and positive.
fn positive_px_per_m(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "expected a positive zoom in pixels per metre, got {s:?}"
        )),
    }
}

/// `WIDTHxHEIGHT` pixels, each from 1 to 8192.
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

/// `--plant`: the world's `plant`.
// Not a `clap::ValueEnum`: clap would print the variants' doc comments as value help.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantArg {
    /// `plant = "physics"`: the robot is a Rapier body driven through its wheels.
    Physics,
    /// `plant = "model"`: the paper's model (2), integrated with RK4.
    Model,
}

/// `--plant`'s values, listed in the help as `[possible values: physics, model]`.
fn plant_arg() -> impl clap::builder::TypedValueParser<Value = PlantArg> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(["physics", "model"]).map(|s| match s.as_str() {
        "physics" => PlantArg::Physics,
        _ => PlantArg::Model,
    })
}

/// A duration, seconds: finite and positive.
fn positive_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number of seconds, got {s:?}")),
    }
}

/// A room side of at least 4 m and at most the arena's extent bound.
fn room_side_m(text: &str) -> Result<f64, String> {
    let v: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if (4.0..=1000.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{v} m: give a side between 4 and 1000 m"))
    }
}

/// A text scale from 0.5 (text below 8 px is unreadable) to 4 (beyond it a caption's two
/// lines no longer fit the image).
fn font_scale(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.5..=4.0).contains(&v) => Ok(v),
        _ => Err(format!("expected a text scale from 0.5 to 4, got {s:?}")),
    }
}

/// A frame rate from 1 to 60 per second: below 1 a lesson's captions flash by unseen, above
/// 60 nothing plays them faster.
fn positive_fps(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (1.0..=60.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "expected frames per second from 1 to 60, got {s:?}"
        )),
    }
}
