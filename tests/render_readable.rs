//! Pictures a room can read, on every shipped world and lesson: the labels are at least 2 % of
//! the image height at 1920x1080 (and follow `Frame::font_scale`), the legend covers neither
//! the arena nor any shape where a corner outside it or over nothing exists, and no two
//! meanings in one frame's legend share a colour. The overlay is laid out without a GPU.

use proxemic::render::overlay::{Item, arena_rect_px, layout, overlaps, shape_boxes, shapes_under};
use proxemic::render::{Camera, Frame, Layers, View};
use proxemic::runner::Runner;
use proxemic::sim::Sim;
use proxemic::view::{Traces, build_frame};
use proxemic::world::{World, world_files};

/// Each shipped world's frame at 0 s and at 3 s (traces, forces and a crowd under way), with
/// the lesson's title and a caption where the world is a lesson.
fn frames() -> Vec<(String, Frame)> {
    let mut out = Vec::new();
    let files = world_files("worlds")
        .unwrap()
        .into_iter()
        .chain(world_files("lessons").unwrap());
    for file in files {
        let world = World::load(&file).unwrap_or_else(|e| panic!("{e}"));
        if !world.spec.external_robots().is_empty() {
            continue;
        }
        let mut runner = Runner::new(Sim::new(world.clone()));
        let mut traces = Traces::new(30.0);
        let name = file.display().to_string();
        for t_s in [0.0, 3.0_f64.min(world.spec.run.duration_s)] {
            runner.run_until(t_s, &mut []).unwrap();
            traces.record(runner.sim());
            let mut frame = build_frame(runner.sim(), &Layers::default(), Some(&traces));
            if world.spec.lesson.is_some() {
                frame.title = Some("A lesson's title".into());
                frame.caption = Some("A caption across the bottom of the image.".into());
            }
            out.push((format!("{name} at {t_s} s"), frame));
        }
    }
    out
}

const SIZES: [[u32; 2]; 3] = [[640, 360], [1280, 800], [1920, 1080]];

#[test]
fn labels_are_at_least_two_percent_of_the_height_at_1920x1080() {
    let (name, frame) = frames()
        .into_iter()
        .find(|(_, f)| !f.labels.is_empty())
        .unwrap();
    let size = [1920, 1080];
    let view = View::new(&Camera::default(), &frame, size);
    let overlay = layout(&frame, &view);
    assert!(!overlay.runs.is_empty(), "{name}");
    for run in &overlay.runs {
        assert!(
            run.size_px as f64 >= 0.02 * 1080.0,
            "{name}: {:?} is {} px",
            run.text,
            run.size_px
        );
    }
    // --font-scale scales every line with it.
    let larger = Frame {
        font_scale: Some(1.5),
        ..frame.clone()
    };
    let scaled = layout(&larger, &view);
    let biggest = |o: &proxemic::render::overlay::Overlay| {
        o.runs.iter().map(|r| r.size_px).fold(0.0, f32::max)
    };
    assert!(biggest(&scaled) >= 1.45 * biggest(&overlay));
}

#[test]
fn the_legend_covers_neither_the_arena_nor_a_shape_where_it_need_not() {
    let mut wrong = Vec::new();
    for (name, frame) in frames() {
        if frame.legend.is_empty() {
            continue;
        }
        for size in SIZES {
            let view = View::new(&Camera::default(), &frame, size);
            let overlay = layout(&frame, &view);
            let (_, legend) = overlay
                .boxes
                .iter()
                .find(|(i, _)| *i == Item::Legend)
                .unwrap();
            let outside = !overlaps(&arena_rect_px(&frame, &view), legend);
            let boxes = shape_boxes(&frame, &view);
            let under = shapes_under(&boxes, legend);
            // Whether a spot over nothing exists, searched independently every 8 pixels
            // (clear of the other furniture, within the image).
            let [w, h] = [legend[2] - legend[0], legend[3] - legend[1]];
            let furniture: Vec<_> = overlay
                .boxes
                .iter()
                .filter(|(i, _)| !matches!(i, Item::Legend | Item::Label(_)))
                .map(|(_, r)| *r)
                .collect();
            let exists = (0..((size[0] as f64 - w) / 8.0) as usize).any(|i| {
                (0..((size[1] as f64 - h) / 8.0) as usize).any(|j| {
                    let r = [
                        i as f64 * 8.0,
                        j as f64 * 8.0,
                        i as f64 * 8.0 + w,
                        j as f64 * 8.0 + h,
                    ];
                    !furniture.iter().any(|f| overlaps(f, &r)) && shapes_under(&boxes, &r) == 0
                })
            });
            if !outside && under > 0 && exists {
                wrong.push(format!(
                    "{name} at {}x{}: the legend {legend:?} covers {under} shape(s)",
                    size[0], size[1]
                ));
            }
            // Nothing else of the overlay sits under it.
            for (item, r) in &overlay.boxes {
                if *item != Item::Legend && overlaps(r, legend) {
                    wrong.push(format!("{name}: the legend covers {item:?}"));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn no_two_meanings_share_a_colour_in_one_frame() {
    let mut wrong = Vec::new();
    for (name, frame) in frames() {
        let rgb = |c: proxemic::render::Rgba| {
            c.0[..3]
                .iter()
                .map(|v| (v * 255.0).round() as i32)
                .collect::<Vec<_>>()
        };
        for (i, a) in frame.legend.iter().enumerate() {
            for b in &frame.legend[i + 1..] {
                if rgb(a.color) == rgb(b.color) {
                    wrong.push(format!(
                        "{name}: {:?} and {:?} share a colour",
                        a.text, b.text
                    ));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
