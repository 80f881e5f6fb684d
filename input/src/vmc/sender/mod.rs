//! The VMC sender: sends a pose as a VMC performer would (root, every bone, the avatar's
//! blendshapes and Apply, OK, T), split into bundles that each fit one datagram under
//! [`DEFAULT_MAX_DATAGRAM`] bytes.

mod blend;
mod rig;

use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::sync::Arc;

use pliant_avatar::{Avatar, HumanoidBone, Pose, RigidTransform, Skeleton};
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

use super::mirror::{position_to_unity, rotation_to_unity};
use super::unity_bones::unity_name;
use super::{VmcError, args};

pub use blend::{
    BLEND_APPLY, BLEND_VAL, BlendOut, MAX_BLEND_NAME, MAX_CUSTOM_NAMES, PRESETS, vmc_blend_name,
};
pub use rig::{BoneSpace, SendRig};

/// Datagram budget: VMC asks for bundles within about 1500 bytes; stay under 1.4 KB.
pub const DEFAULT_MAX_DATAGRAM: usize = 1400;

/// The port a Marionette (a receiving app: VSeeFace, Warudo, VNyan, VMagicMirror) listens
/// on; performers send there.
pub const MARIONETTE_PORT: u16 = 39539;

/// OSC bundle header: `#bundle\0` plus the 8-byte time tag.
const BUNDLE_HEADER: usize = 16;

/// Immediate time tag (OSC's "now").
const IMMEDIATELY: OscTime = OscTime {
    seconds: 0,
    fractional: 1,
};

fn pose_args(name: &str, transform: RigidTransform) -> Vec<OscType> {
    let p = position_to_unity(transform.translation);
    let q = rotation_to_unity(transform.rotation);
    args::pose_args(name, p, q)
}

/// The messages of one performer frame, in order: Root/Pos (14-argument form), one
/// Bone/Pos per bone in `bones` (local transforms in our axes), the `blend` messages, OK, T;
/// all mirrored into Unity's frame.
pub fn performer_messages(
    root: RigidTransform,
    bones: &[(HumanoidBone, RigidTransform)],
    blend: Vec<OscMessage>,
    time: f32,
) -> Vec<OscMessage> {
    let mut messages = Vec::with_capacity(bones.len() + blend.len() + 3);
    let mut root_args = pose_args("root", root);
    root_args.extend([1.0_f32, 1.0, 1.0, 0.0, 0.0, 0.0].map(OscType::Float));
    messages.push(OscMessage {
        addr: "/VMC/Ext/Root/Pos".into(),
        args: root_args,
    });
    for &(bone, local) in bones {
        messages.push(OscMessage {
            addr: "/VMC/Ext/Bone/Pos".into(),
            args: pose_args(unity_name(bone), local),
        });
    }
    messages.extend(blend);
    // loaded, calibrated (3), normal mode (0), tracking ok (1).
    messages.push(OscMessage {
        addr: "/VMC/Ext/OK".into(),
        args: vec![
            OscType::Int(1),
            OscType::Int(3),
            OscType::Int(0),
            OscType::Int(1),
        ],
    });
    messages.push(OscMessage {
        addr: "/VMC/Ext/T".into(),
        args: vec![OscType::Float(time)],
    });
    messages
}

/// The messages of one frame without blendshapes, bones in the normalized rig: Root/Pos,
/// one Bone/Pos per bone the skeleton has (rest offsets, the pose's local rotations), OK, T.
pub fn frame_messages(
    skeleton: &Skeleton,
    pose: &Pose,
    root: RigidTransform,
    time: f32,
) -> Vec<OscMessage> {
    performer_messages(
        root,
        &rig::normalized_locals(skeleton, pose),
        Vec::new(),
        time,
    )
}

