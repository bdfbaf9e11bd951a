//! The labels and the legend of a frame: ids beside bodies, force values, the zones' and
//! rings' names, placed by the renderer from the anchors given here.

use super::{distinct_desc, force_arrow_tip};
use crate::proxemics;
use crate::sim::Sim;
use crate::sim::people::Person;
use crate::world::Role;
use proxemic_frame::{Frame, Label, Layers, LegendEntry, Rgba, Swatch, palette};

/// Dark enough on the labels' white boxes: the force arrow's bluish green, darkened.
const FORCE_INK: Rgba = Rgba::rgb8(0, 110, 80);

/// The o-space's sand, darkened for the same white boxes.
const SAND_INK: Rgba = Rgba::rgb8(125, 105, 30);

/// `n` points round a circle, starting at `start_deg` (counter-clockwise from +x) and going
/// round in eighths: the anchors of a ring's label.
fn ring_anchors(center: [f64; 2], radius_m: f64, start_deg: f64) -> Vec<[f64; 2]> {
    (0..8)
        .map(|k| {
            let a = (start_deg + 45.0 * k as f64).to_radians();
            [
                center[0] + radius_m * a.cos(),
                center[1] + radius_m * a.sin(),
            ]
        })
        .collect()
}

/// The anchors of a body's label: its rim, then a ring 0.5 m further out (for when its
/// neighbours crowd the rim); the body itself is kept clear, so the label sits beside it.
fn body_anchors(center: [f64; 2], radius_m: f64) -> Vec<[f64; 2]> {
    let mut anchors = ring_anchors(center, radius_m, 0.0);
    anchors.extend(ring_anchors(center, radius_m + 0.5, 0.0));
    anchors
}

/// The most named people (`[[people]]`) a frame labels each with its id. A world with more
/// (a crowd written out person by person) labels only its target, and a lesson also the
/// person its caption highlights: a label per person of a thousand would bury the scene,
/// and placing them cost more than drawing the frame. Crowd groups are never labelled;
/// robots always are.
pub const LABELLED_PEOPLE_MAX: usize = 12;

/// The id label of `person`, beside its body.
pub fn person_label(person: &Person) -> Label {
    Label {
        text: person.id.clone(),
        color: palette::BLACK,
        anchors_in_world_m: body_anchors(person.motion.pose.position(), person.radius_m),
        clearance_m: 0.0,
    }
}

/// The labels layer, most important first (the renderer drops from the end of the list
/// when space runs out): robot ids, people's ids (all of them, or only the target's beyond
/// [`LABELLED_PEOPLE_MAX`]), force values, the target's threshold and
/// intimate zone, the personal and social rings, the formations' o-spaces, the obstacles'
/// d_s rings.
pub(super) fn push_labels(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let spec = &sim.world().spec;
    let label = |text: String, color: Rgba, anchors: Vec<[f64; 2]>, clearance_m: f64| Label {
        text,
        color,
        anchors_in_world_m: anchors,
        clearance_m,
    };
    let mut labels = Vec::new();
    if layers.robot {
        for i in 0..sim.robot_count() {
            labels.push(label(
                sim.robot_id(i).to_string(),
                palette::BLACK,
                body_anchors(
                    sim.robot_state_of(i).pose.position(),
                    spec.robot.footprint.bounding_radius_m(),
                ),
                0.0,
            ));
        }
    }
    if layers.people {
        let all = sim.people().len() <= LABELLED_PEOPLE_MAX;
        for p in sim.people() {
            if all || p.role == Role::Target {
                labels.push(person_label(p));
            }
        }
    }
    if layers.forces && layers.force_n_per_m > 0.0 {
        for i in 0..sim.robot_count() {
            if let Some([fx, fy]) = sim.output_of(i).diagnostics.interaction_force_n {
                let from = sim.robot_state_of(i).pose.position();
                let tip = force_arrow_tip(from, [fx, fy], layers.force_n_per_m);
                // At the arrow's tip, else round the robot from the arrow's side on (a short
                // arrow's tip lies inside the robot's keep-clear disc).
                let reach_m = (tip[0] - from[0])
                    .hypot(tip[1] - from[1])
                    .max(spec.robot.footprint.bounding_radius_m());
                let mut anchors = vec![tip];
                anchors.extend(ring_anchors(from, reach_m, fy.atan2(fx).to_degrees()));
                labels.push(label(
                    format!("F_i {:.1} N", fx.hypot(fy)),
                    FORCE_INK,
                    anchors,
                    0.0,
                ));
            }
        }
    }
    let target = sim
        .target_index()
        .map(|i| sim.people()[i].motion.pose.position());
    let mut rings = Vec::new();
    if let (Some(c), true) = (target, layers.target_zones) {
        for rho_d_m in
            distinct_desc((0..sim.robot_count()).map(|i| spec.controller_of(i).rho_d_m()))
        {
            rings.push((
                format!("threshold rho_d = {rho_d_m:.2} m"),
                palette::BLACK,
                ring_anchors(c, rho_d_m, 60.0),
            ));
        }
        rings.push((
            format!("intimate {:.2} m", proxemics::INTIMATE_M),
            palette::VERMILLION,
            ring_anchors(c, proxemics::INTIMATE_M, 120.0),
        ));
    }
    labels.extend(rings.drain(..).map(|(t, c, a)| label(t, c, a, 0.0)));
    if let (Some(c), true) = (target, layers.proxemic_rings) {
        for (name, r, start) in [
            ("personal", proxemics::PERSONAL_M, 30.0),
            ("social", proxemics::SOCIAL_M, 20.0),
        ] {
            labels.push(label(
                format!("{name} {r:.2} m"),
                palette::INDIGO,
                ring_anchors(c, r, start),
                0.0,
            ));
        }
    }
    if layers.o_spaces {
        for o in spec.o_spaces() {
            labels.push(label(
                format!("o-space {} {:.2} m", o.id, o.radius_m),
                SAND_INK,
                ring_anchors(o.center_in_world_m, o.radius_m, 90.0),
                0.0,
            ));
        }
    }
    if layers.obstacles && layers.obstacle_safe_range {
        // One label per distinct d_s, on the obstacle nearest the robot (the one that
        // matters now).
        let robot = sim.robot_state().pose.position();
        let dist = |c: [f64; 2]| (c[0] - robot[0]).hypot(c[1] - robot[1]);
        let nearest = spec
            .arena
            .obstacles
            .iter()
            .min_by(|a, b| dist(a.center).total_cmp(&dist(b.center)));
        if let Some(o) = nearest {
            for d_s_m in distinct_desc(
                (0..sim.robot_count()).filter_map(|i| spec.controller_of(i).safe_range_m()),
            ) {
                labels.push(label(
                    format!("d_s {d_s_m:.2} m"),
                    palette::WALL,
                    ring_anchors(o.center, o.radius_m + d_s_m, 45.0),
                    0.0,
                ));
            }
        }
    }
    frame.labels = labels;
}

