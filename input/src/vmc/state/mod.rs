//! The receiver's frame state: what the VMC messages received so far say, in our world.
//!
//! Messages from any number of datagrams accumulate here (VirtualMotionCapture spreads one
//! frame's bones over several), so a frame is always "the latest value of everything".
//!
//! Anyone who can reach the port can send, so the state is bounded: at most
//! [`MAX_DEVICES`] devices, [`MAX_NAMED_VALUES`] blendshapes and buttons; devices, blendshapes
//! and buttons silent for [`EXPIRE_AFTER_S`] are forgotten; and a message does bounded work
//! (roles are only reassigned when a device without one appears while a role is free).

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};

use super::decode::{DeviceKind, MalformedError, VmcMessage, decode_datagram};
use super::mirror::transform_from_unity;
pub use super::roles::DeviceRoles;
use super::roles::{Role, RoleAssignment};
use super::unity_bones::bone_from_unity_name;
use crate::frame::{HandAnalog, Liveness, Tracker, TrackingFrame};

/// What one received datagram did, for counters and tests.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DatagramOutcome {
    /// VMC messages applied.
    pub applied: usize,
    /// OSC messages the datagram carried.
    pub messages: usize,
    /// Malformed units: 1 for an undecodable datagram, else one per bad message.
    pub malformed: usize,
}

/// Running totals of a receiver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct VmcCounters {
    /// Datagrams received.
    pub packets: u64,
    /// OSC messages received (in all datagrams that decoded).
    pub messages: u64,
    /// Undecodable datagrams plus messages with too few or mistyped arguments.
    pub malformed: u64,
    /// Messages with addresses we do not handle.
    pub ignored: u64,
    /// `/VMC/Ext/Bone/Pos` messages applied.
    pub bone_messages: u64,
    /// `/VMC/Ext/T` messages applied (≈ sender frames).
    pub time_messages: u64,
}

/// The sender's `/VMC/Ext/OK` status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PerformerStatus {
    /// Avatar loaded (1) or not (0).
    pub loaded: i32,
    /// Calibration state (3 = calibrated), V2.5+.
    pub calibration_state: Option<i32>,
    /// Calibration mode, V2.5+.
    pub calibration_mode: Option<i32>,
    /// Tracking status (1 ok), V2.7+.
    pub tracking_status: Option<i32>,
}

/// Most tracked devices kept at once (a full-body SteamVR setup has about a dozen).
pub const MAX_DEVICES: usize = 32;
/// Most blendshape names, and most button names, kept at once (ARKit has 52 blendshapes,
/// VRM presets 18).
pub const MAX_NAMED_VALUES: usize = 256;
/// A device, blendshape or button not heard of for this long is forgotten, seconds.
pub const EXPIRE_AFTER_S: f64 = 10.0;
/// How often silent entries are looked for, seconds.
const EXPIRY_SWEEP_S: f64 = 1.0;

#[derive(Clone, Debug, Default)]
struct DeviceState {
    kind: Option<DeviceKind>,
    pose: Option<RigidTransform>,
    local_pose: Option<RigidTransform>,
    last_seen: f64,
}

/// A named value with the time it was last set.
#[derive(Clone, Copy, Debug)]
struct Stamped<T> {
    value: T,
    at: f64,
}

/// Sets `name` in a capped map: a new name beyond the cap is dropped (returns `false`).
fn set_capped<T>(map: &mut BTreeMap<String, Stamped<T>>, name: String, value: T, at: f64) -> bool {
    if let Some(entry) = map.get_mut(&name) {
        *entry = Stamped { value, at };
        return true;
    }
    if map.len() >= MAX_NAMED_VALUES {
        return false;
    }
    map.insert(name, Stamped { value, at });
    true
}

impl DeviceState {
    /// The scaled pose when sent, else the raw `/Local` one.
    fn best_pose(&self) -> Option<RigidTransform> {
        self.pose.or(self.local_pose)
    }
}