/// Packs messages, in order, into as few bundles as fit `max_datagram` bytes each and
/// encodes them. A single message too large for the budget is an error.
pub fn pack_bundles(
    messages: Vec<OscMessage>,
    max_datagram: usize,
) -> Result<Vec<Vec<u8>>, VmcError> {
    let mut datagrams = Vec::new();
    let mut current: Vec<OscPacket> = Vec::new();
    let mut current_size = BUNDLE_HEADER;
    let flush =
        |content: &mut Vec<OscPacket>, datagrams: &mut Vec<Vec<u8>>| -> Result<(), VmcError> {
            if content.is_empty() {
                return Ok(());
            }
            let bundle = OscPacket::Bundle(OscBundle {
                timetag: IMMEDIATELY,
                content: std::mem::take(content),
            });
            datagrams
                .push(rosc::encoder::encode(&bundle).map_err(|e| VmcError::Encode(e.to_string()))?);
            Ok(())
        };
    for message in messages {
        let packet = OscPacket::Message(message);
        let size = 4 + rosc::encoder::encode(&packet)
            .map_err(|e| VmcError::Encode(e.to_string()))?
            .len();
        if BUNDLE_HEADER + size > max_datagram {
            return Err(VmcError::Encode(format!(
                "one message needs {size} bytes, over the {max_datagram}-byte datagram budget"
            )));
        }
        if current_size + size > max_datagram {
            flush(&mut current, &mut datagrams)?;
            current_size = BUNDLE_HEADER;
        }
        current.push(packet);
        current_size += size;
    }
    flush(&mut current, &mut datagrams)?;
    Ok(datagrams)
}

/// Encodes one performer frame into datagrams (see [`frame_messages`], [`pack_bundles`]).
pub fn encode_frame(
    skeleton: &Skeleton,
    pose: &Pose,
    root: RigidTransform,
    time: f32,
    max_datagram: usize,
) -> Result<Vec<Vec<u8>>, VmcError> {
    pack_bundles(frame_messages(skeleton, pose, root, time), max_datagram)
}

/// Sends poses and expressions to a VMC receiver (a Marionette such as VSeeFace or Warudo).
pub struct VmcSender {
    socket: UdpSocket,
    target: SocketAddr,
    rig: SendRig,
    blend: BlendOut,
    /// The avatar root sent with every frame (identity: hips carry the world position).
    pub root: RigidTransform,
    /// Datagram budget in bytes.
    pub max_datagram: usize,
}

impl VmcSender {
    /// A sender to `target` (`"127.0.0.1:39539"`) for an avatar with this skeleton, bones in
    /// the normalized rig.
    pub fn new(target: impl ToSocketAddrs, skeleton: Skeleton) -> Result<Self, VmcError> {
        Self::with_rig(target, SendRig::normalized(skeleton))
    }

    /// A sender to `target` for `avatar`, bones in `space` (see [`SendRig::for_avatar`]).
    pub fn for_avatar(
        target: impl ToSocketAddrs,
        avatar: Arc<Avatar>,
        space: BoneSpace,
    ) -> Result<Self, VmcError> {
        Self::with_rig(target, SendRig::for_avatar(avatar, space))
    }

    fn with_rig(target: impl ToSocketAddrs, rig: SendRig) -> Result<Self, VmcError> {
        let target = target
            .to_socket_addrs()?
            .next()
            .ok_or_else(|| VmcError::Encode("the target address resolved to nothing".into()))?;
        let bind: SocketAddr = if target.is_ipv4() {
            SocketAddr::from(([0, 0, 0, 0], 0))
        } else {
            SocketAddr::from(([0_u16; 8], 0))
        };
        let socket =
            UdpSocket::bind(bind).map_err(|source| VmcError::Bind { addr: bind, source })?;
        Ok(Self {
            socket,
            target,
            rig,
            blend: BlendOut::default(),
            root: RigidTransform::IDENTITY,
            max_datagram: DEFAULT_MAX_DATAGRAM,
        })
    }

    /// Where frames go.
    pub fn target(&self) -> SocketAddr {
        self.target
    }

    /// Sends another avatar's bones from now on (slot 0 loaded a new file), keeping the
    /// socket.
    pub fn set_rig(&mut self, rig: SendRig) {
        self.rig = rig;
    }

    /// The space the bones are sent in.
    pub fn bone_space(&self) -> BoneSpace {
        self.rig.space()
    }

