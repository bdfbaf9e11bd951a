//! Line of sight: how much of a person's disc a sensor sees, as the share of its angular
//! width (seen from the sensor) that no wall, box, obstacle, other person or robot hides and
//! that lies in the field of view.
//!
//! Exact for convex blockers that do not overlap the person: the cone from the sensor
//! tangent to the person's disc is cut by the disc into a near part and a far part, and a
//! convex blocker that misses the disc meets the cone in one convex piece, so it lies wholly
//! in one part. A blocker in the near part hides exactly the bearings it spans (its tangent
//! lines); one ray through the middle of that span tells which part it is in. The hidden
//! bearings are a union of intervals, measured once merged.

use super::static_index::{StaticIndex, StaticKind, StaticShape};
use crate::math::wrap_angle;
use rapier2d::prelude::*;
use std::f64::consts::PI;

/// A disc in the world frame: a person, or a robot's bounding circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre, world frame, m.
    pub center_in_world_m: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
}

/// Where the sensor is and what it can see past: its position and heading, its field of
/// view, and the static colliders.
pub(super) struct Viewpoint<'a> {
    /// Sensor position, world frame, m.
    pub(super) origin_in_world_m: [f64; 2],
    /// The heading the field of view is centred on, world frame, rad.
    pub(super) heading_rad: f64,
    /// Field of view, rad (2 pi = all round).
    pub(super) fov_rad: f64,
    /// The walls, boxes and obstacles.
    pub(super) statics: &'a StaticIndex,
}

/// The hidden parts of the target's angular interval `[-half, half]` (bearings relative to
/// the bearing of its centre), clipped to it.
struct Hidden {
    half: f64,
    spans: Vec<(f64, f64)>,
}

impl Hidden {
    /// Hides the arc of bearings centred on `centre` (relative, rad, any turn) with
    /// half-width `half` (at most pi), wherever it meets the target's interval.
    fn arc(&mut self, centre: f64, half: f64) {
        let c = wrap_angle(centre);
        for shift in [-2.0 * PI, 0.0, 2.0 * PI] {
            let (lo, hi) = (
                (c + shift - half).max(-self.half),
                (c + shift + half).min(self.half),
            );
            if lo < hi {
                self.spans.push((lo, hi));
            }
        }
    }

    /// The share of the interval not hidden.
    fn visible_share(mut self) -> f64 {
        if self.half <= 0.0 {
            return 1.0;
        }
        self.spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut hidden = 0.0;
        let mut reach = -self.half;
        for (lo, hi) in self.spans {
            let lo = lo.max(reach);
            if hi > lo {
                hidden += hi - lo;
                reach = hi;
            }
        }
        (1.0 - hidden / (2.0 * self.half)).clamp(0.0, 1.0)
    }
}

/// The distance along the ray from `o` in unit direction `u` to where it enters `disc`,
/// if it meets it.
fn ray_enters_disc(o: [f64; 2], u: [f64; 2], disc: &Disc) -> Option<f64> {
    let (dx, dy) = (
        disc.center_in_world_m[0] - o[0],
        disc.center_in_world_m[1] - o[1],
    );
    let along = dx * u[0] + dy * u[1];
    let off2 = (dx * dx + dy * dy) - along * along;
    let r2 = disc.radius_m * disc.radius_m;
    (off2 <= r2).then(|| (along - (r2 - off2).max(0.0).sqrt()).max(0.0))
}

/// The arc of bearings from `o` that the points span (a convex shape's corners, `o` outside
/// it): `(centre, half)`, world frame, rad.
fn points_arc(o: [f64; 2], points: &[[f64; 2]]) -> (f64, f64) {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let axis = (mean[1] - o[1]).atan2(mean[0] - o[0]);
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for p in points {
        let b = wrap_angle((p[1] - o[1]).atan2(p[0] - o[0]) - axis);
        lo = lo.min(b);
        hi = hi.max(b);
    }
    (axis + (lo + hi) / 2.0, (hi - lo) / 2.0)
}

