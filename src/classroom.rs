//! A lesson rendered for a class: its run with the captions burnt into an animation (MP4
//! through `ffmpeg` when it is on PATH, else a GIF), key frames as PNGs at every caption and
//! pause, and `handout.md` with the questions and their measured answers.
//!
//! The animation is cheap on purpose: 10 frames a second, one palette for the whole GIF
//! (quantised once, from the first frame and the drawing palette), and every frame after the
//! first stores only the rectangle that changed, with unchanged pixels transparent.

use crate::lesson::{Evaluation, KeyMoment, Lesson};
use proxemic_core::runner::{Observer, ObserverError};
use proxemic_core::sim::Sim;
use proxemic_core::view::Traces;
use proxemic_frame::{Camera, Frame, Layers, palette};
use proxemic_render::{Image, Offscreen, RenderError};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// How long the animation holds still at a pause, seconds: time to read the question.
pub const PAUSE_HOLD_S: f64 = 3.0;

/// Which format the animation was written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnimationFormat {
    /// H.264 in MP4, through `ffmpeg`.
    Mp4,
    /// An animated GIF (no `ffmpeg` on PATH).
    Gif,
}

impl AnimationFormat {
    /// The file name of the animation in this format.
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

/// Why a lesson's animation, key frames or handout could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ClassroomError {
    /// Rendering failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// GIF encoding failed.
    #[error("GIF: {0}")]
    Gif(#[from] gif::EncodingError),
    /// A file could not be written, or `ffmpeg` could not be run.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file (or `ffmpeg`).
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// `ffmpeg` ran but failed (no error value: its exit status says so).
    #[error("ffmpeg failed writing {} ({status})", path.display())]
    Ffmpeg {
        /// The MP4 file.
        path: PathBuf,
        /// Its exit status.
        status: std::process::ExitStatus,
    },
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> ClassroomError + '_ {
    move |source| ClassroomError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An animation being written, frame by frame.
pub struct AnimationWriter {
    path: PathBuf,
    fps: f64,
    out: Out,
}

enum Out {
    Mp4(Child, Option<ChildStdin>),
    Gif(Box<GifDelta>),
}

impl AnimationWriter {
    /// Starts `dir/animation.<ext>` in `format`, `size_px` pixels (even sides for MP4),
    /// `fps` frames per second.
    pub fn create(
        dir: &Path,
        format: AnimationFormat,
        size_px: [u32; 2],
        fps: f64,
    ) -> Result<AnimationWriter, ClassroomError> {
        let path = dir.join(format.file_name());
        let out = match format {
            AnimationFormat::Mp4 => {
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
                    .arg(&path)
                    .stdin(Stdio::piped())
                    .spawn()
                    .map_err(io_at(Path::new("ffmpeg")))?;
                let stdin = child.stdin.take();
                Out::Mp4(child, stdin)
            }
            AnimationFormat::Gif => {
                let file = std::fs::File::create(&path).map_err(io_at(&path))?;
                Out::Gif(Box::new(GifDelta::new(file, size_px)?))
            }
        };
        Ok(AnimationWriter { path, fps, out })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `image`, shown for `frames` frame times (1 normally, more to hold it).
    pub fn push(&mut self, image: &Image, frames: u32) -> Result<(), ClassroomError> {
        match &mut self.out {
            Out::Mp4(_, stdin) => {
                let stdin = stdin.as_mut().expect("open until finish");
                for _ in 0..frames.max(1) {
                    stdin.write_all(&image.rgba).map_err(io_at(&self.path))?;
                }
                Ok(())
            }
            Out::Gif(g) => {
                // GIF delays are in hundredths of a second.
                let delay = (f64::from(frames.max(1)) * 100.0 / self.fps).round() as u16;
                g.push(image, delay.max(2))
            }
        }
    }

    /// Finishes the file.
    pub fn finish(self) -> Result<PathBuf, ClassroomError> {
        match self.out {
            Out::Mp4(mut child, stdin) => {
                drop(stdin);
                let status = child.wait().map_err(io_at(&self.path))?;
                if !status.success() {
                    return Err(ClassroomError::Ffmpeg {
                        path: self.path,
                        status,
                    });
                }
            }
            Out::Gif(g) => g.finish(&self.path)?,
        }
        Ok(self.path)
    }
}

/// Index of the transparent colour: pixels unchanged since the previous frame.
const TRANSPARENT: u8 = 255;

/// A GIF with one global palette whose frames store only what changed.
struct GifDelta {
    /// The file until the first frame, then its encoder (a GIF's palette comes first).
    file: Option<std::fs::File>,
    encoder: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>>,
    size_px: [u32; 2],
    /// RGB of each palette entry (up to 255; the last index is transparent).
    palette: Vec<[u8; 3]>,
    /// Palette index of each 5-5-5 bit colour, `u16::MAX` until first looked up.
    lookup: Vec<u16>,
    /// The indexed image on screen after the last written frame.
    shown: Vec<u8>,
    /// A frame waiting for its delay to be known (a following identical frame adds to it).
    pending: Option<gif::Frame<'static>>,
}

impl GifDelta {
    fn new(file: std::fs::File, size_px: [u32; 2]) -> Result<GifDelta, ClassroomError> {
        Ok(GifDelta {
            file: Some(file),
            encoder: None,
            size_px,
            palette: Vec::new(),
            lookup: vec![u16::MAX; 1 << 15],
            shown: Vec::new(),
            pending: None,
        })
    }

    /// The palette from the first frame: NeuQuant's 240 colours of it, then the drawing
    /// palette's own colours exactly, so flat fills stay true.
    fn make_palette(&mut self, rgba: &[u8]) -> Result<(), ClassroomError> {
        let nq = color_quant::NeuQuant::new(10, 240, rgba);
        let map = nq.color_map_rgb();
        let mut colours: Vec<[u8; 3]> = map.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        for c in [
            palette::BLACK,
            palette::ORANGE,
            palette::SKY_BLUE,
            palette::BLUISH_GREEN,
            palette::YELLOW,
            palette::BLUE,
            palette::VERMILLION,
            palette::REDDISH_PURPLE,
            palette::BACKGROUND,
            palette::WALL,
        ] {
            let [r, g, b, _] = c.0.map(|v| (v * 255.0).round() as u8);
            colours.push([r, g, b]);
        }
        colours.push([255, 255, 255]);
        colours.truncate(TRANSPARENT as usize);
        let mut flat: Vec<u8> = colours.iter().flatten().copied().collect();
        // Pad to 256 entries; the last is the transparent one.
        flat.resize(256 * 3, 0);
        self.palette = colours;
        let file = self.file.take().expect("the palette is made once");
        let (w, h) = (self.size_px[0] as u16, self.size_px[1] as u16);
        let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &flat)?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        self.encoder = Some(encoder);
        Ok(())
    }

    fn index_of(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let key = ((r as usize >> 3) << 10) | ((g as usize >> 3) << 5) | (b as usize >> 3);
        if self.lookup[key] == u16::MAX {
            // The nearest palette colour to the middle of the 5-bit cell.
            let c = [r | 4, g | 4, b | 4].map(i32::from);
            let best = self
                .palette
                .iter()
                .enumerate()
                .min_by_key(|(_, p)| {
                    let d = |k: usize| (i32::from(p[k]) - c[k]).pow(2);
                    d(0) + d(1) + d(2)
                })
                .map_or(0, |(i, _)| i);
            self.lookup[key] = best as u16;
        }
        self.lookup[key] as u8
    }

    fn push(&mut self, image: &Image, delay_cs: u16) -> Result<(), ClassroomError> {
        if self.palette.is_empty() {
            self.make_palette(&image.rgba)?;
        }
        let indexed: Vec<u8> = image
            .rgba
            .chunks_exact(4)
            .map(|p| self.index_of(p[0], p[1], p[2]))
            .collect();
        let [w, h] = self.size_px.map(|v| v as usize);
        let first = self.shown.is_empty();
        // The rectangle of changed pixels (all of the first frame).
        let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
        if first {
            (x0, y0, x1, y1) = (0, 0, w, h);
        } else {
            for y in 0..h {
                let row = &indexed[y * w..(y + 1) * w];
                let old = &self.shown[y * w..(y + 1) * w];
                if row == old {
                    continue;
                }
                let l = row.iter().zip(old).position(|(a, b)| a != b).unwrap_or(0);
                let r = w - row
                    .iter()
                    .zip(old)
                    .rev()
                    .position(|(a, b)| a != b)
                    .unwrap_or(0);
                (x0, x1) = (x0.min(l), x1.max(r));
                (y0, y1) = (y0.min(y), y + 1);
            }
        }
        if x1 <= x0 || y1 <= y0 {
            // Nothing changed: the frame on screen stays longer.
            if let Some(p) = &mut self.pending {
                p.delay = p.delay.saturating_add(delay_cs);
            }
            return Ok(());
        }
        let mut buffer = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for y in y0..y1 {
            for x in x0..x1 {
                let i = y * w + x;
                let same = !first && self.shown[i] == indexed[i];
                buffer.push(if same { TRANSPARENT } else { indexed[i] });
            }
        }
        let frame = gif::Frame {
            left: x0 as u16,
            top: y0 as u16,
            width: (x1 - x0) as u16,
            height: (y1 - y0) as u16,
            delay: delay_cs,
            dispose: gif::DisposalMethod::Keep,
            transparent: (!first).then_some(TRANSPARENT),
            buffer: buffer.into(),
            ..gif::Frame::default()
        };
        if let (Some(p), Some(e)) = (self.pending.replace(frame), &mut self.encoder) {
            e.write_frame(&p)?;
        }
        self.shown = indexed;
        Ok(())
    }

    fn finish(mut self, path: &Path) -> Result<(), ClassroomError> {
        let Some(mut encoder) = self.encoder.take() else {
            // No frame at all: a GIF of nothing would not open; leave the empty file.
            return Ok(());
        };
        if let Some(p) = self.pending.take() {
            encoder.write_frame(&p)?;
        }
        let mut w = encoder.into_inner()?;
        w.flush().map_err(io_at(path))
    }
}

/// How a [`LessonCapture`] renders: image size, frame rate and format.
pub struct LessonOptions {
    /// Image size, `[width, height]` pixels (even, for MP4).
    pub size_px: [u32; 2],
    /// Animation frames per simulated second.
    pub fps: f64,
    /// The animation's format.
    pub format: AnimationFormat,
}

/// A key frame written to disk.
#[derive(Debug, Clone)]
pub struct KeyFrame {
    /// The caption or pause it shows.
    pub moment: KeyMoment,
    /// The PNG, relative to the output folder.
    pub file: String,
    /// The time of the frame, s (the first control tick at or after the moment).
    pub at_s: f64,
}

/// Renders the lesson's run as it goes: every n-th tick into the animation, and the first
/// tick at or after each key moment into a PNG.
pub struct LessonCapture<'a> {
    lesson: &'a Lesson,
    offscreen: Offscreen,
    camera: Camera,
    layers: Layers,
    traces: Traces,
    animation: AnimationWriter,
    every_ticks: u64,
    ticks: u64,
    moments: Vec<KeyMoment>,
    next_moment: usize,
    dir: PathBuf,
    /// The key frames written so far.
    pub key_frames: Vec<KeyFrame>,
    /// Animation frames written (held frames counted once).
    pub frames: u64,
}

impl<'a> LessonCapture<'a> {
    /// A capture of `lesson` into `dir` (`keyframes/` is made there).
    pub fn new(
        lesson: &'a Lesson,
        dir: &Path,
        options: &LessonOptions,
    ) -> Result<LessonCapture<'a>, ClassroomError> {
        let keys = dir.join("keyframes");
        std::fs::create_dir_all(&keys).map_err(io_at(&keys))?;
        let offscreen = Offscreen::new(options.size_px)?;
        let animation = AnimationWriter::create(dir, options.format, options.size_px, options.fps)?;
        let control_hz = lesson.world().spec.run.control_hz;
        Ok(LessonCapture {
            lesson,
            offscreen,
            camera: Camera::default(),
            layers: Layers::default(),
            traces: Traces::new(30.0),
            animation,
            every_ticks: ((control_hz / options.fps).round() as u64).max(1),
            ticks: 0,
            moments: lesson.key_moments(),
            next_moment: 0,
            dir: dir.to_path_buf(),
            key_frames: Vec::new(),
            frames: 0,
        })
    }

