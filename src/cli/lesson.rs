//! `proxemic lesson`: a lesson rendered headless for a class, an animation with its captions,
//! key frames as PNGs and `handout.md` with the questions and their measured answers.

use super::shared::{parse_sets, print_run, world_report};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::frame::{Camera, Frame, Layers};
use proxemic::lesson::{
    BesideRun, KeyFrame, KeyMoment, Lesson, LessonError, PAUSE_HOLD_S, TraceTable, answer_key,
    handout, plots, with_unit, worksheet,
};
use proxemic::record::{RunOptions, run_headless_with};
use proxemic::render::{
    AnimationFormat, AnimationOutputs, AnimationWriter, Gpu, Image, Offscreen, RenderError,
};
use proxemic::runner::{Observer, ObserverError};
use proxemic::sim::Sim;
use proxemic::view::Traces;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn lesson_report(e: LessonError) -> miette::Report {
    match e {
        LessonError::World(w) | LessonError::Prose(w) => world_report(w),
        other => miette::Report::msg(other.to_string()),
    }
}

/// What `proxemic lesson` was asked for besides the lesson and the output folder.
pub struct LessonArgs {
    /// Image size, `[width, height]` pixels.
    pub size_px: [u32; 2],
    /// Animation frames per simulated second.
    pub fps: f64,
    /// `--set PATH=VALUE` changes: render a variant.
    pub set: Vec<String>,
    /// Also write `worksheet.md` and `answers.md`.
    pub worksheet: bool,
    /// Add the strip of plots under the arena.
    pub plots: bool,
    /// Text size as a multiple of the default.
    pub font_scale: f64,
}

/// The lesson file as a student's shell in the repository folder names it: relative to the
/// current folder where it lies under it.
fn shown_path(path: &Path) -> PathBuf {
    std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf())
}

