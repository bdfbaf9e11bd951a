//! The renderer puts things where the camera says: a person at a known world position lands on
//! the expected pixel, the intimate zone has the expected radius in pixels, and a crowd of
//! 1000 people is drawn in one frame. Runs on Mesa's software adapters; without any adapter it
//! fails and says what to install.

use proxemic::proxemics;
use proxemic::render::palette;
use proxemic::render::{Camera, Disc, Frame, Gpu, Image, Layers, Offscreen};
use proxemic::sim::Sim;
use proxemic::view::build_frame;
use proxemic::world::World;

fn offscreen(size_px: [u32; 2]) -> Offscreen {
    Offscreen::new(size_px).unwrap_or_else(|e| panic!("rendering tests need an adapter: {e}"))
}

fn rgb(c: proxemic::render::Rgba) -> [i32; 3] {
    let [r, g, b, _] = c.0;
    [r, g, b].map(|v| (v * 255.0).round() as i32)
}

fn distance(p: [u8; 4], c: [i32; 3]) -> i32 {
    (0..3).map(|i| (p[i] as i32 - c[i]).abs()).max().unwrap()
}

const WORLD: &str = r#"
[[people]]
id = "t"
role = "target"
start = { x_m = 3.0, y_m = 2.0, theta_rad = 1.5707963 }

[robot]
start = { x_m = -1.0, y_m = -1.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0, w_radps = 0.0 }
"#;

fn only_people_and_zones() -> Layers {
    Layers {
        walls: false,
        obstacles: false,
        obstacle_safe_range: false,
        people: true,
        target_zones: true,
        proxemic_rings: false,
        robot: false,
        forces: false,
        traces: false,
        time_stamp: false,
        scale_bar: false,
        labels: false,
        legend: false,
        ..Layers::default()
    }
}

#[test]
fn person_lands_on_its_pixel_and_the_intimate_ring_has_its_radius() {
    let sim = Sim::new(World::from_source("geometry.toml", WORLD).unwrap());
    let frame = build_frame(&sim, &only_people_and_zones(), None);
    let px_per_m = 50.0;
    // The image centre (160, 90) shows world (2, 1): the person at (3, 2) is at (210, 40).
    let camera = Camera::Fixed {
        center_in_world_m: [2.0, 1.0],
        px_per_m,
    };
    let image = offscreen([320, 180]).render(&frame, &camera).unwrap();
    let (cx, cy) = (210u32, 40u32);
    let person = rgb(palette::BLUE);
    // The heading mark runs from the centre up the image (theta = pi/2 is world +y), so the
    // body colour shows just below the centre and the mark's yellow just above it.
    assert!(
        distance(image.pixel(cx, cy + 4), person) <= 2,
        "person pixel below the centre is {:?}, expected {person:?}",
        image.pixel(cx, cy + 4)
    );
    let mark = image.pixel(cx, cy - 6);
    assert!(
        distance(mark, rgb(palette::YELLOW)) <= 40,
        "heading mark pixel {mark:?}"
    );
    // Ten pixels off the centre is still the person (radius 0.25 m = 12.5 px), fifteen is not.
    assert!(distance(image.pixel(cx - 10, cy), person) <= 2);
    assert!(distance(image.pixel(cx - 15, cy), person) > 40);
    // Far away: background.
    assert!(distance(image.pixel(5, 170), rgb(palette::BACKGROUND)) <= 1);

    // Along the row to the right, the intimate zone's outline is the most vermillion pixel.
    let red = rgb(palette::VERMILLION);
    let ring_x = (cx + 14..cx + 45)
        .min_by_key(|&x| distance(image.pixel(x, cy), red))
        .unwrap();
    let radius_px = ring_x as f64 + 0.5 - cx as f64;
    let expected_px = proxemics::INTIMATE_M * px_per_m;
    assert!(
        (radius_px - expected_px).abs() <= 1.0,
        "intimate ring at {radius_px} px, expected {expected_px} px"
    );
    assert!(distance(image.pixel(ring_x, cy), red) <= 3);
    // Inside the ring the vermillion fill tints the threshold zone (less blue); outside it
    // only the sky-blue fill shows.
    let inside = image.pixel(cx + 18, cy);
    let outside = image.pixel(cx + 35, cy);
    assert!(
        outside[2] > inside[2] + 40,
        "inside {inside:?} outside {outside:?}"
    );
    // The threshold zone (rho_d = 1 m = 50 px) ends: beyond it, background again.
    assert!(distance(image.pixel(cx + 45, cy), rgb(palette::BACKGROUND)) > 5);
    assert!(distance(image.pixel(cx + 55, cy), rgb(palette::BACKGROUND)) <= 1);
}

