//! A slot's motion source: a scripted demo motion (through IK), VMC from another app, a HID
//! gamepad or headset ([`hid`]), a BVH file or a pliant recording (both with
//! play/pause/scrub/loop), or standing still. Live sources receive on their own threads (the
//! input crate's); file sources are read here, on the sim thread, which only indexes frames
//! already in memory.

pub(crate) mod hid;
#[cfg(test)]
pub(crate) mod replay;

use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use pliant_avatar::Skeleton;
use pliant_ik::ThreePointTargets;
use pliant_ik::motions::Motion;
use pliant_input::bvh::{Bvh, BvhError, BvhPlayer, RetargetError, RetargetOptions, retarget};
use pliant_input::recording::RecordingError;
use pliant_input::recording::frames::{FramePlayer, read_frames};
use pliant_input::vmc::{VmcError, VmcReceiver, VmcReceiverConfig};
use pliant_input::{Liveness, SourceClock, TrackingFrame, TrackingSource};

use self::hid::{HidMotion, HidOpenError};
use super::command::Playback;
use super::snapshot::PlaybackView;
use crate::settings::SourceSetting;
use pliant_input::collab::CollabLink;

/// Why a source could not open, as a sentence for the status line.
#[derive(Debug, thiserror::Error)]
pub(crate) enum SourceError {
    /// The VMC port could not be bound.
    #[error("cannot listen for VMC on port {port}: {source}")]
    Vmc {
        /// The port.
        port: u16,
        /// The receiver's reason.
        source: VmcError,
    },
    /// The HID device is missing or cannot be read.
    #[error(transparent)]
    Hid(#[from] HidOpenError),
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A file could not be opened.
    #[error("cannot open {}: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The BVH text does not parse.
    #[error("{} is not a usable BVH: {source}", path.display())]
    Bvh {
        /// The file.
        path: PathBuf,
        /// The parser's reason.
        source: BvhError,
    },
    /// The BVH skeleton does not map onto the avatar.
    #[error("cannot retarget {}: {source}", path.display())]
    Retarget {
        /// The file.
        path: PathBuf,
        /// The retargeter's reason.
        source: RetargetError,
    },
    /// The file is not a recording.
    #[error("{} is not a pliant recording: {source}", path.display())]
    Recording {
        /// The file.
        path: PathBuf,
        /// The reader's reason.
        source: RecordingError,
    },
    /// The recording has no frames.
    #[error("{} holds no frames", path.display())]
    Empty {
        /// The file.
        path: PathBuf,
    },
}

/// What a source gives for one step.
#[derive(Clone, Debug)]
pub(crate) enum Sample {
    /// Head and hand targets for IK, avatar-local, from a scripted motion.
    Targets(Box<ThreePointTargets>),
    /// A frame from a device or a file (IK'd when it has no body).
    Frame(Box<TrackingFrame>),
}

/// A file being played.
pub(crate) struct FilePlayback {
    kind: FileKind,
    position_s: f64,
    duration_s: f64,
    playing: bool,
    looping: bool,
    last_now: Option<f64>,
}

enum FileKind {
    Bvh(Box<BvhPlayer>),
    Recording(FramePlayer),
}

/// A slot's source.
pub(crate) enum InputSource {
    /// A scripted motion, looped, timed from `started_s`.
    Scripted { motion: Motion, started_s: f64 },
    /// The VMC receiver (its own socket thread).
    Vmc(Box<VmcReceiver>),
    /// A HID device around a standing pose (its own reading thread).
    Hid(Box<HidMotion>),
    /// A BVH file or recording.
    File(FilePlayback),
    /// Rest pose.
    Idle,
    /// The guest's performer of a collab this pliant hosts (the link's own thread).
    Collab(Arc<CollabLink>),
}

impl InputSource {
    /// Opens the source a setting names, for `skeleton`; errors are readable sentences.
    pub(crate) fn open(
        setting: &SourceSetting,
        skeleton: &Skeleton,
        clock: SourceClock,
        now_s: f64,
    ) -> Result<InputSource, SourceError> {
        match setting {
            SourceSetting::Scripted { motion } => Ok(InputSource::Scripted {
                motion: *motion,
                started_s: now_s,
            }),
            SourceSetting::Vmc { port, lan } => {
                let defaults = if *lan {
                    VmcReceiverConfig::lan(*port)
                } else {
                    VmcReceiverConfig::on_port(*port)
                };
                let config = VmcReceiverConfig { clock, ..defaults };
                VmcReceiver::start(config)
                    .map(|r| InputSource::Vmc(Box::new(r)))
                    .map_err(|source| SourceError::Vmc {
                        port: *port,
                        source,
                    })
            }
            SourceSetting::Hid {
                path,
                vendor_id,
                product_id,
            } => Ok(InputSource::Hid(Box::new(HidMotion::open(
                path,
                *vendor_id,
                *product_id,
                skeleton,
                clock,
            )?))),
            SourceSetting::Bvh { path } => open_bvh(path, skeleton),
            SourceSetting::Recording { path } => open_recording(path),
            SourceSetting::Idle => Ok(InputSource::Idle),
        }
    }

