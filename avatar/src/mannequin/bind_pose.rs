//! Where a [`Variant`]'s joints and vertices sit in its bind pose, derived from the default
//! mannequin's.
//!
//! The body code builds the default shape only. A variant is a per-joint map from the
//! default's world bind pose to its own (scale about the neck for the head, a turn about the
//! shoulder joint for the A-pose, a uniform scale for the height), applied to every vertex
//! as a linear blend over its skin weights — the same blend skinning does, so the bound mesh
//! is exactly what posing the default would give. Rest rotations and removed bones change
//! only the joint frames and the weights' joint indices. The default variant skips all of
//! it, so its file stays byte-identical.

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::body::Part;
use super::rig::{self, Joint};
use super::variant::{RestStyle, Variant};
use crate::HumanoidBone;

/// How far the A-pose lowers each arm from the T-pose, degrees.
const A_POSE_DEGREES: f64 = 45.0;

/// The bind pose of one variant, over the default's joints (the *source* joints of
/// [`rig::joints`]) and the joints the file keeps.
pub(crate) struct BindPose {
    /// Per source joint: the map from the default world bind pose to this variant's.
    deform: Vec<DAffine3>,
    /// Per source joint: its world rest rotation in the file.
    rotation: Vec<DQuat>,
    /// Per source joint: the file's joint index that takes its weights (its own, or its
    /// nearest kept ancestor's when the bone is removed).
    remap: Vec<u8>,
    /// The source joint of each of the file's joints, in order.
    kept: Vec<usize>,
    /// The default's joints.
    source: Vec<Joint>,
    /// Whether vertices move at all (not for rest rotations or removed bones alone).
    moves_vertices: bool,
    /// Whether this is the default avatar: then every value is passed through untouched.
    identity: bool,
}

/// Whether source joint `j` is `bone` or below it.
fn is_under(source: &[Joint], mut j: usize, bone: HumanoidBone) -> bool {
    loop {
        if source[j].humanoid == Some(bone) {
            return true;
        }
        match source[j].parent {
            Some(p) => j = p,
            None => return false,
        }
    }
}

/// A fixed, arbitrary, clearly non-identity rotation for joint `j` (40°–160° about an axis
/// that differs per joint), so the rest frames look like an exporter's.
fn arbitrary_rotation(j: usize) -> DQuat {
    let t = j as f64;
    let axis = DVec3::new(
        (1.7 * t + 0.3).sin(),
        (2.3 * t + 1.1).cos(),
        (0.7 * t + 2.0).sin() + 0.5,
    )
    .try_normalize()
    .unwrap_or(DVec3::Y);
    let angle = (40.0 + 20.0 * (j % 7) as f64).to_radians();
    DQuat::from_axis_angle(axis, angle)
}

/// Scale by `factor` about `centre`.
fn scale_about(centre: DVec3, factor: f64) -> DAffine3 {
    DAffine3::from_translation(centre)
        * DAffine3::from_scale(DVec3::splat(factor))
        * DAffine3::from_translation(-centre)
}

impl BindPose {
    /// The bind pose of `variant`.
    pub(crate) fn new(variant: &Variant) -> Self {
        let source = rig::joints(&super::skeleton());
        let body = DAffine3::from_scale(DVec3::splat(variant.height_scale()));
        let head = scale_about(rig::rest(HumanoidBone::Neck), variant.head_factor());
        let arm_turn = |upper: HumanoidBone, sign: f64| {
            let turn = DQuat::from_rotation_z(-sign * A_POSE_DEGREES.to_radians());
            let pivot = rig::rest(upper);
            let map = DAffine3::from_translation(pivot)
                * DAffine3::from_quat(turn)
                * DAffine3::from_translation(-pivot);
            (upper, turn, map)
        };
        let arms = match variant.rest {
            RestStyle::TPose => Vec::new(),
            RestStyle::APose => vec![
                arm_turn(HumanoidBone::LeftUpperArm, 1.0),
                arm_turn(HumanoidBone::RightUpperArm, -1.0),
            ],
        };
        let mut deform = Vec::with_capacity(source.len());
        let mut rotation = Vec::with_capacity(source.len());
        for j in 0..source.len() {
            let mut map = DAffine3::IDENTITY;
            let mut turn = DQuat::IDENTITY;
            if is_under(&source, j, HumanoidBone::Head) {
                map = head;
            }
            for &(upper, arm_rotation, arm_map) in &arms {
                if is_under(&source, j, upper) {
                    map = arm_map * map;
                    turn = arm_rotation;
                }
            }
            deform.push(body * map);
            let own = if variant.rotated_rest {
                arbitrary_rotation(j)
            } else {
                DQuat::IDENTITY
            };
            rotation.push(turn * own);
        }
        let keep = |joint: &Joint| {
            variant.optional_bones || joint.humanoid.is_none_or(HumanoidBone::is_required)
        };
        let mut remap = Vec::with_capacity(source.len());
        let mut kept = Vec::new();
        for (j, joint) in source.iter().enumerate() {
            let index = if keep(joint) {
                kept.push(j);
                (kept.len() - 1) as u8
            } else {
                // Parents come first, so the parent's entry exists; hips are always kept.
                joint.parent.map_or(0, |p| remap[p])
            };
            remap.push(index);
        }
        Self {
            deform,
            rotation,
            remap,
            kept,
            source,
            moves_vertices: variant.height_scale() != 1.0
                || variant.head_factor() != 1.0
                || variant.rest != RestStyle::TPose,
            identity: variant.is_default_shape(),
        }
    }

