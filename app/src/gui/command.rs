//! What the control window's panels and hotkeys ask for. Everything that changes the
//! simulation is a [`Command`] for the runtime; the rest (file dialogs, windows, settings)
//! is handled by the app itself. Both are applied at the end of the frame, in
//! `PliantApp::run_command`.

use std::path::PathBuf;

use crate::api::UserItemSpec;
use crate::runtime::{CollabChoice, Command, Slot};

/// Which file a dialog picks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilePurpose {
    /// An avatar for a slot.
    Avatar(Slot),
    /// A BVH file as a slot's source.
    Bvh(Slot),
    /// A recording as a slot's source.
    Recording(Slot),
    /// Where to record a slot's input.
    RecordTo(Slot),
    /// A picture for a user gift item.
    ItemPicture,
    /// The stream background picture.
    Background,
    /// A hit sound (WAV/OGG) for the item the gift button drops.
    ItemSound,
}

/// A request from the control window.
#[must_use = "a UI command does nothing until the app runs it"]
#[derive(Clone, Debug)]
pub enum UiCommand {
    /// Change the simulation.
    Runtime(Command),
    /// Load an avatar file into a slot (`None` = the built-in one), off the UI thread.
    LoadAvatar(Slot, Option<PathBuf>),
    /// Open a file dialog.
    PickFile(FilePurpose),
    /// Drop the configured gift (the button and the hotkey).
    DropGift,
    /// Fire a named trigger of the catalogue.
    FireTrigger(String),
    /// Add a user gift item from a picture.
    AddUserItem(UserItemSpec),
    /// Open or close the stream window.
    ShowStreamWindow(bool),
    /// The stream settings changed (resolution, background, meter).
    StreamSettingsChanged,
    /// Restart the gift API with the current settings.
    RestartApi,
    /// Settings changed; save them soon.
    SaveSettings,
    /// Use this stream camera.
    SetCamera(crate::settings::CameraShot),
    /// Switch to a saved camera slot (0-based; an empty slot is ignored).
    RecallCameraSlot(usize),
    /// Save the current camera in a slot (0-based).
    StoreCameraSlot(usize),
    /// Host or join a two-PC collab (the link opens here, then goes to the sim thread).
    StartCollab {
        /// Host or join.
        choice: CollabChoice,
        /// The token to require (host) or present (guest).
        token: Option<String>,
    },
}

impl From<Command> for UiCommand {
    fn from(command: Command) -> Self {
        UiCommand::Runtime(command)
    }
}
