//! Analytic two-bone IK (upper/lower arm, upper/lower leg): law of cosines in the plane of the
//! target and a bend (pole) direction, soft IK near full extension, a straight chain pointing
//! at unreachable targets, the end bone oriented from the target, and the twist of the end
//! bone split between the lower bone and the end bone.
//!
//! Works in the normalized rig: each bone's local offset is the difference of rest positions
//! and its rest rotation is the identity.

use glam::{Quat, Vec3};

use crate::geometry::{
    EPSILON, finite_or, frame_rotation, perpendicular, rotation_arc, twist_angle, unit_or,
    unit_quat_or,
};

/// The bones of a two-bone chain and where its root is now.
///
/// # Example
/// ```
/// use glam::{Quat, Vec3};
/// use pliant_ik::two_bone::{self, TwoBoneChain, TwoBoneGoal};
/// // A left arm along +X (normalized T-pose), elbow pointing back (-Z) when it bends.
/// let chain = TwoBoneChain {
///     root_in_world: Vec3::new(0.15, 1.33, 0.0),
///     parent_rotation: Quat::IDENTITY,
///     upper_offset: Vec3::new(0.26, 0.0, 0.0),
///     lower_offset: Vec3::new(0.23, 0.0, 0.0),
///     rest_bend: Vec3::NEG_Z,
/// };
/// let goal = TwoBoneGoal {
///     target_in_world: Vec3::new(0.35, 1.1, 0.3),
///     ..TwoBoneGoal::new(Vec3::ZERO, Vec3::new(0.0, -1.0, -1.0))
/// };
/// let solution = two_bone::solve(&chain, &goal);
/// assert!((solution.end_in_world - goal.target_in_world).length() < 1e-4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneChain {
    /// World position of the root joint (shoulder or hip) this frame.
    pub root_in_world: Vec3,
    /// World rotation of the upper bone's parent this frame (the frame its local rotation is
    /// relative to).
    pub parent_rotation: Quat,
    /// Rest offset from the root joint to the middle joint (elbow, knee), in the upper bone's
    /// rest frame (= the difference of rest positions in the normalized rig).
    pub upper_offset: Vec3,
    /// Rest offset from the middle joint to the end joint (wrist, ankle).
    pub lower_offset: Vec3,
    /// The direction the middle joint points, in the rest frame, when the limb bends the way
    /// it naturally does: `-Z` (back) for elbows, `+Z` (forward) for knees. It fixes the
    /// upper bone's twist: the limb bends about `upper × rest_bend`.
    pub rest_bend: Vec3,
}

/// Where a [`TwoBoneChain`] should go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneGoal {
    /// World position for the end joint.
    pub target_in_world: Vec3,
    /// World rotation for the end bone (hand, foot); `None` keeps it aligned with the lower
    /// bone (local identity).
    pub end_rotation: Option<Quat>,
    /// World direction the middle joint should point to (the pole or bend goal). Only its
    /// part perpendicular to the root→target line matters; it need not be normalized.
    pub bend_direction: Vec3,
    /// Soft-IK zone as a fraction of the chain length (0 = hard IK). Targets closer than
    /// `(1 - softness)·length` are reached exactly; farther ones are approached
    /// asymptotically, so the chain never snaps straight.
    pub softness: f32,
    /// Share (0..1) of the end bone's twist about the lower bone carried by the lower bone
    /// (forearm pronation), so the wrist never twists alone (no candy wrapper).
    pub lower_twist_share: f32,
}

impl TwoBoneGoal {
    /// A hard-IK goal with no end rotation and no twist sharing.
    pub fn new(target_in_world: Vec3, bend_direction: Vec3) -> Self {
        Self {
            target_in_world,
            end_rotation: None,
            bend_direction,
            softness: 0.0,
            lower_twist_share: 0.0,
        }
    }
}

/// The solved chain: local rotations for the pose and the resulting world state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneSolution {
    /// Upper bone rotation relative to its parent.
    pub upper_local: Quat,
    /// Lower bone rotation relative to the upper bone.
    pub lower_local: Quat,
    /// End bone rotation relative to the lower bone.
    pub end_local: Quat,
    /// Upper bone world rotation.
    pub upper_world: Quat,
    /// Lower bone world rotation.
    pub lower_world: Quat,
    /// End bone world rotation.
    pub end_world: Quat,
    /// World position of the middle joint.
    pub mid_in_world: Vec3,
    /// World position of the end joint.
    pub end_in_world: Vec3,
    /// Root→target distance over the chain length (≥ 1: out of reach).
    pub reach_ratio: f32,
}

