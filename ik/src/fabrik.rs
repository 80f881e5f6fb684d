//! FABRIK (Forward And Backward Reaching IK, Aristidou & Lasenby 2011) for joint chains such
//! as the spine, with a cone limit per joint, and the conversion of solved joint positions
//! into bone rotations with a twist per bone held inside a twist limit.
//!
//! Limits are enforced in the root→tip pass, which is always the last pass, so on return
//! every segment keeps its length and lies inside its cone whether or not the target was
//! reached.

use glam::{Quat, Vec3};

use crate::geometry::{
    EPSILON, clamp_to_cone, finite_or, perpendicular, rotation_arc, unit_or, unit_quat_or,
};

/// The most joints a chain may have (a humanoid spine has at most 6).
pub const MAX_JOINTS: usize = 16;

/// Why [`solve`] or [`bone_rotations`] refused a chain.
#[derive(Debug, thiserror::Error, Clone, Copy, PartialEq, Eq)]
pub enum FabrikError {
    /// A chain needs at least two joints.
    #[error("a chain needs at least two joints, got {0}")]
    TooShort(usize),
    /// More than [`MAX_JOINTS`] joints.
    #[error("a chain may have at most {MAX_JOINTS} joints, got {0}")]
    TooLong(usize),
    /// A per-segment slice does not have one entry per segment.
    #[error("{what} has {got} entries for {segments} segments")]
    LengthMismatch {
        /// Which slice.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of segments (joints − 1).
        segments: usize,
    },
}

/// A chain to solve: joint positions (root first) and, per segment, its rest direction and
/// cone limit.
#[derive(Debug)]
pub struct FabrikChain<'a> {
    /// Joint positions in the world, root first: the initial guess on input, the solution on
    /// return. Segment lengths are taken from the initial guess; the root stays put.
    pub positions: &'a mut [Vec3],
    /// Per segment, its direction in the rest pose, expressed in the root frame
    /// (`root_rotation` turns it into the world).
    pub rest_directions: &'a [Vec3],
    /// Per segment, the largest angle (radians) between the segment and its reference
    /// direction: for segment 0 `root_rotation · rest_directions[0]`; for segment `i > 0`
    /// the rest direction carried by the parent segment's swing (its rest relation to the
    /// parent). `π` means unlimited.
    pub cone_limits: &'a [f32],
    /// World rotation of the frame the chain hangs from.
    pub root_rotation: Quat,
}

/// Iteration settings for [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FabrikSettings {
    /// Maximum forward+backward iterations.
    pub max_iterations: u32,
    /// Stop once the tip is this close to the target (metres).
    pub tolerance: f32,
}

impl Default for FabrikSettings {
    fn default() -> Self {
        Self {
            max_iterations: 20,
            tolerance: 1e-4,
        }
    }
}

/// What [`solve`] achieved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FabrikOutcome {
    /// Iterations run.
    pub iterations: u32,
    /// Final distance from the tip to the target (metres).
    pub tip_error: f32,
}

