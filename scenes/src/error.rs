//! Why a scene could not be played.

/// Why a scene event or step could not be applied to the world.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The simulation refused the setup (avatar, gift, spring).
    #[error("simulation: {0}")]
    Sim(#[from] pliant_sim::SimError),
    /// The avatar lacks a bone the scene uses.
    #[error("the avatar has no {0} bone")]
    MissingBone(pliant_avatar::HumanoidBone),
}