    fn frame(&self, sim: &Sim, pause: Option<&str>) -> Frame {
        let mut frame = self.lesson.frame(sim, &self.layers, Some(&self.traces));
        if let Some(ask) = pause {
            frame.caption = Some(format!("Pause - predict: {ask}"));
        }
        frame
    }

    /// Renders the tick of `sim`: the animation frame when due, key frames when reached.
    pub fn tick(&mut self, sim: &Sim) -> Result<(), ClassroomError> {
        self.traces.record(sim);
        let due = self.ticks.is_multiple_of(self.every_ticks);
        self.ticks += 1;
        let now = sim.time_s();
        let hold = (PAUSE_HOLD_S * self.animation.fps).round() as u32;
        // Small slack: a moment at t = 2.0 belongs to the tick at 1.99999..
        while let Some(m) = self.moments.get(self.next_moment).cloned()
            && m.at_s <= now + 1e-9
        {
            self.next_moment += 1;
            let frame = self.frame(sim, m.pause.then_some(m.text.as_str()));
            let image = self.offscreen.render(&frame, &self.camera)?;
            let n = self.key_frames.len();
            let file = format!(
                "keyframes/{n:02}_{}_{:.1}s.png",
                if m.pause { "pause" } else { "caption" },
                m.at_s
            );
            image.save_png(&self.dir.join(&file))?;
            if m.pause {
                self.animation.push(&image, hold)?;
                self.frames += 1;
            }
            self.key_frames.push(KeyFrame {
                moment: m,
                file,
                at_s: now,
            });
        }
        if due {
            let frame = self.frame(sim, None);
            let image = self.offscreen.render(&frame, &self.camera)?;
            self.animation.push(&image, 1)?;
            self.frames += 1;
        }
        Ok(())
    }