/// The bearings from `o` that a static shape spans, `(centre, half)` in the world frame;
/// `None` when `o` is inside it (it then hides everything).
fn static_arc(o: [f64; 2], shape: &StaticShape) -> Option<(f64, f64)> {
    let world = |p: Vector| {
        let p = shape.pose.transform_point(p);
        [p.x as f64, p.y as f64]
    };
    match &shape.kind {
        StaticKind::Segment { ends, .. } => Some(points_arc(o, ends)),
        StaticKind::Ball(b) => {
            let c = world(Vector::ZERO);
            let d = (c[0] - o[0]).hypot(c[1] - o[1]);
            let r = b.radius as f64;
            (d > r).then(|| ((c[1] - o[1]).atan2(c[0] - o[0]), (r / d).asin()))
        }
        StaticKind::Cuboid(c) => {
            let (x, y) = (c.half_extents.x, c.half_extents.y);
            let local = shape
                .pose
                .inverse_transform_point(Vector::new(o[0] as f32, o[1] as f32));
            if local.x.abs() <= x && local.y.abs() <= y {
                return None;
            }
            let corners =
                [(-x, -y), (x, -y), (x, y), (-x, y)].map(|(a, b)| world(Vector::new(a, b)));
            Some(points_arc(o, &corners))
        }
        StaticKind::Other(_) => {
            // Whatever else a scene holds: its box's corners, a wider span than the shape's,
            // the ray through its middle then deciding.
            let (a, b) = (shape.aabb.mins, shape.aabb.maxs);
            let (x0, y0, x1, y1) = (a.x as f64, a.y as f64, b.x as f64, b.y as f64);
            if o[0] >= x0 && o[0] <= x1 && o[1] >= y0 && o[1] <= y1 {
                return None;
            }
            Some(points_arc(o, &[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
        }
    }
}

impl Viewpoint<'_> {
    /// The share (0 to 1) of the angular width of `target`, seen from the sensor, that is in
    /// the field of view and hidden by none of the static colliders and none of `blockers`
    /// (which must not include the target itself). A sensor inside the target's disc sees
    /// all of it.
    pub(super) fn visible_fraction(
        &self,
        target: &Disc,
        blockers: impl Iterator<Item = Disc>,
    ) -> f64 {
        let o = self.origin_in_world_m;
        let c = target.center_in_world_m;
        let (dx, dy) = (c[0] - o[0], c[1] - o[1]);
        let d = dx.hypot(dy);
        // Inside the disc (or a NaN distance): nothing to hide.
        if d.is_nan() || d <= target.radius_m {
            return 1.0;
        }
        let axis = dy.atan2(dx);
        let mut hidden = Hidden {
            half: (target.radius_m / d).asin(),
            spans: Vec::new(),
        };
        if self.fov_rad < 2.0 * PI {
            // Outside the field of view: the arc opposite the heading.
            let half_fov = self.fov_rad / 2.0;
            hidden.arc(self.heading_rad + PI - axis, PI - half_fov);
        }
        // Whether a blocker spanning `arc` (world frame) lies between the sensor and the
        // target: the ray through the middle of its overlap with the target's interval
        // meets it (`hit` gives its distance) before it enters the target's disc.
        let overlap_mid = |hidden: &Hidden, centre: f64, half: f64| -> Option<f64> {
            let rel = wrap_angle(centre - axis);
            let (lo, hi) = (
                (rel - half).max(-hidden.half),
                (rel + half).min(hidden.half),
            );
            (lo < hi).then_some((lo + hi) / 2.0)
        };
        let far = d;
        for shape in &self.statics.shapes {
            // Nothing wholly farther than the target's centre can hide any of it.
            let (a, b) = (shape.aabb.mins, shape.aabb.maxs);
            let gx = (a.x as f64 - o[0]).max(o[0] - b.x as f64).max(0.0);
            let gy = (a.y as f64 - o[1]).max(o[1] - b.y as f64).max(0.0);
            if gx.hypot(gy) > far {
                continue;
            }
            let Some((centre, half)) = static_arc(o, shape) else {
                return 0.0;
            };
            let Some(mid) = overlap_mid(&hidden, centre, half) else {
                continue;
            };
            let u = [(axis + mid).cos(), (axis + mid).sin()];
            let enter = ray_enters_disc(o, u, target).unwrap_or(d);
            let ray = Ray::new(
                Vector::new(o[0] as f32, o[1] as f32),
                Vector::new(u[0] as f32, u[1] as f32),
            );
            if shape.cast(&ray, enter as f32).is_some() {
                hidden.arc(centre - axis, half);
            }
        }
        for b in blockers {
            let bc = b.center_in_world_m;
            let (bx, by) = (bc[0] - o[0], bc[1] - o[1]);
            // Cheap rejections first (a crowd has many): wholly beyond the target's centre.
            let reach = far + b.radius_m;
            let d2 = bx * bx + by * by;
            if d2 > reach * reach {
                continue;
            }
            let db = d2.sqrt();
            if db <= b.radius_m {
                // The sensor is inside them.
                return 0.0;
            }
            let centre = by.atan2(bx);
            let half = (b.radius_m / db).asin();
            let Some(mid) = overlap_mid(&hidden, centre, half) else {
                continue;
            };
            let u = [(axis + mid).cos(), (axis + mid).sin()];
            let enter = ray_enters_disc(o, u, target).unwrap_or(d);
            if ray_enters_disc(o, u, &b).is_some_and(|t| t < enter) {
                hidden.arc(centre - axis, half);
            }
        }
        hidden.visible_share()
    }
}

#[cfg(test)]
#[path = "sight_tests.rs"]
mod tests;