    /// The file's joints in skin order (parents first), with their bind positions and
    /// world rest rotations.
    pub(crate) fn joints(&self) -> Vec<Joint> {
        if self.identity {
            return self.source.clone();
        }
        self.kept
            .iter()
            .map(|&j| {
                let s = &self.source[j];
                Joint {
                    name: s.name.clone(),
                    humanoid: s.humanoid,
                    rest_in_world: self.deform[j]
                        .transform_point3(s.rest_in_world.as_dvec3())
                        .as_vec3(),
                    rest_rotation: self.rotation[j].as_quat().normalize(),
                    parent: s.parent.map(|p| self.remap[p] as usize),
                }
            })
            .collect()
    }

    /// The file's joint index that a source joint's weights go to.
    pub(crate) fn joint_index(&self, source_joint: u8) -> u8 {
        self.remap.get(source_joint as usize).copied().unwrap_or(0)
    }

    /// The blended map of a vertex with these (source-joint) influences.
    fn blended(&self, influences: &[(u8, f64)]) -> DAffine3 {
        let total: f64 = influences.iter().map(|&(_, w)| w.max(0.0)).sum();
        if total <= 0.0 {
            return self.deform[0];
        }
        let mut matrix3 = DMat3::ZERO;
        let mut translation = DVec3::ZERO;
        for &(j, w) in influences {
            let Some(map) = self.deform.get(j as usize) else {
                continue;
            };
            let w = w.max(0.0) / total;
            matrix3 += map.matrix3 * w;
            translation += map.translation * w;
        }
        DAffine3::from_mat3_translation(matrix3, translation)
    }

    /// Moves a part (and its morph displacements) into this variant's bind pose and points
    /// its weights at the file's joints.
    pub(crate) fn reshape(&self, part: &mut Part, targets: &mut [Vec<DVec3>]) {
        if self.identity {
            return;
        }
        if self.moves_vertices {
            for (i, (vertex, influences)) in part
                .surface
                .vertices
                .iter_mut()
                .zip(&part.influences)
                .enumerate()
            {
                let map = self.blended(influences);
                vertex.position = map.transform_point3(vertex.position);
                for target in targets.iter_mut() {
                    if let Some(d) = target.get_mut(i) {
                        *d = map.transform_vector3(*d);
                    }
                }
            }
            part.surface.recompute_normals();
        }
        for influences in &mut part.influences {
            for (j, _) in influences.iter_mut() {
                *j = self.joint_index(*j);
            }
        }
    }

    /// The file's joint carrying something attached to `bone` in the default, and the
    /// attachment's offset in that joint's frame, for an `offset` given in the default's
    /// bone frame (world axes). Unchanged for the default avatar.
    pub(crate) fn attach(&self, bone: HumanoidBone, offset: [f64; 3]) -> (usize, [f64; 3]) {
        let j = rig::joint(bone) as usize;
        let file_joint = self.remap[j] as usize;
        if self.identity {
            return (file_joint, offset);
        }
        let in_default = self.source[j].rest_in_world.as_dvec3() + DVec3::from_array(offset);
        let in_variant = self.deform[j].transform_point3(in_default);
        let carrier = self.kept[file_joint];
        let carrier_at =
            self.deform[carrier].transform_point3(self.source[carrier].rest_in_world.as_dvec3());
        let local = self.rotation[carrier].inverse() * (in_variant - carrier_at);
        (file_joint, local.to_array())
    }

    /// How much lengths near source joint `j` grow (1 for the default).
    pub(crate) fn size_factor(&self, source_joint: usize) -> f64 {
        if self.identity {
            return 1.0;
        }
        self.deform
            .get(source_joint)
            .map_or(1.0, |m| m.matrix3.determinant().abs().cbrt())
    }

    /// Whether this is the default avatar.
    pub(crate) fn is_identity(&self) -> bool {
        self.identity
    }
}
