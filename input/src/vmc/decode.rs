//! The pure VMC decode layer: datagram bytes → OSC packets (rosc) → typed [`VmcMessage`]s.
//!
//! No sockets and no state here, so every rule is unit-testable and fuzzable: unknown
//! addresses and extra arguments are ignored; too few or wrongly typed arguments make the
//! message malformed.

use glam::{Quat, Vec3};
use rosc::{OscMessage, OscPacket};

use super::args::Args;
pub use super::malformed::{MAX_BUNDLE_DEPTH, MalformedError};

/// Which tracked device a `/VMC/Ext/{Hmd,Con,Tra}/Pos` message describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeviceKind {
    /// Head-mounted display.
    Hmd,
    /// Hand controller.
    Controller,
    /// Generic tracker (waist, feet, ...).
    Tracker,
}

/// One decoded VMC message, still in Unity's left-handed coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum VmcMessage {
    /// `/VMC/Ext/Root/Pos`: the avatar root (8 arguments, or 14 with MR scale and offset).
    Root {
        /// Root position (Unity frame).
        position: Vec3,
        /// Root rotation (Unity frame).
        rotation: Quat,
        /// V2.1 mixed-reality scale, when sent.
        scale: Option<Vec3>,
        /// V2.1 mixed-reality offset, when sent.
        offset: Option<Vec3>,
    },
    /// `/VMC/Ext/Bone/Pos`: one bone's local transform.
    Bone {
        /// Unity `HumanBodyBones` name.
        name: String,
        /// Local position (Unity frame).
        position: Vec3,
        /// Local rotation (Unity frame).
        rotation: Quat,
    },
    /// `/VMC/Ext/{Hmd,Con,Tra}/Pos[/Local]`: a device pose.
    Device {
        /// HMD, controller or tracker.
        kind: DeviceKind,
        /// `true` for the raw `/Local` variant.
        local: bool,
        /// OpenVR serial.
        serial: String,
        /// Position (Unity frame).
        position: Vec3,
        /// Rotation (Unity frame).
        rotation: Quat,
    },
    /// `/VMC/Ext/Con`: a controller button or axis event.
    Controller {
        /// 1 press, 0 release, 2 axis change.
        active: i32,
        /// Input name (`"PullTrigger"`, `"ClickGrip"`, ...).
        name: String,
        /// Left hand.
        is_left: bool,
        /// Touch rather than click.
        is_touch: bool,
        /// Axis input.
        is_axis: bool,
        /// Axis value (`x` carries a 1-D axis such as a trigger pull).
        axis: Vec3,
    },
    /// `/VMC/Ext/Blend/Val`.
    BlendValue {
        /// Case-sensitive blendshape name.
        name: String,
        /// Value.
        value: f32,
    },
    /// `/VMC/Ext/Blend/Apply`: commit the accumulated blendshape values.
    BlendApply,
    /// `/VMC/Ext/OK`.
    Status {
        /// Avatar loaded.
        loaded: i32,
        /// V2.5 calibration state.
        calibration_state: Option<i32>,
        /// V2.5 calibration mode.
        calibration_mode: Option<i32>,
        /// V2.7 tracking status (1 ok).
        tracking_status: Option<i32>,
    },
    /// `/VMC/Ext/T`: the sender's relative time.
    Time(f32),
}

/// The outcome of decoding one datagram: the VMC messages it held, how many OSC messages it
/// carried in all, and the messages rejected as malformed (good messages beside a bad one
/// are kept).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DecodedDatagram {
    /// The VMC messages, in packet order.
    pub messages: Vec<VmcMessage>,
    /// OSC messages in the datagram (known, unknown and malformed).
    pub osc_messages: usize,
    /// OSC messages with an address we know whose arguments were unusable.
    pub malformed: Vec<MalformedError>,
    /// OSC messages whose address we do not handle (ignored, not errors).
    pub ignored: usize,
}

/// Decodes one UDP datagram. `Err` means the whole datagram is unusable (not OSC); a bundle
/// that parses in part is `Ok`, with each unusable element (truncated, not OSC, nested too
/// deep, or a message with bad arguments) listed in [`DecodedDatagram::malformed`] and the
/// good elements kept.
pub fn decode_datagram(bytes: &[u8]) -> Result<DecodedDatagram, MalformedError> {
    let mut out = DecodedDatagram::default();
    if bytes.starts_with(BUNDLE_TAG) {
        walk_bundle(bytes, 0, &mut out);
    } else {
        let message = decode_single_message(bytes)?;
        collect_message(&message, &mut out);
    }
    Ok(out)
}

