//! The viewer's commands: every change the user can make, as data, so a session replays.

use super::edit::Body;
use proxemic_core::sim::people::KeyboardInput;
use std::path::PathBuf;

/// A numeric parameter of the impedance follower (or of the run) that a slider sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// rho_d, m.
    RhoD,
    /// Impedance inertia i, kg.
    Inertia,
    /// Impedance damping b, N s/m.
    Damping,
    /// Impedance stiffness k, N/m.
    Stiffness,
    /// Repulsion at contact gamma, N.
    Gamma,
    /// Repulsion exponent n.
    Exponent,
    /// Compensator gain K_w, 1/s.
    HeadingGain,
    /// Compensator threshold delta along x, m.
    DeltaX,
    /// Compensator threshold delta along y, m.
    DeltaY,
    /// Avoidance gain k0, rad/s^2 per rad.
    K0,
    /// Avoidance angular decay c1, 1/rad.
    C1,
    /// Avoidance distance decay c2, 1/m.
    C2,
    /// Safe distance d_s, m.
    SafeDistance,
    /// Control rate, Hz (a run setting; takes effect at the next restart).
    ControlHz,
}

/// An optional limit of the impedance follower's commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// |v|, m/s.
    Speed,
    /// |w|, rad/s.
    TurnRate,
    /// |v'|, m/s^2.
    Accel,
    /// |w'|, rad/s^2.
    AngularAccel,
}

/// A part of the impedance follower that can be switched off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Switch {
    /// The social repulsion (3)-(4).
    Repulsion,
    /// The heading compensator (13)-(14).
    Compensator,
    /// The behavioural-dynamics avoidance (15)-(17).
    Avoidance,
}

/// A layer of the scene the viewer can hide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// The target's zones and proxemic rings.
    Zones,
    /// The interaction force arrow.
    Forces,
    /// The lidar's beams and clustered obstacles.
    Lidar,
    /// Fading paths.
    Traces,
    /// The follower's desired position X_d.
    DesiredPosition,
    /// Text labels and the legend.
    Labels,
    /// The line-of-sight tracker's view (worlds with `line_of_sight`).
    Perception,
}

/// What "reset parameters" goes back to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResetTo {
    /// The values of the loaded world file.
    World,
    /// The paper's Table I (every part on, no limits) at the world's control rate.
    Paper,
}

/// Every change the user can make, applied between physics steps by [`Session::apply`](super::Session::apply).
#[derive(Debug, Clone, PartialEq)]
pub enum UiCommand {
    /// Stop stepping.
    Pause,
    /// Step in real time (times the speed factor).
    Resume,
    /// One physics step while paused.
    Step,
    /// Simulated seconds per real second, clamped to [`SPEED_RANGE`](super::SPEED_RANGE).
    SetSpeed(f64),
    /// Start the world again at t = 0 with the current parameters.
    Restart,
    /// Load a world file; a broken one leaves the old world running and sets the error.
    LoadWorld(PathBuf),
    /// Set a parameter (see [`Param`] for units); restarts when nothing has been simulated yet.
    SetParam(Param, f64),
    /// Set or lift (`None`) a command limit.
    SetLimit(Limit, Option<f64>),
    /// Switch a part of the follower on or off.
    SetSwitch(Switch, bool),
    /// Reset every follower parameter.
    ResetParams(ResetTo),
    /// What the keyboard asks of the keyboard-driven person now.
    KeyInput(KeyboardInput),
    /// Switch the target's driver to the keyboard.
    TakeOverTarget,
    /// Show or hide a layer.
    SetLayer(Layer, bool),
    /// Record the session from now on into this folder (trace.csv; summary.json at the stop).
    StartRecording(PathBuf),
    /// Finish the recording.
    StopRecording,
    /// Show robot `i`'s metrics, plots, lidar and X_d (0 is `[robot]`).
    SelectRobot(usize),
    /// Drag a body so that it starts at this point, world metres (a person's route moves
    /// with it); the run restarts at t = 0 from the edited layout.
    MoveBody(Body, [f64; 2]),
    /// Add a circular obstacle: centre in world metres, radius in metres; restarts the run.
    AddObstacle {
        /// Centre, world metres.
        center_in_world_m: [f64; 2],
        /// Radius, m.
        radius_m: f64,
    },
    /// Delete `arena.obstacles[i]` (later ones move down one index); restarts the run.
    RemoveObstacle(usize),
    /// Write the session's world (layout edits and parameters) as a world file.
    SaveWorldAs(PathBuf),
    /// Open a lesson file (a world with `[lesson]`) in lesson mode; restarts at t = 0.
    OpenLesson(PathBuf),
    /// Jump to the lesson's next caption: restart and run to its time.
    NextCaption,
    /// Jump to the lesson's previous caption (from the first: the first again).
    PreviousCaption,
    /// Leave the prediction point the run stopped at and play on.
    ContinueFromPause,
    /// Apply the lesson's "try this" change number `i` and restart from the changed world.
    TryThis(usize),
    /// Undo a "try this": the lesson's own world again, from t = 0.
    LessonWorld,
    /// Run question `i`'s world headless (in the background) and show the measured answer.
    CheckQuestion(usize),
}
