//! Proxemics, defined once: Hall's zones round a person, the follower's threshold zone and
//! the obstacles' safe range. Metrics, world validation and the frames all read them here.
//!
//! Hall's zones are measured centre to centre: intimate below 0.45 m, personal to 1.2 m,
//! social to 3.6 m, public beyond (E. T. Hall, *The Hidden Dimension*, the close phases'
//! outer edges). The follower keeps the threshold distance rho_d; inside it the virtual
//! repulsion acts.

use serde::Serialize;

/// Outer radius of the intimate zone, m.
pub const INTIMATE_M: f64 = 0.45;
/// Outer radius of the personal zone, m.
pub const PERSONAL_M: f64 = 1.2;
/// Outer radius of the social zone, m.
pub const SOCIAL_M: f64 = 3.6;
/// The threshold distance rho_d of the paper's Table I (and of controllers that set none), m.
pub const DEFAULT_RHO_D_M: f64 = 1.0;
/// The safe range d_s kept round each obstacle's surface in the paper's Table I, m.
pub const DEFAULT_SAFE_RANGE_M: f64 = 0.6;

/// Hall's zones by centre-to-centre distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Zone {
    /// [0, 0.45) m.
    Intimate,
    /// [0.45, 1.2) m.
    Personal,
    /// [1.2, 3.6) m.
    Social,
    /// 3.6 m and beyond.
    Public,
}

impl Zone {
    /// Outer radius of the intimate zone, m.
    pub const INTIMATE_M: f64 = INTIMATE_M;
    /// Outer radius of the personal zone, m.
    pub const PERSONAL_M: f64 = PERSONAL_M;
    /// Outer radius of the social zone, m.
    pub const SOCIAL_M: f64 = SOCIAL_M;

    /// The zone a distance falls in.
    pub fn of_distance(rho_m: f64) -> Zone {
        if rho_m < Self::INTIMATE_M {
            Zone::Intimate
        } else if rho_m < Self::PERSONAL_M {
            Zone::Personal
        } else if rho_m < Self::SOCIAL_M {
            Zone::Social
        } else {
            Zone::Public
        }
    }

    /// The zone's name as written in traces.
    pub fn as_str(self) -> &'static str {
        match self {
            Zone::Intimate => "intimate",
            Zone::Personal => "personal",
            Zone::Social => "social",
            Zone::Public => "public",
        }
    }
}
