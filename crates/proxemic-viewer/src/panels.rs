//! The egui panels: each a small struct with a `ui` function that reads the [`Session`] and
//! pushes [`UiCommand`]s; nothing here changes the simulation directly.

use super::session::{
    Layer, Limit, Param, ResetTo, SPEED_RANGE, Session, Switch, UiCommand, what_to_watch,
};
use proxemic_core::world::ImpedanceSpec;
use std::path::{Path, PathBuf};

/// What the panels asked for in one frame.
#[derive(Debug, Default)]
pub struct PanelOutput {
    /// Commands to apply before the next physics step, in order.
    pub commands: Vec<UiCommand>,
    /// A screenshot to write after this frame is drawn.
    pub screenshot: Option<PathBuf>,
}

/// Play/pause, step, speed, restart, world picker, recording and screenshots.
pub struct ControlsPanel {
    /// Shipped worlds to pick from (files in the worlds folder), sorted.
    pub worlds: Vec<PathBuf>,
    /// The path typed into the "open" field.
    pub path_text: String,
    /// Folder recordings go into.
    pub record_dir: String,
    /// File screenshots go into.
    pub screenshot_path: String,
}

impl ControlsPanel {
    /// A panel listing the `*.toml` files of `worlds_dir`.
    pub fn new(worlds_dir: &Path, screenshot_path: &Path) -> Self {
        let mut worlds: Vec<PathBuf> = std::fs::read_dir(worlds_dir)
            .map(|d| {
                d.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                    .collect()
            })
            .unwrap_or_default();
        worlds.sort();
        Self {
            worlds,
            path_text: String::new(),
            record_dir: "recording".into(),
            screenshot_path: screenshot_path.display().to_string(),
        }
    }

    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut PanelOutput) {
        let Self {
            worlds,
            path_text,
            record_dir,
            screenshot_path,
        } = self;
        let sim = session.sim();
        ui.heading("Run");
        ui.label(format!(
            "t = {:.2} s of {:.1} s{}",
            sim.time_s(),
            sim.world().spec.run.duration_s,
            if session.divergence().is_some() {
                " (diverged)"
            } else if sim.finished() {
                " (end)"
            } else {
                ""
            }
        ));
        ui.horizontal(|ui| {
            if session.paused() {
                if ui.button("Play").clicked() {
                    out.commands.push(UiCommand::Resume);
                }
            } else if ui.button("Pause").clicked() {
                out.commands.push(UiCommand::Pause);
            }
            if ui.button("Step").clicked() {
                out.commands.push(UiCommand::Step);
            }
            if ui.button("Restart").clicked() {
                out.commands.push(UiCommand::Restart);
            }
        });
        let mut speed = session.speed();
        if ui
            .add(
                egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                    .logarithmic(true)
                    .text("speed (x real time)"),
            )
            .changed()
        {
            out.commands.push(UiCommand::SetSpeed(speed));
        }
        ui.separator();
        ui.heading("World");
        let current = session.world().file.clone();
        egui::ComboBox::from_id_salt("world picker")
            .selected_text(file_name(&current))
            .show_ui(ui, |ui| {
                for w in worlds.iter() {
                    if ui.selectable_label(*w == current, file_name(w)).clicked() {
                        out.commands.push(UiCommand::LoadWorld(w.clone()));
                    }
                }
            });
        ui.horizontal(|ui| {
            // Leave the button its room: a text field's default width pushes it off the panel.
            let button_px = 56.0;
            ui.add(
                egui::TextEdit::singleline(path_text)
                    .hint_text("path/to/world.toml")
                    .desired_width((ui.available_width() - button_px).max(40.0)),
            );
            if ui.button("Open").clicked() && !path_text.trim().is_empty() {
                out.commands
                    .push(UiCommand::LoadWorld(PathBuf::from(path_text.trim())));
            }
        });
        if let Some(m) = &session.message {
            // Monospace: world errors carry a source snippet with a caret, as on the terminal.
            ui.label(
                egui::RichText::new(m)
                    .monospace()
                    .color(egui::Color32::from_rgb(200, 40, 40)),
            );
        }
        ui.separator();
        ui.heading("Record");
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(record_dir).desired_width(120.0));
            match session.recording_dir() {
                Some(_) => {
                    if ui.button("Stop").clicked() {
                        out.commands.push(UiCommand::StopRecording);
                    }
                }
                None => {
                    if ui.button("Record").clicked() {
                        out.commands
                            .push(UiCommand::StartRecording(PathBuf::from(record_dir.trim())));
                    }
                }
            }
        });
        if let Some(d) = session.recording_dir() {
            ui.label(format!("recording into {}", d.display()));
        } else if let Some((d, rows)) = session.finished_recordings.last() {
            ui.label(format!("wrote {rows} rows into {}", d.display()));
        }
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(screenshot_path).desired_width(120.0));
            if ui.button("Screenshot").clicked() {
                out.screenshot = Some(PathBuf::from(screenshot_path.trim()));
            }
        });
        ui.separator();
        ui.label("Keys: T takes over the target; W/Up walk, S/Down step back, A/Left and D/Right turn, no key stops; H hides the panels.");
        match session.keyboard_person() {
            Some(i) => ui.label(format!("keyboard drives {}", sim.people()[i].id)),
            None => ui.label("nobody is keyboard-driven"),
        };
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// One slider: which parameter, its label, unit, range and the paper's value.
struct SliderSpec {
    param: Param,
    label: &'static str,
    unit: &'static str,
    range: (f64, f64),
    get: fn(&ImpedanceSpec) -> f64,
}

