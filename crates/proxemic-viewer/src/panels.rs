//! The egui panels: each a small struct with a `ui` function that reads the [`Session`] and
//! pushes [`UiCommand`]s; nothing here changes the simulation directly.

use super::session::{
    Body, Check, Layer, Limit, Param, ResetTo, SPEED_RANGE, Session, Switch, UiCommand,
    lesson_files, what_to_watch,
};
use proxemic_core::world::ImpedanceSpec;
use proxemic_frame::{Camera, View};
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
            // In lesson mode the bar shows the lesson's caption for now.
            let caption = session
                .caption_index()
                .zip(session.lesson())
                .map(|(i, l)| l.lesson.spec().captions[i].text.as_str());
            ui.label(format!("- {}", caption.unwrap_or_else(|| what_to_watch(w))));
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.label(format!("{fps:.0} fps"));
            });
        });
    }
}

/// Lesson mode: the lesson picker always, and for a lesson its title, what to learn, the
/// caption with Previous/Next, the prediction point the run stopped at, the "try this" list
/// and the questions with their checks.
#[derive(Debug, Default)]
pub struct LessonPanel {
    /// Lesson files the picker lists (see [`lesson_files`]), sorted.
    pub lessons: Vec<PathBuf>,
}

/// Width of the lesson's side panel, points.
pub const LESSON_PANEL_W: f32 = 300.0;

impl LessonPanel {
    /// A panel whose picker lists the lessons found for the world at `world`.
    pub fn new(world: &Path) -> Self {
        Self {
            lessons: lesson_files(world),
        }
    }

    /// The lesson picker: a combo box of the lesson files.
    pub fn picker(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut PanelOutput) {
        if self.lessons.is_empty() {
            return;
        }
        let current = session.lesson().map(|l| l.lesson.world().file.clone());
        ui.horizontal(|ui| {
            ui.label("Lesson");
            egui::ComboBox::from_id_salt("lesson picker")
                .selected_text(current.as_deref().map_or("(none)".into(), file_name))
                .show_ui(ui, |ui| {
                    for l in &self.lessons {
                        let chosen = current.as_deref() == Some(l.as_path());
                        if ui.selectable_label(chosen, file_name(l)).clicked() {
                            out.commands.push(UiCommand::OpenLesson(l.clone()));
                        }
                    }
                });
        });
    }

