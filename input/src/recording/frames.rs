//! Tracking-frame recordings: JSON lines with a header (format in the module docs above).

use std::io::{BufRead, Write};

use crate::frame::{Liveness, TrackingFrame, TrackingSource};

use super::RecordingError;

/// Format name in the header line.
pub const FRAME_FORMAT: &str = "pliant-tracking-frames";
/// The version this build writes and reads.
pub const FRAME_VERSION: u32 = 1;

/// The first line of a frame recording.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameFileHeader {
    /// Always [`FRAME_FORMAT`].
    pub format: String,
    /// Format version.
    pub version: u32,
    /// What was recorded (`"VMC on 0.0.0.0:39539"`).
    pub source: String,
}

impl FrameFileHeader {
    /// A version-1 header for a source.
    pub fn new(source: impl Into<String>) -> Self {
        Self {
            format: FRAME_FORMAT.into(),
            version: FRAME_VERSION,
            source: source.into(),
        }
    }
}

/// Writes frames to a stream, one JSON line each.
pub struct FrameRecorder<W: Write> {
    out: W,
    frames: u64,
}

impl<W: Write> FrameRecorder<W> {
    /// Writes the header and returns the recorder.
    pub fn new(mut out: W, header: &FrameFileHeader) -> Result<Self, RecordingError> {
        serde_json::to_writer(&mut out, header).map_err(std::io::Error::from)?;
        out.write_all(b"\n")?;
        Ok(Self { out, frames: 0 })
    }

    /// Appends one frame. Non-finite frames are refused (JSON cannot carry NaN exactly).
    pub fn record(&mut self, frame: &TrackingFrame) -> Result<(), RecordingError> {
        if !frame.is_finite() {
            return Err(RecordingError::NonFinite {
                timestamp: frame.timestamp,
            });
        }
        serde_json::to_writer(&mut self.out, frame).map_err(std::io::Error::from)?;
        self.out.write_all(b"\n")?;
        self.frames += 1;
        Ok(())
    }

    /// Flushes and returns the stream and the number of frames written.
    pub fn finish(mut self) -> Result<(W, u64), RecordingError> {
        self.out.flush()?;
        Ok((self.out, self.frames))
    }
}

/// Reads a whole frame recording.
pub fn read_frames(
    input: impl BufRead,
) -> Result<(FrameFileHeader, Vec<TrackingFrame>), RecordingError> {
    let mut lines = input.lines();
    let first = lines
        .next()
        .transpose()?
        .ok_or_else(|| RecordingError::BadHeader {
            expected: FRAME_FORMAT,
            detail: "the file is empty".into(),
        })?;
    let header: FrameFileHeader =
        serde_json::from_str(&first).map_err(|e| RecordingError::BadHeader {
            expected: FRAME_FORMAT,
            detail: e.to_string(),
        })?;
    if header.format != FRAME_FORMAT {
        return Err(RecordingError::BadHeader {
            expected: FRAME_FORMAT,
            detail: format!("format is {:?}", header.format),
        });
    }
    if header.version != FRAME_VERSION {
        return Err(RecordingError::UnsupportedVersion {
            format: FRAME_FORMAT,
            found: header.version,
            supported: FRAME_VERSION,
        });
    }
    let mut frames = Vec::new();
    for (i, line) in lines.enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let frame = serde_json::from_str(&line).map_err(|e| RecordingError::BadFrame {
            line: i + 2,
            detail: e.to_string(),
        })?;
        frames.push(frame);
    }
    Ok((header, frames))
}

/// Replays recorded frames as a source: at playback time `now` (seconds since playback
/// start) it returns the last frame whose timestamp, relative to the first, is ≤ `now`.
pub struct FramePlayer {
    frames: Vec<TrackingFrame>,
    source: String,
    /// Wrap around at the end.
    pub looping: bool,
}

impl FramePlayer {
    /// A player over frames (sorted by timestamp as recorded).
    pub fn new(header: &FrameFileHeader, frames: Vec<TrackingFrame>) -> Self {
        Self {
            frames,
            source: header.source.clone(),
            looping: false,
        }
    }

    /// Recorded duration in seconds.
    pub fn duration(&self) -> f64 {
        match (self.frames.first(), self.frames.last()) {
            (Some(a), Some(b)) => b.timestamp - a.timestamp,
            _ => 0.0,
        }
    }

    /// The frame shown at playback time `t`, exactly as recorded.
    pub fn frame_at_time(&self, t: f64) -> Option<&TrackingFrame> {
        let start = self.frames.first()?.timestamp;
        let duration = self.duration();
        let t = if self.looping && duration > 0.0 {
            t.rem_euclid(duration)
        } else {
            t
        };
        let index = self.frames.partition_point(|f| f.timestamp - start <= t);
        self.frames.get(index.saturating_sub(1))
    }

    /// All frames.
    pub fn frames(&self) -> &[TrackingFrame] {
        &self.frames
    }
}

impl TrackingSource for FramePlayer {
    fn describe(&self) -> String {
        format!("recording of {}", self.source)
    }

    fn frame_at(&mut self, now: f64) -> Option<TrackingFrame> {
        self.frame_at_time(now).cloned()
    }

