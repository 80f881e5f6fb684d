//! The collab link's datagrams: OSC bundles (the encoding VMC performers already send over
//! UDP, through `rosc`), each opening with a `/pliant/collab/seq` counter so the receiver can
//! measure loss, then the messages of one kind of update. A pose travels as one OSC blob
//! (hips position and one quaternion per humanoid bone, little-endian `f32`), so a whole
//! avatar fits one datagram well under [`MAX_DATAGRAM`].
//!
//! Decoding never trusts the peer: a datagram that is not OSC, a message with the wrong
//! arguments, a blob of the wrong length or a non-finite number is an error or is skipped,
//! never a panic.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};
use rosc::{OscBundle, OscMessage, OscPacket, OscTime, OscType};

/// Largest datagram the link sends (the VMC habit: stay under a typical 1500-byte MTU).
pub const MAX_DATAGRAM: usize = 1400;

/// Wire version, sent in the hello; a host refuses a guest of another version.
pub const WIRE_VERSION: i32 = 1;

const SEQ: &str = "/pliant/collab/seq";
const HELLO: &str = "/pliant/collab/hello";
const PING: &str = "/pliant/collab/ping";
const PONG: &str = "/pliant/collab/pong";
const PERFORMER: &str = "/pliant/collab/performer";
const AVATAR: &str = "/pliant/collab/avatar";
const FRAME: &str = "/pliant/collab/frame";
const GIFT: &str = "/pliant/collab/gift";
const REFUSED: &str = "/pliant/collab/refused";

/// Bytes of a pose blob: hips position, then every bone's rotation.
const POSE_BLOB: usize = 4 * (3 + 4 * HumanoidBone::COUNT);

const IMMEDIATELY: OscTime = OscTime {
    seconds: 0,
    fractional: 1,
};

/// One avatar of the host's scene, as the guest draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct RemoteAvatar {
    /// The host's slot (0 the host's performer, 1 the guest).
    pub slot: u32,
    /// Display name on the host.
    pub name: String,
    /// Controller name (`"pliant"`).
    pub method: String,
    /// k_stiff in force.
    pub k_stiff: f32,
    /// How far the simulated body is from its tracked pose (largest joint distance), m.
    pub displacement_m: f32,
    /// The slots of the avatars it touches now, as bits (bit `s` = slot `s`).
    pub touching: u32,
    /// The simulated pose, in the host's world.
    pub pose: Pose,
}

/// One gift object of the host's scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RemoteGift {
    /// The host's id of the object.
    pub id: u64,
    /// The catalogue item it is (`"box"`).
    pub item_id: String,
    /// Pose of its centre.
    pub transform: RigidTransform,
    /// Half extents of its bounding box, m.
    pub half_extents: Vec3,
}

/// One message of the link.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// Guest → host, once a second: who it is, the token it was given (empty when none)
    /// and the wire version.
    Hello {
        /// The guest's display name.
        name: String,
        /// The API token the host asked for (empty when none).
        token: String,
        /// [`WIRE_VERSION`] of the sender.
        version: i32,
    },
    /// Host → a peer it does not accept, with the reason.
    Refused(String),
    /// A round-trip probe; answered at once with a [`Message::Pong`] of the same fields.
    Ping {
        /// Probe number.
        id: i32,
        /// Sender's clock when sent, s.
        sent_s: f64,
    },
    /// The answer to a [`Message::Ping`].
    Pong {
        /// Probe number.
        id: i32,
        /// The ping's `sent_s`, echoed.
        sent_s: f64,
    },
    /// Guest → host: the guest performer's tracked (not simulated) pose and its k_stiff.
    Performer {
        /// The tracked pose, avatar-local (the host places it on its stage).
        pose: Pose,
        /// The k_stiff the guest set.
        k_stiff: f32,
    },
    /// Host → guest: one simulated avatar.
    Avatar(RemoteAvatar),
    /// Host → guest: a scene frame begins; `gifts` objects follow in [`Message::Gift`]s.
    Frame {
        /// Frame counter.
        frame: i32,
        /// Live gift objects in this frame.
        gifts: i32,
    },
    /// Host → guest: one gift object of a frame.
    Gift {
        /// The frame it belongs to.
        frame: i32,
        /// The object.
        gift: RemoteGift,
    },
}

/// Why a datagram could not be read.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// Not OSC at all.
    #[error("not an OSC packet: {0}")]
    NotOsc(String),
    /// OSC, but not a collab bundle (no sequence number first).
    #[error("not a pliant collab datagram (no {SEQ} first)")]
    NoSequence,
}