    /// Draws the lesson's own panel (nothing when the session runs no lesson).
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session, out: &mut PanelOutput) {
        let Some(state) = session.lesson() else {
            return;
        };
        let spec = state.lesson.spec();
        ui.heading(&spec.title);
        if !spec.learn.is_empty() {
            ui.label(egui::RichText::new("What to learn").strong());
            for point in &spec.learn {
                ui.label(format!("- {point}"));
            }
        }
        ui.separator();
        let index = session.caption_index();
        let count = spec.captions.len();
        ui.label(
            egui::RichText::new(format!(
                "Caption {} of {count} (t = {:.2} s)",
                index.map_or(0, |i| i + 1),
                session.sim().time_s()
            ))
            .strong(),
        );
        if let Some(c) = index.map(|i| &spec.captions[i]) {
            ui.label(&c.text);
        }
        ui.horizontal(|ui| {
            if ui
                .add_enabled(index.is_some_and(|i| i > 0), egui::Button::new("Previous"))
                .clicked()
            {
                out.commands.push(UiCommand::PreviousCaption);
            }
            if ui
                .add_enabled(
                    index.map_or(count > 0, |i| i + 1 < count),
                    egui::Button::new("Next"),
                )
                .clicked()
            {
                out.commands.push(UiCommand::NextCaption);
            }
        });
        if let Some(p) = state.pending_pause.map(|i| &spec.pauses[i]) {
            ui.separator();
            ui.label(
                egui::RichText::new(format!("Predict (t = {:.1} s)", p.at_s))
                    .strong()
                    .color(egui::Color32::from_rgb(230, 159, 0)),
            );
            ui.label(&p.ask);
            if ui.button("Continue").clicked() {
                out.commands.push(UiCommand::ContinueFromPause);
            }
        }
        if !spec.try_this.is_empty() {
            ui.separator();
            ui.label(egui::RichText::new("Try this").strong());
            for (i, t) in spec.try_this.iter().enumerate() {
                let applied = state.applied_try == Some(i);
                if ui.selectable_label(applied, &t.text).clicked() && !applied {
                    out.commands.push(UiCommand::TryThis(i));
                }
            }
            if state.applied_try.is_some() && ui.button("Back to the lesson's world").clicked() {
                out.commands.push(UiCommand::LessonWorld);
            }
        }
        if !spec.questions.is_empty() {
            ui.separator();
            ui.label(egui::RichText::new("Questions").strong());
            for (i, q) in spec.questions.iter().enumerate() {
                ui.label(format!("{}. {}", i + 1, q.text));
                match &state.checks[i] {
                    None => {
                        if ui.button("Check").clicked() {
                            out.commands.push(UiCommand::CheckQuestion(i));
                        }
                    }
                    Some(Check::Running(_)) => {
                        ui.horizontal(|ui| {
                            ui.spinner();
                            ui.label("running the question's world...");
                        });
                    }
                    Some(Check::Done(Ok(e))) => {
                        let (mark, colour) = if e.agrees {
                            ("agrees", egui::Color32::from_rgb(0, 158, 115))
                        } else {
                            ("differs", egui::Color32::from_rgb(213, 94, 0))
                        };
                        ui.label(
                            egui::RichText::new(format!(
                                "measured: {} ({}); the lesson says {}: {mark}",
                                e.measured_answer, e.measured, e.stated_answer
                            ))
                            .color(colour),
                        );
                        if !q.explain.is_empty() {
                            ui.label(egui::RichText::new(&q.explain).italics());
                        }
                    }
                    Some(Check::Done(Err(why))) => {
                        ui.label(
                            egui::RichText::new(why).color(egui::Color32::from_rgb(200, 40, 40)),
                        );
                        if ui.button("Check again").clicked() {
                            out.commands.push(UiCommand::CheckQuestion(i));
                        }
                    }
                }
            }
        }
    }
}

/// The user's camera on top of the fit to the scene area: a pan and a zoom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeCamera {
    /// How far the view centre is moved from the fitted one, world metres.
    pub pan_in_world_m: [f64; 2],
    /// Zoom factor over the fitted scale (1 shows the whole arena).
    pub zoom: f64,
}

impl Default for FreeCamera {
    fn default() -> Self {
        Self {
            pan_in_world_m: [0.0, 0.0],
            zoom: 1.0,
        }
    }
}

/// Zoom limits over the fitted scale.
pub const ZOOM_RANGE: (f64, f64) = (0.2, 20.0);

impl FreeCamera {
    /// `fit` (a [`Camera::Fixed`], as [`camera_for_rect`](crate::window::camera_for_rect)
    /// gives) panned and zoomed; other cameras are returned as they are.
    pub fn apply(&self, fit: Camera) -> Camera {
        match fit {
            Camera::Fixed {
                center_in_world_m: c,
                px_per_m,
            } => Camera::Fixed {
                center_in_world_m: [c[0] + self.pan_in_world_m[0], c[1] + self.pan_in_world_m[1]],
                px_per_m: px_per_m * self.zoom,
            },
            other => other,
        }
    }

    /// Pans by a pointer drag of `delta_px` (pixels, y down) in `view`: the world follows the
    /// pointer.
    pub fn pan_by_px(&mut self, view: &View, delta_px: [f64; 2]) {
        self.pan_in_world_m[0] -= delta_px[0] / view.px_per_m;
        self.pan_in_world_m[1] += delta_px[1] / view.px_per_m;
    }