/// Renders the lesson at `path` into `out`: `animation.mp4` (or `.gif`), `keyframes/`,
/// `handout.md` and the run's own files in `run/`, with every placeholder of the prose
/// filled from the lesson's runs; with `--worksheet` also `worksheet.md` and `answers.md`.
/// Fails when a measured answer disagrees with the one the lesson states, after writing
/// everything (a `--set` variant only reports it).
pub fn lesson(path: &Path, out: &Path, args: &LessonArgs) -> Result<()> {
    let started = Instant::now();
    let shipped = Lesson::load(path).map_err(lesson_report)?;
    let changes = parse_sets(&args.set)?;
    let lesson = shipped.with_set(&changes).map_err(lesson_report)?;
    std::fs::create_dir_all(out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    let format = AnimationFormat::available();
    // H.264 in 4:2:0 wants even sides.
    let size_px = match format {
        AnimationFormat::Mp4 => args.size_px.map(|v| (v + 1) & !1),
        AnimationFormat::Gif => args.size_px,
    };
    let options = LessonOptions {
        size_px,
        fps: args.fps,
        format,
        font_scale: args.font_scale,
        plots: args.plots,
    };
    outln!(
        "{}: {} s simulated, {} question(s); animation as {}{}",
        lesson.title(),
        lesson.world().spec.run.duration_s,
        lesson.spec().questions.len(),
        format.file_name(),
        match format {
            AnimationFormat::Mp4 => " (ffmpeg)",
            AnimationFormat::Gif => " (no ffmpeg on PATH)",
        }
    );
    // Every run the prose quotes or the questions ask about first, so that the captions
    // drawn into the animation carry their measured numbers.
    let measured = lesson.measure().map_err(lesson_report)?;
    let filled = lesson.filled(&measured).map_err(lesson_report)?;
    let beside = BesideRun::new(&filled, Layers::default()).map_err(lesson_report)?;
    // The strip plots the lesson's own run, measured above: the same world and seed as the
    // run drawn, so the curve is that run's.
    let strip = args.plots.then(|| measured.base().trace.clone());
    let mut capture =
        LessonCapture::new(&filled, beside, strip, out, &options).into_diagnostic()?;
    let report = run_headless_with(
        filled.world().clone(),
        &out.join("run"),
        RunOptions::default(),
        &mut [&mut capture],
    )
    .into_diagnostic()?;
    let (animation, key_frames, frames) = capture.finish().into_diagnostic()?;
    let render_time = started.elapsed();
    let answers = filled
        .answers(Some(&report.summary), &measured.question_runs())
        .map_err(lesson_report)?;
    print_run(&report);
    let bytes = std::fs::metadata(&animation).map_or(0, |m| m.len());
    outln!(
        "  wrote {} ({frames} frames, {:.1} MB, rendered in {:.1} s wall for {:.1} s simulated)",
        animation.display(),
        bytes as f64 / 1e6,
        render_time.as_secs_f64(),
        report.summary.duration_s
    );
    outln!(
        "  wrote {} key frame(s) into {}",
        key_frames.len(),
        out.join("keyframes").display()
    );
    let shown = shown_path(path);
    let write = |name: &str, text: String| -> Result<()> {
        let file = out.join(name);
        std::fs::write(&file, text)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", file.display()))?;
        outln!("  wrote {}", file.display());
        Ok(())
    };
    let plots = write_plots(&filled, &measured, out, size_px, args.font_scale)?;
    write(
        "handout.md",
        handout(&filled, &shown, &animation, &key_frames, &answers, &plots),
    )?;
    if args.worksheet {
        write(
            "worksheet.md",
            worksheet(&filled, &shown, &animation, &key_frames),
        )?;
        let tries = filled.try_answers(&measured);
        write("answers.md", answer_key(&filled, &answers, &tries))?;
    }
    let mut wrong = Vec::new();
    for (q, a) in filled.spec().questions.iter().zip(&answers) {
        outln!(
            "  question {}: {} -> measured {} ({}), answer {} (stated {})",
            a.question + 1,
            q.check_text(),
            with_unit(&q.metric, &a.measured),
            if q.set.is_empty() {
                "lesson run"
            } else {
                "its own run"
            },
            a.measured_answer,
            a.stated_answer
        );
        if !a.agrees {
            wrong.push(a.question + 1);
        }
    }
    outln!("  done in {:.1} s wall", started.elapsed().as_secs_f64());
    if !wrong.is_empty() {
        if !changes.is_empty() {
            outln!(
                "  with --set, question(s) {wrong:?} answer otherwise than the shipped lesson states"
            );
            return Ok(());
        }
        miette::bail!(
            help =
                "the follower or the world changed: measure again and correct the lesson's answers",
            "{}: the runs disagree with the stated answers of question(s) {wrong:?}",
            path.display()
        );
    }
    Ok(())
}

/// Renders the lesson run's time-series plots into `out/plots/*.png`; returns their paths
/// relative to `out`, as the handout names them.
fn write_plots(
    lesson: &Lesson,
    measured: &proxemic::lesson::Measurements,
    out: &Path,
    size_px: [u32; 2],
    font_scale: f64,
) -> Result<Vec<String>> {
    let plots = plots::plots(
        &measured.base().trace,
        lesson.world().spec.controller.rho_d_m(),
        lesson.title(),
    );
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", dir.display()))?;
    let mut offscreen = Offscreen::new(size_px).into_diagnostic()?;
    let mut files = Vec::new();
    for mut p in plots {
        p.frame.font_scale = Some(font_scale);
        let image = offscreen
            .render(&p.frame, &Camera::default())
            .into_diagnostic()?;
        let file = format!("plots/{}.png", p.name);
        image.save_png(&out.join(&file)).into_diagnostic()?;
        files.push(file);
    }
    outln!("  wrote {} plot(s) into {}", files.len(), dir.display());
    Ok(files)
}

/// How a [`LessonCapture`] renders: image size, frame rate and format.
pub struct LessonOptions {
    /// Image size, `[width, height]` pixels (even, for MP4).
    pub size_px: [u32; 2],
    /// Animation frames per simulated second.
    pub fps: f64,
    /// The animation's format.
    pub format: AnimationFormat,
    /// Text size as a multiple of the default (`Frame::font_scale`).
    pub font_scale: f64,
    /// With a strip of plots under the arena (see [`strip_height_px`]).
    pub plots: bool,
}

/// The height of the strip of plots under an arena `arena_height_px` tall: a third of it,
/// even (H.264 wants even sides).
pub fn strip_height_px(arena_height_px: u32) -> u32 {
    (arena_height_px / 3) & !1
}

/// The strip of plots under the arena (`--plots`): the lesson run's trace, plotted up to
/// each frame's time, one panel per plot.
struct Strip {
    trace: TraceTable,
    rho_d_m: f64,
    panels: Vec<Offscreen>,
}

impl Strip {
    /// A strip `width_px` wide and `height_px` tall of `trace`'s plots, drawn on `gpu`.
    fn new(trace: TraceTable, rho_d_m: f64, gpu: &Gpu, [width_px, height_px]: [u32; 2]) -> Strip {
        let n = plots::strip(&trace, rho_d_m, 0.0).len().max(1) as u32;
        let panels = (0..n)
            .map(|i| {
                // The last panel takes what the division leaves.
                let w = if i + 1 == n {
                    width_px - (n - 1) * (width_px / n)
                } else {
                    width_px / n
                };
                Offscreen::with_gpu(gpu.clone(), [w, height_px])
            })
            .collect();
        Strip {
            trace,
            rho_d_m,
            panels,
        }
    }

    /// The strip at `t_s`: each plot drawn up to it, the panels side by side.
    fn image(&mut self, t_s: f64, font_scale: f64) -> Result<Image, RenderError> {
        let mut row: Option<Image> = None;
        let plots = plots::strip(&self.trace, self.rho_d_m, t_s);
        for (mut p, offscreen) in plots.into_iter().zip(&mut self.panels) {
            p.frame.font_scale = Some(font_scale);
            let image = offscreen.render(&p.frame, &Camera::default())?;
            row = Some(match row {
                None => image,
                Some(r) => r.beside(&image),
            });
        }
        Ok(row.expect("a strip has a panel"))
    }
}

/// Renders the lesson's run as it goes: every n-th tick into the animation, and the first
/// tick at or after each key moment into a PNG. With a run beside the lesson's
/// (`[lesson.beside]`) each image is two panels, the lesson's run on the left and the other
/// on the right, stepped to the same time.
pub struct LessonCapture<'a> {
    lesson: &'a Lesson,
    offscreen: Offscreen,
    beside: Option<(BesideRun, Offscreen)>,
    strip: Option<Strip>,
    camera: Camera,
    layers: Layers,
    traces: Traces,
    animation: AnimationWriter,
    fps: f64,
    every_ticks: u64,
    ticks: u64,
    font_scale: f64,
    moments: Vec<KeyMoment>,
    next_moment: usize,
    dir: PathBuf,
    /// The key frames written so far.
    pub key_frames: Vec<KeyFrame>,
    /// Animation frames written (held frames counted once).
    pub frames: u64,
}