/// The soft-IK distance the chain actually spans for a target at `distance`: the identity up
/// to `(1 - softness)·length`, then an exponential approach to `length` (value and slope are
/// continuous, so there is no snap at full extension).
pub fn soft_distance(distance: f32, length: f32, softness: f32) -> f32 {
    let soft_zone = (softness.clamp(0.0, 1.0) * length).max(0.0);
    let hard_limit = length - soft_zone;
    if distance <= hard_limit {
        return distance;
    }
    if soft_zone <= EPSILON {
        return length;
    }
    hard_limit + soft_zone * (1.0 - (-(distance - hard_limit) / soft_zone).exp())
}

/// Cosine and sine of the angle at the root between the root→end line (length `spanned`)
/// and the upper bone. Exact at full extension and full fold; elsewhere the sine comes from
/// the triangle's area (Kahan's stable Heron formula), which stays accurate in the
/// near-straight and near-folded triangles where `sqrt(1 - cos²)` loses all precision.
fn root_angle(upper: f32, lower: f32, spanned: f32, length: f32) -> (f32, f32) {
    if upper <= EPSILON || spanned <= EPSILON || spanned >= length {
        return (1.0, 0.0);
    }
    if spanned <= (upper - lower).abs() {
        return if upper >= lower {
            (1.0, 0.0)
        } else {
            (-1.0, 0.0)
        };
    }
    let cos = (upper * upper + spanned * spanned - lower * lower) / (2.0 * upper * spanned);
    let mut sides = [upper, lower, spanned];
    sides.sort_by(|x, y| y.total_cmp(x));
    let [a, b, c] = sides;
    let product = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    let area = 0.25 * product.max(0.0).sqrt();
    let sin = (2.0 * area / (upper * spanned)).min(1.0);
    let norm = (cos * cos + sin * sin).sqrt();
    if norm > EPSILON && norm.is_finite() {
        (cos / norm, sin / norm)
    } else {
        (1.0, 0.0)
    }
}

