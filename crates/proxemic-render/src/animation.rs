//! The one animation writer of proxemic, used by `proxemic run --frames/--animation` and
//! `proxemic lesson`: numbered PNG frames into a folder and/or an animation, an MP4 (H.264
//! through `ffmpeg` when it is on PATH) or a GIF.
//!
//! The GIF is cheap on purpose (`animation/gif_delta.rs`): one palette for the whole file (quantised
//! once, from the first frame and the drawing palette), and every frame after the first
//! stores only the rectangle that changed, with unchanged pixels transparent.

mod gif_delta;

use super::{Camera, Frame, Image, Offscreen, RenderError};
use gif_delta::GifDelta;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// Which format an animation is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnimationFormat {
    /// H.264 in MP4, through `ffmpeg`.
    Mp4,
    /// An animated GIF.
    Gif,
}

impl AnimationFormat {
    /// The file name of an animation in this format.
    pub fn file_name(self) -> &'static str {
        match self {
            AnimationFormat::Mp4 => "animation.mp4",
            AnimationFormat::Gif => "animation.gif",
        }
    }

    /// MP4 when `ffmpeg` runs, else GIF.
    pub fn available() -> AnimationFormat {
        let ffmpeg = Command::new("ffmpeg")
            .arg("-version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        if ffmpeg.is_ok_and(|s| s.success()) {
            AnimationFormat::Mp4
        } else {
            AnimationFormat::Gif
        }
    }
}

/// Where an [`AnimationWriter`] writes.
#[derive(Debug, Clone)]
pub struct AnimationOutputs {
    /// Folder for `frame_NNNNNN.png` files, one per pushed image (created if missing).
    pub png_dir: Option<PathBuf>,
    /// The animation's file and format.
    pub animation: Option<(PathBuf, AnimationFormat)>,
    /// Frames per second of the animation.
    pub fps: f64,
}

/// Writes images as they come: PNG frames and/or an animation. Call
/// [`AnimationWriter::push`] for every image and [`AnimationWriter::finish`] at the end.
pub struct AnimationWriter {
    png_dir: Option<PathBuf>,
    animation: Option<(PathBuf, Encoder)>,
    fps: f64,
    pushed: u64,
}

enum Encoder {
    Mp4(Child, Option<ChildStdin>),
    Gif(Box<GifDelta>),
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> RenderError + '_ {
    move |source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl AnimationWriter {
    /// Starts the `outputs` for images of `size_px` pixels (even sides for MP4).
    pub fn create(
        outputs: AnimationOutputs,
        size_px: [u32; 2],
    ) -> Result<AnimationWriter, RenderError> {
        if let Some(dir) = &outputs.png_dir {
            std::fs::create_dir_all(dir).map_err(io_at(dir))?;
        }
        let animation = match outputs.animation {
            None => None,
            Some((path, AnimationFormat::Mp4)) => {
                let encoder = ffmpeg(&path, size_px, outputs.fps)?;
                Some((path, encoder))
            }
            Some((path, AnimationFormat::Gif)) => {
                let file = std::fs::File::create(&path).map_err(io_at(&path))?;
                let encoder = Encoder::Gif(Box::new(GifDelta::new(file, size_px)?));
                Some((path, encoder))
            }
        };
        Ok(AnimationWriter {
            png_dir: outputs.png_dir,
            animation,
            fps: outputs.fps,
            pushed: 0,
        })
    }

    /// The animation being written, if any.
    pub fn animation_path(&self) -> Option<&Path> {
        self.animation.as_ref().map(|(p, _)| p.as_path())
    }

    /// Appends `image`: the next PNG frame, and the animation's next `frames` frame times (1
    /// normally, more to hold it still).
    pub fn push(&mut self, image: &Image, frames: u32) -> Result<(), RenderError> {
        if let Some(dir) = &self.png_dir {
            image.save_png(&frame_path(dir, self.pushed))?;
        }
        self.pushed += 1;
        match &mut self.animation {
            None => Ok(()),
            Some((path, Encoder::Mp4(_, stdin))) => {
                let stdin = stdin.as_mut().expect("open until finish");
                for _ in 0..frames.max(1) {
                    stdin.write_all(&image.rgba).map_err(io_at(path))?;
                }
                Ok(())
            }
            Some((_, Encoder::Gif(g))) => {
                // GIF delays are in hundredths of a second; most viewers clamp below 2.
                let delay = (f64::from(frames.max(1)) * 100.0 / self.fps).round() as u16;
                g.push(image, delay.max(2))
            }
        }
    }

    /// Images pushed so far (a held image counts once).
    pub fn frames_written(&self) -> u64 {
        self.pushed
    }

    /// Finishes the animation (if any) and returns the number of images pushed.
    pub fn finish(self) -> Result<u64, RenderError> {
        match self.animation {
            None => {}
            Some((path, Encoder::Mp4(mut child, stdin))) => {
                drop(stdin);
                let status = child.wait().map_err(io_at(&path))?;
                if !status.success() {
                    return Err(RenderError::Ffmpeg { path, status });
                }
            }
            Some((path, Encoder::Gif(g))) => g.finish(&path)?,
        }
        Ok(self.pushed)
    }
}

/// `ffmpeg` reading raw RGBA frames on its stdin and writing H.264 into `path`.
fn ffmpeg(path: &Path, size_px: [u32; 2], fps: f64) -> Result<Encoder, RenderError> {
    let mut child = Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args(["-s", &format!("{}x{}", size_px[0], size_px[1])])
        .args(["-r", &fps.to_string(), "-i", "-"])
        .args([
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
        ])
        .arg(path)
        .stdin(Stdio::piped())
        .spawn()
        .map_err(io_at(Path::new("ffmpeg")))?;
    let stdin = child.stdin.take();
    Ok(Encoder::Mp4(child, stdin))
}

/// `dir/frame_NNNNNN.png`, numbered from 0 in writing order.
pub fn frame_path(dir: &Path, index: u64) -> PathBuf {
    dir.join(format!("frame_{index:06}.png"))
}

#[cfg(test)]
mod tests;

/// Frames of a run rendered as it goes: every `every_ticks`-th control tick (the first
/// included) drawn through a camera into an [`AnimationWriter`]. The caller says when a tick
/// happens ([`Capture::due`]) and, when one is due, builds that tick's frame (the CLI's
/// `run --frames/--animation` and Python's `proxemic.run(..., animation=)` share it).
pub struct Capture {
    offscreen: Offscreen,
    camera: Camera,
    writer: AnimationWriter,
    every_ticks: u64,
    ticks: u64,
}

impl Capture {
    /// A capture into `writer`, rendered by `offscreen` through `camera`, every `every_ticks`
    /// ticks (at least 1).
    pub fn new(
        offscreen: Offscreen,
        camera: Camera,
        writer: AnimationWriter,
        every_ticks: u64,
    ) -> Capture {
        Capture {
            offscreen,
            camera,
            writer,
            every_ticks: every_ticks.max(1),
            ticks: 0,
        }
    }

    /// Counts a tick; whether its frame is due.
    pub fn due(&mut self) -> bool {
        let due = self.ticks.is_multiple_of(self.every_ticks);
        self.ticks += 1;
        due
    }

    /// Renders `frame` and writes it.
    pub fn push(&mut self, frame: &Frame) -> Result<(), RenderError> {
        let image = self.offscreen.render(frame, &self.camera)?;
        self.writer.push(&image, 1)
    }

    /// Finishes the outputs and returns the number of frames written.
    pub fn finish(self) -> Result<u64, RenderError> {
        self.writer.finish()
    }
}