const BUNDLE_TAG: &[u8] = b"#bundle\0";

/// One OSC message (rosc parses it); anything else is an error.
fn decode_single_message(bytes: &[u8]) -> Result<OscMessage, MalformedError> {
    match rosc::decoder::decode_udp(bytes) {
        Ok((_, OscPacket::Message(message))) => Ok(message),
        Ok((_, OscPacket::Bundle(_))) => Err(MalformedError::NotOsc("unexpected bundle".into())),
        Err(e) => Err(MalformedError::NotOsc(e.to_string())),
    }
}

fn collect_message(message: &OscMessage, out: &mut DecodedDatagram) {
    out.osc_messages += 1;
    match decode_message(message) {
        Ok(Some(m)) => out.messages.push(m),
        Ok(None) => out.ignored += 1,
        Err(e) => out.malformed.push(e),
    }
}

/// Walks the bundle framing ourselves (`#bundle\0`, 8-byte time tag, then `size:i32,
/// element` pairs) so that one bad element is counted and skipped instead of silently
/// ending the bundle, and so nesting depth is bounded.
fn walk_bundle(bytes: &[u8], depth: usize, out: &mut DecodedDatagram) {
    if depth >= MAX_BUNDLE_DEPTH {
        out.malformed.push(MalformedError::TooDeep);
        return;
    }
    let Some(mut rest) = bytes.get(16..) else {
        out.malformed
            .push(MalformedError::NotOsc("bundle header cut short".into()));
        return;
    };
    while !rest.is_empty() {
        let Some(size_bytes) = rest.get(..4) else {
            out.malformed.push(MalformedError::NotOsc(
                "bundle element size cut short".into(),
            ));
            return;
        };
        let size = u32::from_be_bytes([size_bytes[0], size_bytes[1], size_bytes[2], size_bytes[3]])
            as usize;
        let Some(element) = rest.get(4..4 + size) else {
            out.malformed.push(MalformedError::NotOsc(format!(
                "bundle element claims {size} bytes, {} remain",
                rest.len() - 4
            )));
            return;
        };
        if element.starts_with(BUNDLE_TAG) {
            walk_bundle(element, depth + 1, out);
        } else {
            match decode_single_message(element) {
                Ok(message) => collect_message(&message, out),
                Err(e) => out.malformed.push(e),
            }
        }
        rest = &rest[4 + size..];
    }
}