const SLIDERS: &[SliderSpec] = &[
    SliderSpec {
        param: Param::RhoD,
        label: "rho_d",
        unit: "m",
        range: (0.5, 3.0),
        get: |s| s.rho_d_m,
    },
    SliderSpec {
        param: Param::Inertia,
        label: "i",
        unit: "kg",
        range: (0.001, 0.1),
        get: |s| s.inertia_kg,
    },
    SliderSpec {
        param: Param::Damping,
        label: "b",
        unit: "N s/m",
        range: (0.005, 0.5),
        get: |s| s.damping_nspm,
    },
    SliderSpec {
        param: Param::Stiffness,
        label: "k",
        unit: "N/m",
        range: (0.02, 2.0),
        get: |s| s.stiffness_npm,
    },
    SliderSpec {
        param: Param::Gamma,
        label: "gamma",
        unit: "N",
        range: (0.0, 5.0),
        get: |s| s.repulsion_gain_n,
    },
    SliderSpec {
        param: Param::Exponent,
        label: "n",
        unit: "-",
        range: (1.0, 10.0),
        get: |s| s.repulsion_exponent,
    },
    SliderSpec {
        param: Param::HeadingGain,
        label: "K_w",
        unit: "1/s",
        range: (0.0, 5.0),
        get: |s| s.heading_gain_per_s,
    },
    SliderSpec {
        param: Param::DeltaX,
        label: "delta_x",
        unit: "m",
        range: (0.0, 0.5),
        get: |s| s.compensator_threshold_m[0],
    },
    SliderSpec {
        param: Param::DeltaY,
        label: "delta_y",
        unit: "m",
        range: (0.0, 0.5),
        get: |s| s.compensator_threshold_m[1],
    },
    SliderSpec {
        param: Param::K0,
        label: "k0",
        unit: "rad/s^2/rad",
        range: (0.0, 200.0),
        get: |s| s.avoidance_gain_per_s2,
    },
    SliderSpec {
        param: Param::C1,
        label: "c1",
        unit: "1/rad",
        range: (0.01, 2.0),
        get: |s| s.avoidance_angle_decay_per_rad,
    },
    SliderSpec {
        param: Param::C2,
        label: "c2",
        unit: "1/m",
        range: (0.01, 2.0),
        get: |s| s.avoidance_distance_decay_per_m,
    },
    SliderSpec {
        param: Param::SafeDistance,
        label: "d_s",
        unit: "m",
        range: (0.1, 2.0),
        get: |s| s.safe_distance_m,
    },
];

/// Sliders and switches for the impedance follower's parameters.
#[derive(Default)]
pub struct ParamsPanel;

