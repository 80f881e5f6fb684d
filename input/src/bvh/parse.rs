//! BVH (Biovision hierarchy) parsing: `HIERARCHY` with any channel order, `MOTION` frames,
//! and forward kinematics with the common composition rule
//! `local = T(offset, position channels replacing components) · R_ch1 · R_ch2 · R_ch3`
//! (rotation channels in the order the file lists them, degrees).

use glam::{Quat, Vec3};
use pliant_avatar::RigidTransform;

use super::error::{BvhError, BvhErrorKind};
use super::tokens::{Tokens, parse_number, shown};

/// Most joints accepted (real files have tens; this only bounds hostile input).
const MAX_JOINTS: usize = 10_000;
/// Deepest joint nesting accepted.
const MAX_DEPTH: usize = 256;

/// One BVH channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs, reason = "the variants are the BVH channel names")]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    fn parse(token: &str) -> Option<Channel> {
        Some(match token.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xposition,
            "yposition" => Channel::Yposition,
            "zposition" => Channel::Zposition,
            "xrotation" => Channel::Xrotation,
            "yrotation" => Channel::Yrotation,
            "zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

/// One joint of the hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// Name as written (may contain spaces).
    pub name: String,
    /// Parent joint index; `None` for a root.
    pub parent: Option<usize>,
    /// Offset from the parent, file units.
    pub offset: Vec3,
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// Index of the first channel within a frame's values.
    pub first_channel: usize,
    /// The `End Site` offset, when the joint has one.
    pub end_site: Option<Vec3>,
}

/// A parsed BVH file.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Joints in file (depth-first) order; parents come before children.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame.
    pub frame_time: f32,
    /// Values per frame (sum of all channels).
    pub channel_count: usize,
    values: Vec<f32>,
}

/// Largest offset or channel value accepted, in file units (centimetres or degrees in
/// practice): beyond it no body is plausible and IK would only see infinities.
const MAX_VALUE: f32 = 1.0e6;

impl Bvh {
    /// Parses a whole BVH text.
    pub fn parse(text: &str) -> Result<Bvh, BvhError> {
        let mut tokens = Tokens::new(text);
        tokens.expect("HIERARCHY")?;
        let mut joints = Vec::new();
        let mut channel_count = 0;
        while tokens
            .peek()
            .is_some_and(|t| t.eq_ignore_ascii_case("ROOT"))
        {
            tokens.next("ROOT")?;
            parse_joint(&mut tokens, None, 0, &mut joints, &mut channel_count)?;
        }
        if joints.is_empty() {
            return Err(tokens.error(BvhErrorKind::Structure(
                "the hierarchy has no ROOT joint".into(),
            )));
        }
        tokens.expect("MOTION")?;
        tokens.expect("Frames:")?;
        let declared = tokens.number("the frame count")?;
        if declared < 0.0 || declared.fract() != 0.0 {
            return Err(tokens.error(BvhErrorKind::BadNumber {
                token: declared.to_string(),
            }));
        }
        let declared = declared as usize;
        tokens.expect("Frame")?;
        tokens.expect("Time:")?;
        let frame_time_line = tokens.line();
        let frame_time = tokens.number("the frame time")?;
        if frame_time <= 0.0 {
            return Err(BvhError {
                line: frame_time_line,
                kind: BvhErrorKind::Structure(format!(
                    "Frame Time must be positive, got {frame_time}"
                )),
            });
        }
        let values = parse_frames(&mut tokens, declared, channel_count)?;
        Ok(Bvh {
            joints,
            frame_time,
            channel_count,
            values,
        })
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.values
            .len()
            .checked_div(self.channel_count)
            .unwrap_or(0)
    }

    /// Frames per second.
    pub fn fps(&self) -> f32 {
        1.0 / self.frame_time
    }

    /// The channel values of one frame (empty for an index out of range, or a hierarchy
    /// without channels).
    pub fn frame(&self, index: usize) -> &[f32] {
        let start = index.saturating_mul(self.channel_count);
        self.values
            .get(start..start + self.channel_count)
            .unwrap_or(&[])
    }