/// Accumulated VMC state, fed datagram by datagram. Pure: no sockets, time passed in.
#[derive(Clone, Debug)]
pub struct VmcState {
    roles: RoleAssignment,
    counters: VmcCounters,
    root: Option<RigidTransform>,
    bones: [Option<RigidTransform>; HumanoidBone::COUNT],
    unknown_bones: u64,
    devices: BTreeMap<String, DeviceState>,
    left: HandAnalog,
    right: HandAnalog,
    buttons: BTreeMap<String, Stamped<bool>>,
    pending_blend: BTreeMap<String, Stamped<f32>>,
    blendshapes: BTreeMap<String, Stamped<f32>>,
    /// The time of the datagram being applied.
    now: f64,
    last_sweep: f64,
    /// Messages dropped because a cap was full.
    dropped: u64,
    status: Option<PerformerStatus>,
    sender_time: Option<f32>,
    last_valid_at: Option<f64>,
    last_error: Option<MalformedError>,
}

impl Default for VmcState {
    fn default() -> Self {
        Self {
            roles: RoleAssignment::new(DeviceRoles::default()),
            counters: VmcCounters::default(),
            root: None,
            bones: [None; HumanoidBone::COUNT],
            unknown_bones: 0,
            devices: BTreeMap::new(),
            left: HandAnalog::default(),
            right: HandAnalog::default(),
            buttons: BTreeMap::new(),
            pending_blend: BTreeMap::new(),
            blendshapes: BTreeMap::new(),
            now: 0.0,
            last_sweep: 0.0,
            dropped: 0,
            status: None,
            sender_time: None,
            last_valid_at: None,
            last_error: None,
        }
    }
}

impl VmcState {
    /// Empty state with automatic device roles.
    pub fn new() -> Self {
        Self::default()
    }

    /// Empty state with the given device roles.
    pub fn with_roles(roles: DeviceRoles) -> Self {
        Self {
            roles: RoleAssignment::new(roles),
            ..Self::default()
        }
    }

    /// Decodes one datagram received at `now` (seconds) and applies its messages.
    pub fn apply_datagram(&mut self, bytes: &[u8], now: f64) -> DatagramOutcome {
        self.counters.packets += 1;
        self.now = now;
        if (now - self.last_sweep).abs() >= EXPIRY_SWEEP_S {
            self.forget_silent(now);
        }
        let decoded = match decode_datagram(bytes) {
            Ok(d) => d,
            Err(e) => {
                tracing::trace!("dropped VMC datagram: {e}");
                self.counters.malformed += 1;
                self.last_error = Some(e);
                return DatagramOutcome {
                    malformed: 1,
                    ..DatagramOutcome::default()
                };
            }
        };
        self.counters.messages += decoded.osc_messages as u64;
        self.counters.ignored += decoded.ignored as u64;
        self.counters.malformed += decoded.malformed.len() as u64;
        if let Some(e) = decoded.malformed.last() {
            self.last_error = Some(e.clone());
        }
        let applied = decoded.messages.len();
        for message in decoded.messages {
            self.apply(message);
        }
        if applied > 0 {
            self.last_valid_at = Some(now);
        }
        DatagramOutcome {
            applied,
            messages: decoded.osc_messages,
            malformed: decoded.malformed.len(),
        }
    }

