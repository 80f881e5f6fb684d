//! Retargeting a BVH clip onto the normalized humanoid of a [`Skeleton`] by joint-name
//! mapping with rest-pose alignment.
//!
//! Per mapped target bone `b` with source joint `s` and target chain child `c`:
//! `A_b` = the swing from the source's zero-pose direction `s → s(c)` to the target's T-pose
//! direction `b → c` (bones without a usable direction inherit their parent's `A`). A frame's
//! target world rotation is `G_b = W_s · A_b⁻¹` (the bone points where the source bone points
//! and keeps its twist); unmapped target bones follow their parent; local rotations are
//! `G_parent⁻¹ · G_b`. Source joints without a counterpart (`LHipJoint`, `lowerneck`, fingers
//! the target lacks) fold into the next mapped child automatically, since only world
//! rotations are read. The source is first turned about +Y so its left side lies at +X (our
//! facing), and the hips translation is scaled by target / source leg length (thigh + shin;
//! hips heights when legs are unmapped). Mocap zero poses are rarely anatomical standing
//! poses (CMU's ankles sit 2 cm above the toes at rest but 10 cm when standing), so by
//! default the clip is then shifted vertically so its typical planted foot (the 10th
//! percentile over frames of the lowest foot or toe joint) sits at the target's rest height
//! of that joint.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, Skeleton};

use super::names::{NamingScheme, bone_for_name, detect_scheme};
use super::parse::Bvh;

/// Candidate units (metres per file unit) for scale detection: metres, centimetres,
/// millimetres, inches and the CMU unit ((1/0.45)·2.54/100 m).
pub const UNIT_CANDIDATES: [(f32, &str); 5] = [
    (1.0, "m"),
    (0.01, "cm"),
    (0.001, "mm"),
    (0.0254, "inch"),
    (0.056_444, "CMU unit"),
];

/// The height a human figure is assumed to have for unit detection, metres.
const TYPICAL_FIGURE_HEIGHT_M: f32 = 1.7;

/// Guesses the file's unit: the candidate that makes the zero-pose figure height closest to
/// 1.7 m in ratio. Falls back to 1 for a flat figure.
pub fn detect_unit_scale(bvh: &Bvh) -> f32 {
    let height_units = bvh.height(None, 1.0);
    if !(height_units.is_finite() && height_units > 0.0) {
        return 1.0;
    }
    UNIT_CANDIDATES
        .iter()
        .map(|&(scale, _)| {
            (
                scale,
                (height_units * scale / TYPICAL_FIGURE_HEIGHT_M).ln().abs(),
            )
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(scale, _)| scale)
        .unwrap_or(1.0)
}

/// Retargeting settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RetargetOptions {
    /// Metres per file unit; `None` detects it ([`detect_unit_scale`]).
    pub unit_scale: Option<f32>,
    /// Move the clip so the first frame's hips are above the origin (keeps height).
    pub recentre: bool,
    /// Shift the clip vertically so planted feet meet the target's floor (module docs).
    pub align_floor: bool,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        Self {
            unit_scale: None,
            recentre: true,
            align_floor: true,
        }
    }
}

/// Why a clip cannot be retargeted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RetargetError {
    /// No joint maps to the hips.
    #[error("no BVH joint maps to the hips (names: {0})")]
    NoHips(String),
    /// The explicit scale is not a positive number.
    #[error("the unit scale must be positive and finite, got {0}")]
    BadScale(f32),
}

/// Which source joint drives each humanoid bone.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointMapping {
    /// The naming scheme detected.
    pub scheme: NamingScheme,
    /// `(bone, joint index)`, one per mapped bone, in bone order.
    pub bones: Vec<(HumanoidBone, usize)>,
    /// Names of joints that map to no bone (folded into children).
    pub unmapped: Vec<String>,
}

impl JointMapping {
    /// Maps a file's joints by name; a bone claimed twice keeps the joint nearer the root.
    pub fn of(bvh: &Bvh) -> Self {
        let scheme = detect_scheme(bvh.joints.iter().map(|j| j.name.as_str()));
        let mut by_bone: [Option<usize>; HumanoidBone::COUNT] = [None; HumanoidBone::COUNT];
        let mut unmapped = Vec::new();
        for (index, joint) in bvh.joints.iter().enumerate() {
            match bone_for_name(&joint.name, scheme) {
                Some(bone) if by_bone[bone.index()].is_none() => {
                    by_bone[bone.index()] = Some(index)
                }
                _ => unmapped.push(joint.name.clone()),
            }
        }
        let bones = HumanoidBone::ALL
            .iter()
            .filter_map(|&b| by_bone[b.index()].map(|j| (b, j)))
            .collect();
        Self {
            scheme,
            bones,
            unmapped,
        }
    }