/// The legend: one row for each kind of thing the frame shows, in the colour it is drawn in.
pub(super) fn push_legend(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let spec = &sim.world().spec;
    let mut rows = Vec::new();
    let mut row = |color: Rgba, swatch: Swatch, text: String| {
        rows.push(LegendEntry {
            color,
            swatch,
            text,
        })
    };
    if layers.robot {
        for i in 0..sim.robot_count() {
            row(
                palette::robot(i),
                Swatch::Fill,
                format!("{} ({})", sim.robot_id(i), sim.controller_name(i)),
            );
        }
    }
    if layers.people {
        if sim.target_index().is_some() {
            row(palette::BLUE, Swatch::Fill, "target".into());
        }
        let bystanders = sim.people().iter().chain(sim.crowd());
        if bystanders.into_iter().any(|p| p.role != Role::Target) {
            row(palette::REDDISH_PURPLE, Swatch::Fill, "bystander".into());
        }
    }
    if sim.target_index().is_some() && layers.target_zones {
        row(palette::VERMILLION, Swatch::Fill, "intimate zone".into());
        row(palette::SKY_BLUE, Swatch::Fill, "threshold rho_d".into());
    }
    if sim.target_index().is_some() && layers.proxemic_rings {
        row(palette::INDIGO, Swatch::Ring, "personal, social".into());
    }
    if layers.o_spaces && !spec.formations.is_empty() {
        row(
            palette::SAND,
            Swatch::Fill,
            "o-space of a conversation".into(),
        );
    }
    let forces = layers.forces
        && layers.force_n_per_m > 0.0
        && (0..sim.robot_count())
            .any(|i| sim.output_of(i).diagnostics.interaction_force_n.is_some());
    if forces {
        row(palette::BLUISH_GREEN, Swatch::Line, "force F_i".into());
    }
    let safe_ranges =
        (0..sim.robot_count()).any(|i| spec.controller_of(i).safe_range_m().is_some());
    if layers.obstacles && !spec.arena.obstacles.is_empty() {
        // One meaning, one colour: the dashed ring is the obstacle's own safe range.
        let text = if layers.obstacle_safe_range && safe_ranges {
            "obstacle, dashed: safe range d_s"
        } else {
            "obstacle"
        };
        row(palette::WALL, Swatch::Fill, text.into());
    }
    // The perception layer's marks, as `push_perception` draws them: each while it is drawn.
    if layers.perception
        && let (Some(sight), Some(_)) = (sim.sight(), sim.target_index())
    {
        row(
            palette::SIGHT,
            Swatch::Line,
            "line of sight, dashed: hidden".into(),
        );
        if sight.last_seen.is_some() {
            row(palette::LAST_SEEN, Swatch::Ring, "last seen".into());
            if !sight.visible && sim.observe().target.is_some() {
                row(
                    palette::PREDICTION,
                    Swatch::Ring,
                    "prediction; lost: time unseen".into(),
                );
            }
        }
    }
    frame.legend = rows;
}