    /// A short description for the Input panel.
    pub(crate) fn describe(&self) -> String {
        match self {
            InputSource::Scripted { motion, .. } => format!("scripted {}", motion.name()),
            InputSource::Vmc(r) => r.describe(),
            InputSource::Hid(h) => h.describe(),
            InputSource::File(f) => match &f.kind {
                FileKind::Bvh(p) => p.describe(),
                FileKind::Recording(p) => p.describe(),
            },
            InputSource::Idle => "idle (rest pose)".into(),
            InputSource::Collab(link) => {
                let status = link.status();
                match (status.peer, status.connected) {
                    (Some(peer), true) => {
                        format!("collab guest {:?} at {peer}", link.peer_name())
                    }
                    _ => format!(
                        "collab: waiting for a guest on {}",
                        link.local_addr()
                            .map_or_else(|| "?".into(), |a| a.to_string())
                    ),
                }
            }
        }
    }

    /// Whether this is a collab guest's performer.
    pub(crate) fn is_collab(&self) -> bool {
        matches!(self, InputSource::Collab(_))
    }

    /// Whether data is arriving.
    pub(crate) fn liveness(&self, now_s: f64) -> Liveness {
        match self {
            InputSource::Vmc(r) => r.liveness(now_s),
            InputSource::Hid(h) => h.liveness(now_s),
            InputSource::Collab(link) => Liveness::from_last_seen(
                link.performer().0.map(|p| p.arrived_s),
                now_s,
                pliant_input::LOST_AFTER_S,
            ),
            _ => Liveness::Live,
        }
    }

    /// Datagrams (VMC) or reports (HID) received so far, for the packets/s display.
    pub(crate) fn packet_count(&self) -> Option<u64> {
        match self {
            InputSource::Vmc(r) => Some(r.counters().packets),
            InputSource::Hid(h) => Some(h.report_count()),
            InputSource::Collab(link) => Some(link.performer().1),
            _ => None,
        }
    }

    /// Playback state of a file source.
    pub(crate) fn playback(&self) -> Option<PlaybackView> {
        match self {
            InputSource::File(f) => Some(PlaybackView {
                position_s: f.position_s,
                duration_s: f.duration_s,
                playing: f.playing,
                looping: f.looping,
            }),
            _ => None,
        }
    }

    /// The file playback, to control it.
    pub(crate) fn playback_mut(&mut self) -> Option<&mut FilePlayback> {
        match self {
            InputSource::File(f) => Some(f),
            _ => None,
        }
    }

    /// The sample at `now_s` (source clock) for `skeleton`, or `None` when nothing has
    /// arrived (the avatar then keeps its last target).
    pub(crate) fn sample(&mut self, skeleton: &Skeleton, now_s: f64) -> Option<Sample> {
        match self {
            InputSource::Scripted { motion, started_s } => {
                let duration = motion.duration_s().max(1e-3);
                let t = (now_s - *started_s).rem_euclid(duration);
                Some(Sample::Targets(Box::new(motion.targets(skeleton, t))))
            }
            InputSource::Vmc(r) => r.frame_at(now_s).map(|f| Sample::Frame(Box::new(f))),
            InputSource::Hid(h) => h.frame().map(|f| Sample::Frame(Box::new(f))),
            InputSource::File(f) => f.frame(now_s).map(|f| Sample::Frame(Box::new(f))),
            InputSource::Idle => Some(Sample::Targets(Box::new(ThreePointTargets::rest(skeleton)))),
            InputSource::Collab(link) => link.performer().0.map(|p| {
                Sample::Frame(Box::new(TrackingFrame {
                    timestamp: p.arrived_s,
                    body: Some(p.pose),
                    ..TrackingFrame::default()
                }))
            }),
        }
    }
}

impl FilePlayback {
    fn new(kind: FileKind, duration_s: f64) -> Self {
        FilePlayback {
            kind,
            position_s: 0.0,
            duration_s: if duration_s.is_finite() {
                duration_s.max(0.0)
            } else {
                0.0
            },
            playing: true,
            looping: true,
            last_now: None,
        }
    }

    /// Applies a playback action.
    pub(crate) fn control(&mut self, action: Playback) {
        match action {
            Playback::Play => self.playing = true,
            Playback::Pause => self.playing = false,
            Playback::Seek(t) if t.is_finite() => self.position_s = t.clamp(0.0, self.duration_s),
            Playback::Seek(_) => {}
            Playback::Loop(looping) => self.looping = looping,
        }
    }