/// Solves the chain toward `target` for its tip.
///
/// # Example
/// ```
/// use glam::{Quat, Vec3};
/// use pliant_ik::fabrik::{self, FabrikChain, FabrikSettings};
/// let rest = [Vec3::Y; 3];
/// let cones = [0.6; 3];
/// let target = Vec3::new(0.15, 0.5, 0.1);
/// // Start bent toward the target (a straight start also works, but needs more iterations).
/// let mut positions = [Vec3::ZERO; 4];
/// fabrik::uniform_bend_guess(&mut positions, &[0.2; 3], Vec3::ZERO, target, Vec3::Z, Vec3::Y, 0.6);
/// let mut chain = FabrikChain {
///     positions: &mut positions,
///     rest_directions: &rest,
///     cone_limits: &cones,
///     root_rotation: Quat::IDENTITY,
/// };
/// let outcome = fabrik::solve(&mut chain, target, FabrikSettings::default())?;
/// assert!(outcome.tip_error < 1e-3);
/// # Ok::<(), fabrik::FabrikError>(())
/// ```
pub fn solve(
    chain: &mut FabrikChain<'_>,
    target: Vec3,
    settings: FabrikSettings,
) -> Result<FabrikOutcome, FabrikError> {
    let joints = chain.positions.len();
    let segments = check_lengths(joints, chain.rest_directions.len(), chain.cone_limits.len())?;
    let root_rotation = unit_quat_or(chain.root_rotation, Quat::IDENTITY);
    for p in chain.positions.iter_mut() {
        *p = finite_or(*p, Vec3::ZERO);
    }
    let root = chain.positions[0];
    let target = finite_or(target, chain.positions[joints - 1]);
    let mut lengths = [0.0_f32; MAX_JOINTS];
    let mut rest_in_world = [Vec3::Y; MAX_JOINTS];
    for i in 0..segments {
        lengths[i] = (chain.positions[i + 1] - chain.positions[i]).length();
        rest_in_world[i] = root_rotation * unit_or(chain.rest_directions[i], Vec3::Y);
    }
    let cone = |i: usize| {
        let c = chain.cone_limits[i];
        if c.is_finite() {
            c.max(0.0)
        } else {
            std::f32::consts::PI
        }
    };

    let total: f32 = lengths[..segments].iter().sum();
    let out_of_reach = (target - root).length() >= total;
    if out_of_reach {
        // Out of reach: the classic FABRIK answer is the chain stretched toward the target
        // (then bent only as far as the limits demand); iterating cannot do better.
        let toward = unit_or(target - root, rest_in_world[0]);
        for (i, length) in lengths.iter().enumerate().take(segments) {
            chain.positions[i + 1] = chain.positions[i] + toward * *length;
        }
    }
    // Make the chain (stretched, or the initial guess) respect the limits, so the result
    // does even with 0 iterations.
    reach_from_root(
        chain.positions,
        &lengths,
        &rest_in_world,
        segments,
        root,
        &cone,
    );
    if out_of_reach {
        return Ok(FabrikOutcome {
            iterations: 0,
            tip_error: (chain.positions[joints - 1] - target).length(),
        });
    }
    let mut iterations = 0;
    while iterations < settings.max_iterations
        && (chain.positions[joints - 1] - target).length() > settings.tolerance
    {
        iterations += 1;
        // Tip → root: pull the tip onto the target, each joint toward its child, keeping
        // each joint's bend inside its cone as seen from the child (the same relation
        // mirrored), so the pass does not wander into shapes the root→tip pass must undo.
        chain.positions[joints - 1] = target;
        let mut child_swing: Option<(Vec3, Vec3)> = None;
        for i in (0..segments).rev() {
            let wanted = unit_or(
                chain.positions[i + 1] - chain.positions[i],
                child_swing.map_or(rest_in_world[i], |(rest, solved)| {
                    rotation_arc(rest, solved) * rest_in_world[i]
                }),
            );
            let direction = match child_swing {
                Some((child_rest, child_solved)) => {
                    let reference = rotation_arc(child_rest, child_solved) * rest_in_world[i];
                    clamp_to_cone(wanted, reference, cone(i + 1))
                }
                None => wanted,
            };
            chain.positions[i] = chain.positions[i + 1] - direction * lengths[i];
            child_swing = Some((rest_in_world[i], direction));
        }
        // Root → tip with limits.
        reach_from_root(
            chain.positions,
            &lengths,
            &rest_in_world,
            segments,
            root,
            &cone,
        );
    }
    Ok(FabrikOutcome {
        iterations,
        tip_error: (chain.positions[joints - 1] - target).length(),
    })
}

fn check_lengths(joints: usize, rest: usize, cones: usize) -> Result<usize, FabrikError> {
    if joints < 2 {
        return Err(FabrikError::TooShort(joints));
    }
    if joints > MAX_JOINTS {
        return Err(FabrikError::TooLong(joints));
    }
    let segments = joints - 1;
    for (what, got) in [("rest_directions", rest), ("cone_limits", cones)] {
        if got != segments {
            return Err(FabrikError::LengthMismatch {
                what,
                got,
                segments,
            });
        }
    }
    Ok(segments)
}