impl<'a> LessonCapture<'a> {
    /// A capture of `lesson` into `dir` (`keyframes/` is made there), with `beside` (the run
    /// of its `[lesson.beside]`) in a right-hand panel when given: then each panel takes half
    /// the width; with `options.plots`, `strip` (the lesson run's trace) plotted under them.
    pub fn new(
        lesson: &'a Lesson,
        beside: Option<BesideRun>,
        strip: Option<TraceTable>,
        dir: &Path,
        options: &LessonOptions,
    ) -> Result<LessonCapture<'a>, RenderError> {
        let keys = dir.join("keyframes");
        std::fs::create_dir_all(&keys).map_err(|source| RenderError::Io {
            path: keys.clone(),
            source,
        })?;
        let [w, h] = options.size_px;
        let (offscreen, beside) = match beside {
            None => (Offscreen::new(options.size_px)?, None),
            Some(run) => {
                let left = Offscreen::new([w / 2, h])?;
                let right = Offscreen::with_gpu(left.gpu().clone(), [w - w / 2, h]);
                (left, Some((run, right)))
            }
        };
        let rho_d_m = lesson.world().spec.controller.rho_d_m();
        let strip_px = [w, strip_height_px(h)];
        let strip = strip
            .filter(|_| options.plots)
            .map(|trace| Strip::new(trace, rho_d_m, offscreen.gpu(), strip_px));
        let image_px = match strip {
            Some(_) => [w, h + strip_px[1]],
            None => options.size_px,
        };
        let outputs = AnimationOutputs {
            png_dir: None,
            animation: Some((dir.join(options.format.file_name()), options.format)),
            fps: options.fps,
        };
        let animation = AnimationWriter::create(outputs, image_px)?;
        let control_hz = lesson.world().spec.run.control_hz;
        Ok(LessonCapture {
            lesson,
            offscreen,
            beside,
            strip,
            camera: Camera::default(),
            layers: Layers::default(),
            traces: Traces::new(30.0),
            animation,
            fps: options.fps,
            every_ticks: ((control_hz / options.fps).round() as u64).max(1),
            ticks: 0,
            font_scale: options.font_scale,
            moments: lesson.key_moments(),
            next_moment: 0,
            dir: dir.to_path_buf(),
            key_frames: Vec::new(),
            frames: 0,
        })
    }

    fn frame(&self, sim: &Sim, pause: Option<&str>) -> Frame {
        let mut frame = self.lesson.frame(sim, &self.layers, Some(&self.traces));
        frame.font_scale = Some(self.font_scale);
        if let Some(ask) = pause {
            frame.caption = Some(format!("Pause - predict: {ask}"));
        }
        // Beside another run, the panel's title says which run it is.
        if let (Some(_), Some(b)) = (&self.beside, &self.lesson.spec().beside) {
            frame.title = Some(b.main_title.clone());
        }
        frame
    }

    /// The image of `sim` now: the lesson's panel, the panel beside it when there is one,
    /// and the strip of plots under them with `--plots`.
    fn image(&mut self, sim: &Sim, pause: Option<&str>) -> Result<Image, RenderError> {
        let frame = self.frame(sim, pause);
        let mut image = self.offscreen.render(&frame, &self.camera)?;
        if let Some((run, offscreen)) = &mut self.beside {
            let mut right = run.frame();
            right.font_scale = Some(self.font_scale);
            image = image.beside(&offscreen.render(&right, &self.camera)?);
        }
        if let Some(strip) = &mut self.strip {
            image = image.above(&strip.image(sim.time_s(), self.font_scale)?);
        }
        Ok(image)
    }

    /// What the panel beside shows now, for the handout: its title, and its banner once its
    /// run has diverged.
    fn beside_text(&self) -> Option<String> {
        let (run, _) = self.beside.as_ref()?;
        let frame = run.frame();
        let title = frame.title.unwrap_or_default();
        Some(match frame.caption {
            Some(banner) => format!("{title}. {banner}."),
            None => format!("{title}."),
        })
    }

    /// Renders the tick of `sim`: the animation frame when due, key frames when reached (the
    /// run beside, if any, first stepped to its time).
    pub fn tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.traces.record(sim);
        if let Some((run, _)) = &mut self.beside {
            run.advance_to(sim.time_s())?;
        }
        let due = self.ticks.is_multiple_of(self.every_ticks);
        self.ticks += 1;
        let now = sim.time_s();
        let hold = (PAUSE_HOLD_S * self.fps).round() as u32;
        // Small slack: a moment at t = 2.0 belongs to the tick at 1.99999..
        while let Some(m) = self.moments.get(self.next_moment).cloned()
            && m.at_s <= now + 1e-9
        {
            self.next_moment += 1;
            let image = self.image(sim, m.pause.then_some(m.text.as_str()))?;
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
                beside: self.beside_text(),
            });
        }
        if due {
            let image = self.image(sim, None)?;
            self.animation.push(&image, 1)?;
            self.frames += 1;
        }
        Ok(())
    }

    /// Finishes the animation; returns its path, the key frames and the frames written.
    pub fn finish(self) -> Result<(PathBuf, Vec<KeyFrame>, u64), RenderError> {
        let path = self.animation.animation_path().map(Path::to_path_buf);
        self.animation.finish()?;
        Ok((
            path.expect("a lesson capture writes an animation"),
            self.key_frames,
            self.frames,
        ))
    }
}

impl Observer for LessonCapture<'_> {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.tick(sim)
    }
}
