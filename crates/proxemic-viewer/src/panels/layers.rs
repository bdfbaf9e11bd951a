//! The layers panel: which layers the scene shows.

use super::PanelOutput;
use crate::session::{Layer, Session, UiCommand};

/// Layer toggles.
#[derive(Default)]
pub struct LayersPanel;

impl LayersPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut PanelOutput) {
        ui.heading("Layers");
        let l = session.layers;
        ui.horizontal_wrapped(|ui| {
            for (layer, label, on) in [
                (Layer::Zones, "zones", l.zones),
                (Layer::Forces, "forces", l.forces),
                (Layer::Lidar, "lidar", l.lidar),
                (Layer::Traces, "traces", l.traces),
                (Layer::DesiredPosition, "X_d", l.desired_position),
                (Layer::Labels, "labels", l.labels),
                (Layer::Perception, "perception", l.perception),
            ] {
                let mut v = on;
                if ui.checkbox(&mut v, label).changed() {
                    out.commands.push(UiCommand::SetLayer(layer, v));
                }
            }
        });
        // Which robot the metrics, plots, lidar and X_d are about, in worlds with several.
        let sim = session.sim();
        if sim.robot_count() > 1 {
            let selected = session.selected_robot();
            egui::ComboBox::from_label("robot shown")
                .selected_text(sim.robot_id(selected))
                .show_ui(ui, |ui| {
                    for i in 0..sim.robot_count() {
                        let label = format!("{} ({})", sim.robot_id(i), sim.controller_name(i));
                        if ui.selectable_label(i == selected, label).clicked() && i != selected {
                            out.commands.push(UiCommand::SelectRobot(i));
                        }
                    }
                });
        }
    }
}
