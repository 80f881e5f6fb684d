//! Where an avatar's *mesh* is, per body part, in any pose: the camera frames what is drawn,
//! not where the bones are, so a big stylised head, a tall hat or long legs stay in the shot.
//!
//! [`BodyBounds::new`] measures once per avatar: every rest-pose vertex goes to the humanoid
//! bone that dominates its skin weights (rigid meshes to the bone that moves their node),
//! and each bone keeps the box of its vertices in its own rest frame. [`BodyBounds::posed`]
//! then moves the eight corners of each box with the bone's posed node matrix, which costs a
//! few hundred transforms instead of skinning every vertex per frame. The boxes grow a little
//! where a bone bends (a corner swings wider than any vertex), never shrink.

use glam::{Mat4, Vec3};
use pliant_avatar::{Avatar, HumanoidBone};

/// An axis-aligned box in world metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The low corner.
    pub min: Vec3,
    /// The high corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around one point.
    pub fn point(p: Vec3) -> Self {
        Aabb { min: p, max: p }
    }

    /// This box grown to hold `p`.
    #[must_use]
    pub fn with_point(self, p: Vec3) -> Self {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The box around both.
    #[must_use]
    pub fn union(self, other: Aabb) -> Self {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The centre.
    pub fn centre(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The size along each axis.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

fn grow(slot: &mut Option<Aabb>, b: Aabb) {
    *slot = Some(slot.map_or(b, |a| a.union(b)));
}

/// The bones whose mesh is "the head": the skull and what hangs from it (hair and hats are
/// skinned to the head or to joints below it).
const HEAD: [HumanoidBone; 4] = [
    HumanoidBone::Head,
    HumanoidBone::LeftEye,
    HumanoidBone::RightEye,
    HumanoidBone::Jaw,
];

/// The trunk, for the width of a bust shot.
const TORSO: [HumanoidBone; 7] = [
    HumanoidBone::Hips,
    HumanoidBone::Spine,
    HumanoidBone::Chest,
    HumanoidBone::UpperChest,
    HumanoidBone::Neck,
    HumanoidBone::LeftShoulder,
    HumanoidBone::RightShoulder,
];

/// One bone's mesh box in its node's rest frame.
#[derive(Clone, Debug)]
struct BoneBox {
    bone: HumanoidBone,
    node: usize,
    box_in_node: Aabb,
}

/// Per-bone mesh boxes of one avatar (see the module doc).
#[derive(Clone, Debug, Default)]
pub struct BodyBounds {
    boxes: Vec<BoneBox>,
}

/// The posed mesh's extent: the whole body and the parts framings need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PosedBounds {
    /// Everything drawn.
    pub all: Aabb,
    /// The head and what hangs from it, if the avatar has head vertices.
    pub head: Option<Aabb>,
    /// The trunk (hips to neck, shoulders), if it has vertices there.
    pub torso: Option<Aabb>,
}

impl BodyBounds {
    /// Measures `avatar`'s rest mesh (empty for an avatar without vertices).
    pub fn new(avatar: &Avatar) -> Self {
        let rest_world = avatar.rest_node_world_matrices();
        let mut by_bone: Vec<Option<Aabb>> = vec![None; HumanoidBone::COUNT];
        for (index, vertices) in avatar.rest_vertices_by_bone().iter().enumerate() {
            for &v in vertices {
                grow(&mut by_bone[index], Aabb::point(v));
            }
        }
        // Rigid meshes (a hat parented to the head, glasses) through their node.
        for instance in avatar.mesh_instances.iter().filter(|i| i.skin.is_none()) {
            let (Some(bone), Some(world), Some(mesh)) = (
                avatar.humanoid_bone_moving(instance.node),
                rest_world.get(instance.node),
                avatar.meshes.get(instance.mesh),
            ) else {
                continue;
            };
            for p in mesh.primitives.iter().flat_map(|p| &p.positions) {
                grow(
                    &mut by_bone[bone.index()],
                    Aabb::point(world.transform_point3(*p)),
                );
            }
        }
        let boxes = HumanoidBone::ALL
            .iter()
            .filter_map(|&bone| {
                let world_box = by_bone[bone.index()]?;
                let node = avatar.humanoid.node(bone)?;
                let node_from_world = rest_world.get(node)?.inverse();
                let box_in_node = world_box
                    .corners()
                    .iter()
                    .map(|&c| node_from_world.transform_point3(c))
                    .fold(None, |acc: Option<Aabb>, p| {
                        Some(acc.map_or(Aabb::point(p), |a| a.with_point(p)))
                    })?;
                Some(BoneBox {
                    bone,
                    node,
                    box_in_node,
                })
            })
            .collect();
        BodyBounds { boxes }
    }

    /// Whether nothing was measured (no mesh, or none skinned to humanoid bones).
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// The mesh's extent posed by `node_world` (the avatar's node world matrices);
    /// `None` when empty.
    pub fn posed(&self, node_world: &[Mat4]) -> Option<PosedBounds> {
        let mut all = None;
        let mut head = None;
        let mut torso = None;
        for b in &self.boxes {
            let Some(world_from_node) = node_world.get(b.node) else {
                continue;
            };
            let Some(posed) = b
                .box_in_node
                .corners()
                .iter()
                .map(|&c| world_from_node.transform_point3(c))
                .fold(None, |acc: Option<Aabb>, p| {
                    Some(acc.map_or(Aabb::point(p), |a| a.with_point(p)))
                })
            else {
                continue;
            };
            grow(&mut all, posed);
            if HEAD.contains(&b.bone) {
                grow(&mut head, posed);
            }
            if TORSO.contains(&b.bone) {
                grow(&mut torso, posed);
            }
        }
        Some(PosedBounds {
            all: all?,
            head,
            torso,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_avatar() -> Avatar {
        Avatar::from_slice(pliant_avatar::mannequin::DEFAULT_VRM).expect("the built-in avatar")
    }

    #[test]
    fn rest_bounds_hold_the_whole_mesh_and_the_head_sits_on_top() {
        let avatar = default_avatar();
        let bounds = BodyBounds::new(&avatar);
        let posed = bounds
            .posed(&avatar.rest_node_world_matrices())
            .expect("a mesh");
        let (lo, hi) = avatar.rest_mesh_bounds().expect("a mesh");
        // Boxes per bone are never smaller than the vertices they hold.
        assert!(
            posed.all.max.y >= hi.y - 1e-4,
            "{} vs {}",
            posed.all.max.y,
            hi.y
        );
        assert!(posed.all.min.y <= lo.y + 1e-4);
        let head = posed.head.expect("head vertices");
        assert!((head.max.y - hi.y).abs() < 0.05, "the head is the top");
        let torso = posed.torso.expect("torso vertices");
        assert!(torso.max.y < head.max.y && torso.min.y < head.min.y);
    }

    #[test]
    fn the_boxes_follow_the_pose() {
        let avatar = default_avatar();
        let bounds = BodyBounds::new(&avatar);
        let rest = avatar.rest_node_world_matrices();
        let lifted: Vec<Mat4> = rest
            .iter()
            .map(|m| Mat4::from_translation(Vec3::new(0.5, 1.0, 0.0)) * *m)
            .collect();
        let a = bounds.posed(&rest).expect("a mesh");
        let b = bounds.posed(&lifted).expect("a mesh");
        assert!((b.all.min - a.all.min - Vec3::new(0.5, 1.0, 0.0)).length() < 1e-4);
    }
}
