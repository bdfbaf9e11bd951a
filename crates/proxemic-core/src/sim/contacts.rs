//! What each robot touches: the contacts Rapier reports against its collider, kept per
//! partner as a count of contacts begun and the time spent in contact.

use super::rig::Rigs;
use crate::scene::{Partner, Scene};
use rapier2d::prelude::ColliderHandle;

/// Surfaces closer than this count as touching. Rapier keeps a resting body a few
/// millimetres off a surface it pushes against (CCD stops it just before impact), so an exact
/// zero would miss real collisions.
pub const CONTACT_TOLERANCE_M: f64 = 0.01;

/// Robot contacts: how often each partner was touched and for how long.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactLog {
    touching: Vec<Partner>,
    /// `(partner, number of contacts begun, seconds in contact)`, sorted by partner.
    pub by_partner: Vec<(Partner, u64, f64)>,
}

impl ContactLog {
    /// Contacts begun with any partner of `kind` (`"wall"`, `"person"`, ...).
    pub fn count(&self, kind: &str) -> u64 {
        self.by_partner
            .iter()
            .filter(|(p, _, _)| p.kind() == kind)
            .map(|(_, n, _)| n)
            .sum()
    }

    /// Seconds in contact with partners of `kind`.
    pub fn duration_s(&self, kind: &str) -> f64 {
        self.by_partner
            .iter()
            .filter(|(p, _, _)| p.kind() == kind)
            .fold(0.0, |total, (_, _, t)| total + t)
    }

    /// Contacts begun in total.
    pub fn total(&self) -> u64 {
        self.by_partner.iter().map(|(_, n, _)| n).sum()
    }

    /// Partners touching the robot now, sorted.
    pub fn touching(&self) -> &[Partner] {
        &self.touching
    }

    /// Logs one step of `dt_s` with the partners touching now (sorted, no repeats).
    pub(super) fn update(&mut self, now: Vec<Partner>, dt_s: f64) {
        for p in &now {
            let entry = match self.by_partner.binary_search_by(|(q, _, _)| q.cmp(p)) {
                Ok(i) => i,
                Err(i) => {
                    self.by_partner.insert(i, (*p, 0, 0.0));
                    i
                }
            };
            if self.touching.binary_search(p).is_err() {
                self.by_partner[entry].1 += 1;
            }
            self.by_partner[entry].2 += dt_s;
        }
        self.touching = now;
    }
}

impl Rigs {
    /// Brings every robot's contact log up to the physics step of `dt_s` just taken.
    pub(super) fn update_contacts(&mut self, scene: &Scene, dt_s: f64) {
        for (i, rig) in self.iter_mut().enumerate() {
            rig.contacts.update(touching_partners(scene, i), dt_s);
        }
    }
}

/// The partners robot `index` touches after the latest physics step, sorted, no repeats: the
/// pairs Rapier reports in contact, and the pairs whose shapes are within the solver's
/// prediction distance although the pair's contacts say otherwise. Rapier recycles a pair's
/// contacts while its bodies moved less than a drift bound since its last full update, so a
/// robot that CCD stopped at a wall (updated short of it, clamped onto it, then creeping in by
/// micrometres) keeps the stale contacts of its approach while it presses on the wall.
fn touching_partners(scene: &Scene, index: usize) -> Vec<Partner> {
    let physics = &scene.physics;
    let me = scene.robot_colliders[index];
    let prediction_m = physics.integration_parameters.prediction_distance();
    let mine = physics.colliders.get(me);
    let within_prediction = |other: ColliderHandle| {
        let (Some(a), Some(b)) = (mine, physics.colliders.get(other)) else {
            return false;
        };
        parry2d::query::distance(a.position(), a.shape(), b.position(), b.shape())
            .is_ok_and(|d| d.distance <= prediction_m)
    };
    let mut partners: Vec<Partner> = physics
        .narrow_phase
        .contact_pairs_with(me)
        .filter_map(|pair| {
            let other = if pair.collider1 == me {
                pair.collider2
            } else {
                pair.collider1
            };
            let reported = pair.has_any_active_contact()
                && pair.manifolds().iter().any(|m| {
                    m.points
                        .iter()
                        .any(|p| (p.dist as f64) < CONTACT_TOLERANCE_M)
                });
            (reported || within_prediction(other)).then_some(other)
        })
        .filter_map(|other| {
            physics
                .colliders
                .get(other)
                .and_then(|c| Partner::decode(c.user_data))
        })
        .collect();
    partners.sort();
    partners.dedup();
    partners
}
