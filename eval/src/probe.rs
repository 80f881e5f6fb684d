//! The library side of `pliant probe`: listen to VMC for a while, or inspect a BVH file, and
//! report what arrived as serde-serializable structs with a human-readable `Display`.

use std::fmt;
use std::net::SocketAddr;
use std::path::Path;
use std::time::{Duration, Instant};

use pliant_avatar::{RigidTransform, mannequin};

use pliant_input::bvh::{Bvh, BvhError, RetargetError, RetargetOptions, retarget};
use pliant_input::vmc::{VmcError, VmcReceiver, VmcReceiverConfig};

/// A pose as the probe prints it: `{"p":[x,y,z],"q":[x,y,z,w]}` in our world.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProbePose {
    /// Position, metres.
    pub p: [f32; 3],
    /// Rotation quaternion `x, y, z, w`.
    pub q: [f32; 4],
}

impl From<RigidTransform> for ProbePose {
    fn from(t: RigidTransform) -> Self {
        Self {
            p: t.translation.to_array(),
            q: t.rotation.to_array(),
        }
    }
}

impl fmt::Display for ProbePose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [x, y, z] = self.p;
        let [qx, qy, qz, qw] = self.q;
        write!(
            f,
            "p = ({x:+.3}, {y:+.3}, {z:+.3}) m, q = ({qx:+.3}, {qy:+.3}, {qz:+.3}, {qw:+.3})"
        )
    }
}

/// What `pliant probe vmc` saw.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VmcProbeReport {
    /// Datagrams received.
    pub packets: u64,
    /// OSC messages in them.
    pub messages: u64,
    /// Undecodable datagrams plus messages with bad arguments.
    pub malformed: u64,
    /// Distinct humanoid bones received.
    pub bones_seen: usize,
    /// Last head pose, if any.
    pub head: Option<ProbePose>,
    /// Last left-hand pose, if any.
    pub left_hand: Option<ProbePose>,
    /// Last right-hand pose, if any.
    pub right_hand: Option<ProbePose>,
    /// Last left trigger value, if any.
    pub trigger_left: Option<f32>,
    /// Last right trigger value, if any.
    pub trigger_right: Option<f32>,
}

fn optional<T: fmt::Display>(value: &Option<T>) -> String {
    value
        .as_ref()
        .map_or_else(|| "never seen".to_owned(), T::to_string)
}

impl fmt::Display for VmcProbeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "packets:       {}", self.packets)?;
        writeln!(f, "messages:      {}", self.messages)?;
        writeln!(f, "malformed:     {}", self.malformed)?;
        writeln!(f, "bones seen:    {}", self.bones_seen)?;
        writeln!(f, "head:          {}", optional(&self.head))?;
        writeln!(f, "left hand:     {}", optional(&self.left_hand))?;
        writeln!(f, "right hand:    {}", optional(&self.right_hand))?;
        writeln!(f, "trigger left:  {}", optional(&self.trigger_left))?;
        write!(f, "trigger right: {}", optional(&self.trigger_right))
    }
}

/// Listens for VMC on `port` (all interfaces) for `seconds` and reports what arrived.
pub fn vmc(port: u16, seconds: f64) -> Result<VmcProbeReport, VmcError> {
    vmc_on(VmcReceiverConfig::on_port(port).bind, seconds)
}

/// [`vmc`] on an explicit address (tests use loopback).
pub fn vmc_on(bind: SocketAddr, seconds: f64) -> Result<VmcProbeReport, VmcError> {
    let receiver = VmcReceiver::start(VmcReceiverConfig {
        bind,
        ..VmcReceiverConfig::default()
    })?;
    let wait = Duration::try_from_secs_f64(seconds.max(0.0)).unwrap_or(Duration::ZERO);
    let deadline = Instant::now() + wait;
    while let Some(left) = deadline.checked_duration_since(Instant::now()) {
        std::thread::sleep(left.min(Duration::from_millis(50)));
    }
    let report = report_from(&receiver);
    receiver.stop();
    Ok(report)
}

/// The report for a running receiver's current state.
pub fn report_from(receiver: &VmcReceiver) -> VmcProbeReport {
    let counters = receiver.counters();
    let frame = receiver.frame();
    VmcProbeReport {
        packets: counters.packets,
        messages: counters.messages,
        malformed: counters.malformed,
        bones_seen: receiver.with_state(|s| s.bones_seen()),
        head: frame.as_ref().and_then(|f| f.head).map(ProbePose::from),
        left_hand: frame
            .as_ref()
            .and_then(|f| f.left_hand)
            .map(ProbePose::from),
        right_hand: frame
            .as_ref()
            .and_then(|f| f.right_hand)
            .map(ProbePose::from),
        trigger_left: frame.as_ref().and_then(|f| f.left.trigger),
        trigger_right: frame.as_ref().and_then(|f| f.right.trigger),
    }
}