    fn liveness(&self, _now: f64) -> Liveness {
        if self.frames.is_empty() {
            Liveness::NeverSeen
        } else {
            Liveness::Live
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{Tracker, TrackerRole};
    use glam::{Quat, Vec3};
    use pliant_avatar::{RigidTransform, mannequin};
    use proptest::prelude::*;

    fn frame_from_bits(bits: &[u32], t: f64) -> TrackingFrame {
        let f = |i: usize| {
            let v = f32::from_bits(bits[i % bits.len()]);
            if v.is_finite() { v } else { 0.5 }
        };
        let transform = |k: usize| {
            RigidTransform::new(
                Vec3::new(f(k), f(k + 1), f(k + 2)),
                Quat::from_xyzw(f(k + 3), f(k + 4), f(k + 5), f(k + 6)),
            )
        };
        let skeleton = mannequin::skeleton();
        let mut body = skeleton.rest_pose();
        for (i, q) in body.rotations.iter_mut().enumerate() {
            *q = Quat::from_xyzw(f(i), f(i + 1), f(i + 2), f(i + 3));
        }
        body.hips_position = Vec3::new(f(7), f(8), -0.0);
        let mut frame = TrackingFrame {
            timestamp: t,
            head: Some(transform(0)),
            left_hand: Some(transform(7)),
            right_hand: None,
            trackers: vec![Tracker {
                serial: "LHR-ÄÖ \"quoted\"".into(),
                role: Some(TrackerRole::LeftFoot),
                pose: transform(3),
            }],
            body: Some(body),
            ..TrackingFrame::default()
        };
        frame.left.trigger = Some(f(9));
        frame.right.grip = Some(f(10));
        frame.buttons.insert("left:ClickTrigger".into(), true);
        frame.blendshapes.insert("Joy".into(), f(11));
        frame
    }

    fn round_trip(frames: &[TrackingFrame]) -> Vec<TrackingFrame> {
        let mut recorder =
            FrameRecorder::new(Vec::new(), &FrameFileHeader::new("test")).expect("header");
        for frame in frames {
            recorder.record(frame).expect("record");
        }
        let (bytes, n) = recorder.finish().expect("finish");
        assert_eq!(n as usize, frames.len());
        let (header, back) = read_frames(bytes.as_slice()).expect("read");
        assert_eq!(header, FrameFileHeader::new("test"));
        back
    }

    /// Compares every float by its bits (PartialEq would accept −0 == +0).
    fn same_bits(a: &TrackingFrame, b: &TrackingFrame) -> bool {
        let json_bits = |f: &TrackingFrame| {
            let mut bits = Vec::new();
            let t = |r: &RigidTransform, bits: &mut Vec<u32>| {
                bits.extend(r.translation.to_array().map(f32::to_bits));
                bits.extend(r.rotation.to_array().map(f32::to_bits));
            };
            for r in [f.head, f.left_hand, f.right_hand].iter().flatten() {
                t(r, &mut bits);
            }
            for tr in &f.trackers {
                t(&tr.pose, &mut bits);
            }
            if let Some(body) = &f.body {
                bits.extend(body.hips_position.to_array().map(f32::to_bits));
                for q in body.rotations {
                    bits.extend(q.to_array().map(f32::to_bits));
                }
            }
            bits.extend(
                [f.left.trigger, f.left.grip, f.right.trigger, f.right.grip]
                    .iter()
                    .flatten()
                    .map(|v| v.to_bits()),
            );
            bits.extend(f.blendshapes.values().map(|v| v.to_bits()));
            (f.timestamp.to_bits(), bits)
        };
        a == b && json_bits(a) == json_bits(b)
    }

    proptest! {
        #[test]
        fn frames_round_trip_bit_exactly(bits in prop::collection::vec(any::<u32>(), 16..64), t in any::<f64>()) {
            let t = if t.is_finite() { t } else { 1.0 };
            let frames = vec![frame_from_bits(&bits, t), TrackingFrame::default()];
            let back = round_trip(&frames);
            prop_assert_eq!(back.len(), 2);
            for (a, b) in frames.iter().zip(&back) {
                prop_assert!(same_bits(a, b));
            }
        }
    }

    #[test]
    fn non_finite_frames_are_refused_and_bad_files_are_errors() {
        let mut recorder =
            FrameRecorder::new(Vec::new(), &FrameFileHeader::new("x")).expect("header");
        let mut frame = TrackingFrame::default();
        frame.left.trigger = Some(f32::NAN);
        assert!(matches!(
            recorder.record(&frame),
            Err(RecordingError::NonFinite { .. })
        ));
        assert!(matches!(
            read_frames(&b""[..]),
            Err(RecordingError::BadHeader { .. })
        ));
        assert!(matches!(
            read_frames(
                &b"{\"format\":\"pliant-tracking-frames\",\"version\":9,\"source\":\"\"}\n"[..]
            ),
            Err(RecordingError::UnsupportedVersion { found: 9, .. })
        ));
        let bad = b"{\"format\":\"pliant-tracking-frames\",\"version\":1,\"source\":\"\"}\n{\"timestamp\":\n";
        assert!(matches!(
            read_frames(&bad[..]),
            Err(RecordingError::BadFrame { line: 2, .. })
        ));
    }

    #[test]
    fn player_follows_recorded_time_and_loops() {
        let frames: Vec<_> = (0..5)
            .map(|i| TrackingFrame {
                timestamp: 10.0 + f64::from(i) * 0.1,
                ..TrackingFrame::default()
            })
            .collect();
        let mut player = FramePlayer::new(&FrameFileHeader::new("x"), frames);
        assert_eq!(player.frame_at(0.25).map(|f| f.timestamp), Some(10.2));
        assert_eq!(
            player.frame_at(9.0).map(|f| f.timestamp),
            Some(10.4),
            "holds the end"
        );
        player.looping = true;
        assert!((player.frame_at(0.45).map(|f| f.timestamp).unwrap_or(0.0) - 10.0).abs() < 1e-9);
    }
}
