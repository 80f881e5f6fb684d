//! Long work off the UI thread: loading avatars and file dialogs, each on its own named
//! thread, reporting back through a channel the app drains every frame.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};

use pliant_avatar::Avatar;

use super::command::FilePurpose;
use crate::runtime::{AvatarLoadError, Slot, load_avatar};

/// Why a background job could not start.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The loader thread could not be started.
    #[error("cannot start loading: {0}")]
    StartLoading(std::io::Error),
    /// No desktop portal to show a file dialog.
    #[error(
        "No file dialog available: the desktop portal needs a D-Bus session. \
         Type the path instead, or drop the file on the window."
    )]
    NoPortal,
    /// The dialog's thread or runtime could not be started.
    #[error("cannot open a file dialog: {0}")]
    Dialog(std::io::Error),
}

/// A finished job.
pub enum JobResult {
    /// An avatar loaded (or failed to).
    Avatar {
        /// The slot it is for.
        slot: Slot,
        /// The file (`None` = built-in).
        path: Option<PathBuf>,
        /// The avatar or why it could not load.
        result: Result<Arc<Avatar>, AvatarLoadError>,
    },
    /// A file dialog closed.
    Picked {
        /// What the file is for.
        purpose: FilePurpose,
        /// The file, or `None` when cancelled.
        path: Option<PathBuf>,
    },
    /// A file dialog could not open.
    DialogFailed(JobError),
}

/// Starts jobs and collects their results.
pub struct Jobs {
    sender: Sender<JobResult>,
    receiver: Receiver<JobResult>,
    /// Slots with a load in flight.
    pub loading: [bool; 2],
    /// Whether a file dialog is open.
    pub dialog_open: bool,
    repaint: Option<egui::Context>,
}

impl Default for Jobs {
    fn default() -> Self {
        let (sender, receiver) = channel();
        Jobs {
            sender,
            receiver,
            loading: [false; 2],
            dialog_open: false,
            repaint: None,
        }
    }
}

impl Jobs {
    /// Lets finished jobs wake the UI.
    pub fn set_repaint(&mut self, ctx: &egui::Context) {
        self.repaint = Some(ctx.clone());
    }

    /// Loads an avatar on a thread.
    pub fn load_avatar(&mut self, slot: Slot, path: Option<PathBuf>) -> Result<(), JobError> {
        let sender = self.sender.clone();
        let repaint = self.repaint.clone();
        std::thread::Builder::new()
            .name("pliant-avatar-loader".into())
            .spawn(move || {
                let result = load_avatar(path.as_deref());
                let _ = sender.send(JobResult::Avatar { slot, path, result });
                if let Some(ctx) = repaint {
                    ctx.request_repaint();
                }
            })
            .map_err(JobError::StartLoading)?;
        if let Some(flag) = self.loading.get_mut(slot) {
            *flag = true;
        }
        Ok(())
    }

    /// Opens a file dialog (the xdg-desktop-portal on Linux) on a thread.
    pub fn pick_file(&mut self, purpose: FilePurpose) -> Result<(), JobError> {
        if self.dialog_open {
            return Ok(());
        }
        if cfg!(target_os = "linux") && std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_none() {
            return Err(JobError::NoPortal);
        }
        let sender = self.sender.clone();
        let repaint = self.repaint.clone();
        std::thread::Builder::new()
            .name("pliant-file-dialog".into())
            .spawn(move || {
                let message = match run_dialog(purpose) {
                    Ok(path) => JobResult::Picked { purpose, path },
                    Err(e) => JobResult::DialogFailed(e),
                };
                let _ = sender.send(message);
                if let Some(ctx) = repaint {
                    ctx.request_repaint();
                }
            })
            .map_err(JobError::Dialog)?;
        self.dialog_open = true;
        Ok(())
    }

    /// Finished jobs since the last call.
    pub fn drain(&mut self) -> Vec<JobResult> {
        let results: Vec<JobResult> = self.receiver.try_iter().collect();
        for result in &results {
            match result {
                JobResult::Avatar { slot, .. } => {
                    if let Some(flag) = self.loading.get_mut(*slot) {
                        *flag = false;
                    }
                }
                JobResult::Picked { .. } | JobResult::DialogFailed(_) => self.dialog_open = false,
            }
        }
        results
    }
}

/// The dialog itself; the portal backend is async, so it runs on a small tokio runtime.
fn run_dialog(purpose: FilePurpose) -> Result<Option<PathBuf>, JobError> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(JobError::Dialog)?;
    let dialog = rfd::AsyncFileDialog::new();
    let dialog = match purpose {
        FilePurpose::Avatar(_) => dialog
            .set_title("Open avatar")
            .add_filter("VRM / glTF", &["vrm", "glb", "gltf"]),
        FilePurpose::Bvh(_) => dialog.set_title("Play BVH").add_filter("BVH", &["bvh"]),
        FilePurpose::Recording(_) => dialog
            .set_title("Play recording")
            .add_filter("pliant recording", &["jsonl", "json"]),
        FilePurpose::RecordTo(_) => dialog
            .set_title("Record input to")
            .set_file_name("take.jsonl"),
        FilePurpose::ItemPicture | FilePurpose::Background => dialog
            .set_title("Choose a picture")
            .add_filter("Pictures", &["png", "jpg", "jpeg"]),
        FilePurpose::ItemSound => dialog
            .set_title("Choose a hit sound")
            .add_filter("Sounds", &["wav", "ogg"]),
    };
    let picked = runtime.block_on(async move {
        match purpose {
            FilePurpose::RecordTo(_) => dialog.save_file().await,
            _ => dialog.pick_file().await,
        }
    });
    Ok(picked.map(|handle| handle.path().to_path_buf()))
}
