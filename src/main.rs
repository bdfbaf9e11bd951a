//! The `proxemic` command line: thin, it parses arguments and calls the library. The
//! arguments and one function per subcommand are in `cli/`.

mod cli;

use clap::Parser;
use cli::run::{RunFrames, SnapshotView};
use cli::{Bench, Cli, Command, SweepCommand};
use miette::Result;
use std::process::ExitCode;

/// Exit codes: 0 a completed (or Ctrl-C interrupted) run, 1 an error, 2 a usage error (clap),
/// 3 a run whose state diverged ([`cli::run::EXIT_DIVERGED`]).
fn main() -> Result<ExitCode> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let result = match Cli::parse().command {
        Command::Check { worlds } => cli::check::check(&worlds),
        Command::Run {
            world,
            out,
            frames,
            animation,
            size,
            follow,
            checkpoint_every,
            overrides,
        } => {
            let frames = RunFrames {
                every_ticks: frames,
                animation,
                size_px: size,
                follow_px_per_m: follow,
            };
            // The subcommands whose exit code says more than success or error.
            return cli::run::run(&world, &out, &frames, checkpoint_every, &overrides);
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
            overrides,
        } => {
            let shot = SnapshotView {
                at_s: at,
                size_px: size,
                follow_px_per_m: follow,
                trace_s,
            };
            cli::run::snapshot(&world, &out, &shot, &overrides)
        }
        Command::Compare {
            world,
            controllers,
            out,
            overrides,
        } => cli::compare::compare(&world, &controllers, out, &overrides),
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
            } => cli::bench::crowd(&sizes, steps.max(1), repeats.max(1), room_m),
            Bench::Render {
                people,
                size,
                repeats,
            } => cli::bench::render(&people, size, repeats.max(1)),
            Bench::Soak {
                duration,
                crowd,
                seed,
                progress_every,
            } => cli::bench::soak(duration, crowd, seed, progress_every),
        },
    };
    result.map(|()| ExitCode::SUCCESS)
}
