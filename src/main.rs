//! The `proxemic` command line: thin, it parses arguments and calls the library. The
//! arguments and one function per subcommand are in `cli/`.

#[macro_use]
mod cli;

use clap::Parser;
use cli::run::{RunFrames, SnapshotView};
use cli::{Bench, Cli, Command, FrameArgs, SuiteCommand, SweepCommand};
use miette::Result;
use std::process::ExitCode;

/// Exit codes: 0 a completed (or Ctrl-C interrupted) run, 1 an error, 2 a usage error (clap),
/// 3 a run whose state diverged ([`cli::run::EXIT_DIVERGED`]), 141 output cut short by a closed
/// pipe ([`cli::out::EXIT_BROKEN_PIPE`]).
fn main() -> ExitCode {
    if let Some(dir) = ensure_runtime_dir() {
        cli::out::keep_until_exit(dir);
    }
    let code = match dispatch(Cli::parse()) {
        Ok(code) => code,
        Err(report) => {
            // What `main` returning the error would print, through the pipe-safe writer.
            errln!("Error: {report:?}");
            ExitCode::FAILURE
        }
    };
    cli::out::release();
    code
}

/// Sets up logging and runs the subcommand `cli` names.
fn dispatch(cli: Cli) -> Result<ExitCode> {
    // Without RUST_LOG: errors only, less wgpu's report of the GL backend it probes and does
    // not use on a machine without a GPU driver (the Vulkan one renders).
    let filter = match std::env::var_os("RUST_LOG") {
        Some(_) => tracing_subscriber::EnvFilter::from_default_env(),
        None => tracing_subscriber::EnvFilter::new("error,wgpu_hal::gles::egl=off"),
    };
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
    let result = match cli.command {
        Command::Check { worlds } => cli::check::check(&worlds),
        Command::Run {
            world,
            out,
            frames,
            checkpoint_every,
            mcap,
            set,
            overrides,
        } => {
            let frames = run_frames(frames, mcap);
            // The subcommands whose exit code says more than success or error.
            return cli::run::run(&world, &out, &frames, checkpoint_every, &set, &overrides);
        }
        Command::Resume {
            checkpoint,
            out,
            checkpoint_every,
        } => return cli::run::resume(&checkpoint, &out, checkpoint_every),
        Command::Snapshot {
            world,
            at,
            out,
            size,
            follow,
            trace_s,
            no_labels,
            font_scale,
            overrides,
        } => {
            let shot = SnapshotView {
                at_s: at,
                size_px: size,
                follow_px_per_m: follow,
                trace_s,
                labels: !no_labels,
                font_scale,
            };
            cli::run::snapshot(&world, &out, &shot, &overrides)
        }
        Command::Lesson {
            lesson,
            out,
            size,
            fps,
            set,
            worksheet,
            plots,
            font_scale,
        } => cli::lesson::lesson(
            &lesson,
            &out,
            &cli::lesson::LessonArgs {
                size_px: size,
                fps,
                set,
                worksheet,
                plots,
                font_scale,
            },
        ),
        Command::Render {
            run_dir,
            out,
            frames,
        } => cli::render::render(&run_dir, out, &run_frames(frames, false)),
        Command::Compare {
            world,
            controllers,
            out,
            seeds,
            fixed_target,
            overrides,
        } => cli::compare::compare(&world, &controllers, out, seeds, fixed_target, &overrides),
        Command::Sweep {
            merge: Some(SweepCommand::Merge { out, inputs }),
            ..
        } => cli::sweep::merge(&inputs, &out),
        Command::Sweep {
            merge: None,
            world,
            set,
            shard,
            out,
            keep_runs,
            jobs,
            resume,
        } => {
            let world =
                world.ok_or_else(|| miette::miette!("sweep needs a WORLD (or `sweep merge`)"))?;
            cli::sweep::sweep(&world, &set, &shard, &out, keep_runs, jobs, resume)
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
            let options = proxemic::app::ViewOptions {
                size_px: size,
                screenshot_after_frames: screenshot_after,
                screenshot_path: screenshot,
                exit_after_screenshot: exit,
                worlds_dir,
                hide_panels,
                panels_every_frame: false,
            };
            cli::view::view(&world, options, &overrides)
        }
        Command::Bench { what } => match what {
            Bench::Run {
                world,
                repeats,
                overrides,
            } => cli::bench::run(&world, repeats.max(1), &overrides),
            Bench::Crowd {
                sizes,
                room_m,
                steps,
                repeats,
                line_of_sight,
            } => cli::bench::crowd(&sizes, steps.max(1), repeats.max(1), room_m, line_of_sight),
            Bench::Render {
                people,
                size,
                repeats,
            } => cli::bench::render(&people, size, repeats.max(1)),
            Bench::CrowdValidation {
                out,
                densities,
                widths,
                seed,
                python,
                replot,
            } => cli::crowd_validation::run(&cli::crowd_validation::Options {
                out,
                densities,
                widths,
                seed,
                python,
                replot,
            }),
            Bench::Soak {
                duration,
                crowd,
                seed,
                progress_every,
            } => cli::bench::soak(duration, crowd, seed, progress_every),
            Bench::Suite {
                merge: Some(SuiteCommand::Merge { out, suite, inputs }),
                ..
            } => cli::suite::merge(&inputs, &out, suite.as_deref()),
            Bench::Suite {
                merge: None,
                suite,
                controllers,
                seeds,
                out,
                shard,
                jobs,
                resume,
                benchmark_doc,
            } => {
                let out = out.ok_or_else(|| miette::miette!("bench suite needs --out DIR"))?;
                cli::suite::suite(&cli::suite::Options {
                    suite,
                    controllers,
                    seeds,
                    out,
                    shard,
                    jobs,
                    resume,
                    benchmark_doc,
                })
            }
        },
    };
    result.map(|()| ExitCode::SUCCESS)
}

/// Mesa's software drivers print "error: XDG_RUNTIME_DIR is invalid or not set" twice on a
/// headless server without one. Where it is missing or not a folder, this process gets a
/// private one (mode 0700, removed by [`cli::out::release`] at exit).
fn ensure_runtime_dir() -> Option<tempfile::TempDir> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir()) {
        return None;
    }
    let dir = tempfile::Builder::new()
        .prefix("proxemic-runtime-")
        .tempdir()
        .ok()?;
    // SAFETY: the first thing main does, before any other thread exists, so no thread can
    // read the environment while it changes.
    unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir.path()) };
    Some(dir)
}

/// The frames a run draws, from the command line's frame options.
fn run_frames(f: FrameArgs, mcap: bool) -> RunFrames {
    RunFrames {
        every_ticks: f.frames,
        animation: f.animation,
        size_px: f.size,
        follow_px_per_m: f.follow,
        labels: !f.no_labels,
        font_scale: f.font_scale,
        mcap,
    }
}