    /// Zooms `view` by `factor` (clamped to [`ZOOM_RANGE`]) keeping the world point under
    /// `at_px` where it is on the screen.
    pub fn zoom_at(&mut self, view: &View, at_px: [f64; 2], factor: f64) {
        let zoom = (self.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
        let w = view.world_from_px(at_px);
        let px_per_m = view.px_per_m * zoom / self.zoom;
        // The centre that puts w at at_px at the new scale.
        let half = [view.size_px[0] as f64 / 2.0, view.size_px[1] as f64 / 2.0];
        let center = [
            w[0] - (at_px[0] - half[0]) / px_per_m,
            w[1] + (at_px[1] - half[1]) / px_per_m,
        ];
        self.pan_in_world_m[0] += center[0] - view.center_in_world_m[0];
        self.pan_in_world_m[1] += center[1] - view.center_in_world_m[1];
        self.zoom = zoom;
    }
}

/// The scene area: drag a body to move it, drag the background to pan, the wheel zooms,
/// right-click adds an obstacle (or deletes the one under the pointer, as Delete does), and
/// hovering a body shows its id, speed and distance to the target.
#[derive(Default)]
pub struct ScenePanel {
    /// The user's pan and zoom.
    pub camera: FreeCamera,
    /// The view the scene was last drawn with (physical pixels), for picking; set by the
    /// window each frame.
    pub view: Option<View>,
    /// The body being dragged and its centre's offset from the pointer, world metres.
    grabbed: Option<(Body, [f64; 2])>,
    /// Where the last move put the grabbed body, so a still pointer sends no command.
    last_move: Option<[f64; 2]>,
}

impl ScenePanel {
    /// Handles the pointer over `rect` (points), the area the scene is drawn in.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        rect: egui::Rect,
        session: &Session,
        new_obstacle_radius_m: f64,
        out: &mut PanelOutput,
    ) {
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let Some(view) = self.view else {
            return;
        };
        let ppp = ui.ctx().pixels_per_point() as f64;
        let px = |p: egui::Pos2| [p.x as f64 * ppp, p.y as f64 * ppp];
        let world = |p: egui::Pos2| view.world_from_px(px(p));
        if response.drag_started_by(egui::PointerButton::Primary) {
            let origin = ui.input(|i| i.pointer.press_origin());
            self.grabbed = origin.and_then(|o| {
                let at = world(o);
                let body = session.body_at(at)?;
                let c = session.body_position_in_world_m(body)?;
                Some((body, [c[0] - at[0], c[1] - at[1]]))
            });
            self.last_move = None;
        }
        if response.dragged_by(egui::PointerButton::Primary)
            && let (Some((body, offset)), Some(p)) = (self.grabbed, response.interact_pointer_pos())
        {
            let at = world(p);
            let to = [at[0] + offset[0], at[1] + offset[1]];
            if self.last_move != Some(to) {
                out.commands.push(UiCommand::MoveBody(body, to));
                self.last_move = Some(to);
            }
        } else if response.dragged() {
            let d = response.drag_delta();
            self.camera
                .pan_by_px(&view, [d.x as f64 * ppp, d.y as f64 * ppp]);
        }
        if response.drag_stopped() {
            self.grabbed = None;
        }
        let hovered = response.hover_pos().map(|p| (p, session.body_at(world(p))));
        if let Some((p, _)) = hovered {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
            if scroll != 0.0 {
                // About 1.65x per notch of 100 points.
                self.camera.zoom_at(&view, px(p), (scroll / 200.0).exp());
            }
        }
        if response.secondary_clicked()
            && let Some(p) = response.interact_pointer_pos()
        {
            match session.body_at(world(p)) {
                Some(Body::Obstacle(i)) => out.commands.push(UiCommand::RemoveObstacle(i)),
                Some(_) => {}
                None => out.commands.push(UiCommand::AddObstacle {
                    center_in_world_m: world(p),
                    radius_m: new_obstacle_radius_m,
                }),
            }
        }
        if let Some((_, Some(Body::Obstacle(i)))) = hovered
            && ui.input(|i| i.key_pressed(egui::Key::Delete))
        {
            out.commands.push(UiCommand::RemoveObstacle(i));
        }
        if let Some((_, Some(body))) = hovered {
            ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
            if self.grabbed.is_none()
                && let Some(info) = session.body_info(body)
            {
                response.on_hover_ui_at_pointer(|ui| {
                    ui.strong(&info.id);
                    ui.label(format!("speed {:.2} m/s", info.speed_mps));
                    match info.distance_to_target_m {
                        Some(d) => ui.label(format!("{d:.2} m to the target")),
                        None => ui.label("no distance to a target"),
                    };
                });
            }
        }
    }
}

