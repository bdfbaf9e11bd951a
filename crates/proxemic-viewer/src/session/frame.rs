//! What the scene shows of the session: the headless renderer's frame with the viewer's
//! layers and extras, and the caption's "what to watch".

use super::Session;
use proxemic_core::view;
use proxemic_core::world::World;
use proxemic_frame::palette;
use proxemic_frame::{Disc, Frame, Layers, Line, Rgba};

impl Session {
    /// The frame to draw now: the headless renderer's frame with the viewer's layers, plus the
    /// lidar sweep and the desired position X_d when shown.
    pub fn frame(&self) -> Frame {
        let l = self.layers;
        let layers = Layers {
            target_zones: l.zones,
            proxemic_rings: l.zones,
            o_spaces: l.zones,
            forces: l.forces,
            traces: l.traces,
            labels: l.labels,
            legend: l.labels,
            perception: l.perception,
            ..Layers::default()
        };
        // A lesson's frame carries its title, the caption showing now and its highlight.
        let mut frame = match &self.lesson {
            Some(l) => l
                .lesson
                .frame(self.runner.sim(), &layers, Some(&self.traces)),
            None => view::build_frame(self.runner.sim(), &layers, Some(&self.traces)),
        };
        if l.lidar
            && let Some(scan) = self.runner.sim().lidar_scan_for(self.selected)
        {
            for (_, hit) in &scan.beams {
                if let Some(p) = hit {
                    frame.lines.push(Line {
                        from_in_world_m: scan.origin_in_world_m,
                        to_in_world_m: *p,
                        width: 1.0,
                        width_in_m: false,
                        color: palette::VERMILLION.with_alpha(0.25),
                        round: false,
                    });
                    frame.discs.push(point(*p, 0.03, palette::VERMILLION));
                }
            }
        }
        if l.desired_position
            && let Some(x_d) = self.desired_position_in_world_m()
        {
            frame.discs.push(Disc {
                center_in_world_m: x_d,
                radius_m: 0.08,
                fill: Rgba::NONE,
                stroke: palette::BLUISH_GREEN,
                stroke_px: 2.0,
                dashes: 0,
                mark: None,
            });
            let a = 0.08;
            for (dx, dy) in [(a, 0.0), (0.0, a)] {
                frame.lines.push(Line {
                    from_in_world_m: [x_d[0] - dx, x_d[1] - dy],
                    to_in_world_m: [x_d[0] + dx, x_d[1] + dy],
                    width: 2.0,
                    width_in_m: false,
                    color: palette::BLUISH_GREEN,
                    round: false,
                });
            }
        }
        frame
    }

    /// X_d of the selected robot in the world (see [`view::desired_position_in_world_m`]);
    /// `None` when the controller reports no error.
    pub fn desired_position_in_world_m(&self) -> Option<[f64; 2]> {
        proxemic_core::view::desired_position_in_world_m(self.runner.sim(), self.selected)
    }
}

fn point(center: [f64; 2], radius_m: f64, color: Rgba) -> Disc {
    Disc {
        center_in_world_m: center,
        radius_m,
        fill: color,
        stroke: color,
        stroke_px: 0.0,
        dashes: 0,
        mark: None,
    }
}

/// A short "what to watch" for each shipped world, by file stem, for the caption bar.
pub fn what_to_watch(world: &World) -> &'static str {
    let stem = world
        .file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match stem.as_str() {
        "straight" | "straight_follow" => {
            "Watch rho settle to rho_d behind the target and alpha, beta go to zero."
        }
        "straight_follow_20hz" => {
            "At 20 Hz the limits keep the law stable: compare v and w with the 240 Hz world."
        }
        "s_curve" => {
            "Watch the robot keep its distance through the bends while avoidance swings it past \
             the obstacles (the w plot spikes)."
        }
        "stop_and_step_back" => {
            "When the target stops and steps back, the repulsion pushes the robot back: rho \
             stays out of the intimate zone."
        }
        "u_turn" => "The target turns on the spot: watch beta jump and the compensator act.",
        "head_on" => "A person walks at the robot: the repulsion (green arrow) pushes it ahead.",
        "open_loop_s" => "Open loop: no feedback, so the errors grow; compare with s_curve.",
        "corridor_crowd" => "A counter-flow: watch the clearance and contacts in the metrics.",
        "doorway" => "A bottleneck: watch the zone plot as the crowd squeezes the follower.",
        "plaza" => "Random walkers cross between the robot and the target: watch the lidar.",
        _ => "Press T to drive the target with the arrows or WASD.",
    }
}