    /// Applies one decoded message.
    pub fn apply(&mut self, message: VmcMessage) {
        match message {
            VmcMessage::Root {
                position, rotation, ..
            } => self.root = Some(transform_from_unity(position, rotation)),
            VmcMessage::Bone {
                name,
                position,
                rotation,
            } => match bone_from_unity_name(&name) {
                Some(bone) => {
                    self.counters.bone_messages += 1;
                    self.bones[bone.index()] = Some(transform_from_unity(position, rotation));
                }
                None => self.unknown_bones += 1,
            },
            VmcMessage::Device {
                kind,
                local,
                serial,
                position,
                rotation,
            } => {
                if !self.devices.contains_key(&serial) && !self.make_room_for_device() {
                    self.dropped += 1;
                    return;
                }
                let now = self.now;
                let assigned = self.roles.is_assigned(&serial);
                let device = self.devices.entry(serial).or_default();
                let needs_role = !assigned && device.kind != Some(kind);
                device.kind = Some(kind);
                device.last_seen = now;
                let pose = Some(transform_from_unity(position, rotation));
                if local {
                    device.local_pose = pose;
                } else {
                    device.pose = pose;
                }
                // Roles stick once made, so only a device that is new (or changed kind)
                // can change them: re-running the rules for every message of every known
                // device made a flood of serials quadratic.
                if needs_role && self.roles.has_free_role() {
                    self.assign_roles();
                }
            }
            VmcMessage::Controller {
                active,
                name,
                is_left,
                is_axis,
                axis,
                ..
            } => self.apply_controller(active, &name, is_left, is_axis, axis),
            VmcMessage::BlendValue { name, value } => {
                if !set_capped(&mut self.pending_blend, name, value, self.now) {
                    self.dropped += 1;
                }
            }
            VmcMessage::BlendApply => {
                let pending = std::mem::take(&mut self.pending_blend);
                for (name, v) in pending {
                    if !set_capped(&mut self.blendshapes, name, v.value, self.now) {
                        self.dropped += 1;
                    }
                }
            }
            VmcMessage::Status {
                loaded,
                calibration_state,
                calibration_mode,
                tracking_status,
            } => {
                self.status = Some(PerformerStatus {
                    loaded,
                    calibration_state,
                    calibration_mode,
                    tracking_status,
                });
            }
            VmcMessage::Time(t) => {
                self.counters.time_messages += 1;
                self.sender_time = Some(t);
            }
        }
    }

    fn apply_controller(
        &mut self,
        active: i32,
        name: &str,
        is_left: bool,
        is_axis: bool,
        axis: Vec3,
    ) {
        let analog = if is_left {
            &mut self.left
        } else {
            &mut self.right
        };
        // Button names are not standardized: match SteamVR's vector1 actions partially.
        let lower = name.to_ascii_lowercase();
        if active == 2 && is_axis {
            let value = axis.x.clamp(0.0, 1.0);
            if lower.contains("trigger") {
                analog.trigger = Some(value);
            } else if lower.contains("grip") || lower.contains("squeeze") {
                analog.grip = Some(value);
            }
            return;
        }
        if active == 0 || active == 1 {
            let side = if is_left { "left" } else { "right" };
            if !set_capped(
                &mut self.buttons,
                format!("{side}:{name}"),
                active == 1,
                self.now,
            ) {
                self.dropped += 1;
            }
        }
    }

    /// Makes room for one more device: forgets the longest-silent device that plays no
    /// role, if the table is full. `false` when every slot is taken by a role.
    fn make_room_for_device(&mut self) -> bool {
        if self.devices.len() < MAX_DEVICES {
            return true;
        }
        let oldest = self
            .devices
            .iter()
            .filter(|(serial, _)| !self.roles.is_assigned(serial))
            .min_by(|a, b| a.1.last_seen.total_cmp(&b.1.last_seen))
            .map(|(serial, _)| serial.clone());
        match oldest {
            Some(serial) => {
                self.devices.remove(&serial);
                true
            }
            None => false,
        }
    }

    /// Forgets devices, blendshapes and buttons silent for [`EXPIRE_AFTER_S`].
    fn forget_silent(&mut self, now: f64) {
        self.last_sweep = now;
        let fresh = |at: f64| now - at < EXPIRE_AFTER_S;
        self.devices.retain(|_, d| fresh(d.last_seen));
        self.blendshapes.retain(|_, v| fresh(v.at));
        self.pending_blend.retain(|_, v| fresh(v.at));
        self.buttons.retain(|_, v| fresh(v.at));
    }

    /// Messages dropped because a cap (devices, blendshapes, buttons) was full.
    pub fn dropped_messages(&self) -> u64 {
        self.dropped
    }