/// The root→tip pass: re-anchors the root and places each joint at its segment's length
/// from its parent, inside the segment's cone.
fn reach_from_root(
    positions: &mut [Vec3],
    lengths: &[f32; MAX_JOINTS],
    rest_in_world: &[Vec3; MAX_JOINTS],
    segments: usize,
    root: Vec3,
    cone: &impl Fn(usize) -> f32,
) {
    positions[0] = root;
    let mut parent_swing = Quat::IDENTITY;
    for i in 0..segments {
        let reference = parent_swing * rest_in_world[i];
        let wanted = unit_or(positions[i + 1] - positions[i], reference);
        let direction = clamp_to_cone(wanted, reference, cone(i));
        positions[i + 1] = positions[i] + direction * lengths[i];
        parent_swing = rotation_arc(rest_in_world[i], direction);
    }
}

/// The reference direction of each segment for the cone limits, as [`solve`] uses them, and
/// the angle of each solved segment from it (radians). For checking limits.
pub fn cone_angles(
    positions: &[Vec3],
    rest_directions: &[Vec3],
    root_rotation: Quat,
    out_angles: &mut [f32],
) -> Result<(), FabrikError> {
    let segments = check_lengths(positions.len(), rest_directions.len(), out_angles.len())?;
    let root_rotation = unit_quat_or(root_rotation, Quat::IDENTITY);
    let mut parent_swing = Quat::IDENTITY;
    for i in 0..segments {
        let rest = root_rotation * unit_or(rest_directions[i], Vec3::Y);
        let reference = parent_swing * rest;
        let direction = unit_or(positions[i + 1] - positions[i], reference);
        out_angles[i] = direction.dot(reference).clamp(-1.0, 1.0).acos();
        parent_swing = rotation_arc(rest, direction);
    }
    Ok(())
}

/// Turns solved joint positions into local bone rotations (normalized rig: rest rotations
/// are the identity, so bone `i`'s rest axis is `rest_directions[i]` in its own frame).
///
/// Bone `i` (from joint `i` to joint `i + 1`) gets `local = swing · twist`: the twist about
/// its own rest axis is `twists[i]` clamped to `±twist_limits[i]`, and the swing turns the
/// axis onto the solved segment. `parent_rotation` is the world rotation of bone 0's parent
/// (identity if bone 0 is the root). Writes one local rotation per segment into `out_local`
/// and returns the world rotation of the last bone.
pub fn bone_rotations(
    positions: &[Vec3],
    rest_directions: &[Vec3],
    parent_rotation: Quat,
    twists: &[f32],
    twist_limits: &[f32],
    out_local: &mut [Quat],
) -> Result<Quat, FabrikError> {
    let segments = check_lengths(positions.len(), rest_directions.len(), twists.len())?;
    for (what, got) in [
        ("twist_limits", twist_limits.len()),
        ("out_local", out_local.len()),
    ] {
        if got != segments {
            return Err(FabrikError::LengthMismatch {
                what,
                got,
                segments,
            });
        }
    }
    let mut world = unit_quat_or(parent_rotation, Quat::IDENTITY);
    for i in 0..segments {
        let axis = unit_or(rest_directions[i], Vec3::Y);
        let segment = positions[i + 1] - positions[i];
        let direction_in_parent = if segment.length() > EPSILON {
            world.inverse() * segment
        } else {
            axis
        };
        let limit = if twist_limits[i].is_finite() {
            twist_limits[i].abs()
        } else {
            std::f32::consts::PI
        };
        let twist = if twists[i].is_finite() {
            twists[i].clamp(-limit, limit)
        } else {
            0.0
        };
        let local = unit_quat_or(
            rotation_arc(axis, direction_in_parent) * Quat::from_axis_angle(axis, twist),
            Quat::IDENTITY,
        );
        out_local[i] = local;
        world = unit_quat_or(world * local, world);
    }
    Ok(world)
}