#[test]
fn a_thousand_people_are_drawn_in_one_frame() {
    // A 40 x 25 grid of discs 0.25 m across, 0.5 m apart, at 40 px/m: 20 px apart.
    let mut frame = Frame {
        background: palette::BACKGROUND,
        ..Frame::default()
    };
    for i in 0..1000 {
        let (col, row) = ((i % 40) as f64, (i / 40) as f64);
        frame.discs.push(Disc {
            center_in_world_m: [col * 0.5, row * 0.5],
            radius_m: 0.125,
            fill: if i % 2 == 0 {
                palette::BLUE
            } else {
                palette::ORANGE
            },
            stroke: palette::BLACK,
            stroke_px: 0.0,
            dashes: 0,
            mark: None,
        });
    }
    let camera = Camera::Fixed {
        // The image centre (400, 250) shows (9.75, 6): disc 0 at (0, 0) is at pixel (10, 490),
        // columns go right and rows up, 20 px apart.
        center_in_world_m: [9.75, 6.0],
        px_per_m: 40.0,
    };
    let image: Image = offscreen([800, 500]).render(&frame, &camera).unwrap();
    for i in [0usize, 1, 39, 40, 517, 998, 999] {
        let (col, row) = ((i % 40) as u32, (i / 40) as u32);
        let x = 10 + 20 * col;
        let y = 490 - 20 * row;
        let want = if i % 2 == 0 {
            rgb(palette::BLUE)
        } else {
            rgb(palette::ORANGE)
        };
        let got = image.pixel(x, y);
        assert!(
            distance(got, want) <= 2,
            "disc {i} at ({x}, {y}) is {got:?}"
        );
        // Between two rows: background.
        assert!(distance(image.pixel(x, y - 10), rgb(palette::BACKGROUND)) <= 1);
    }
}

#[test]
fn an_srgb_target_shows_the_same_opaque_colours() {
    // A window surface is usually sRGB: the renderer then hands the shader linear colours
    // and the GPU encodes them on write, so opaque colours must come out as on Rgba8Unorm.
    let sim = Sim::new(World::from_source("geometry.toml", WORLD).unwrap());
    let frame = build_frame(&sim, &only_people_and_zones(), None);
    let camera = Camera::Fixed {
        center_in_world_m: [2.0, 1.0],
        px_per_m: 50.0,
    };
    let gpu = || Gpu::new().unwrap_or_else(|e| panic!("rendering tests need an adapter: {e}"));
    let unorm = Offscreen::with_format(gpu(), [320, 180], wgpu::TextureFormat::Rgba8Unorm)
        .render(&frame, &camera)
        .unwrap();
    let srgb = Offscreen::with_format(gpu(), [320, 180], wgpu::TextureFormat::Rgba8UnormSrgb)
        .render(&frame, &camera)
        .unwrap();
    for (x, y) in [(210, 44), (5, 170), (300, 10)] {
        let (a, b) = (unorm.pixel(x, y), srgb.pixel(x, y));
        assert!(
            distance(a, [b[0], b[1], b[2]].map(i32::from)) <= 1,
            "({x}, {y}): {a:?} vs {b:?}"
        );
    }
}

/// Whether `p` is within `tol` (per channel) of the colour `c`.
fn near(p: [u8; 4], c: proxemic::render::Rgba, tol: i32) -> bool {
    distance(p, rgb(c)) <= tol
}

