//! The one command type every surface becomes: control-window panels, hotkeys, the command
//! line and gift API requests. The sim thread applies them in one place
//! (`SimLoop::apply`), between steps.

use std::path::PathBuf;
use std::sync::Arc;

use pliant_avatar::Avatar;
use pliant_scenes::SceneId;
use pliant_sim::{Controller, SimConfig};

use crate::api::{ApiCommand, AvatarControl, ExpressionOrder, SceneOrder, ThrowOrder};
use crate::settings::SourceSetting;
use pliant_input::collab::CollabLink;

/// Which avatar slot a command is about: 0 = the first performer, 1 = the second.
pub type Slot = usize;

/// A playback action on a file source (BVH or recording).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Playback {
    /// Resume.
    Play,
    /// Pause (the avatar holds the frame).
    Pause,
    /// Jump to this many seconds from the start.
    Seek(f64),
    /// Loop at the end, or hold the last frame.
    Loop(bool),
}

/// The paper's falling-object scene (§4.2, 9): what falls on the head.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FallingObject {
    /// The 10 kg weight.
    Weight10Kg,
    /// A 1 kg ball.
    Ball1Kg,
    /// A 3 kg cube.
    Cube3Kg,
}

/// Something to change in the running simulation.
#[must_use = "a command does nothing until the runtime applies it"]
#[derive(Clone, Debug)]
pub enum Command {
    /// Sets a slot's controller (in compare mode the ONEWAY twin stays ONEWAY).
    SetController(Slot, Controller),
    /// Switches slot 0 between PLIANT and ONEWAY (the hotkey).
    ToggleMethod,
    /// Shows ONEWAY beside the chosen method, on the same motion.
    SetCompare(bool),
    /// Sets a slot's k_stiff (clamped to 1..9); turns trigger control off for it.
    SetKStiff(Slot, f32),
    /// Changes a slot's k_stiff by this much (hotkeys).
    NudgeKStiff(Slot, f32),
    /// Lets the input's trigger drive k_stiff (or not).
    SetKFromTrigger(Slot, bool),
    /// Rebuilds a slot's body with new physics parameters.
    SetPhysics(Slot, Box<SimConfig>),
    /// Puts an avatar (already loaded, off the UI thread) in a slot; `None` path = built-in.
    SetAvatar {
        /// The slot (1 adds the second performer).
        slot: Slot,
        /// The avatar.
        avatar: Arc<Avatar>,
        /// Where it came from.
        path: Option<PathBuf>,
    },
    /// Removes the second performer.
    RemoveSecondAvatar,
    /// Changes a slot's motion source (files are read on the sim thread's side, errors
    /// come back as notices).
    SetSource(Slot, SourceSetting),
    /// Controls a file source.
    Playback(Slot, Playback),
    /// Scales the avatar's input to the performer from the current (T-pose) sample.
    Calibrate(Slot),
    /// Starts recording a slot's live input frames to a file.
    StartRecording(Slot, PathBuf),
    /// Stops recording.
    StopRecording(Slot),
    /// Throws gifts (from the app's own button: the runtime's cap applies).
    Throw(ThrowOrder),
    /// A request from the gift API.
    Api(ApiCommand),
    /// Removes every gift and cancels queued throws.
    ClearGifts,
    /// Sets the global cap on live gift objects.
    SetObjectCap(u32),
    /// Plays the falling-object scene on every avatar.
    DropObject(FallingObject),
    /// The Scenes panel's shove: a heavy, soft cube (20 kg, 0.3 m) thrown at 4 m/s into
    /// the subject's chest from the front, from half a metre away — a push the balance
    /// takes by stepping. The subject is the scene's subject while a scene plays, else the
    /// first performer's body.
    Shove,
    /// Plays one of the paper's two-avatar scenes (§4.2) with the scripted partner in
    /// slot 1 (replaces the stage until [`Command::StopScene`]).
    PlayScene(ScenePreset),
    /// Stops the playing scene and puts the usual stage back.
    StopScene,
    /// Starts (`Some`) or stops the VMC sender.
    SetVmcOutput(Option<crate::settings::VmcOutTarget>),
    /// Hosts or joins a collab over this started link (replacing any running one).
    StartCollab(Arc<CollabLink>),
    /// Ends the collab.
    StopCollab,
    /// Turns automatic blinking on or off.
    SetAutoBlink(bool),
    /// Toggles a held expression (hotkeys), by VRM 1.0 name.
    ToggleExpression(Slot, String),
    /// Shows an expression for a while, or until the next one (the control API).
    SetExpression(Slot, ExpressionOrder),
    /// Stops the sim thread.
    Shutdown,
    /// Makes the sim thread panic, so tests can check that the supervisor restarts it.
    /// Nothing in the app sends it.
    #[doc(hidden)]
    CrashForTest,
}

impl Command {
    /// The commands one control API request becomes: k_stiff, controller, expression.
    pub fn from_avatar_control(control: AvatarControl) -> Vec<Command> {
        let slot = control.index;
        let k = control.k_stiff.map(|k| Command::SetKStiff(slot, k));
        let method = control.method.map(|m| Command::SetController(slot, m));
        let expression = control.expression.map(|e| Command::SetExpression(slot, e));
        k.into_iter().chain(method).chain(expression).collect()
    }

    /// The command a scene request through the API becomes: play the preset (as the
    /// Scenes panel would) or stop.
    pub fn from_scene_order(order: SceneOrder) -> Command {
        match order {
            SceneOrder::Play(play) => Command::PlayScene(ScenePreset {
                scene: play.scene,
                subject_k_stiff: play.subject_k_stiff,
                subject: if play.performer {
                    SubjectMotion::Performer
                } else {
                    SubjectMotion::Scripted
                },
                looping: play.looping,
            }),
            SceneOrder::Stop => Command::StopScene,
        }
    }
}

/// Who moves the subject (slot 0) while a preset plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SubjectMotion {
    /// The scene's own script (the whole scene plays by itself).
    #[default]
    Scripted,
    /// The performer's live input (or whatever source slot 0 has).
    Performer,
}

/// A scene to play.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenePreset {
    /// Which scene.
    pub scene: SceneId,
    /// The subject's k_stiff at the start (1..9; the slaps are shown relaxed and braced).
    pub subject_k_stiff: f32,
    /// Who moves the subject.
    pub subject: SubjectMotion,
    /// Start over at the end.
    pub looping: bool,
}

impl ScenePreset {
    /// `scene` with its first k_stiff, scripted subject, looping.
    pub fn new(scene: SceneId) -> Self {
        Self {
            scene,
            subject_k_stiff: scene.subject_k_stiffs().first().copied().unwrap_or(1.0),
            subject: SubjectMotion::Scripted,
            looping: true,
        }
    }
}