    /// Index of a joint by exact name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// World transform of every joint for a frame (`None` = the zero-rotation rest pose of
    /// the offsets), in file units with positions multiplied by `scale`.
    pub fn world_transforms(&self, frame: Option<usize>, scale: f32) -> Vec<RigidTransform> {
        let values = frame.map(|i| self.frame(i)).unwrap_or(&[]);
        let mut world: Vec<RigidTransform> = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let mut translation = joint.offset;
            let mut rotation = Quat::IDENTITY;
            for (k, channel) in joint.channels.iter().enumerate() {
                let Some(&v) = values.get(joint.first_channel + k) else {
                    continue;
                };
                match channel {
                    Channel::Xposition => translation.x = v,
                    Channel::Yposition => translation.y = v,
                    Channel::Zposition => translation.z = v,
                    Channel::Xrotation => rotation *= Quat::from_rotation_x(v.to_radians()),
                    Channel::Yrotation => rotation *= Quat::from_rotation_y(v.to_radians()),
                    Channel::Zrotation => rotation *= Quat::from_rotation_z(v.to_radians()),
                }
            }
            let local = RigidTransform::new(translation * scale, rotation);
            let transform = match joint.parent.and_then(|p| world.get(p)) {
                Some(parent) => parent.mul(&local),
                None => local,
            };
            world.push(transform);
        }
        world
    }

    /// World positions of every joint and end site for a frame (see
    /// [`Bvh::world_transforms`]).
    pub fn world_points(&self, frame: Option<usize>, scale: f32) -> Vec<Vec3> {
        let world = self.world_transforms(frame, scale);
        let mut points: Vec<Vec3> = world.iter().map(|t| t.translation).collect();
        for (joint, transform) in self.joints.iter().zip(&world) {
            if let Some(end) = joint.end_site {
                points.push(transform.transform_point(end * scale));
            }
        }
        points
    }

    /// Vertical extent (max y − min y) of joints and end sites for a frame.
    pub fn height(&self, frame: Option<usize>, scale: f32) -> f32 {
        let points = self.world_points(frame, scale);
        let (lo, hi) = points
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        if hi >= lo { hi - lo } else { 0.0 }
    }
}

fn parse_joint(
    tokens: &mut Tokens<'_>,
    parent: Option<usize>,
    depth: usize,
    joints: &mut Vec<BvhJoint>,
    channel_count: &mut usize,
) -> Result<(), BvhError> {
    if depth > MAX_DEPTH || joints.len() >= MAX_JOINTS {
        return Err(tokens.error(BvhErrorKind::Structure(
            "the hierarchy is too deep or too large".into(),
        )));
    }
    let name = tokens.name()?;
    tokens.expect("{")?;
    tokens.expect("OFFSET")?;
    let offset_line = tokens.line();
    let offset = Vec3::new(
        tokens.number("OFFSET x")?,
        tokens.number("OFFSET y")?,
        tokens.number("OFFSET z")?,
    );
    if offset.abs().max_element() > MAX_VALUE {
        return Err(BvhError {
            line: offset_line,
            kind: BvhErrorKind::Structure(format!(
                "OFFSET {offset} is not a plausible bone (at most {MAX_VALUE:e} units)"
            )),
        });
    }
    let mut channels = Vec::new();
    if tokens
        .peek()
        .is_some_and(|t| t.eq_ignore_ascii_case("CHANNELS"))
    {
        tokens.next("CHANNELS")?;
        let declared_line = tokens.line();
        let declared = tokens.number("the channel count")?;
        if !(0.0..=6.0).contains(&declared) || declared.fract() != 0.0 {
            return Err(BvhError {
                line: declared_line,
                kind: BvhErrorKind::BadChannels(format!(
                    "{declared} channels (a joint has 0 to 6)"
                )),
            });
        }
        let declared = declared as usize;
        for listed in 0..declared {
            let line = tokens.line();
            let token = tokens.next("a channel name")?;
            let channel = Channel::parse(token).ok_or_else(|| BvhError {
                line,
                kind: BvhErrorKind::ChannelCount {
                    declared,
                    listed,
                    found: shown(token),
                },
            })?;
            if channels.contains(&channel) {
                return Err(BvhError {
                    line,
                    kind: BvhErrorKind::BadChannels(format!("{token} listed twice")),
                });
            }
            channels.push(channel);
        }
    }
    let index = joints.len();
    joints.push(BvhJoint {
        name,
        parent,
        offset,
        first_channel: *channel_count,
        channels,
        end_site: None,
    });
    *channel_count += joints[index].channels.len();
    loop {
        let line = tokens.line();
        let token = tokens.next("JOINT, End Site or }")?;
        if token == "}" {
            return Ok(());
        } else if token.eq_ignore_ascii_case("JOINT") {
            parse_joint(tokens, Some(index), depth + 1, joints, channel_count)?;
        } else if token.eq_ignore_ascii_case("End") {
            tokens.expect("Site")?;
            tokens.expect("{")?;
            tokens.expect("OFFSET")?;
            let end = Vec3::new(
                tokens.number("OFFSET x")?,
                tokens.number("OFFSET y")?,
                tokens.number("OFFSET z")?,
            );
            tokens.expect("}")?;
            joints[index].end_site.get_or_insert(end);
        } else if Channel::parse(token).is_some() {
            let declared = joints[index].channels.len();
            return Err(BvhError {
                line,
                kind: BvhErrorKind::BadChannels(format!(
                    "CHANNELS declares {declared} channels but lists more ({token})"
                )),
            });
        } else {
            return Err(BvhError {
                line,
                kind: BvhErrorKind::Expected {
                    expected: "JOINT, End Site or }".into(),
                    found: shown(token),
                },
            });
        }
    }
}