    /// The joint driving a bone.
    pub fn joint(&self, bone: HumanoidBone) -> Option<usize> {
        self.bones.iter().find(|(b, _)| *b == bone).map(|&(_, j)| j)
    }
}

/// A clip retargeted onto a skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct RetargetedClip {
    /// One pose per file frame.
    pub frames: Vec<Pose>,
    /// Seconds per frame.
    pub frame_time: f32,
    /// Metres per file unit used.
    pub unit_scale: f32,
    /// Target / source leg length (the hips translation factor).
    pub height_ratio: f32,
    /// Metres added to every hips height by floor alignment.
    pub floor_shift: f32,
    /// How joints were mapped.
    pub mapping: JointMapping,
}

impl RetargetedClip {
    /// Duration in seconds (frames × frame time).
    pub fn duration(&self) -> f64 {
        self.frames.len() as f64 * f64::from(self.frame_time)
    }
}

/// Yaw that turns the source so its left side points to +X.
fn facing_correction(rest: &[Vec3], mapping: &JointMapping) -> Quat {
    use HumanoidBone as B;
    let pairs = [
        (B::LeftUpperLeg, B::RightUpperLeg),
        (B::LeftUpperArm, B::RightUpperArm),
        (B::LeftShoulder, B::RightShoulder),
    ];
    for (left, right) in pairs {
        if let (Some(l), Some(r)) = (mapping.joint(left), mapping.joint(right)) {
            let lateral = rest[l] - rest[r];
            if lateral.x.hypot(lateral.z) > 1e-6 {
                return Quat::from_rotation_y(lateral.z.atan2(lateral.x));
            }
        }
    }
    Quat::IDENTITY
}

/// Retargets every frame of `bvh` onto `skeleton`.
pub fn retarget(
    bvh: &Bvh,
    skeleton: &Skeleton,
    options: RetargetOptions,
) -> Result<RetargetedClip, RetargetError> {
    let unit_scale = match options.unit_scale {
        Some(s) if s.is_finite() && s > 0.0 => s,
        Some(s) => return Err(RetargetError::BadScale(s)),
        None => detect_unit_scale(bvh),
    };
    let mapping = JointMapping::of(bvh);
    let hips_joint = mapping.joint(HumanoidBone::Hips).ok_or_else(|| {
        RetargetError::NoHips(
            bvh.joints
                .iter()
                .map(|j| j.name.as_str())
                .take(8)
                .collect::<Vec<_>>()
                .join(", "),
        )
    })?;
    let rest_world = bvh.world_transforms(None, unit_scale);
    let rest: Vec<Vec3> = rest_world.iter().map(|t| t.translation).collect();
    let facing = facing_correction(&rest, &mapping);
    let alignment = rest_alignment(skeleton, &mapping, &rest, facing);

    let height_ratio = leg_length_ratio(skeleton, &mapping, &rest)
        .or_else(|| hips_height_ratio(bvh, skeleton, &rest, hips_joint, unit_scale))
        .unwrap_or(1.0);
    let mut frames = Vec::with_capacity(bvh.frame_count());
    let mut origin_xz: Option<Vec3> = None;
    for f in 0..bvh.frame_count() {
        let world = bvh.world_transforms(Some(f), unit_scale);
        let mut global = [Quat::IDENTITY; HumanoidBone::COUNT];
        let mut rotations = [Quat::IDENTITY; HumanoidBone::COUNT];
        for bone in skeleton.bones() {
            let parent_global = skeleton
                .parent(bone)
                .map(|p| global[p.index()])
                .unwrap_or(Quat::IDENTITY);
            let g = match mapping.joint(bone).and_then(|j| world.get(j)) {
                Some(source) => (facing
                    * source.rotation
                    * facing.inverse()
                    * alignment[bone.index()].inverse())
                .normalize(),
                None => parent_global,
            };
            global[bone.index()] = g;
            rotations[bone.index()] = (parent_global.inverse() * g).normalize();
        }
        let hips_source = facing
            * world
                .get(hips_joint)
                .map(|t| t.translation)
                .unwrap_or(Vec3::ZERO);
        let mut hips = hips_source * height_ratio;
        if options.recentre {
            let origin = *origin_xz.get_or_insert(Vec3::new(hips.x, 0.0, hips.z));
            hips -= origin;
        }
        frames.push(Pose {
            hips_position: hips,
            rotations,
        });
    }
    let floor_shift = if options.align_floor {
        floor_shift(skeleton, &frames)
    } else {
        0.0
    };
    for pose in &mut frames {
        pose.hips_position.y += floor_shift;
    }
    Ok(RetargetedClip {
        frames,
        frame_time: bvh.frame_time,
        unit_scale,
        height_ratio,
        floor_shift,
        mapping,
    })
}