/// Fills `positions` (root at `root`) with a chain of the given segment lengths bent with
/// the same angle at every joint, so that its tip lies on the line from `root` toward
/// `target` at the target's distance (or as close as `max_bend` per joint allows; straight
/// if the target is out of reach). The chain curls toward `forward` (made perpendicular to
/// the root→target line; `up` is the fallback when the line points along `forward`).
///
/// A good initial guess for [`solve`]: FABRIK started from a straight chain converges
/// slowly (tens of iterations) when the target needs the chain to compress under active
/// cone limits, and from this guess it usually has nothing left to do. Slices must have
/// `positions.len() == lengths.len() + 1`; otherwise nothing is written.
pub fn uniform_bend_guess(
    positions: &mut [Vec3],
    lengths: &[f32],
    root: Vec3,
    target: Vec3,
    forward: Vec3,
    up: Vec3,
    max_bend: f32,
) {
    if positions.len() != lengths.len() + 1 {
        return;
    }
    let total: f32 = lengths.iter().sum();
    let chord = unit_or(target - root, up);
    let curl = unit_or(
        perpendicular(forward, chord),
        unit_or(perpendicular(-up, chord), chord.any_orthonormal_vector()),
    );
    let distance = (target - root).length().min(total);
    // Chord vector of the bent chain in its plane, first segment along +x.
    let chord_of = |bend: f32| {
        let mut sum = glam::Vec2::ZERO;
        for (k, length) in lengths.iter().enumerate() {
            let angle = bend * k as f32;
            sum += glam::Vec2::new(angle.cos(), angle.sin()) * *length;
        }
        sum
    };
    // The chord shrinks as the bend grows (over this range): bisect for the bend angle.
    let max_bend = max_bend.clamp(0.0, std::f32::consts::PI / lengths.len().max(1) as f32);
    let (mut low, mut high) = (0.0_f32, max_bend);
    if chord_of(high).length() >= distance {
        low = high;
    } else {
        for _ in 0..20 {
            let middle = 0.5 * (low + high);
            if chord_of(middle).length() > distance {
                low = middle;
            } else {
                high = middle;
            }
        }
    }
    let bend = low;
    let planar = chord_of(bend);
    let chord_angle = planar.y.atan2(planar.x);
    positions[0] = root;
    for (k, length) in lengths.iter().enumerate() {
        let angle = bend * k as f32 - chord_angle;
        let direction = chord * angle.cos() + curl * angle.sin();
        positions[k + 1] = positions[k] + direction * *length;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A mannequin-like spine: hips → spine → chest → upper chest → neck → head.
    fn spine() -> ([Vec3; 6], [Vec3; 5]) {
        let ys = [0.90, 0.98, 1.10, 1.22, 1.37, 1.45];
        let positions = ys.map(|y| Vec3::new(0.0, y, 0.0));
        (
            [
                positions[0],
                positions[1],
                positions[2],
                positions[3],
                positions[4],
                positions[5],
            ],
            [Vec3::Y; 5],
        )
    }

    fn bent_guess(positions: &mut [Vec3; 6]) {
        // A slight forward bias, as the body solver uses, so compression bends the chain.
        let root = positions[0];
        for (i, p) in positions.iter_mut().enumerate() {
            let height = p.y - root.y;
            p.z += 0.02 * height * i as f32;
        }
    }

    proptest! {
        #[test]
        fn converges_within_a_millimetre_inside_the_limits(
            bends in proptest::array::uniform5(-0.35f32..0.35),
            sides in proptest::array::uniform5(-0.35f32..0.35),
        ) {
            let (rest, directions) = spine();
            // A target made by bending the rest chain inside the limits is reachable.
            let mut target_chain = rest;
            let mut rotation = Quat::IDENTITY;
            for i in 0..5 {
                rotation *= Quat::from_rotation_x(bends[i]) * Quat::from_rotation_z(sides[i]);
                let length = (rest[i + 1] - rest[i]).length();
                target_chain[i + 1] = target_chain[i] + rotation * Vec3::Y * length;
            }
            let target = target_chain[5];
            // Start from the straight rest chain, the usual FABRIK initial guess.
            let mut guess = rest;
            let cones = [0.8; 5];
            let mut chain = FabrikChain {
                positions: &mut guess,
                rest_directions: &directions,
                cone_limits: &cones,
                root_rotation: Quat::IDENTITY,
            };
            let settings = FabrikSettings { max_iterations: 200, tolerance: 1e-4 };
            let outcome = solve(&mut chain, target, settings).unwrap();
            prop_assert!(outcome.tip_error < 1e-3, "tip error {}", outcome.tip_error);
            for i in 0..5 {
                let length = (rest[i + 1] - rest[i]).length();
                prop_assert!(((guess[i + 1] - guess[i]).length() - length).abs() < 1e-4);
            }
        }

        #[test]
        fn limits_hold_for_any_target(
            target in (-2.0f32..2.0, -1.0f32..3.0, -2.0f32..2.0),
            cone in 0.0f32..1.0,
        ) {
            let (rest, directions) = spine();
            let mut positions = rest;
            let cones = [cone; 5];
            let root_rotation = Quat::from_rotation_y(0.5);
            let mut chain = FabrikChain {
                positions: &mut positions,
                rest_directions: &directions,
                cone_limits: &cones,
                root_rotation,
            };
            let target = Vec3::new(target.0, target.1, target.2);
            solve(&mut chain, target, FabrikSettings::default()).unwrap();
            let mut angles = [0.0; 5];
            cone_angles(&positions, &directions, root_rotation, &mut angles).unwrap();
            for (i, a) in angles.iter().enumerate() {
                prop_assert!(*a <= cone + 1e-3, "segment {i}: {a} > {cone}");
                let length = (rest[i + 1] - rest[i]).length();
                prop_assert!(((positions[i + 1] - positions[i]).length() - length).abs() < 1e-4);
            }
            prop_assert!(positions.iter().all(|p| p.is_finite()));
        }
    }

    #[test]
    fn out_of_reach_target_straightens_toward_it() {
        let (rest, directions) = spine();
        let mut positions = rest;
        bent_guess(&mut positions);
        let cones = [std::f32::consts::PI; 5];
        let target = Vec3::new(0.0, 0.9, 2.0);
        let mut chain = FabrikChain {
            positions: &mut positions,
            rest_directions: &directions,
            cone_limits: &cones,
            root_rotation: Quat::IDENTITY,
        };
        let outcome = solve(&mut chain, target, FabrikSettings::default()).unwrap();
        assert!(outcome.tip_error > 1.0);
        let along = (target - positions[0]).try_normalize().unwrap();
        for w in positions.windows(2) {
            let d = (w[1] - w[0]).try_normalize().unwrap();
            assert!(d.dot(along) > 0.999);
        }
    }

    #[test]
    fn rotations_reproduce_positions_and_clamp_twist() {
        let (rest, directions) = spine();
        let mut positions = rest;
        bent_guess(&mut positions);
        let twists = [0.1, 0.5, -0.5, 0.2, 0.0];
        let limits = [0.2, 0.3, 0.3, 0.3, 0.3];
        let mut local = [Quat::IDENTITY; 5];
        let parent = Quat::from_rotation_y(0.3);
        bone_rotations(
            &positions,
            &directions,
            parent,
            &twists,
            &limits,
            &mut local,
        )
        .unwrap();
        let mut world = parent;
        let mut p = positions[0];
        for i in 0..5 {
            world *= local[i];
            let length = (positions[i + 1] - positions[i]).length();
            p += world * directions[i] * length;
            assert!((p - positions[i + 1]).length() < 1e-5);
            let twist = crate::geometry::twist_angle(local[i], directions[i]);
            assert!(twist.abs() <= limits[i] + 1e-4, "bone {i} twist {twist}");
        }
    }

    #[test]
    fn bad_chains_are_errors() {
        let mut one = [Vec3::ZERO];
        let mut chain = FabrikChain {
            positions: &mut one,
            rest_directions: &[],
            cone_limits: &[],
            root_rotation: Quat::IDENTITY,
        };
        assert_eq!(
            solve(&mut chain, Vec3::Y, FabrikSettings::default()),
            Err(FabrikError::TooShort(1))
        );
        let mut two = [Vec3::ZERO, Vec3::Y];
        let mut chain = FabrikChain {
            positions: &mut two,
            rest_directions: &[Vec3::Y, Vec3::Y],
            cone_limits: &[1.0],
            root_rotation: Quat::IDENTITY,
        };
        assert!(matches!(
            solve(&mut chain, Vec3::Y, FabrikSettings::default()),
            Err(FabrikError::LengthMismatch { .. })
        ));
    }
}
