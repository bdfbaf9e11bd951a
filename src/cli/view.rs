//! `proxemic view`: the interactive viewer on a world.

use super::Overrides;
use super::shared::load;
use miette::{IntoDiagnostic, Result};
use proxemic::app::ViewOptions;
use std::path::{Path, PathBuf};

/// Opens the viewer on the world at `path` and prints what the session did once the window
/// closes. `options.worlds_dir`, when `None`, becomes the world's own folder.
pub fn view(path: &Path, mut options: ViewOptions, overrides: &Overrides) -> Result<()> {
    options.worlds_dir = options.worlds_dir.or_else(|| own_folder(path));
    // The frame-rate benchmark's "before": every panel drawn every frame.
    options.panels_every_frame |=
        std::env::var_os("PROXEMIC_VIEW_PANELS_EVERY_FRAME").is_some_and(|v| v == "1");
    let world = load(path, overrides)?;
    // External controllers come from a program, and the viewer is not one.
    if !world.spec.external_robots().is_empty() {
        return Err(miette::miette!(
            "{}",
            proxemic::app::session::external_message(&world)
        ));
    }
    let report = proxemic::app::run(world, options).into_diagnostic()?;
    outln!(
        "view: {} frames at {:.1} fps mean on {}, t = {:.2} s simulated",
        report.frames,
        report.mean_fps,
        report.adapter,
        report.sim_time_s
    );
    if let Some(p) = report.screenshot {
        outln!("  wrote {}", p.display());
    }
    Ok(())
}

/// The folder a world file is in (`.` for a bare file name).
fn own_folder(world: &Path) -> Option<PathBuf> {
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
}