/// Target / source thigh + shin length, when both legs' joints are mapped on one side.
fn leg_length_ratio(skeleton: &Skeleton, mapping: &JointMapping, rest: &[Vec3]) -> Option<f32> {
    use HumanoidBone as B;
    let chain = [B::LeftUpperLeg, B::LeftLowerLeg, B::LeftFoot];
    let mut source = 0.0;
    let mut target = 0.0;
    for pair in chain.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        source += (rest[mapping.joint(b)?] - rest[mapping.joint(a)?]).length();
        target += (skeleton.rest_position(b)? - skeleton.rest_position(a)?).length();
    }
    (source > 1e-6 && target > 1e-6).then(|| target / source)
}

/// Target / source hips height above the lowest rest point.
fn hips_height_ratio(
    bvh: &Bvh,
    skeleton: &Skeleton,
    rest: &[Vec3],
    hips_joint: usize,
    unit_scale: f32,
) -> Option<f32> {
    let source_floor = bvh
        .world_points(None, unit_scale)
        .iter()
        .map(|p| p.y)
        .fold(f32::INFINITY, f32::min);
    let source = rest.get(hips_joint)?.y - source_floor;
    let target_floor = skeleton
        .bones()
        .filter_map(|b| skeleton.rest_position(b))
        .map(|p| p.y)
        .fold(0.0, f32::min);
    let target = skeleton.rest_position(HumanoidBone::Hips)?.y - target_floor;
    (source > 1e-6 && target > 1e-6).then(|| target / source)
}

/// The vertical shift that puts the clip's typical planted foot at the target's rest
/// height of its lowest foot joint (0 without feet).
fn floor_shift(skeleton: &Skeleton, frames: &[Pose]) -> f32 {
    use HumanoidBone as B;
    let feet: Vec<HumanoidBone> = [B::LeftFoot, B::RightFoot, B::LeftToes, B::RightToes]
        .into_iter()
        .filter(|&b| skeleton.has(b))
        .collect();
    let Some(rest_low) = feet
        .iter()
        .filter_map(|&b| skeleton.rest_position(b))
        .map(|p| p.y)
        .reduce(f32::min)
    else {
        return 0.0;
    };
    let mut lowest: Vec<f32> = frames
        .iter()
        .filter_map(|pose| {
            let world = skeleton.world_transforms(pose);
            feet.iter()
                .map(|b| world[b.index()].translation.y)
                .reduce(f32::min)
        })
        .filter(|y| y.is_finite())
        .collect();
    if lowest.is_empty() {
        return 0.0;
    }
    lowest.sort_by(f32::total_cmp);
    rest_low - lowest[lowest.len() / 10]
}

