//! Scene presets through the control API: `POST /api/scene` and `/ws` `scene` messages
//! start one of the live Scenes panel's presets (the paper's §4.2 scenes from
//! `pliant-scenes`) or stop the one playing. A checked request (see `scene_request`)
//! becomes one [`ApiCommand::Scene`](super::ApiCommand) the sim thread applies between
//! steps.

use pliant_scenes::SceneId;
use serde_json::{Value, json};

/// A preset to play, as the Scenes panel starts one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenePlay {
    /// Which scene.
    pub scene: SceneId,
    /// The subject's k_stiff at the start (1..9).
    pub subject_k_stiff: f32,
    /// Whether the performer's live motion moves the subject (else the scene's script).
    pub performer: bool,
    /// Start over at the end.
    pub looping: bool,
}

/// Start a preset, or stop the one playing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SceneOrder {
    /// Play this preset (it replaces one already playing).
    Play(ScenePlay),
    /// Stop the playing preset and put the usual stage back.
    Stop,
}

impl SceneOrder {
    /// What was asked for, as the reply shows it.
    pub fn applied(&self) -> Value {
        match self {
            SceneOrder::Play(play) => json!({
                "scene": play.scene.name(),
                "k_stiff": play.subject_k_stiff,
                "subject": if play.performer { "performer" } else { "scripted" },
                "loop": play.looping,
            }),
            SceneOrder::Stop => json!({ "scene": null }),
        }
    }
}