/// A decoded datagram: its sequence number and the messages it carried that could be read
/// (unknown or malformed messages are counted, not fatal).
#[derive(Clone, Debug, PartialEq)]
pub struct Datagram {
    /// The sender's datagram counter.
    pub seq: u32,
    /// The messages, in order.
    pub messages: Vec<Message>,
    /// Messages that were skipped as unknown or malformed.
    pub skipped: usize,
}

/// Packs messages into datagrams of at most [`MAX_DATAGRAM`] bytes, numbering each with
/// `next_seq` (advanced once per datagram). A single message too big for one datagram is
/// sent alone (no message here comes near the limit).
pub fn encode(messages: &[Message], next_seq: &mut u32) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let mut batch: Vec<OscMessage> = Vec::new();
    for message in messages {
        let osc = to_osc(message);
        let mut trial = batch.clone();
        trial.push(osc.clone());
        if !batch.is_empty() && bundle_bytes(*next_seq, &trial).len() > MAX_DATAGRAM {
            out.push(bundle_bytes(*next_seq, &batch));
            *next_seq = next_seq.wrapping_add(1);
            batch = vec![osc];
        } else {
            batch = trial;
        }
    }
    if !batch.is_empty() {
        out.push(bundle_bytes(*next_seq, &batch));
        *next_seq = next_seq.wrapping_add(1);
    }
    out
}

fn bundle_bytes(seq: u32, messages: &[OscMessage]) -> Vec<u8> {
    let mut content = vec![OscPacket::Message(OscMessage {
        addr: SEQ.into(),
        args: vec![OscType::Int(seq as i32)],
    })];
    content.extend(messages.iter().cloned().map(OscPacket::Message));
    let bundle = OscPacket::Bundle(OscBundle {
        timetag: IMMEDIATELY,
        content,
    });
    // Encoding a bundle of messages with plain arguments cannot fail.
    rosc::encoder::encode(&bundle).unwrap_or_default()
}

/// Reads one datagram.
pub fn decode(bytes: &[u8]) -> Result<Datagram, WireError> {
    let (_, packet) =
        rosc::decoder::decode_udp(bytes).map_err(|e| WireError::NotOsc(e.to_string()))?;
    let OscPacket::Bundle(bundle) = packet else {
        return Err(WireError::NoSequence);
    };
    let mut messages = bundle.content.into_iter().filter_map(|p| match p {
        OscPacket::Message(m) => Some(m),
        OscPacket::Bundle(_) => None,
    });
    let seq = match messages.next() {
        Some(m) if m.addr == SEQ => match m.args.as_slice() {
            [OscType::Int(n)] => *n as u32,
            _ => return Err(WireError::NoSequence),
        },
        _ => return Err(WireError::NoSequence),
    };
    let mut datagram = Datagram {
        seq,
        messages: Vec::new(),
        skipped: 0,
    };
    for message in messages {
        match from_osc(&message) {
            Some(m) => datagram.messages.push(m),
            None => datagram.skipped += 1,
        }
    }
    Ok(datagram)
}

fn to_osc(message: &Message) -> OscMessage {
    let (addr, args) = match message {
        Message::Hello {
            name,
            token,
            version,
        } => (
            HELLO,
            vec![
                OscType::String(name.clone()),
                OscType::String(token.clone()),
                OscType::Int(*version),
            ],
        ),
        Message::Refused(why) => (REFUSED, vec![OscType::String(why.clone())]),
        Message::Ping { id, sent_s } => (PING, vec![OscType::Int(*id), OscType::Double(*sent_s)]),
        Message::Pong { id, sent_s } => (PONG, vec![OscType::Int(*id), OscType::Double(*sent_s)]),
        Message::Performer { pose, k_stiff } => (
            PERFORMER,
            vec![OscType::Float(*k_stiff), OscType::Blob(pose_blob(pose))],
        ),
        Message::Avatar(a) => (
            AVATAR,
            vec![
                OscType::Int(a.slot as i32),
                OscType::String(a.name.clone()),
                OscType::String(a.method.clone()),
                OscType::Float(a.k_stiff),
                OscType::Float(a.displacement_m),
                OscType::Int(a.touching as i32),
                OscType::Blob(pose_blob(&a.pose)),
            ],
        ),
        Message::Frame { frame, gifts } => {
            (FRAME, vec![OscType::Int(*frame), OscType::Int(*gifts)])
        }
        Message::Gift { frame, gift } => {
            let t = gift.transform;
            let mut args = vec![
                OscType::Int(*frame),
                OscType::Long(gift.id as i64),
                OscType::String(gift.item_id.clone()),
            ];
            let floats = [
                t.translation.x,
                t.translation.y,
                t.translation.z,
                t.rotation.x,
                t.rotation.y,
                t.rotation.z,
                t.rotation.w,
                gift.half_extents.x,
                gift.half_extents.y,
                gift.half_extents.z,
            ];
            args.extend(floats.map(OscType::Float));
            (GIFT, args)
        }
    };
    OscMessage {
        addr: addr.into(),
        args,
    }
}