    fn assign_roles(&mut self) {
        let devices: Vec<(String, DeviceKind, RigidTransform)> = self
            .devices
            .iter()
            .filter_map(|(serial, d)| Some((serial.clone(), d.kind?, d.best_pose()?)))
            .collect();
        self.roles.update(&devices);
    }

    fn device_with_role(&self, role: Role) -> Option<RigidTransform> {
        self.roles
            .serial_of(role)
            .and_then(|serial| self.devices.get(serial))
            .and_then(DeviceState::best_pose)
    }

    /// The running counters.
    pub fn counters(&self) -> VmcCounters {
        self.counters
    }

    /// The number of distinct humanoid bones seen so far.
    pub fn bones_seen(&self) -> usize {
        self.bones.iter().filter(|b| b.is_some()).count()
    }

    /// Bone messages whose name is not a Unity humanoid bone.
    pub fn unknown_bone_messages(&self) -> u64 {
        self.unknown_bones
    }

    /// The sender's last `/VMC/Ext/OK`.
    pub fn status(&self) -> Option<PerformerStatus> {
        self.status
    }

    /// The sender's last `/VMC/Ext/T`.
    pub fn sender_time(&self) -> Option<f32> {
        self.sender_time
    }

    /// The last malformed datagram's or message's error.
    pub fn last_error(&self) -> Option<&MalformedError> {
        self.last_error.as_ref()
    }

    /// Local transform of a bone as last received (our frame), if seen.
    pub fn bone_local(&self, bone: HumanoidBone) -> Option<RigidTransform> {
        self.bones[bone.index()]
    }

    /// When the last valid message arrived.
    pub fn last_valid_at(&self) -> Option<f64> {
        self.last_valid_at
    }

    /// Liveness at `now` with the given timeout.
    pub fn liveness(&self, now: f64, timeout: f64) -> Liveness {
        Liveness::from_last_seen(self.last_valid_at, now, timeout)
    }

    /// The full-body pose from the received bones: hips world = root ∘ hips local; other
    /// bones carry their local rotations (identity when never received). `None` before any
    /// bone arrived.
    pub fn body_pose(&self) -> Option<Pose> {
        if self.bones.iter().all(Option::is_none) {
            return None;
        }
        let root = self.root.unwrap_or(RigidTransform::IDENTITY);
        let mut rotations = [Quat::IDENTITY; HumanoidBone::COUNT];
        for (rotation, bone) in rotations.iter_mut().zip(&self.bones) {
            if let Some(local) = bone {
                *rotation = local.rotation;
            }
        }
        let hips = self.bones[HumanoidBone::Hips.index()].unwrap_or(RigidTransform::IDENTITY);
        let hips_in_world = root.mul(&hips);
        rotations[HumanoidBone::Hips.index()] = hips_in_world.rotation;
        Some(Pose {
            hips_position: hips_in_world.translation,
            rotations,
        })
    }

    /// The current frame, or `None` before anything valid arrived.
    pub fn frame(&self) -> Option<TrackingFrame> {
        let timestamp = self.last_valid_at?;
        let trackers = self
            .devices
            .iter()
            .filter(|(serial, d)| {
                d.kind == Some(DeviceKind::Tracker) && !self.roles.is_assigned(serial)
            })
            .filter_map(|(serial, d)| {
                Some(Tracker {
                    serial: serial.clone(),
                    role: self.roles.config.trackers.get(serial).copied(),
                    pose: d.best_pose()?,
                })
            })
            .collect();
        Some(TrackingFrame {
            timestamp,
            head: self.device_with_role(Role::Head),
            left_hand: self.device_with_role(Role::LeftHand),
            right_hand: self.device_with_role(Role::RightHand),
            trackers,
            body: self.body_pose(),
            left: self.left,
            right: self.right,
            buttons: self
                .buttons
                .iter()
                .map(|(k, v)| (k.clone(), v.value))
                .collect(),
            blendshapes: self
                .blendshapes
                .iter()
                .map(|(k, v)| (k.clone(), v.value))
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests;
