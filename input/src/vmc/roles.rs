//! Which tracked device is the head, the left hand and the right hand: explicit serials
//! first, then automatic rules that stick once made.

use std::collections::BTreeMap;

use glam::Vec3;
use pliant_avatar::RigidTransform;

use super::decode::DeviceKind;
use crate::frame::TrackerRole;

/// Which device serial plays which part; anything unset is assigned automatically.
///
/// Automatic rules: the head is the first HMD seen. A controller whose serial contains
/// "left" or "right" (any case) takes that hand; otherwise, once two controllers have been
/// seen, the one further along the head's left axis (+X of the head, our world) becomes the
/// left hand. Assignments stick while the receiver runs. Trackers get a role only from `trackers`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DeviceRoles {
    /// Serial of the head device.
    pub head: Option<String>,
    /// Serial of the left-hand device.
    pub left_hand: Option<String>,
    /// Serial of the right-hand device.
    pub right_hand: Option<String>,
    /// Roles of extra trackers by serial.
    pub trackers: BTreeMap<String, TrackerRole>,
}

/// A part a device can play.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    Head,
    LeftHand,
    RightHand,
}

/// The configured roles plus the assignments made so far.
#[derive(Clone, Debug, Default)]
pub(crate) struct RoleAssignment {
    pub(crate) config: DeviceRoles,
    assigned: BTreeMap<String, Role>,
}

impl RoleAssignment {
    pub(crate) fn new(config: DeviceRoles) -> Self {
        let mut assigned = BTreeMap::new();
        let explicit = [
            (Role::Head, &config.head),
            (Role::LeftHand, &config.left_hand),
            (Role::RightHand, &config.right_hand),
        ];
        for (role, serial) in explicit {
            if let Some(serial) = serial {
                assigned.insert(serial.clone(), role);
            }
        }
        Self { config, assigned }
    }

    pub(crate) fn serial_of(&self, role: Role) -> Option<&str> {
        self.assigned
            .iter()
            .find(|(_, r)| **r == role)
            .map(|(serial, _)| serial.as_str())
    }

    pub(crate) fn is_assigned(&self, serial: &str) -> bool {
        self.assigned.contains_key(serial)
    }

    /// Whether the head or a hand is still unassigned.
    pub(crate) fn has_free_role(&self) -> bool {
        [Role::Head, Role::LeftHand, Role::RightHand]
            .into_iter()
            .any(|r| !self.taken(r))
    }

    fn taken(&self, role: Role) -> bool {
        self.assigned.values().any(|&r| r == role)
    }

    /// Assigns roles to devices not yet assigned, given every device with a pose.
    pub(crate) fn update(&mut self, devices: &[(String, DeviceKind, RigidTransform)]) {
        let unassigned: Vec<&(String, DeviceKind, RigidTransform)> = devices
            .iter()
            .filter(|(serial, _, _)| !self.is_assigned(serial))
            .collect();
        for (serial, kind, _) in &unassigned {
            if *kind == DeviceKind::Hmd && !self.taken(Role::Head) {
                self.assigned.insert(serial.clone(), Role::Head);
            }
        }
        let mut controllers: Vec<&(String, DeviceKind, RigidTransform)> = Vec::new();
        for device in unassigned {
            let (serial, kind, _) = device;
            if *kind != DeviceKind::Controller {
                continue;
            }
            let lower = serial.to_ascii_lowercase();
            let named = if lower.contains("left") {
                Some(Role::LeftHand)
            } else if lower.contains("right") {
                Some(Role::RightHand)
            } else {
                None
            };
            match named {
                Some(role) if !self.taken(role) => {
                    self.assigned.insert(serial.clone(), role);
                }
                _ => controllers.push(device),
            }
        }
        let left_free = !self.taken(Role::LeftHand);
        let right_free = !self.taken(Role::RightHand);
        if controllers.len() >= 2 && left_free && right_free {
            // Further along the head's left axis (+X of the head in our world) = left hand.
            let head_rotation = self
                .serial_of(Role::Head)
                .and_then(|head| devices.iter().find(|(s, _, _)| s == head))
                .map(|(_, _, pose)| pose.rotation);
            let left_axis = head_rotation.map(|q| q * Vec3::X).unwrap_or(Vec3::X);
            let lateral = |t: &RigidTransform| t.translation.dot(left_axis);
            controllers.sort_by(|a, b| lateral(&b.2).total_cmp(&lateral(&a.2)));
            self.assigned
                .insert(controllers[0].0.clone(), Role::LeftHand);
            if let Some(last) = controllers.last() {
                self.assigned.insert(last.0.clone(), Role::RightHand);
            }
        } else if controllers.len() == 1 && left_free != right_free {
            let role = if left_free {
                Role::LeftHand
            } else {
                Role::RightHand
            };
            self.assigned.insert(controllers[0].0.clone(), role);
        }
    }
}