/// What `pliant probe bvh` found.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BvhProbeReport {
    /// Frames in the file.
    pub frames: usize,
    /// Frames per second.
    pub fps: f32,
    /// Joints (end sites not counted).
    pub joints: usize,
    /// Humanoid bones mapped (VRM 1.0 names).
    pub mapped_bones: Vec<String>,
    /// Joints that map to no bone.
    pub unmapped: Vec<String>,
    /// Height (vertical extent of joints and end sites) of the first frame, metres, after
    /// the unit scale.
    pub height_m: f32,
    /// Metres per file unit used (detected unless given).
    pub unit_scale: f32,
}

impl fmt::Display for BvhProbeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "frames:       {}", self.frames)?;
        writeln!(f, "fps:          {:.3}", self.fps)?;
        writeln!(f, "joints:       {}", self.joints)?;
        writeln!(f, "unit scale:   {} m per unit", self.unit_scale)?;
        writeln!(f, "height:       {:.3} m (first frame)", self.height_m)?;
        writeln!(
            f,
            "mapped bones: {} ({})",
            self.mapped_bones.len(),
            self.mapped_bones.join(", ")
        )?;
        write!(
            f,
            "unmapped:     {} ({})",
            self.unmapped.len(),
            self.unmapped.join(", ")
        )
    }
}

/// Why `probe bvh` failed.
#[derive(Debug, thiserror::Error)]
pub enum BvhProbeError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is not valid BVH.
    #[error("{path}: {source}")]
    Parse {
        /// The file.
        path: String,
        /// What is wrong.
        source: BvhError,
    },
    /// The clip cannot be retargeted.
    #[error("{path}: {source}")]
    Retarget {
        /// The file.
        path: String,
        /// Why.
        source: RetargetError,
    },
}

/// Parses and retargets a BVH file onto the default avatar and reports on it; `scale` is
/// metres per file unit (`None` = detect).
pub fn bvh(path: &Path, scale: Option<f32>) -> Result<BvhProbeReport, BvhProbeError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| BvhProbeError::Read {
        path: shown.clone(),
        source,
    })?;
    let file = Bvh::parse(&text).map_err(|source| BvhProbeError::Parse {
        path: shown.clone(),
        source,
    })?;
    let clip = retarget(
        &file,
        &mannequin::skeleton(),
        RetargetOptions {
            unit_scale: scale,
            ..RetargetOptions::default()
        },
    )
    .map_err(|source| BvhProbeError::Retarget {
        path: shown,
        source,
    })?;
    Ok(BvhProbeReport {
        frames: file.frame_count(),
        fps: file.fps(),
        joints: file.joints.len(),
        mapped_bones: clip
            .mapping
            .bones
            .iter()
            .map(|(b, _)| b.vrm1_name().to_owned())
            .collect(),
        unmapped: clip.mapping.unmapped.clone(),
        height_m: file.height(Some(0), clip.unit_scale),
        unit_scale: clip.unit_scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_serialize_with_the_documented_keys() {
        let report = VmcProbeReport {
            packets: 3,
            messages: 10,
            malformed: 1,
            bones_seen: 2,
            head: Some(ProbePose {
                p: [0.0, 1.5, 0.0],
                q: [0.0, 0.0, 0.0, 1.0],
            }),
            left_hand: None,
            right_hand: None,
            trigger_left: Some(0.5),
            trigger_right: None,
        };
        let json = serde_json::to_value(&report).expect("json");
        assert_eq!(json["head"]["p"][1], 1.5);
        assert_eq!(json["head"]["q"][3], 1.0);
        assert!(json["left_hand"].is_null() && json["trigger_right"].is_null());
        for key in [
            "packets",
            "messages",
            "malformed",
            "bones_seen",
            "trigger_left",
        ] {
            assert!(json.get(key).is_some(), "{key}");
        }
        let text = report.to_string();
        assert!(
            text.contains("left hand:     never seen") && text.contains("malformed:     1"),
            "{text}"
        );
    }

    #[test]
    fn vmc_probe_on_a_quiet_port_reports_nothing() {
        let report = vmc_on(SocketAddr::from(([127, 0, 0, 1], 0)), 0.1).expect("binds");
        assert_eq!(
            (report.packets, report.bones_seen, report.head),
            (0, 0, None)
        );
    }

    #[test]
    fn bvh_probe_errors_name_the_file() {
        let missing = bvh(Path::new("/nonexistent/x.bvh"), None).expect_err("missing");
        assert!(missing.to_string().contains("/nonexistent/x.bvh"));
    }
}