/// Decodes one OSC message: `Ok(None)` for an address we do not handle.
pub fn decode_message(message: &OscMessage) -> Result<Option<VmcMessage>, MalformedError> {
    let args = Args {
        address: &message.addr,
        values: &message.args,
    };
    let decoded = match message.addr.as_str() {
        "/VMC/Ext/Root/Pos" => {
            args.at_least(8)?;
            let extended = message.args.len() >= 14;
            VmcMessage::Root {
                position: args.vec3(1)?,
                rotation: args.quat(4)?,
                scale: if extended { Some(args.vec3(8)?) } else { None },
                offset: if extended { Some(args.vec3(11)?) } else { None },
            }
        }
        "/VMC/Ext/Bone/Pos" => {
            args.at_least(8)?;
            VmcMessage::Bone {
                name: args.string(0)?,
                position: args.vec3(1)?,
                rotation: args.quat(4)?,
            }
        }
        address @ ("/VMC/Ext/Hmd/Pos"
        | "/VMC/Ext/Con/Pos"
        | "/VMC/Ext/Tra/Pos"
        | "/VMC/Ext/Hmd/Pos/Local"
        | "/VMC/Ext/Con/Pos/Local"
        | "/VMC/Ext/Tra/Pos/Local") => {
            args.at_least(8)?;
            let kind = match &address[9..12] {
                "Hmd" => DeviceKind::Hmd,
                "Con" => DeviceKind::Controller,
                _ => DeviceKind::Tracker,
            };
            VmcMessage::Device {
                kind,
                local: address.ends_with("/Local"),
                serial: args.string(0)?,
                position: args.vec3(1)?,
                rotation: args.quat(4)?,
            }
        }
        "/VMC/Ext/Con" => {
            args.at_least(8)?;
            VmcMessage::Controller {
                active: args.int(0)?,
                name: args.string(1)?,
                is_left: args.int(2)? != 0,
                is_touch: args.int(3)? != 0,
                is_axis: args.int(4)? != 0,
                axis: args.vec3(5)?,
            }
        }
        "/VMC/Ext/Blend/Val" => {
            args.at_least(2)?;
            VmcMessage::BlendValue {
                name: args.string(0)?,
                value: args.float(1)?,
            }
        }
        "/VMC/Ext/Blend/Apply" => VmcMessage::BlendApply,
        "/VMC/Ext/OK" => {
            args.at_least(1)?;
            VmcMessage::Status {
                loaded: args.int(0)?,
                calibration_state: args.optional_int(1)?,
                calibration_mode: args.optional_int(2)?,
                tracking_status: args.optional_int(3)?,
            }
        }
        "/VMC/Ext/T" => {
            args.at_least(1)?;
            VmcMessage::Time(args.float(0)?)
        }
        _ => return Ok(None),
    };
    Ok(Some(decoded))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vmc::args::pose_args;
    use rosc::{OscBundle, OscTime, OscType};

    fn msg(addr: &str, args: Vec<OscType>) -> OscPacket {
        OscPacket::Message(OscMessage {
            addr: addr.into(),
            args,
        })
    }

    fn encode(p: &OscPacket) -> Vec<u8> {
        rosc::encoder::encode(p).expect("encodes")
    }

    fn f(v: f32) -> OscType {
        OscType::Float(v)
    }

    fn bone(name: &str) -> OscPacket {
        msg(
            "/VMC/Ext/Bone/Pos",
            pose_args(
                name,
                Vec3::new(0.0, 1.0, 0.0),
                Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
            ),
        )
    }

    fn bundle(content: Vec<OscPacket>) -> OscPacket {
        OscPacket::Bundle(OscBundle {
            timetag: OscTime::from((0, 1)),
            content,
        })
    }

    #[test]
    fn root_in_both_forms() {
        let mut args = pose_args(
            "root",
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_xyzw(0.0, 0.0, 0.0, 2.0),
        );
        let short = decode_datagram(&encode(&msg("/VMC/Ext/Root/Pos", args.clone()))).expect("ok");
        let VmcMessage::Root {
            position,
            rotation,
            scale,
            offset,
        } = &short.messages[0]
        else {
            panic!("{short:?}");
        };
        assert_eq!(*position, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(*rotation, Quat::IDENTITY, "normalized");
        assert_eq!((*scale, *offset), (None, None));
        args.extend([f(1.0), f(1.0), f(1.0), f(0.5), f(0.0), f(0.0)]);
        let long = decode_datagram(&encode(&msg("/VMC/Ext/Root/Pos", args))).expect("ok");
        assert!(
            matches!(&long.messages[0], VmcMessage::Root { offset: Some(o), .. } if o.x == 0.5)
        );
    }

    #[test]
    fn nested_bundles_flatten_in_order() {
        let inner = bundle(vec![bone("Hips"), bone("Spine")]);
        let outer = bundle(vec![inner, bone("Head"), msg("/VMC/Ext/T", vec![f(3.5)])]);
        let d = decode_datagram(&encode(&outer)).expect("ok");
        let names: Vec<_> = d
            .messages
            .iter()
            .filter_map(|m| match m {
                VmcMessage::Bone { name, .. } => Some(name.as_str()),
                _ => None,
            })
            .collect();
        assert_eq!(names, ["Hips", "Spine", "Head"]);
        assert_eq!(d.messages.last(), Some(&VmcMessage::Time(3.5)));
        assert_eq!(d.osc_messages, 4);
    }

    #[test]
    fn unknown_addresses_and_extra_arguments_are_ignored() {
        let mut args = pose_args(
            "Hips",
            Vec3::new(0.0, 1.0, 0.0),
            Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        );
        args.push(OscType::String("extra".into()));
        let d = decode_datagram(&encode(&bundle(vec![
            msg("/VMC/Ext/Bone/Pos", args),
            msg("/VMC/Ext/Light", vec![f(1.0)]),
        ])))
        .expect("ok");
        assert_eq!(d.messages.len(), 1);
        assert_eq!(d.ignored, 1);
        assert!(d.malformed.is_empty());
    }

    #[test]
    fn too_few_or_mistyped_arguments_are_malformed_but_neighbours_survive() {
        let short = msg("/VMC/Ext/Bone/Pos", vec!["Hips".into(), f(0.0)]);
        let typed = msg(
            "/VMC/Ext/Con",
            vec![
                OscType::Float(2.0),
                "PullTrigger".into(),
                OscType::Int(1),
                OscType::Int(0),
                OscType::Int(1),
                f(0.5),
                f(0.0),
                f(0.0),
            ],
        );
        let int_for_float = msg("/VMC/Ext/T", vec![OscType::Int(3)]);
        let zero_quat = msg(
            "/VMC/Ext/Bone/Pos",
            pose_args(
                "Hips",
                Vec3::new(0.0, 1.0, 0.0),
                Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
            ),
        );
        let nan = msg("/VMC/Ext/T", vec![f(f32::NAN)]);
        let d = decode_datagram(&encode(&bundle(vec![
            short,
            typed,
            int_for_float,
            zero_quat,
            nan,
            bone("Head"),
        ])))
        .expect("ok");
        assert_eq!(d.malformed.len(), 5, "{:?}", d.malformed);
        assert!(matches!(
            d.malformed[0],
            MalformedError::TooFewArguments {
                expected: 8,
                got: 2,
                ..
            }
        ));
        assert!(matches!(
            d.malformed[1],
            MalformedError::WrongType { index: 0, .. }
        ));
        assert_eq!(d.messages.len(), 1);
    }

    #[test]
    fn devices_controllers_blend_status() {
        let pose = |s: &str| {
            pose_args(
                s,
                Vec3::new(0.1, 1.5, 0.2),
                Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
            )
        };
        let d = decode_datagram(&encode(&bundle(vec![
            msg("/VMC/Ext/Hmd/Pos", pose("HMD1")),
            msg("/VMC/Ext/Con/Pos/Local", pose("C1")),
            msg("/VMC/Ext/Tra/Pos", pose("T1")),
            msg(
                "/VMC/Ext/Con",
                vec![
                    OscType::Int(2),
                    "PullTrigger".into(),
                    OscType::Int(1),
                    OscType::Int(0),
                    OscType::Int(1),
                    f(0.75),
                    f(0.0),
                    f(0.0),
                ],
            ),
            msg("/VMC/Ext/Blend/Val", vec!["Joy".into(), f(0.5)]),
            msg("/VMC/Ext/Blend/Apply", vec![]),
            msg(
                "/VMC/Ext/OK",
                vec![OscType::Int(1), OscType::Int(3), OscType::Int(0)],
            ),
        ])))
        .expect("ok");
        assert_eq!(d.messages.len(), 7);
        assert!(matches!(
            &d.messages[0],
            VmcMessage::Device {
                kind: DeviceKind::Hmd,
                local: false,
                ..
            }
        ));
        assert!(matches!(
            &d.messages[1],
            VmcMessage::Device {
                kind: DeviceKind::Controller,
                local: true,
                ..
            }
        ));
        assert!(matches!(
            &d.messages[2],
            VmcMessage::Device {
                kind: DeviceKind::Tracker,
                ..
            }
        ));
        assert!(
            matches!(&d.messages[3], VmcMessage::Controller { active: 2, is_left: true, is_axis: true, axis, .. } if axis.x == 0.75)
        );
        assert_eq!(d.messages[5], VmcMessage::BlendApply);
        assert!(matches!(
            d.messages[6],
            VmcMessage::Status {
                loaded: 1,
                calibration_state: Some(3),
                tracking_status: None,
                ..
            }
        ));
    }

    #[test]
    fn garbage_and_deep_nesting_are_errors_not_panics() {
        assert!(matches!(
            decode_datagram(b"hello world"),
            Err(MalformedError::NotOsc(_))
        ));
        assert!(decode_datagram(&[]).is_err());
        let full = encode(&bundle(vec![bone("Hips"), bone("Spine")]));
        for cut in 0..full.len() {
            let _ = decode_datagram(&full[..cut]);
        }
        let mut deep = bundle(vec![bone("Hips")]);
        for _ in 0..MAX_BUNDLE_DEPTH + 2 {
            deep = bundle(vec![deep]);
        }
        let d = decode_datagram(&encode(&deep)).expect("outer bundle is fine");
        assert_eq!(d.malformed, [MalformedError::TooDeep]);
        // A truncated element is one malformed unit; complete elements before it survive.
        let two = encode(&bundle(vec![bone("Hips"), bone("Spine")]));
        let d = decode_datagram(&two[..two.len() - 8]).expect("header fine");
        assert_eq!((d.messages.len(), d.malformed.len()), (1, 1));
        // A corrupt element in the middle is skipped, later ones still decode.
        let mut corrupt = two.clone();
        corrupt[20] = b'x'; // first element's address no longer starts with '/'
        let d = decode_datagram(&corrupt).expect("header fine");
        assert_eq!((d.messages.len(), d.malformed.len()), (1, 1));
    }
}