impl ParamsPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut PanelOutput) {
        ui.heading("Follower");
        let Some(spec) = session.impedance() else {
            ui.label(format!(
                "This world runs the {} controller; the sliders belong to the impedance follower.",
                session.world().spec.controller.kind.as_str()
            ));
            return;
        };
        let paper = ImpedanceSpec::default();
        for s in SLIDERS {
            let mut v = (s.get)(&spec);
            let response = ui
                .add(
                    egui::Slider::new(&mut v, s.range.0..=s.range.1)
                        .clamping(egui::SliderClamping::Never)
                        .text(format!("{} [{}]", s.label, s.unit)),
                )
                .on_hover_text(format!("paper's default: {}", (s.get)(&paper)));
            if response.changed() {
                out.commands.push(UiCommand::SetParam(s.param, v));
            }
        }
        let mut hz = session.world().spec.run.control_hz;
        if ui
            .add(egui::Slider::new(&mut hz, 5.0..=240.0).text("control rate [Hz]"))
            .on_hover_text("the paper's experiments ran at 20 Hz; applies at the next restart")
            .changed()
        {
            out.commands.push(UiCommand::SetParam(Param::ControlHz, hz));
        }
        for (limit, label, unit, max, get) in [
            (Limit::Speed, "|v| <=", "m/s", 3.0, spec.max_speed_mps),
            (
                Limit::TurnRate,
                "|w| <=",
                "rad/s",
                10.0,
                spec.max_turn_rate_radps,
            ),
            (Limit::Accel, "|v'| <=", "m/s^2", 10.0, spec.max_accel_mps2),
            (
                Limit::AngularAccel,
                "|w'| <=",
                "rad/s^2",
                30.0,
                spec.max_angular_accel_radps2,
            ),
        ] {
            ui.horizontal(|ui| {
                let mut on = get.is_some();
                let mut v = get.unwrap_or(max / 2.0);
                let toggled = ui
                    .checkbox(&mut on, "")
                    .on_hover_text("paper's default: off")
                    .changed();
                let moved = ui
                    .add_enabled(
                        on,
                        egui::Slider::new(&mut v, 0.01..=max).text(format!("{label} [{unit}]")),
                    )
                    .changed();
                if toggled || moved {
                    out.commands
                        .push(UiCommand::SetLimit(limit, on.then_some(v)));
                }
            });
        }
        ui.horizontal(|ui| {
            for (switch, label, on) in [
                (Switch::Compensator, "compensator", spec.compensator),
                (Switch::Avoidance, "avoidance", spec.avoidance),
                (Switch::Repulsion, "repulsion", spec.repulsion),
            ] {
                let mut v = on;
                if ui.checkbox(&mut v, label).changed() {
                    out.commands.push(UiCommand::SetSwitch(switch, v));
                }
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Reset to the world's").clicked() {
                out.commands.push(UiCommand::ResetParams(ResetTo::World));
            }
            if ui.button("Paper defaults").clicked() {
                out.commands.push(UiCommand::ResetParams(ResetTo::Paper));
            }
        });
        ui.label(
            "Changes rebuild the controller at the next tick (at t = 0 they restart the run).",
        );
    }
}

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

/// Live plots of the errors, speeds and zone over the last seconds.
#[derive(Default)]
pub struct PlotsPanel;

impl PlotsPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        use egui_plot::{Legend, Line, Plot, PlotPoints};
        let h = session.history();
        let series = |f: fn(&super::session::Sample) -> Option<f64>| -> PlotPoints<'static> {
            h.iter()
                .filter_map(|s| f(s).map(|y| [s.time_s, y]))
                .collect::<Vec<_>>()
                .into()
        };
        let height = ((ui.available_height() - 24.0) / 1.0).clamp(60.0, 200.0);
        let width = (ui.available_width() / 3.0 - 8.0).max(80.0);
        ui.horizontal(|ui| {
            Plot::new("errors")
                .legend(Legend::default())
                .height(height)
                .width(width)
                .show(ui, |p| {
                    p.line(Line::new("rho - rho_d [m]", series(|s| s.rho_error_m)));
                    p.line(Line::new("alpha - pi [rad]", series(|s| s.alpha_error_rad)));
                    p.line(Line::new("beta [rad]", series(|s| s.beta_rad)));
                });
            Plot::new("speeds")
                .legend(Legend::default())
                .height(height)
                .width(width)
                .show(ui, |p| {
                    p.line(Line::new("v [m/s]", series(|s| Some(s.v_mps))));
                    p.line(Line::new("w [rad/s]", series(|s| Some(s.w_radps))));
                });
            Plot::new("zone")
                .legend(Legend::default())
                .height(height)
                .width(width)
                .include_y(0.0)
                .include_y(3.0)
                .show(ui, |p| {
                    p.line(Line::new(
                        "zone (0 intimate, 1 personal, 2 social, 3 public)",
                        series(|s| s.zone.map(f64::from)),
                    ));
                });
        });
    }
}

