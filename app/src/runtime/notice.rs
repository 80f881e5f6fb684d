//! What the runtime tells the user: a line for the status bar, sent from the sim thread (or
//! the runtime's owner) through a channel the UI drains each frame.

use std::sync::mpsc::Sender;

/// Something the runtime wants the user to know (shown in the status line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Notice {
    /// Something worked.
    Info(String),
    /// Something failed (a file, a port, ...).
    Error(String),
}

/// The sending end of the notice channel. Nobody may be listening (headless without a UI):
/// a notice then goes nowhere.
#[derive(Clone, Debug)]
pub(crate) struct Notices(Sender<Notice>);

impl Notices {
    /// Notices into `sender`.
    pub(crate) fn new(sender: Sender<Notice>) -> Self {
        Notices(sender)
    }

    /// Sends a notice as it is.
    pub(crate) fn send(&self, notice: Notice) {
        let _ = self.0.send(notice);
    }

    /// Tells the user that something worked.
    pub(crate) fn info(&self, text: impl Into<String>) {
        self.send(Notice::Info(text.into()));
    }

    /// Tells the user that something failed, and logs it as a warning.
    pub(crate) fn error(&self, text: impl Into<String>) {
        let text = text.into();
        tracing::warn!("{text}");
        self.send(Notice::Error(text));
    }
}