/// Solves a two-bone chain. Never returns NaN: zero-length bones, a target at the root, a
/// bend direction along the chain and non-finite inputs all fall back to sane directions.
///
/// The middle joint lies in the plane of the root→target line and `bend_direction`, on the
/// bend side. Out of reach, the chain is straight and points at the target.
pub fn solve(chain: &TwoBoneChain, goal: &TwoBoneGoal) -> TwoBoneSolution {
    let upper_offset = finite_or(chain.upper_offset, Vec3::ZERO);
    let lower_offset = finite_or(chain.lower_offset, Vec3::ZERO);
    let upper_length = upper_offset.length();
    let lower_length = lower_offset.length();
    let length = upper_length + lower_length;
    let parent = unit_quat_or(chain.parent_rotation, Quat::IDENTITY);
    let root = finite_or(chain.root_in_world, Vec3::ZERO);
    let target = finite_or(goal.target_in_world, root);

    let rest_upper = unit_or(upper_offset, unit_or(lower_offset, Vec3::X));
    let rest_lower = unit_or(lower_offset, rest_upper);
    let rest_bend = unit_or(
        perpendicular(finite_or(chain.rest_bend, Vec3::ZERO), rest_upper),
        rest_upper.any_orthonormal_vector(),
    );
    let rest_hinge = rest_upper.cross(rest_bend);

    // The chain axis: toward the target, or along the rest chain if the target is at the root.
    let to_target = target - root;
    let distance = to_target.length();
    let rest_axis = parent * unit_or(upper_offset + lower_offset, rest_upper);
    let axis = if distance > EPSILON {
        to_target / distance
    } else {
        rest_axis
    };
    let bend = unit_or(
        perpendicular(finite_or(goal.bend_direction, Vec3::ZERO), axis),
        unit_or(
            perpendicular(parent * rest_bend, axis),
            axis.any_orthonormal_vector(),
        ),
    );

    // Not `f32::clamp`: it panics on NaN bounds, which absurd (infinite) bone lengths give.
    let spanned = soft_distance(distance, length, goal.softness)
        .max((upper_length - lower_length).abs())
        .min(length);
    let (cos_root, sin_root) = root_angle(upper_length, lower_length, spanned, length);
    let upper_dir = axis * cos_root + bend * sin_root;
    let mid = root + upper_dir * upper_length;
    let end = root + axis * spanned;
    let lower_dir = unit_or(end - mid, upper_dir);

    let hinge = axis.cross(bend);
    let upper_world = frame_rotation(rest_upper, rest_hinge, upper_dir, hinge);
    let lower_unturned = unit_quat_or(
        rotation_arc(upper_world * rest_lower, lower_dir) * upper_world,
        upper_world,
    );
    let end_world = goal
        .end_rotation
        .map_or(lower_unturned, |q| unit_quat_or(q, lower_unturned));

    // Move a share of the end's twist about the lower bone into the lower bone. The lower
    // bone turning about its own axis leaves the end joint where it is.
    let end_in_lower = lower_unturned.inverse() * end_world;
    let share = if goal.lower_twist_share.is_finite() {
        goal.lower_twist_share.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lower_twist =
        Quat::from_axis_angle(rest_lower, share * twist_angle(end_in_lower, rest_lower));
    let lower_world = unit_quat_or(lower_unturned * lower_twist, lower_unturned);

    TwoBoneSolution {
        upper_local: unit_quat_or(parent.inverse() * upper_world, Quat::IDENTITY),
        lower_local: unit_quat_or(upper_world.inverse() * lower_world, Quat::IDENTITY),
        end_local: unit_quat_or(lower_world.inverse() * end_world, Quat::IDENTITY),
        upper_world,
        lower_world,
        end_world,
        mid_in_world: mid,
        end_in_world: end,
        reach_ratio: if length > EPSILON {
            distance / length
        } else {
            f32::INFINITY
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arm() -> TwoBoneChain {
        TwoBoneChain {
            root_in_world: Vec3::new(0.15, 1.33, 0.0),
            parent_rotation: Quat::IDENTITY,
            upper_offset: Vec3::new(0.26, 0.0, 0.0),
            lower_offset: Vec3::new(0.23, 0.0, 0.0),
            rest_bend: Vec3::NEG_Z,
        }
    }

    /// Forward kinematics of the solution's local rotations, independent of the solver.
    fn forward(chain: &TwoBoneChain, s: &TwoBoneSolution) -> (Vec3, Vec3, Quat) {
        let upper = chain.parent_rotation * s.upper_local;
        let lower = upper * s.lower_local;
        let mid = chain.root_in_world + upper * chain.upper_offset;
        let end = mid + lower * chain.lower_offset;
        (mid, end, lower * s.end_local)
    }

    fn vec3(range: f32) -> impl Strategy<Value = Vec3> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn rotation() -> impl Strategy<Value = Quat> {
        (vec3(1.0), -3.1f32..3.1).prop_map(|(axis, angle)| {
            Quat::from_axis_angle(axis.try_normalize().unwrap_or(Vec3::Y), angle)
        })
    }

    fn chain_strategy() -> impl Strategy<Value = TwoBoneChain> {
        (vec3(1.0), rotation(), vec3(0.5), vec3(0.5), vec3(1.0)).prop_map(
            |(root, parent, upper, lower, bend)| TwoBoneChain {
                root_in_world: root,
                parent_rotation: parent,
                upper_offset: upper,
                lower_offset: lower,
                rest_bend: bend,
            },
        )
    }

    proptest! {
        #[test]
        fn reachable_targets_are_hit(
            chain in chain_strategy(),
            direction in vec3(1.0),
            fraction in 0.0f32..1.0,
            end_rotation in rotation(),
            bend in vec3(1.0),
            share in 0.0f32..1.0,
        ) {
            let l1 = chain.upper_offset.length();
            let l2 = chain.lower_offset.length();
            prop_assume!(l1 > 0.02 && l2 > 0.02);
            let direction = direction.try_normalize().unwrap_or(Vec3::X);
            let min = (l1 - l2).abs();
            let distance = min + (l1 + l2 - min) * (0.001 + 0.998 * fraction);
            let target = chain.root_in_world + direction * distance;
            let goal = TwoBoneGoal {
                target_in_world: target,
                end_rotation: Some(end_rotation),
                bend_direction: bend,
                softness: 0.0,
                lower_twist_share: share,
            };
            let s = solve(&chain, &goal);
            let (mid, end, end_world) = forward(&chain, &s);
            prop_assert!((end - target).length() < 1e-3, "miss {}", (end - target).length());
            prop_assert!((s.end_in_world - end).length() < 1e-3);
            prop_assert!((s.mid_in_world - mid).length() < 1e-3);
            let angle = crate::geometry::rotation_angle(end_world * end_rotation.inverse());
            prop_assert!(angle < 1f32.to_radians(), "orientation off by {angle} rad");
        }

        #[test]
        fn unreachable_targets_give_a_straight_chain_at_the_target(
            chain in chain_strategy(),
            direction in vec3(1.0),
            beyond in 1.001f32..5.0,
            bend in vec3(1.0),
        ) {
            let l1 = chain.upper_offset.length();
            let l2 = chain.lower_offset.length();
            prop_assume!(l1 > 0.02 && l2 > 0.02);
            let direction = direction.try_normalize().unwrap_or(Vec3::X);
            let target = chain.root_in_world + direction * (l1 + l2) * beyond;
            let s = solve(&chain, &TwoBoneGoal::new(target, bend));
            let (mid, end, _) = forward(&chain, &s);
            let root = chain.root_in_world;
            prop_assert!(((mid - root).normalize_or_zero() - direction).length() < 1e-3);
            prop_assert!(((end - mid).normalize_or_zero() - direction).length() < 1e-3);
            prop_assert!(((end - root).length() - (l1 + l2)).abs() < 1e-3);
        }

        #[test]
        fn never_nan(
            chain in chain_strategy(),
            target in vec3(3.0),
            bend in vec3(1.0),
            softness in -1.0f32..2.0,
            zero_upper in any::<bool>(),
            zero_lower in any::<bool>(),
            at_root in any::<bool>(),
            end_rotation in rotation(),
        ) {
            let mut chain = chain;
            if zero_upper { chain.upper_offset = Vec3::ZERO; }
            if zero_lower { chain.lower_offset = Vec3::ZERO; }
            let target = if at_root { chain.root_in_world } else { target };
            let goal = TwoBoneGoal {
                target_in_world: target,
                end_rotation: Some(end_rotation),
                bend_direction: bend,
                softness,
                lower_twist_share: 0.5,
            };
            let s = solve(&chain, &goal);
            for q in [s.upper_local, s.lower_local, s.end_local] {
                prop_assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-4);
            }
            prop_assert!(s.mid_in_world.is_finite() && s.end_in_world.is_finite());
        }
    }

    #[test]
    fn absurd_bone_lengths_and_targets_do_not_panic() {
        // Lengths whose squares overflow f32 used to reach `f32::clamp` with NaN bounds.
        for (size, target) in [(1.0e20, 1.0e30), (1.0e30, 1.0), (3.0e38, f32::MAX)] {
            let chain = TwoBoneChain {
                root_in_world: Vec3::ZERO,
                parent_rotation: Quat::IDENTITY,
                upper_offset: Vec3::splat(-size),
                lower_offset: Vec3::new(0.0, -size, size),
                rest_bend: Vec3::Z,
            };
            let goal = TwoBoneGoal::new(Vec3::splat(target), Vec3::Z);
            let s = solve(&chain, &goal);
            for q in [s.upper_local, s.lower_local, s.end_local] {
                assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-4, "{q}");
            }
        }
    }

    #[test]
    fn non_finite_inputs_do_not_poison_the_output() {
        let mut chain = arm();
        chain.parent_rotation = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
        let goal = TwoBoneGoal {
            target_in_world: Vec3::new(f32::INFINITY, 0.0, 0.0),
            end_rotation: Some(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
            bend_direction: Vec3::NAN,
            softness: f32::NAN,
            lower_twist_share: f32::NAN,
        };
        let s = solve(&chain, &goal);
        assert!(s.upper_local.is_finite() && s.lower_local.is_finite() && s.end_local.is_finite());
        assert!(s.mid_in_world.is_finite() && s.end_in_world.is_finite());
    }

    #[test]
    fn elbow_points_toward_the_bend_direction() {
        let chain = arm();
        let target = Vec3::new(0.45, 1.33, 0.0);
        let s = solve(&chain, &TwoBoneGoal::new(target, Vec3::NEG_Y));
        assert!(s.mid_in_world.y < 1.33 - 0.05, "elbow {:?}", s.mid_in_world);
        // Rest bend -Z means a pure hinge: with bend -Z the upper arm does not twist.
        let back = solve(&chain, &TwoBoneGoal::new(target, Vec3::NEG_Z));
        assert!((back.upper_world * Vec3::Y - Vec3::Y).length() < 1e-4);
        assert!(back.mid_in_world.z < -0.05);
    }

    #[test]
    fn soft_ik_is_continuous_and_short_of_full_reach() {
        let length = 0.49;
        let mut previous = soft_distance(0.0, length, 0.04);
        for i in 1..=2000 {
            let d = i as f32 * 0.0005;
            let s = soft_distance(d, length, 0.04);
            assert!(s <= length && s >= previous && s - previous <= 0.0005 + 1e-6);
            previous = s;
        }
        assert_eq!(soft_distance(0.95 * length, length, 0.04), 0.95 * length);
        assert!(soft_distance(length, length, 0.04) < length);
    }

    #[test]
    fn lower_bone_takes_its_share_of_the_twist() {
        let chain = arm();
        let target = Vec3::new(0.6, 1.33, 0.0);
        let twist = Quat::from_rotation_x(1.2);
        let goal = TwoBoneGoal {
            end_rotation: Some(twist),
            lower_twist_share: 0.5,
            ..TwoBoneGoal::new(target, Vec3::NEG_Z)
        };
        let s = solve(&chain, &goal);
        let lower_twist = twist_angle(s.lower_local, Vec3::X);
        let end_twist = twist_angle(s.end_local, Vec3::X);
        assert!((lower_twist - 0.6).abs() < 1e-3, "{lower_twist}");
        assert!((end_twist - 0.6).abs() < 1e-3, "{end_twist}");
    }
}