/// The running metrics.
#[derive(Default)]
pub struct MetricsPanel;

impl MetricsPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.heading("Metrics");
        let m = session.metrics();
        egui::Grid::new("metrics").striped(true).show(ui, |ui| {
            let mut row = |k: &str, v: String| {
                ui.label(k);
                ui.label(v);
                ui.end_row();
            };
            if let Some(f) = &m.following {
                row("min rho", format!("{:.3} m", f.min_rho_m));
                row(
                    "settled at",
                    f.settling_time_s
                        .map_or("not yet".into(), |t| format!("{t:.2} s")),
                );
                row(
                    "threshold zone",
                    format!(
                        "{:.2} s, {} entries",
                        f.threshold_zone_s, f.threshold_zone_entries
                    ),
                );
                row(
                    "intimate zone",
                    format!(
                        "{:.2} s, {} entries",
                        f.intimate_zone_s, f.intimate_zone_entries
                    ),
                );
            }
            let z = &m.target_zone_time;
            row(
                "zone time",
                format!(
                    "int {:.1} / pers {:.1} / soc {:.1} / pub {:.1} s",
                    z.intimate_s, z.personal_s, z.social_s, z.public_s
                ),
            );
            row("peak speed", format!("{:.2} m/s", m.motion.peak_speed_mps));
            row("path", format!("{:.2} m", m.motion.path_m));
            row("contacts", format!("{}", session.sim().contacts().total()));
        });
    }
}

/// The caption bar: the world's description and what to watch.
#[derive(Default)]
pub struct CaptionPanel;

impl CaptionPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, fps: f64) {
        let w = session.world();
        ui.horizontal_wrapped(|ui| {
            ui.strong(w.name());
            if !w.spec.description.is_empty() {
                ui.label(&w.spec.description);
            }
            ui.label(format!("- {}", what_to_watch(w)));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.label(format!("{fps:.0} fps"));
            });
        });
    }
}

/// All panels of the window.
pub struct Panels {
    /// Run controls.
    pub controls: ControlsPanel,
    /// Follower parameters.
    pub params: ParamsPanel,
    /// Layer toggles.
    pub layers: LayersPanel,
    /// Live plots.
    pub plots: PlotsPanel,
    /// Running metrics.
    pub metrics: MetricsPanel,
    /// The caption.
    pub caption: CaptionPanel,
    /// Whether only the caption is shown and the scene fills the rest of the window.
    pub hidden: bool,
}

/// Width of the left panel, points.
pub const LEFT_PANEL_W: f32 = 330.0;
/// Height of the bottom panel, points.
pub const BOTTOM_PANEL_H: f32 = 190.0;

impl Panels {
    /// Lays out the panels round the scene and returns the rect left for it, in points.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
        fps: f64,
        out: &mut PanelOutput,
    ) -> egui::Rect {
        let Self {
            controls,
            params,
            layers,
            plots,
            metrics,
            caption,
            hidden,
        } = self;
        egui::Panel::top("caption").show(ui, |ui| caption.ui(ui, session, fps));
        if *hidden {
            return ui.available_rect_before_wrap();
        }
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(LEFT_PANEL_W)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    controls.ui(ui, session, out);
                    ui.separator();
                    layers.ui(ui, session, out);
                    ui.separator();
                    params.ui(ui, session, out);
                    ui.separator();
                    metrics.ui(ui, session);
                });
            });
        egui::Panel::bottom("plots")
            .resizable(false)
            .exact_size(BOTTOM_PANEL_H)
            .show(ui, |ui| plots.ui(ui, session));
        ui.available_rect_before_wrap()
    }
}