fn from_osc(message: &OscMessage) -> Option<Message> {
    use OscType::{Blob, Double, Float, Int, Long, String as Str};
    let finite = |x: f32| x.is_finite().then_some(x);
    Some(match (message.addr.as_str(), message.args.as_slice()) {
        (HELLO, [Str(name), Str(token), Int(version)]) => Message::Hello {
            name: name.clone(),
            token: token.clone(),
            version: *version,
        },
        (REFUSED, [Str(why)]) => Message::Refused(why.clone()),
        (PING, [Int(id), Double(sent_s)]) if sent_s.is_finite() => Message::Ping {
            id: *id,
            sent_s: *sent_s,
        },
        (PONG, [Int(id), Double(sent_s)]) if sent_s.is_finite() => Message::Pong {
            id: *id,
            sent_s: *sent_s,
        },
        (PERFORMER, [Float(k), Blob(blob)]) => Message::Performer {
            pose: pose_from_blob(blob)?,
            k_stiff: finite(*k)?,
        },
        (
            AVATAR,
            [
                Int(slot),
                Str(name),
                Str(method),
                Float(k),
                Float(displacement),
                Int(touching),
                Blob(blob),
            ],
        ) => Message::Avatar(RemoteAvatar {
            slot: u32::try_from(*slot).ok()?,
            name: name.clone(),
            method: method.clone(),
            k_stiff: finite(*k)?,
            displacement_m: finite(*displacement)?,
            touching: *touching as u32,
            pose: pose_from_blob(blob)?,
        }),
        (FRAME, [Int(frame), Int(gifts)]) => Message::Frame {
            frame: *frame,
            gifts: *gifts,
        },
        (GIFT, [Int(frame), Long(id), Str(item), rest @ ..]) if rest.len() == 10 => {
            let mut f = [0.0_f32; 10];
            for (slot, arg) in f.iter_mut().zip(rest) {
                let Float(x) = arg else { return None };
                *slot = finite(*x)?;
            }
            let rotation = Quat::from_xyzw(f[3], f[4], f[5], f[6]);
            if rotation.length_squared() < 1e-6 {
                return None;
            }
            Message::Gift {
                frame: *frame,
                gift: RemoteGift {
                    id: *id as u64,
                    item_id: item.clone(),
                    transform: RigidTransform::new(
                        Vec3::new(f[0], f[1], f[2]),
                        rotation.normalize(),
                    ),
                    half_extents: Vec3::new(f[7], f[8], f[9]).abs(),
                },
            }
        }
        _ => return None,
    })
}

fn pose_blob(pose: &Pose) -> Vec<u8> {
    let mut blob = Vec::with_capacity(POSE_BLOB);
    let mut push = |x: f32| blob.extend_from_slice(&x.to_le_bytes());
    for x in pose.hips_position.to_array() {
        push(x);
    }
    for q in &pose.rotations {
        for x in q.to_array() {
            push(x);
        }
    }
    blob
}