    /// Sends one frame of bones only; returns the number of datagrams sent.
    pub fn send_pose(&self, pose: &Pose, time: f32) -> Result<usize, VmcError> {
        let bones = self.rig.locals(pose);
        let datagrams = pack_bundles(
            performer_messages(self.root, &bones, Vec::new(), time),
            self.max_datagram,
        )?;
        self.send_all(&datagrams)
    }

    /// Encodes one full frame: bones, the expression `weights` (VRM 1.0 or custom names) as
    /// blendshapes with Apply, OK, T.
    pub fn encode(
        &mut self,
        pose: &Pose,
        weights: &[(String, f32)],
        time: f32,
    ) -> Result<Vec<Vec<u8>>, VmcError> {
        let bones = self.rig.locals(pose);
        let blend = self.blend.messages(weights);
        pack_bundles(
            performer_messages(self.root, &bones, blend, time),
            self.max_datagram,
        )
    }

    /// Sends one full frame (see [`VmcSender::encode`]); returns the number of
    /// datagrams sent.
    pub fn send_frame(
        &mut self,
        pose: &Pose,
        weights: &[(String, f32)],
        time: f32,
    ) -> Result<usize, VmcError> {
        let datagrams = self.encode(pose, weights, time)?;
        self.send_all(&datagrams)
    }

    fn send_all(&self, datagrams: &[Vec<u8>]) -> Result<usize, VmcError> {
        for datagram in datagrams {
            self.socket.send_to(datagram, self.target)?;
        }
        Ok(datagrams.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vmc::state::VmcState;
    use glam::{Quat, Vec3};
    use pliant_avatar::mannequin;

    fn bent_pose(skeleton: &Skeleton) -> Pose {
        let mut pose = skeleton.rest_pose();
        pose.hips_position = Vec3::new(0.1, 0.88, -0.2);
        for (i, bone) in skeleton.bones().enumerate() {
            let k = i as f32 * 0.1;
            pose.set_rotation(
                bone,
                Quat::from_euler(glam::EulerRot::YXZ, k, 0.5 - k * 0.3, 0.2 * k),
            );
        }
        pose
    }

    #[test]
    fn bundles_respect_the_budget_and_keep_order() {
        let skeleton = mannequin::skeleton();
        let datagrams = encode_frame(
            &skeleton,
            &bent_pose(&skeleton),
            RigidTransform::IDENTITY,
            1.0,
            1400,
        )
        .expect("encodes");
        assert!(
            datagrams.len() >= 2,
            "22 bones do not fit one 1.4 KB datagram"
        );
        assert!(datagrams.iter().all(|d| d.len() <= 1400));
        let mut state = VmcState::new();
        let messages: usize = datagrams
            .iter()
            .map(|d| state.apply_datagram(d, 0.0).applied)
            .sum();
        assert_eq!(messages, 1 + 22 + 2);
        assert_eq!(state.bones_seen(), 22);
        assert!(
            pack_bundles(
                frame_messages(
                    &skeleton,
                    &skeleton.rest_pose(),
                    RigidTransform::IDENTITY,
                    0.0
                ),
                40
            )
            .is_err()
        );
    }

    #[test]
    fn encode_then_decode_reproduces_the_pose() {
        let skeleton = mannequin::skeleton();
        let pose = bent_pose(&skeleton);
        let mut state = VmcState::new();
        for d in
            encode_frame(&skeleton, &pose, RigidTransform::IDENTITY, 2.0, 1400).expect("encodes")
        {
            state.apply_datagram(&d, 0.0);
        }
        let back = state.body_pose().expect("pose");
        assert!(back.hips_position.abs_diff_eq(pose.hips_position, 1e-6));
        for bone in skeleton.bones() {
            let (a, b) = (back.rotation(bone), pose.rotation(bone));
            assert!(a.dot(b).abs() > 1.0 - 1e-6, "{bone}: {a} vs {b}");
        }
        assert_eq!(state.sender_time(), Some(2.0));
    }
}