    /// Finishes the animation; returns its path, the key frames and the frames written.
    pub fn finish(self) -> Result<(PathBuf, Vec<KeyFrame>, u64), ClassroomError> {
        let path = self.animation.finish()?;
        Ok((path, self.key_frames, self.frames))
    }
}

impl Observer for LessonCapture<'_> {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        Ok(self.tick(sim)?)
    }
}

/// `handout.md`: the lesson's text, its key frames with their captions, what to try, and
/// each question with its check and the answer the run measured.
pub fn handout(
    lesson: &Lesson,
    lesson_file: &Path,
    animation: &Path,
    key_frames: &[KeyFrame],
    answers: &[Evaluation],
) -> String {
    let s = lesson.spec();
    let mut o = String::new();
    let mut line = |text: &str| {
        o.push_str(text);
        o.push('\n');
    };
    line(&format!("# {}", s.title));
    line("");
    line(&format!(
        "Lesson file: `{}`; simulated {} s. Animation: `{}`.",
        lesson_file.display(),
        lesson.world().spec.run.duration_s,
        animation
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    ));
    line("");
    if !s.learn.is_empty() {
        line("## What you will learn");
        line("");
        for l in &s.learn {
            line(&format!("- {}", l.trim()));
        }
        line("");
    }
    if !s.paper.trim().is_empty() {
        line("## What the paper claims");
        line("");
        line(s.paper.trim());
        line("");
    }
    line("## The run, step by step");
    line("");
    for k in key_frames {
        let label = if k.moment.pause {
            format!(
                "**Pause at {:.1} s - predict:** {}",
                k.moment.at_s, k.moment.text
            )
        } else {
            format!("**{:.1} s:** {}", k.moment.at_s, k.moment.text)
        };
        line(&label);
        line("");
        line(&format!("![t = {:.2} s]({})", k.at_s, k.file));
        line("");
    }
    if !s.sandbox.trim().is_empty() {
        line("## What the sandbox shows");
        line("");
        line(s.sandbox.trim());
        line("");
    }
    if !s.try_this.is_empty() {
        line("## Try this");
        line("");
        for (i, t) in s.try_this.iter().enumerate() {
            let sets: Vec<String> = t
                .set
                .iter()
                .map(|(k, v)| format!("--set '{k}={v}'"))
                .collect();
            line(&format!("{}. {}", i + 1, t.text.trim()));
            let kind = t.set.get("controller.kind").and_then(|v| v.as_str());
            let command = match kind {
                // A change of follower alone is a comparison, which drops the other
                // follower's table as the lesson does (a sweep would keep it).
                Some(kind) if t.set.len() == 1 => format!(
                    "proxemic compare {} --controllers {},{kind} --out out/try{}",
                    lesson_file.display(),
                    lesson.world().spec.controller.kind.as_str(),
                    i + 1
                ),
                _ => format!(
                    "proxemic sweep {} {} --out out/try{}.csv",
                    lesson_file.display(),
                    sets.join(" "),
                    i + 1
                ),
            };
            line(&format!("   `{command}`"));
        }
        line("");
    }
    if !s.questions.is_empty() {
        line("## Questions");
        line("");
        for (q, a) in s.questions.iter().zip(answers) {
            line(&format!("{}. {}", a.question + 1, q.text.trim()));
            let set = if q.set.is_empty() {
                String::from("the lesson's run")
            } else {
                let parts: Vec<String> = q.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                format!("a run with {}", parts.join(", "))
            };
            line(&format!(
                "   - Checked on {set}: `{}`, measured {}.",
                q.check_text(),
                a.measured
            ));
            line(&format!(
                "   - Answer: **{}** (the lesson states {}{}).",
                a.measured_answer,
                a.stated_answer,
                if a.agrees { "" } else { "; THE RUN DISAGREES" }
            ));
            if !q.explain.trim().is_empty() {
                line(&format!("   - Why: {}", q.explain.trim()));
            }
        }
        line("");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb8(c: proxemic_frame::Rgba) -> [u8; 4] {
        c.0.map(|v| (v * 255.0).round() as u8)
    }

    /// A background image with a `side`-pixel square of `colour` at `x`.
    fn square(size: [u32; 2], x: u32, side: u32, colour: [u8; 4]) -> Image {
        let bg = rgb8(palette::BACKGROUND);
        let mut rgba = Vec::new();
        for py in 0..size[1] {
            for px in 0..size[0] {
                let inside = (x..x + side).contains(&px) && (10..10 + side).contains(&py);
                rgba.extend_from_slice(if inside { &colour } else { &bg });
            }
        }
        Image {
            size_px: size,
            rgba,
        }
    }

    /// Plays a GIF: every frame composed onto the previous (all are `Keep`), with its delay.
    fn play(path: &Path) -> Vec<(Vec<u8>, u16)> {
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut d = options
            .read_info(std::fs::File::open(path).unwrap())
            .unwrap();
        let (w, h) = (usize::from(d.width()), usize::from(d.height()));
        let mut screen = vec![0u8; w * h * 4];
        let mut out = Vec::new();
        while let Some(f) = d.read_next_frame().unwrap() {
            let (fw, left, top) = (
                usize::from(f.width),
                usize::from(f.left),
                usize::from(f.top),
            );
            for (i, px) in f.buffer.chunks_exact(4).enumerate() {
                // Transparent pixels leave what is on screen.
                if px[3] == 0 {
                    continue;
                }
                let (x, y) = (left + i % fw, top + i / fw);
                screen[(y * w + x) * 4..(y * w + x) * 4 + 4].copy_from_slice(px);
            }
            out.push((screen.clone(), f.delay));
        }
        out
    }

    #[test]
    fn delta_frames_play_back_as_the_images_and_still_frames_only_add_time() {
        let dir = tempfile::tempdir().unwrap();
        let size = [64, 40];
        let orange = rgb8(palette::ORANGE);
        let frames = [
            square(size, 5, 8, orange),
            square(size, 9, 8, orange),
            square(size, 9, 8, orange),
            square(size, 30, 8, rgb8(palette::BLUE)),
        ];
        let mut w = AnimationWriter::create(dir.path(), AnimationFormat::Gif, size, 10.0).unwrap();
        for f in &frames {
            w.push(f, 1).unwrap();
        }
        w.push(&frames[3], 30).unwrap();
        let path = w.finish().unwrap();
        let played = play(&path);
        // The repeated frame is merged into the one before it.
        assert_eq!(played.len(), 3);
        for ((screen, _), image) in played.iter().zip([&frames[0], &frames[1], &frames[3]]) {
            // The drawing palette's colours are in the GIF's palette exactly.
            assert_eq!(screen, &image.rgba);
        }
        // 10 fps: 10 hundredths a frame; the second one showed twice, the last 1 + 30 times.
        let delays: Vec<u16> = played.iter().map(|(_, d)| *d).collect();
        assert_eq!(delays, [10, 20, 310]);
    }
}
