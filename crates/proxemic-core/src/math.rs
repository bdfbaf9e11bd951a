//! Small planar geometry shared by every module: poses and angle wrapping.
//!
//! Frames: the world frame is right-handed, x to the right, y up, angles counter-clockwise
//! positive, in radians. No rapier or glam types appear here so `control` stays physics-free.

use std::f64::consts::PI;

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(angle_rad: f64) -> f64 {
    // `%` (fmod) is exact, and so is the one subtraction it amounts to between one and two
    // turns (Sterbenz): these two cases give its very bits without the call, which a lidar
    // sweep makes once a beam.
    let turn = 2.0 * PI;
    let size = angle_rad.abs();
    let mut a = if size < turn {
        angle_rad
    } else if size > turn && size < 2.0 * turn {
        angle_rad - turn.copysign(angle_rad)
    } else {
        angle_rad % turn
    };
    if a <= -PI {
        a += 2.0 * PI;
    } else if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// A planar pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose2 {
    /// Position along world x, metres.
    pub x_m: f64,
    /// Position along world y, metres.
    pub y_m: f64,
    /// Heading, radians counter-clockwise from world x.
    #[serde(default)]
    pub theta_rad: f64,
}

impl Pose2 {
    /// A pose from its three components.
    pub const fn new(x_m: f64, y_m: f64, theta_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            theta_rad,
        }
    }

    /// The position as an `[x, y]` pair in metres.
    pub fn position(&self) -> [f64; 2] {
        [self.x_m, self.y_m]
    }

    /// Unit vector along the heading, in the world frame.
    pub fn heading_in_world(&self) -> [f64; 2] {
        [self.theta_rad.cos(), self.theta_rad.sin()]
    }

    /// Centre-to-centre distance to another pose, metres.
    pub fn distance_to(&self, other: &Pose2) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }

    /// Bearing of `other`'s position off this pose's heading, rad in [-pi, pi] (0 straight
    /// ahead, positive to the left).
    pub fn bearing_of(&self, other: &Pose2) -> f64 {
        wrap_angle((other.y_m - self.y_m).atan2(other.x_m - self.x_m) - self.theta_rad)
    }

    /// The point `distance_m` from this pose at `bearing_rad` off its heading, `[x, y]` in
    /// metres: the follow point X_d of a person's pose at `rho_d` and `alpha_d`.
    pub fn point_at(&self, distance_m: f64, bearing_rad: f64) -> [f64; 2] {
        let (s, c) = (self.theta_rad + bearing_rad).sin_cos();
        [self.x_m + distance_m * c, self.y_m + distance_m * s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The fast paths of `wrap_angle` give the bits of the plain `%` it replaced.
    #[test]
    fn wrap_angle_equals_the_plain_remainder_bit_for_bit() {
        fn plain(angle_rad: f64) -> f64 {
            let mut a = angle_rad % (2.0 * PI);
            if a <= -PI {
                a += 2.0 * PI;
            } else if a > PI {
                a -= 2.0 * PI;
            }
            a
        }
        let turn = 2.0 * PI;
        let mut values = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            1e300,
            -1e-300,
        ];
        for edge in [PI, turn, 2.0 * turn, 3.0 * turn] {
            for x in [edge, edge.next_up(), edge.next_down()] {
                values.extend([x, -x]);
            }
        }
        let mut x = 0x243f_6a88_85a3_08d3u64;
        for _ in 0..1_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push((x >> 11) as f64 / (1u64 << 53) as f64 * 60.0 - 30.0);
        }
        for v in values {
            assert_eq!(wrap_angle(v).to_bits(), plain(v).to_bits(), "{v:e}");
        }
    }

    #[test]
    fn wrap_maps_pi_to_pi_and_minus_pi_to_pi() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    proptest! {
        #[test]
        fn wrap_lands_in_half_open_interval_and_keeps_the_direction(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI);
            prop_assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
    }
}