#[test]
fn every_label_is_drawn_in_its_box_and_none_covers_another_or_a_robot() {
    use proxemic::render::View;
    use proxemic::render::overlay::{self, Item};
    use proxemic::runner::simulate_to;
    use proxemic::view::Traces;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // Two robots round one target past obstacles: every kind of label (robot ids, forces,
    // zones, the person, rings, d_s) and a full legend.
    let world = World::load(root.join("worlds/s_curve_two_robots.toml")).unwrap();
    let mut traces = Traces::default();
    let sim = simulate_to(world, 12.0, &mut [&mut traces]).unwrap();
    let mut frame = build_frame(&sim, &Layers::default(), Some(&traces));
    frame.title = Some("Two robots follow one target".into());
    frame.caption = Some("Each keeps its own threshold rho_d".into());
    let size = [1280, 720];
    let camera = Camera::default();
    let view = View::new(&camera, &frame, size);
    let layout = overlay::layout(&frame, &view);
    // At this size there is room for all of them.
    assert!(
        layout.dropped_labels.is_empty(),
        "dropped {:?}",
        layout.dropped_labels
    );
    let kinds = [
        "robot",
        "F_i",
        "threshold",
        "intimate",
        "personal",
        "social",
        "d_s",
    ];
    for k in kinds {
        assert!(
            frame.labels.iter().any(|l| l.text.contains(k)),
            "no {k} label"
        );
    }
    let labels: Vec<(usize, [f64; 4])> = layout
        .boxes
        .iter()
        .filter_map(|(item, r)| match item {
            Item::Label(i) => Some((*i, *r)),
            _ => None,
        })
        .collect();
    assert_eq!(labels.len(), frame.labels.len());
    // No box (label, legend, stamp, bands) overlaps another, nor a label a robot.
    for (i, (_, a)) in layout.boxes.iter().enumerate() {
        for (_, b) in &layout.boxes[i + 1..] {
            assert!(!overlaps(a, b), "{a:?} overlaps {b:?}");
        }
    }
    for (_, r) in &labels {
        for k in 0..sim.robot_count() {
            let c = view.px_from_world(sim.robot_state_of(k).pose.position());
            let radius = sim.world().spec.robot.footprint.bounding_radius_m() * view.px_per_m;
            assert!(
                !overlay::overlaps_disc(r, c, radius),
                "{r:?} covers robot {k}"
            );
        }
    }
    // Drawn: inside each label's box, pixels of the label's own colour (its glyphs' fully
    // covered stems), at least one per character; outside the text the box is the light
    // backing.
    let image = offscreen(size).render(&frame, &camera).unwrap();
    for (i, r) in &labels {
        let label = &frame.labels[*i];
        let (x0, y0, x1, y1) = (r[0] as u32, r[1] as u32, r[2] as u32, r[3] as u32);
        let ink = (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| near(image.pixel(x, y), label.color, 40))
            .count();
        assert!(
            ink >= label.text.chars().filter(|c| !c.is_whitespace()).count(),
            "label {:?}: {ink} pixels of its colour in {r:?}",
            label.text
        );
        // The box's corner texel is backing (white over whatever lies beneath, at 85%).
        let corner = image.pixel(x0, y0);
        assert!(
            corner[..3].iter().all(|&c| c >= 200),
            "{:?} corner {corner:?}",
            label.text
        );
    }
    // The title, the caption and the legend are text too.
    for item in [
        Item::Title,
        Item::Caption,
        Item::Legend,
        Item::TimeStamp,
        Item::ScaleBar,
    ] {
        let r = layout.boxes.iter().find(|(k, _)| *k == item).unwrap().1;
        let dark = (r[1] as u32..r[3] as u32)
            .flat_map(|y| (r[0] as u32..r[2] as u32).map(move |x| (x, y)))
            .filter(|&(x, y)| near(image.pixel(x, y), palette::BLACK, 40))
            .count();
        assert!(dark >= 10, "{item:?}: {dark} dark pixels");
    }
}

fn overlaps(a: &[f64; 4], b: &[f64; 4]) -> bool {
    proxemic::render::overlay::overlaps(a, b)
}
