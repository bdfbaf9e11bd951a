//! `proxemic lesson`: a lesson rendered headless for a class, an animation with its captions,
//! key frames as PNGs and `handout.md` with the questions and their measured answers.

use super::shared::{print_run, world_report};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::classroom::{AnimationFormat, LessonCapture, LessonOptions, handout};
use proxemic::lesson::{Lesson, LessonError};
use proxemic::record::{RunOptions, run_headless_with};
use std::path::Path;
use std::time::Instant;

fn lesson_report(e: LessonError) -> miette::Report {
    match e {
        LessonError::World(w) => world_report(w),
        other => miette::Report::msg(other.to_string()),
    }
}

/// Renders the lesson at `path` into `out`: `animation.mp4` (or `.gif`), `keyframes/`,
/// `handout.md` and the run's own files in `run/`. Fails when a measured answer disagrees
/// with the one the lesson states, after writing everything.
pub fn lesson(path: &Path, out: &Path, size_px: [u32; 2], fps: f64) -> Result<()> {
    let started = Instant::now();
    let lesson = Lesson::load(path).map_err(lesson_report)?;
    std::fs::create_dir_all(out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    let format = AnimationFormat::available();
    // H.264 in 4:2:0 wants even sides.
    let size_px = match format {
        AnimationFormat::Mp4 => size_px.map(|v| (v + 1) & !1),
        AnimationFormat::Gif => size_px,
    };
    let options = LessonOptions {
        size_px,
        fps,
        format,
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
    // The rendered run and the questions' other runs go side by side.
    let (rendered, variants) = rayon::join(
        || -> Result<_> {
            let mut capture = LessonCapture::new(&lesson, out, &options).into_diagnostic()?;
            let report = run_headless_with(
                lesson.world().clone(),
                &out.join("run"),
                RunOptions::default(),
                &mut [&mut capture],
            )
            .into_diagnostic()?;
            let finished = capture.finish().into_diagnostic()?;
            Ok((report, finished, started.elapsed()))
        },
        || lesson.run_questions(false),
    );
    let (report, (animation, key_frames, frames), render_time) = rendered?;
    let variants = variants.map_err(lesson_report)?;
    let answers = lesson
        .answers(Some(&report.summary), &variants)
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
    let text = handout(&lesson, path, &animation, &key_frames, &answers);
    let handout_path = out.join("handout.md");
    std::fs::write(&handout_path, text)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot write {}", handout_path.display()))?;
    outln!("  wrote {}", handout_path.display());
    let mut wrong = Vec::new();
    for (q, a) in lesson.spec().questions.iter().zip(&answers) {
        outln!(
            "  question {}: {} -> measured {} ({}), answer {} (stated {})",
            a.question + 1,
            q.check_text(),
            a.measured,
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
        miette::bail!(
            help =
                "the follower or the world changed: measure again and correct the lesson's answers",
            "{}: the runs disagree with the stated answers of question(s) {wrong:?}",
            path.display()
        );
    }
    Ok(())
}