/// Layout edits: the radius of new obstacles, "save world as", and the camera reset.
pub struct EditPanel {
    /// Radius of obstacles that right-click adds, m.
    pub new_obstacle_radius_m: f64,
    /// The file "save world as" writes.
    pub save_path: String,
}

impl Default for EditPanel {
    fn default() -> Self {
        Self {
            new_obstacle_radius_m: 0.3,
            save_path: "edited_world.toml".into(),
        }
    }
}

impl EditPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &mut ScenePanel, out: &mut PanelOutput) {
        ui.heading("Edit");
        ui.label(
            "Drag people, robots and obstacles (the run restarts from the new layout); drag \
             the background to pan, wheel to zoom; right-click adds an obstacle, right-click \
             or Delete on one removes it; hover a body for its id, speed and distance.",
        );
        ui.add(
            egui::Slider::new(&mut self.new_obstacle_radius_m, 0.05..=1.5)
                .text("new obstacle radius [m]"),
        );
        ui.horizontal(|ui| {
            let button_px = 96.0;
            ui.add(
                egui::TextEdit::singleline(&mut self.save_path)
                    .desired_width((ui.available_width() - button_px).max(40.0)),
            );
            if ui.button("Save world as").clicked() && !self.save_path.trim().is_empty() {
                out.commands
                    .push(UiCommand::SaveWorldAs(PathBuf::from(self.save_path.trim())));
            }
        });
        if ui.button("Reset view").clicked() {
            scene.camera = FreeCamera::default();
        }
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
    /// Layout edits and "save world as".
    pub edit: EditPanel,
    /// The scene area's pointer handling and camera.
    pub scene: ScenePanel,
    /// The lesson picker and, in lesson mode, the lesson's side panel.
    pub lesson: LessonPanel,
    /// Whether only the caption is shown and the scene fills the rest of the window.
    pub hidden: bool,
}

/// Width of the left panel, points.
pub const LEFT_PANEL_W: f32 = 330.0;
/// Height of the bottom panel, points.
pub const BOTTOM_PANEL_H: f32 = 190.0;