/// `A_b` per bone (see the module docs).
fn rest_alignment(
    skeleton: &Skeleton,
    mapping: &JointMapping,
    rest: &[Vec3],
    facing: Quat,
) -> [Quat; HumanoidBone::COUNT] {
    let mut alignment = [Quat::IDENTITY; HumanoidBone::COUNT];
    for bone in skeleton.bones() {
        let inherited = skeleton
            .parent(bone)
            .map(|p| alignment[p.index()])
            .unwrap_or(Quat::IDENTITY);
        let own = mapping.joint(bone).and_then(|source| {
            let child = std::iter::once(skeleton.chain_child(bone))
                .flatten()
                .chain(skeleton.children(bone))
                .find(|&c| mapping.joint(c).is_some())?;
            let source_dir = facing * (rest[mapping.joint(child)?] - rest[source]);
            let target_dir = skeleton.rest_position(child)? - skeleton.rest_position(bone)?;
            let (s, t) = (source_dir.try_normalize()?, target_dir.try_normalize()?);
            Some(Quat::from_rotation_arc(s, t))
        });
        alignment[bone.index()] = own.unwrap_or(inherited);
    }
    alignment
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::mannequin;

    /// A tiny humanoid in centimetres, arms down, facing −Z (left side at −X), 2 frames.
    const ARMS_DOWN_CM: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 95 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Spine { OFFSET 0 10 0 CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT Neck { OFFSET 0 45 0 CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT Head { OFFSET 0 10 0 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 20 0 } }
    }
    JOINT LeftArm { OFFSET -18 40 0 CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT LeftForeArm { OFFSET 0 -28 0 CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT LeftHand { OFFSET 0 -25 0 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 -8 0 } } } }
    JOINT RightArm { OFFSET 18 40 0 CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT RightForeArm { OFFSET 0 -28 0 CHANNELS 3 Zrotation Yrotation Xrotation
        JOINT RightHand { OFFSET 0 -25 0 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 -8 0 } } } }
  }
  JOINT LeftUpLeg { OFFSET -9 -5 0 CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT LeftLeg { OFFSET 0 -42 0 CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT LeftFoot { OFFSET 0 -42 0 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 -6 -12 } } } }
  JOINT RightUpLeg { OFFSET 9 -5 0 CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT RightLeg { OFFSET 0 -42 0 CHANNELS 3 Zrotation Yrotation Xrotation
      JOINT RightFoot { OFFSET 0 -42 0 CHANNELS 3 Zrotation Yrotation Xrotation End Site { OFFSET 0 -6 -12 } } } }
}
MOTION
Frames: 2
Frame Time: 0.04
0 95 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
0 95 -100 0 0 0 0 0 0 0 0 0 0 0 0 90 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
";

    #[test]
    fn units_are_detected() {
        let bvh = Bvh::parse(ARMS_DOWN_CM).expect("parses");
        assert_eq!(detect_unit_scale(&bvh), 0.01);
    }

    #[test]
    fn arms_down_source_facing_away_is_aligned_and_turned() {
        let bvh = Bvh::parse(ARMS_DOWN_CM).expect("parses");
        let skeleton = mannequin::skeleton();
        let clip = retarget(&bvh, &skeleton, RetargetOptions::default()).expect("retargets");
        assert_eq!(clip.mapping.scheme, NamingScheme::MotionBuilder);
        let world = skeleton.world_transforms(&clip.frames[0]);
        let at = |b: HumanoidBone| world[b.index()].translation;
        // Zero pose = arms down: the target's hands hang below its shoulders...
        let (shoulder, hand) = (at(HumanoidBone::LeftUpperArm), at(HumanoidBone::LeftHand));
        assert!(hand.y < shoulder.y - 0.4, "{shoulder} {hand}");
        assert!((hand.x - shoulder.x).abs() < 1e-4);
        // ...and the source's left (−X, since it faces −Z) is our left (+X).
        assert!(hand.x > 0.0);
        // Frame 1 walks 1 m toward the source's front (−Z there): our +Z, scaled by height.
        let travel = clip.frames[1].hips_position - clip.frames[0].hips_position;
        assert!(
            (travel.z - clip.height_ratio).abs() < 1e-4,
            "{travel} ratio {}",
            clip.height_ratio
        );
        // The left arm raised 90° about the source Z... stays a pure swing of the arm.
        let world1 = skeleton.world_transforms(&clip.frames[1]);
        let raised = world1[HumanoidBone::LeftHand.index()].translation
            - world1[HumanoidBone::LeftUpperArm.index()].translation;
        assert!(raised.y.abs() < 1e-3, "arm horizontal: {raised}");
        assert!(clip.frames.iter().all(Pose::is_finite));
    }

    #[test]
    fn missing_hips_and_bad_scale_are_errors() {
        let text = ARMS_DOWN_CM.replace("ROOT Hips", "ROOT Pelvis");
        let bvh = Bvh::parse(&text).expect("parses");
        let skeleton = mannequin::skeleton();
        assert!(matches!(
            retarget(&bvh, &skeleton, RetargetOptions::default()),
            Err(RetargetError::NoHips(_))
        ));
        let bvh = Bvh::parse(ARMS_DOWN_CM).expect("parses");
        let bad = RetargetOptions {
            unit_scale: Some(-1.0),
            ..RetargetOptions::default()
        };
        assert_eq!(
            retarget(&bvh, &skeleton, bad),
            Err(RetargetError::BadScale(-1.0))
        );
    }
}