    fn advance(&mut self, now_s: f64) {
        if let Some(last) = self.last_now
            && self.playing
        {
            let next = self.position_s + (now_s - last).max(0.0);
            self.position_s = if next <= self.duration_s || self.duration_s <= 0.0 {
                next.min(self.duration_s.max(0.0))
            } else if self.looping {
                next.rem_euclid(self.duration_s)
            } else {
                self.duration_s
            };
        }
        self.last_now = Some(now_s);
    }

    /// The frame at the playback position, stamped `now_s` (it "arrives" as it plays).
    fn frame(&mut self, now_s: f64) -> Option<TrackingFrame> {
        self.advance(now_s);
        let mut frame = match &mut self.kind {
            FileKind::Bvh(player) => {
                player.seek(self.position_s);
                player.current_frame(now_s)?
            }
            FileKind::Recording(player) => player.frame_at_time(self.position_s)?.clone(),
        };
        frame.timestamp = now_s;
        Some(frame)
    }
}

fn open_bvh(path: &Path, skeleton: &Skeleton) -> Result<InputSource, SourceError> {
    let path_buf = || path.to_owned();
    let text = std::fs::read_to_string(path).map_err(|source| SourceError::Read {
        path: path_buf(),
        source,
    })?;
    let bvh = Bvh::parse(&text).map_err(|source| SourceError::Bvh {
        path: path_buf(),
        source,
    })?;
    let clip = retarget(&bvh, skeleton, RetargetOptions::default()).map_err(|source| {
        SourceError::Retarget {
            path: path_buf(),
            source,
        }
    })?;
    let duration = clip.duration();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut player = BvhPlayer::new(clip, skeleton.clone(), name);
    // The playback position is ours; the player only indexes frames.
    player.looping = false;
    player.pause();
    Ok(InputSource::File(FilePlayback::new(
        FileKind::Bvh(Box::new(player)),
        duration,
    )))
}

fn open_recording(path: &Path) -> Result<InputSource, SourceError> {
    let file = std::fs::File::open(path).map_err(|source| SourceError::Open {
        path: path.to_owned(),
        source,
    })?;
    let (header, frames) =
        read_frames(BufReader::new(file)).map_err(|source| SourceError::Recording {
            path: path.to_owned(),
            source,
        })?;
    if frames.is_empty() {
        return Err(SourceError::Empty {
            path: path.to_owned(),
        });
    }
    let player = FramePlayer::new(&header, frames);
    let duration = player.duration();
    Ok(InputSource::File(FilePlayback::new(
        FileKind::Recording(player),
        duration,
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripted_motion_loops_and_bad_files_are_messages() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let clock = SourceClock::start();
        let setting = SourceSetting::Scripted {
            motion: Motion::Wave,
        };
        let mut source = InputSource::open(&setting, &skeleton, clock, 0.0).expect("opens");
        let period = Motion::Wave.duration_s();
        let a = source.sample(&skeleton, 0.3);
        let b = source.sample(&skeleton, 0.3 + period);
        match (a, b) {
            (Some(Sample::Targets(a)), Some(Sample::Targets(b))) => {
                assert!((a.right_hand.translation - b.right_hand.translation).length() < 1e-4);
            }
            other => panic!("expected targets, got {other:?}"),
        }
        let missing = SourceSetting::Bvh {
            path: "/nonexistent/take.bvh".into(),
        };
        let err = InputSource::open(&missing, &skeleton, clock, 0.0)
            .err()
            .expect("a missing file fails")
            .to_string();
        assert!(err.contains("cannot read"), "{err}");
    }

    #[test]
    fn playback_pauses_seeks_and_loops() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let pose = skeleton.rest_pose();
        let clip = pliant_input::bvh::RetargetedClip {
            frames: vec![pose.clone(); 10],
            frame_time: 0.1,
            unit_scale: 1.0,
            height_ratio: 1.0,
            floor_shift: 0.0,
            mapping: pliant_input::bvh::JointMapping {
                scheme: pliant_input::bvh::NamingScheme::MotionBuilder,
                bones: Vec::new(),
                unmapped: Vec::new(),
            },
        };
        let player = BvhPlayer::new(clip, skeleton.clone(), "test");
        let mut playback = FilePlayback::new(FileKind::Bvh(Box::new(player)), 1.0);
        assert!(playback.frame(0.0).is_some());
        playback.frame(0.4);
        assert!((playback.position_s - 0.4).abs() < 1e-9);
        playback.control(Playback::Pause);
        playback.frame(0.9);
        assert!((playback.position_s - 0.4).abs() < 1e-9, "paused");
        playback.control(Playback::Play);
        playback.frame(1.6);
        assert!((playback.position_s - 0.1).abs() < 1e-9, "looped");
        playback.control(Playback::Loop(false));
        playback.frame(3.0);
        assert!((playback.position_s - 1.0).abs() < 1e-9, "held at the end");
        playback.control(Playback::Seek(0.25));
        assert!((playback.position_s - 0.25).abs() < 1e-9);
    }
}
