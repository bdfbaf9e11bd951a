//! Tests of `sim/sight.rs`: the visible share of a disc against the tangent lines of what
//! hides it.

use super::*;
use crate::world::World;

/// The static colliders of a world with the given `[arena]` lines.
fn statics(arena: &str) -> StaticIndex {
    let text = format!(
        "[arena]\n{arena}\n[robot]\nstart = {{ x_m = -50, y_m = -50 }}\n\n[controller]\n\
         kind = \"open_loop\"\nopen_loop = {{ v_mps = 0.0 }}\n"
    );
    let world = World::from_source("sight.toml", &text).unwrap_or_else(|e| panic!("{e}"));
    StaticIndex::of(&crate::scene::build(&world).physics)
}

fn view(statics: &StaticIndex) -> Viewpoint<'_> {
    Viewpoint {
        origin_in_world_m: [0.0, 0.0],
        heading_rad: 0.0,
        fov_rad: 2.0 * PI,
        statics,
    }
}

/// The share of the target's bearings `[b - h, b + h]` outside `[lo, hi]`, from the tangent
/// lines: `b` the bearing of its centre, `h = asin(r / d)`.
fn expected(target: [f64; 2], radius: f64, hidden: (f64, f64)) -> f64 {
    let d = target[0].hypot(target[1]);
    let (b, h) = (target[1].atan2(target[0]), (radius / d).asin());
    let overlap = ((b + h).min(hidden.1) - (b - h).max(hidden.0)).max(0.0);
    1.0 - overlap / (2.0 * h)
}

fn disc(x: f64, y: f64, r: f64) -> Disc {
    Disc {
        center_in_world_m: [x, y],
        radius_m: r,
    }
}

#[test]
fn a_pillar_hides_the_bearings_between_its_tangents() {
    let s = statics("obstacles = [{ center = [3, 0], radius_m = 0.5 }]");
    let v = view(&s);
    let big = (0.5f64 / 3.0).asin();
    let mut seen = [false; 3];
    for k in -60..=60 {
        let y = k as f64 * 0.025;
        let got = v.visible_fraction(&disc(6.0, y, 0.25), std::iter::empty());
        let want = expected([6.0, y], 0.25, (-big, big));
        assert!((got - want).abs() < 1e-5, "y {y}: {got} vs {want}");
        seen[0] |= got == 0.0;
        seen[1] |= got > 0.0 && got < 1.0;
        seen[2] |= got == 1.0;
    }
    assert_eq!(
        seen, [true; 3],
        "wholly hidden, partly and wholly seen all occur"
    );
}

#[test]
fn a_wall_corner_hides_what_is_behind_it_and_nothing_in_front() {
    for arena in [
        "walls = [{ from = [3, 0], to = [3, 5] }]",
        // A thick wall, spanning from its corners.
        "walls = [{ from = [3, 0], to = [3, 5], thickness_m = 0.2 }]",
    ] {
        let s = statics(arena);
        let v = view(&s);
        // The thick wall's corners are (2.9, 0), (3.1, 0), (2.9, 5), (3.1, 5).
        let top = if arena.contains("thickness") {
            5.0f64.atan2(2.9)
        } else {
            5.0f64.atan2(3.0)
        };
        let corner = 0.0;
        for k in -40..=40 {
            let y = k as f64 * 0.025;
            let got = v.visible_fraction(&disc(6.0, y, 0.25), std::iter::empty());
            let want = expected([6.0, y], 0.25, (corner, top));
            assert!((got - want).abs() < 1e-5, "{arena}, y {y}: {got} vs {want}");
            // The same person in front of the wall is always seen whole.
            let front = v.visible_fraction(&disc(2.0, y, 0.25), std::iter::empty());
            assert_eq!(front, 1.0, "{arena}, y {y}");
        }
    }
}

#[test]
fn a_crossing_person_hides_the_bearings_of_their_tangents_and_only_when_in_front() {
    let s = statics("");
    let v = view(&s);
    for k in -40..=40 {
        let y = k as f64 * 0.025;
        let blocker = disc(3.0, y, 0.3);
        let got = v.visible_fraction(&disc(6.0, 0.0, 0.25), std::iter::once(blocker));
        let (b, h) = (y.atan2(3.0), (0.3 / 3.0f64.hypot(y)).asin());
        let want = expected([6.0, 0.0], 0.25, (b - h, b + h));
        assert!((got - want).abs() < 1e-9, "y {y}: {got} vs {want}");
        // Behind the target they hide nothing.
        let behind = v.visible_fraction(&disc(6.0, 0.0, 0.25), std::iter::once(disc(9.0, y, 0.3)));
        assert_eq!(behind, 1.0);
    }
}

#[test]
fn the_field_of_view_and_the_sensors_place_bound_what_is_seen() {
    let s = statics("");
    let mut v = view(&s);
    v.fov_rad = PI / 2.0;
    // Straight ahead: all of it; behind: none; on the edge of the view: half.
    assert_eq!(
        v.visible_fraction(&disc(5.0, 0.0, 0.25), std::iter::empty()),
        1.0
    );
    assert_eq!(
        v.visible_fraction(&disc(-5.0, 0.0, 0.25), std::iter::empty()),
        0.0
    );
    let edge = [5.0 * (PI / 4.0).cos(), 5.0 * (PI / 4.0).sin()];
    let half = v.visible_fraction(&disc(edge[0], edge[1], 0.25), std::iter::empty());
    assert!((half - 0.5).abs() < 1e-9, "{half}");
    // Turned round, the view looks the other way.
    v.heading_rad = PI;
    assert_eq!(
        v.visible_fraction(&disc(-5.0, 0.0, 0.25), std::iter::empty()),
        1.0
    );
    // A sensor inside a pillar sees nothing.
    let s = statics("obstacles = [{ center = [0, 0], radius_m = 0.5 }]");
    let v = view(&s);
    assert_eq!(
        v.visible_fraction(&disc(5.0, 0.0, 0.25), std::iter::empty()),
        0.0
    );
}