impl Panels {
    /// The panels with `controls` and `lesson` as given and every other panel in its default
    /// state; `hidden` shows only the caption.
    pub fn new(controls: ControlsPanel, lesson: LessonPanel, hidden: bool) -> Self {
        Self {
            controls,
            params: Default::default(),
            layers: Default::default(),
            plots: Default::default(),
            metrics: Default::default(),
            caption: Default::default(),
            edit: Default::default(),
            scene: Default::default(),
            lesson,
            hidden,
        }
    }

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
            edit,
            scene,
            lesson,
            hidden,
        } = self;
        egui::Panel::top("caption").show(ui, |ui| caption.ui(ui, session, fps));
        if *hidden {
            let rect = ui.available_rect_before_wrap();
            scene.ui(ui, rect, session, edit.new_obstacle_radius_m, out);
            return rect;
        }
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(LEFT_PANEL_W)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    controls.ui(ui, session, out);
                    lesson.picker(ui, session, out);
                    ui.separator();
                    layers.ui(ui, session, out);
                    ui.separator();
                    edit.ui(ui, scene, out);
                    ui.separator();
                    params.ui(ui, session, out);
                    ui.separator();
                    metrics.ui(ui, session);
                });
            });
        // The lesson panel takes its own side panel, before the bottom one, so the scene
        // keeps the rest.
        if session.lesson().is_some() {
            egui::Panel::right("lesson")
                .resizable(false)
                .exact_size(LESSON_PANEL_W)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical()
                        .id_salt("lesson scroll")
                        .show(ui, |ui| lesson.ui(ui, session, out));
                });
        }
        egui::Panel::bottom("plots")
            .resizable(false)
            .exact_size(BOTTOM_PANEL_H)
            .show(ui, |ui| plots.ui(ui, session));
        let rect = ui.available_rect_before_wrap();
        scene.ui(ui, rect, session, edit.new_obstacle_radius_m, out);
        rect
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view_of(camera: &FreeCamera, fit: Camera, size_px: [u32; 2]) -> View {
        let Camera::Fixed {
            center_in_world_m,
            px_per_m,
        } = camera.apply(fit)
        else {
            unreachable!("a fixed camera stays fixed")
        };
        View {
            center_in_world_m,
            px_per_m,
            size_px,
        }
    }

    #[test]
    fn zooming_keeps_the_point_under_the_pointer_and_panning_follows_the_drag() {
        let fit = Camera::Fixed {
            center_in_world_m: [12.5, 6.0],
            px_per_m: 40.0,
        };
        let size = [1280, 800];
        let mut cam = FreeCamera::default();
        let at_px = [900.0, 250.0];
        let before = view_of(&cam, fit, size).world_from_px(at_px);
        cam.zoom_at(&view_of(&cam, fit, size), at_px, 2.5);
        let view = view_of(&cam, fit, size);
        assert_eq!(view.px_per_m, 100.0);
        let after = view.world_from_px(at_px);
        for k in 0..2 {
            assert!(
                (after[k] - before[k]).abs() < 1e-9,
                "{before:?} -> {after:?}"
            );
        }
        // A drag of (+50, +20) px carries the world point under the pointer along with it.
        let grabbed = view.world_from_px([400.0, 400.0]);
        cam.pan_by_px(&view, [50.0, 20.0]);
        let moved = view_of(&cam, fit, size).px_from_world(grabbed);
        assert!((moved[0] - 450.0).abs() < 1e-9 && (moved[1] - 420.0).abs() < 1e-9);
        // Zoom stays within its range however far the wheel turns.
        cam.zoom_at(&view, at_px, 1e6);
        assert_eq!(cam.zoom, ZOOM_RANGE.1);
    }

    /// Where text containing `needle` is visible (inside its clip rect), in points.
    fn visible_text(shapes: &[egui::epaint::ClippedShape], needle: &str) -> Option<egui::Rect> {
        fn walk(shape: &egui::Shape, clip: egui::Rect, needle: &str) -> Option<egui::Rect> {
            match shape {
                egui::Shape::Text(t) if t.galley.text().contains(needle) => {
                    let r = t.visual_bounding_rect().intersect(clip);
                    r.is_positive().then_some(r)
                }
                egui::Shape::Vec(v) => v.iter().find_map(|s| walk(s, clip, needle)),
                _ => None,
            }
        }
        shapes
            .iter()
            .find_map(|c| walk(&c.shape, c.clip_rect, needle))
    }

    #[test]
    fn the_left_panel_scrolls_to_its_last_slider_at_1280x800() {
        let world = proxemic_core::world::World::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../worlds/s_curve.toml"
        ))
        .unwrap();
        let session = Session::new(world);
        let dir = tempfile::tempdir().unwrap();
        let mut panels = Panels::new(
            ControlsPanel::new(dir.path(), Path::new("shot.png")),
            Default::default(),
            false,
        );
        let ctx = egui::Context::default();
        let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0));
        let over_left = egui::pos2(LEFT_PANEL_W / 2.0, 500.0);
        let mut frame = |i: usize, wheel: bool| {
            let mut events = vec![egui::Event::PointerMoved(over_left)];
            if wheel {
                events.push(egui::Event::MouseWheel {
                    unit: egui::MouseWheelUnit::Point,
                    delta: egui::vec2(0.0, -200.0),
                    phase: egui::TouchPhase::Move,
                    source: egui::MouseWheelSource::Unknown,
                    modifiers: Default::default(),
                });
            }
            let raw = egui::RawInput {
                screen_rect: Some(screen),
                time: Some(i as f64 / 60.0),
                events,
                ..Default::default()
            };
            let mut out = PanelOutput::default();
            let mut full = ctx.run_ui(raw, |ui| {
                panels.ui(ui, &session, 60.0, &mut out);
            });
            // Nothing draws here, so the font atlas's updates are dropped on purpose.
            full.textures_delta.clear();
            full.shapes
        };
        // The last limit slider is below the fold at first...
        let last = "|w'| <=";
        let first = frame(0, false);
        assert_eq!(visible_text(&first, last), None);
        // ...and the wheel over the panel brings it into view, inside the window.
        let mut shapes = first;
        for i in 1..240 {
            shapes = frame(i, i < 60);
        }
        let r = visible_text(&shapes, last).expect("the last slider is shown after scrolling");
        assert!(r.max.y <= screen.max.y && r.min.x < LEFT_PANEL_W, "{r:?}");
    }
}
