//! `proxemic bench`: `bench run` (headless runs of a world), `bench crowd` (the crowd model at
//! scale), `bench render` (offscreen frames of crowds) and `bench soak` (a long checked run).

use super::Overrides;
use super::shared::{load, world_report};
use miette::{IntoDiagnostic, Result};
use proxemic::record::{RunOptions, run_headless};
use proxemic::render::{self, Camera, Layers, Offscreen};
use proxemic::runner::{self, Runner};
use proxemic::sim::Sim;
use proxemic::view::{self, Traces};
use proxemic::world::World;
use std::path::Path;

/// `bench run`: the median real-time factor of `repeats` headless runs of the world at
/// `path`, its trace written as in `proxemic run`.
pub fn run(path: &Path, repeats: usize, overrides: &Overrides) -> Result<()> {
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
    outln!(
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

/// CPU time this process has used so far, s (all threads; one works here).
#[cfg(unix)]
fn cpu_time_s() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Wall time since the first call where no CPU clock is at hand, s.
#[cfg(not(unix))]
fn cpu_time_s() -> f64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
}

/// Peak resident memory of this process so far, MiB (Linux), if known.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// `bench crowd`: for each size, the median of `repeats` timed runs of `steps` physics steps
/// (after 50 untimed ones) in a `room_m` room, as agent-steps per CPU second (and per wall
/// second), with the peak memory. With `line_of_sight`, each run is followed by one with the
/// line-of-sight tracker on, and both medians are printed with their ratio.
pub fn crowd(
    sizes: &[u32],
    steps: u64,
    repeats: usize,
    room_m: f64,
    line_of_sight: bool,
) -> Result<()> {
    outln!(
        "bench crowd: {room_m} m x {room_m} m room, dt 0.01 s, {steps} steps per run, median of {repeats}, one thread"
    );
    for &n in sizes {
        let text = proxemic::bench::worlds::crowd_room(n, room_m);
        let world =
            World::from_source(format!("bench-crowd-{n}.toml"), &text).map_err(world_report)?;
        let mut sighted = world.clone();
        sighted.spec.sensing.tracker.line_of_sight = true;
        let kinds: &[(&World, &str)] = if line_of_sight {
            &[(&world, ""), (&sighted, " (line of sight)")]
        } else {
            &[(&world, "")]
        };
        // Per kind: CPU and wall seconds of each run, alternating kinds run by run.
        let mut times = vec![(Vec::new(), Vec::new()); kinds.len()];
        let mut placed = 0;
        for _ in 0..repeats {
            for (k, (w, _)) in kinds.iter().enumerate() {
                let (cpu_s, wall_s, agents) = time_crowd(w, steps)?;
                times[k].0.push(cpu_s);
                times[k].1.push(wall_s);
                placed = agents;
            }
        }
        let mut ms_per_step = Vec::new();
        for ((cpu, wall), (_, what)) in times.iter_mut().zip(kinds) {
            cpu.sort_by(f64::total_cmp);
            wall.sort_by(f64::total_cmp);
            let (cpu_s, wall_s) = (cpu[cpu.len() / 2], wall[wall.len() / 2]);
            let agents = placed as f64;
            ms_per_step.push(1e3 * cpu_s / steps as f64);
            outln!(
                "  N = {placed:>5}{what}: {:>9.0} agent-steps per CPU-s ({:.0} per wall-s), \
                 {:>6.1}x real time, {:.3} ms/step; peak RSS {}",
                agents * steps as f64 / cpu_s,
                agents * steps as f64 / wall_s,
                steps as f64 * 0.01 / cpu_s,
                1e3 * cpu_s / steps as f64,
                peak_rss_mib().map_or("n/a".to_string(), |m| format!("{m:.0} MiB")),
            );
        }
        if let [off, on] = ms_per_step[..] {
            outln!(
                "  N = {placed:>5}: the line-of-sight tracker costs {:+.1}% per step",
                100.0 * (on / off - 1.0)
            );
        }
    }
    Ok(())
}

/// One timed run of `bench crowd`: CPU and wall seconds of `steps` physics steps after 50
/// untimed ones, and how many the crowd model moves.
fn time_crowd(world: &World, steps: u64) -> Result<(f64, f64, usize)> {
    let sim = Sim::new(world.clone());
    // Everyone the crowd model moves: the group and the target walking among them.
    let placed = sim.crowd().len() + sim.people().len();
    let mut runner = Runner::new(sim);
    // Let the crowd get going before timing it.
    for _ in 0..50 {
        runner.step(&mut []).map_err(|e| miette::miette!("{e}"))?;
    }
    let (started, cpu_started) = (std::time::Instant::now(), cpu_time_s());
    for _ in 0..steps {
        runner.step(&mut []).map_err(|e| miette::miette!("{e}"))?;
    }
    Ok((
        cpu_time_s() - cpu_started,
        started.elapsed().as_secs_f64(),
        placed,
    ))
}

/// `bench render`'s world of `n` people ([`proxemic::bench::worlds::crowd_hall`]).
fn crowd_world(n: usize) -> Result<World> {
    let text = proxemic::bench::worlds::crowd_hall(n);
    World::from_source(format!("bench_crowd_{n}.toml"), &text).map_err(world_report)
}

/// The median of `v` (the upper one of an even count), sorting `v`.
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

/// `bench render`: the median time of an empty frame, then of frames of each crowd size in
/// `people` with all layers and without traces, on a `size` offscreen image.
pub fn render(people: &[usize], size: [u32; 2], repeats: usize) -> Result<()> {
    use std::time::Instant;
    let started = Instant::now();
    let mut offscreen = Offscreen::new(size).into_diagnostic()?;
    outln!(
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
    outln!(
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
            outln!(
                "  {n:>5} people, {what:<10}: {:>5} discs, {:>5} polylines ({:>5} points), {:>5} \
                 lines, {:>4} labels: median {f:.2} ms per frame (min {:.2}, max {:.2}; building \
                 the Frame takes {build_ms:.2} of it)",
                frame.discs.len(),
                frame.polylines.len(),
                frame
                    .polylines
                    .iter()
                    .map(|p| p.points_in_world_m.len())
                    .sum::<usize>(),
                frame.lines.len(),
                frame.labels.len(),
                frame_ms[0],
                frame_ms[frame_ms.len() - 1]
            );
        }
    }
    Ok(())
}

/// `bench soak`: runs the soak (`proxemic::bench::soak`) and prints its report; an error when
/// it failed, so the exit code says so.
pub fn soak(duration_s: f64, crowd: u32, seed: u64, progress_every_s: f64) -> Result<()> {
    use proxemic::bench::soak::{SoakSpec, run_soak};
    let spec = SoakSpec::new(duration_s, crowd, seed);
    outln!(
        "bench soak: {duration_s:.0} s simulated, crowd {crowd} (seed {seed}), two robots with \
         lidars, dt 0.01 s, one thread"
    );
    let report = run_soak(&spec, progress_every_s, |t_s, wall_s| {
        let rss = peak_rss_mib().map_or("n/a".to_string(), |m| format!("{m:.1} MiB"));
        outln!("  t = {t_s:>6.0} s after {wall_s:>7.1} s wall, peak RSS {rss}");
    })
    .map_err(|e| match e {
        proxemic::bench::soak::SoakError::World(w) => world_report(w),
        other => miette::miette!("{other}"),
    })?;
    outln!("{report}");
    if report.passed() {
        Ok(())
    } else {
        Err(miette::miette!("the soak failed: see the report above"))
    }
}
