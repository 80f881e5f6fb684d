//! Recording a slot's live input: every new frame written to a pliant recording file (the
//! input crate's frame format), which a file source plays back later.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use pliant_input::TrackingFrame;
use pliant_input::recording::RecordingError;
use pliant_input::recording::frames::{FrameFileHeader, FrameRecorder};

/// Why recording could not start or finish.
#[derive(Debug, thiserror::Error)]
pub(crate) enum RecordError {
    /// The file could not be created.
    #[error("cannot create {}: {source}", path.display())]
    Create {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The header could not be written.
    #[error("cannot record to {}: {source}", path.display())]
    Start {
        /// The file.
        path: std::path::PathBuf,
        /// The recorder's reason.
        source: RecordingError,
    },
    /// The last frames could not be written.
    #[error(transparent)]
    Finish(RecordingError),
}

/// The recorder of one slot, while it records.
#[derive(Default)]
pub(crate) struct InputRecorder {
    file: Option<FrameRecorder<BufWriter<File>>>,
}

impl InputRecorder {
    /// Starts recording to `path`, the header naming the `source`.
    pub(crate) fn start(&mut self, path: &Path, source: String) -> Result<(), RecordError> {
        let file = File::create(path).map_err(|source| RecordError::Create {
            path: path.to_owned(),
            source,
        })?;
        let header = FrameFileHeader::new(source);
        let recorder = FrameRecorder::new(BufWriter::new(file), &header).map_err(|source| {
            RecordError::Start {
                path: path.to_owned(),
                source,
            }
        })?;
        self.file = Some(recorder);
        Ok(())
    }

    /// Writes a frame; a write that fails stops the recording (with a warning).
    pub(crate) fn record(&mut self, frame: &TrackingFrame) {
        if let Some(recorder) = &mut self.file
            && let Err(e) = recorder.record(frame)
        {
            tracing::warn!("recording stopped: {e}");
            self.file = None;
        }
    }

    /// Stops recording; returns the number of frames written (0 when none was running).
    pub(crate) fn stop(&mut self) -> Result<u64, RecordError> {
        match self.file.take() {
            Some(recorder) => recorder
                .finish()
                .map(|(_, frames)| frames)
                .map_err(RecordError::Finish),
            None => Ok(0),
        }
    }

    /// Whether frames are being written.
    pub(crate) fn is_recording(&self) -> bool {
        self.file.is_some()
    }
}