/// Reads the frame lines after `Frame Time:`; one line per frame.
fn parse_frames(
    tokens: &mut Tokens<'_>,
    declared: usize,
    channel_count: usize,
) -> Result<Vec<f32>, BvhError> {
    // Frames are line-based: group the remaining tokens by line. A value takes at least two
    // bytes of text, which bounds what a lying `Frames:` count can reserve.
    let room = tokens.rest.len() / 2 + 1;
    let mut values = Vec::with_capacity(room.min(declared.saturating_mul(channel_count)));
    let mut frame = 0;
    while let Some((line, _)) = tokens.peek_token() {
        let start = values.len();
        while let Some((l, token)) = tokens.peek_token() {
            if l != line {
                break;
            }
            let v = parse_number(token)
                .filter(|v| v.abs() <= MAX_VALUE)
                .ok_or(BvhError {
                    line,
                    kind: BvhErrorKind::BadNumber {
                        token: shown(token),
                    },
                })?;
            values.push(v);
            tokens.take();
        }
        if frame >= declared {
            return Err(BvhError {
                line,
                kind: BvhErrorKind::ExtraFrames { declared },
            });
        }
        let got = values.len() - start;
        if got != channel_count {
            return Err(BvhError {
                line,
                kind: BvhErrorKind::FrameLength {
                    frame,
                    expected: channel_count,
                    got,
                },
            });
        }
        frame += 1;
    }
    if frame < declared && channel_count > 0 {
        return Err(BvhError {
            line: tokens.last_line,
            kind: BvhErrorKind::MissingFrames {
                declared,
                found: frame,
            },
        });
    }
    Ok(values)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A two-joint arm: root with 6 channels (XYZ position, ZXY rotation), one child with
    /// YXZ rotation order, an end site; two frames.
    pub const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Left Arm
  {
    OFFSET 1 0 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 1 0 0 0 0 0 0 0
5 1 0 90 0 0 0 0 90
";

    #[test]
    fn absurd_values_and_huge_tokens_are_refused_briefly() {
        let huge_offset = SMALL.replacen("OFFSET 1 0 0", "OFFSET 1e30 0 0", 1);
        let e = Bvh::parse(&huge_offset).expect_err("absurd offset");
        assert!(e.to_string().contains("plausible"), "{e}");
        let huge_value = SMALL.replacen("5 1 0 90", "5 1e20 0 90", 1);
        assert!(Bvh::parse(&huge_value).is_err());
        let token = "7".repeat(5_000_000) + "x";
        let e = Bvh::parse(&SMALL.replacen("5 1 0 90", &format!("5 {token} 0 90"), 1))
            .expect_err("bad token");
        assert!(e.to_string().len() < 200, "{} bytes", e.to_string().len());
        assert_eq!(e.line, 20);
    }

    #[test]
    fn small_file_parses_with_names_channels_and_order() {
        let bvh = Bvh::parse(SMALL).expect("parses");
        assert_eq!(bvh.joints.len(), 2);
        assert_eq!(bvh.joints[1].name, "Left Arm");
        assert_eq!(bvh.joints[1].first_channel, 6);
        assert_eq!(
            bvh.joints[1].channels,
            [Channel::Yrotation, Channel::Xrotation, Channel::Zrotation]
        );
        assert_eq!(bvh.frame_count(), 2);
        assert_eq!(bvh.fps(), 2.0);
        let rest = bvh.world_points(None, 1.0);
        assert_eq!(rest, [Vec3::ZERO, Vec3::X, Vec3::new(2.0, 0.0, 0.0)]);
    }

    #[test]
    fn rotations_compose_in_listed_order() {
        let bvh = Bvh::parse(SMALL).expect("parses");
        // Frame 1: root at (5,1,0) turned 90° about Z; the child turned 90° about its Z.
        let points = bvh.world_points(Some(1), 2.0);
        assert!(points[0].abs_diff_eq(Vec3::new(10.0, 2.0, 0.0), 1e-5));
        // Root Z 90° maps +X to +Y: the child joint sits 2 above the root.
        assert!(
            points[1].abs_diff_eq(Vec3::new(10.0, 4.0, 0.0), 1e-5),
            "{}",
            points[1]
        );
        // The child's own 90° about Z turns its +X (already +Y) to −X: end site to the left.
        assert!(
            points[2].abs_diff_eq(Vec3::new(8.0, 4.0, 0.0), 1e-5),
            "{}",
            points[2]
        );
        // ZXY composition differs from XYZ: check one mixed rotation against glam directly.
        let text = SMALL.replace("5 1 0 90 0 0 0 0 90", "0 0 0 30 40 50 0 0 0");
        let bvh = Bvh::parse(&text).expect("parses");
        let q = bvh.world_transforms(Some(1), 1.0)[0].rotation;
        let expected = Quat::from_rotation_z(30_f32.to_radians())
            * Quat::from_rotation_x(40_f32.to_radians())
            * Quat::from_rotation_y(50_f32.to_radians());
        assert!(q.abs_diff_eq(expected, 1e-6));
    }

    fn err(text: &str) -> BvhError {
        Bvh::parse(text).expect_err("must fail")
    }

    #[test]
    fn malformed_files_give_clear_errors() {
        let truncated = &SMALL[..SMALL.len() - 12];
        assert!(matches!(
            err(truncated).kind,
            BvhErrorKind::FrameLength { frame: 1, .. }
        ));
        let missing_frame = SMALL.replace("Frames: 2", "Frames: 3");
        let e = err(&missing_frame);
        assert!(
            matches!(
                e.kind,
                BvhErrorKind::MissingFrames {
                    declared: 3,
                    found: 2
                }
            ),
            "{e}"
        );
        let cut_hierarchy = &SMALL[..80];
        assert!(matches!(
            err(cut_hierarchy).kind,
            BvhErrorKind::UnexpectedEnd { .. }
        ));
        let wrong_count = SMALL.replace(
            "CHANNELS 3 Yrotation Xrotation Zrotation",
            "CHANNELS 3 Yrotation Xrotation",
        );
        let e = err(&wrong_count);
        assert!(
            matches!(
                e.kind,
                BvhErrorKind::ChannelCount {
                    declared: 3,
                    listed: 2,
                    ..
                }
            ),
            "{e}"
        );
        assert_eq!(e.line, 10, "points at the token after the short list");
        let bad_number = SMALL.replace("5 1 0 90", "5 1 zero 90");
        let e = err(&bad_number);
        assert_eq!(e.line, 20);
        assert!(e.to_string().contains("\"zero\" is not a number"), "{e}");
        let too_many = SMALL.replace("CHANNELS 3 Y", "CHANNELS 9 Y");
        assert!(matches!(err(&too_many).kind, BvhErrorKind::BadChannels(_)));
        assert!(matches!(
            err("HIERARCHY\nMOTION\n").kind,
            BvhErrorKind::Structure(_)
        ));
        assert!(matches!(err("").kind, BvhErrorKind::UnexpectedEnd { .. }));
        let extra = SMALL.to_owned() + "1 2 3 4 5 6 7 8 9\n";
        assert!(matches!(
            err(&extra).kind,
            BvhErrorKind::ExtraFrames { declared: 2 }
        ));
        let nan = SMALL.replace("5 1 0 90", "5 1 NaN 90");
        assert!(matches!(err(&nan).kind, BvhErrorKind::BadNumber { .. }));
        let zero_time = SMALL.replace("Frame Time: 0.5", "Frame Time: 0");
        assert!(matches!(err(&zero_time).kind, BvhErrorKind::Structure(_)));
    }

    #[test]
    fn every_prefix_of_a_file_fails_cleanly_or_parses() {
        for cut in 0..SMALL.len() {
            if let Some(prefix) = SMALL.get(..cut) {
                let _ = Bvh::parse(prefix);
            }
        }
    }
}