/// A pose from its blob; `None` when the length is wrong or a number is not finite. Each
/// rotation is normalized (a peer's rounding must not scale a bone).
fn pose_from_blob(blob: &[u8]) -> Option<Pose> {
    if blob.len() != POSE_BLOB {
        return None;
    }
    let floats: Vec<f32> = blob
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if !floats.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut pose = Pose {
        hips_position: Vec3::new(floats[0], floats[1], floats[2]),
        rotations: [Quat::IDENTITY; HumanoidBone::COUNT],
    };
    for (rotation, q) in pose.rotations.iter_mut().zip(floats[3..].chunks_exact(4)) {
        let q = Quat::from_xyzw(q[0], q[1], q[2], q[3]);
        *rotation = if q.length_squared() > 1e-6 {
            q.normalize()
        } else {
            Quat::IDENTITY
        };
    }
    Some(pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn waved_pose() -> Pose {
        let mut pose = pliant_avatar::mannequin::skeleton().rest_pose();
        pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(0.7));
        pose.hips_position += Vec3::new(0.55, 0.0, 0.1);
        pose
    }

    #[test]
    fn every_message_survives_the_round_trip() {
        let gift = RemoteGift {
            id: u64::MAX - 3,
            item_id: "box".into(),
            transform: RigidTransform::new(Vec3::new(0.1, 1.5, -0.2), Quat::from_rotation_y(1.0)),
            half_extents: Vec3::splat(0.1),
        };
        let messages = vec![
            Message::Hello {
                name: "guest".into(),
                token: "t0k".into(),
                version: WIRE_VERSION,
            },
            Message::Refused("wrong token".into()),
            Message::Ping {
                id: 7,
                sent_s: 1.25,
            },
            Message::Pong {
                id: 7,
                sent_s: 1.25,
            },
            Message::Performer {
                pose: waved_pose(),
                k_stiff: 3.0,
            },
            Message::Avatar(RemoteAvatar {
                slot: 1,
                name: "default".into(),
                method: "pliant".into(),
                k_stiff: 5.0,
                displacement_m: 0.03,
                touching: 0b01,
                pose: waved_pose(),
            }),
            Message::Frame { frame: 9, gifts: 1 },
            Message::Gift { frame: 9, gift },
        ];
        let mut seq = 41;
        let datagrams = encode(&messages, &mut seq);
        assert!(datagrams.len() >= 2, "two poses do not fit one datagram");
        assert_eq!(seq, 41 + datagrams.len() as u32);
        let mut back = Vec::new();
        for (k, bytes) in datagrams.iter().enumerate() {
            assert!(bytes.len() <= MAX_DATAGRAM, "{} bytes", bytes.len());
            let d = decode(bytes).expect("decodes");
            assert_eq!(d.seq, 41 + k as u32);
            assert_eq!(d.skipped, 0);
            back.extend(d.messages);
        }
        assert_eq!(back.len(), messages.len());
        for (a, b) in back.iter().zip(&messages) {
            match (a, b) {
                (Message::Gift { gift: a, .. }, Message::Gift { gift: b, .. }) => {
                    assert_eq!(a.id, b.id);
                    assert!(a.transform.rotation.angle_between(b.transform.rotation) < 1e-5);
                }
                (Message::Performer { pose: a, .. }, Message::Performer { pose: b, .. }) => {
                    assert!((a.hips_position - b.hips_position).length() < 1e-6);
                    let (qa, qb) = (
                        a.rotation(HumanoidBone::LeftUpperArm),
                        b.rotation(HumanoidBone::LeftUpperArm),
                    );
                    assert!(qa.angle_between(qb) < 1e-5);
                }
                _ => assert_eq!(a, b),
            }
        }
    }

    #[test]
    fn hostile_datagrams_are_errors_or_skipped_never_panics() {
        assert!(decode(b"").is_err());
        assert!(decode(b"not osc at all").is_err());
        let lone = rosc::encoder::encode(&OscPacket::Message(OscMessage {
            addr: PING.into(),
            args: vec![OscType::Int(1), OscType::Double(0.0)],
        }))
        .expect("encodes");
        assert!(matches!(decode(&lone), Err(WireError::NoSequence)));
        let bad = [
            OscMessage {
                addr: PERFORMER.into(),
                args: vec![OscType::Float(1.0), OscType::Blob(vec![0; 12])],
            },
            OscMessage {
                addr: PERFORMER.into(),
                args: vec![
                    OscType::Float(f32::NAN),
                    OscType::Blob(pose_blob(&waved_pose())),
                ],
            },
            OscMessage {
                addr: PING.into(),
                args: vec![OscType::Int(1), OscType::Double(f64::INFINITY)],
            },
            OscMessage {
                addr: GIFT.into(),
                args: vec![OscType::Int(1)],
            },
            OscMessage {
                addr: "/VMC/Ext/OK".into(),
                args: vec![OscType::Int(1)],
            },
        ];
        let bytes = bundle_bytes(3, &bad);
        let d = decode(&bytes).expect("the bundle itself is fine");
        assert_eq!(d.messages, Vec::new());
        assert_eq!(d.skipped, bad.len());
        let mut nan_blob = pose_blob(&waved_pose());
        nan_blob[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(pose_from_blob(&nan_blob).is_none());
        // Any byte string: no panic.
        // A small xorshift: the same byte flips on every run.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move |below: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % below.max(1) as u64) as usize
        };
        for _ in 0..2000 {
            let mut bytes = bundle_bytes(
                1,
                &[to_osc(&Message::Performer {
                    pose: waved_pose(),
                    k_stiff: 1.0,
                })],
            );
            let flips = 1 + next(7);
            for _ in 0..flips {
                let i = next(bytes.len());
                bytes[i] = next(256) as u8;
            }
            let keep = next(bytes.len() + 1);
            bytes.truncate(keep);
            let _ = decode(&bytes);
        }
    }
}
