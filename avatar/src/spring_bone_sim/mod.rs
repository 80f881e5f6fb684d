//! Spring-bone simulation (hair, skirts, accessories): the verlet algorithm of the VRM 1.0
//! `VRMC_springBone` spec (as three-vrm runs it) on the chains of
//! [`Avatar::spring_chains`], pure CPU.
//!
//! It runs after the body pose is known: the caller computes node world matrices for the
//! physics pose ([`Avatar::node_world_matrices`]), hands them to [`SpringBoneSim::step`],
//! which rewrites the matrices of the spring joints and everything below them, and then
//! builds joint matrices ([`Avatar::joint_matrices`]) for skinning.
//!
//! - **Fixed timestep**: the simulation advances in steps of 1/60 s (configurable) however
//!   often it is called; between two calls the driving nodes (chain parents, colliders,
//!   centres) are interpolated, so a 30 Hz and a 144 Hz caller see the same motion. The
//!   pose written back continues the last step's turn over the time since that step, so
//!   a caller faster than the step rate sees motion every frame, without added lag.
//! - **Colliders**: spheres and capsules on their nodes, pushed out with the joint's
//!   `hitRadius`.
//! - **Centre space**: with a chain `center`, inertia is kept in that node's space, so
//!   moving the centre (walking, teleporting) does not whip the chain; gravity stays world.
//! - **Scale**: lengths, radii, stiffness and gravity scale with the world scale of the
//!   nodes, so a scaled avatar behaves like a scaled copy (UniVRM's runtime scaling fix).
//! - **Reset**: [`SpringBoneSim::reset`] puts every tail back at rest; a driving node that
//!   jumps more than [`SpringBoneSim::teleport_distance`] in one call resets automatically.
//!
//! # Example
//! ```
//! use pliant_avatar::{Avatar, spring_bone_sim::SpringBoneSim};
//! let avatar = Avatar::builtin_default().expect("built-in avatar");
//! let mut sim = SpringBoneSim::new(&avatar);
//! let mut pose = avatar.skeleton.rest_pose();
//! for frame in 0..30 {
//!     pose.hips_position.x = 0.01 * frame as f32; // walk sideways
//!     let mut world = avatar.node_world_matrices(&pose);
//!     sim.step(1.0 / 30.0, &mut world);
//!     let _joints = avatar.joint_matrices(0, &world); // ready for skinning
//! }
//! ```

mod chain;
mod collider;
#[cfg(test)]
mod tests;

use glam::{Mat4, Quat, Vec3};

use crate::Avatar;
use crate::spring_bone::SpringCollider;
use chain::ChainState;
use collider::{WorldShape, uniform_scale, world_shape};

/// Collision passes per joint and step: pushing out and restoring the bone length
/// alternate, so a tail between two colliders settles outside both.
const COLLISION_PASSES: usize = 8;

/// Simulates the spring-bone chains of one avatar. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct SpringBoneSim {
    chains: Vec<ChainState>,
    colliders: Vec<SpringCollider>,
    /// Parent of every node.
    parent: Vec<Option<usize>>,
    /// Nodes the simulation reads from the caller and interpolates between calls.
    drivers: Vec<usize>,
    /// Nodes whose world matrix `step` rewrites (spring joints and their descendants),
    /// parents first, with the joint each one is if any: `(node, Some((chain, joint)))`.
    rewritten: Vec<(usize, Option<(usize, usize)>)>,
    step_seconds: f64,
    max_steps_per_call: usize,
    teleport_distance: f32,
    accumulator: f64,
    previous_input: Option<Vec<Mat4>>,
    /// Scratch: interpolated input for one step.
    work: Vec<Mat4>,
    /// Scratch: the buffer the next call copies its input into.
    input_scratch: Vec<Mat4>,
}

impl SpringBoneSim {
    /// A simulation of every spring chain of `avatar`, tails at rest, stepping at 60 Hz.
    pub fn new(avatar: &Avatar) -> Self {
        let chains: Vec<ChainState> = avatar
            .spring_chains
            .iter()
            .map(|c| ChainState::new(c, avatar))
            .collect();
        let parent: Vec<Option<usize>> = avatar.nodes.iter().map(|n| n.parent).collect();
        let mut joint_at = vec![None; avatar.nodes.len()];
        for (c, chain) in chains.iter().enumerate() {
            for (j, joint) in chain.joints.iter().enumerate() {
                joint_at[joint.node] = Some((c, j));
            }
        }
        let mut drivers: Vec<usize> = chains
            .iter()
            .flat_map(|chain| {
                let parents = chain
                    .joints
                    .iter()
                    .map(|j| j.parent)
                    .filter(|&p| joint_at[p].is_none());
                let colliders = chain
                    .colliders
                    .iter()
                    .map(|&c| avatar.spring_colliders[c].node);
                parents
                    .chain(colliders)
                    .chain(chain.center)
                    .collect::<Vec<_>>()
            })
            .filter(|&n| n < avatar.nodes.len())
            .collect();
        drivers.sort_unstable();
        drivers.dedup();
        // A node is rewritten if it or an ancestor is a simulated joint.
        let mut below_joint = vec![false; avatar.nodes.len()];
        let mut rewritten = Vec::new();
        for &n in &avatar.parents_first {
            let inherited = parent[n].is_some_and(|p| below_joint[p]);
            below_joint[n] = inherited || joint_at[n].is_some();
            if below_joint[n] {
                rewritten.push((n, joint_at[n]));
            }
        }
        SpringBoneSim {
            chains,
            colliders: avatar.spring_colliders.clone(),
            parent,
            drivers,
            rewritten,
            step_seconds: 1.0 / 60.0,
            max_steps_per_call: 8,
            teleport_distance: 1.0,
            accumulator: 0.0,
            previous_input: None,
            work: Vec::new(),
            input_scratch: Vec::new(),
        }
    }

    /// Sets the simulation rate in steps per second (default 60; clamped to 10..=1000).
    #[must_use]
    pub fn with_step_rate(mut self, steps_per_second: f64) -> Self {
        self.step_seconds = 1.0 / steps_per_second.clamp(10.0, 1000.0);
        self
    }

    /// Sets how far (metres) a driving node may move in one call before the chains are
    /// reset instead of simulated (default 1 m).
    #[must_use]
    pub fn with_teleport_distance(mut self, metres: f32) -> Self {
        self.teleport_distance = metres;
        self
    }

    /// The fixed step, seconds.
    pub fn step_seconds(&self) -> f64 {
        self.step_seconds
    }

    /// The teleport threshold, metres.
    pub fn teleport_distance(&self) -> f32 {
        self.teleport_distance
    }

    /// Number of joints being simulated, over all chains.
    pub fn joint_count(&self) -> usize {
        self.chains.iter().map(|c| c.joints.len()).sum()
    }

    /// Puts every tail back at rest at the next [`step`](Self::step) (after a teleport, an
    /// avatar reload or a pose jump).
    pub fn reset(&mut self) {
        self.previous_input = None;
        self.accumulator = 0.0;
    }

    /// World position of every simulated tail, chain by chain, parents first.
    pub fn tails_in_world(&self) -> Vec<Vec3> {
        self.chains
            .iter()
            .flat_map(|c| c.joints.iter().map(|j| j.tail_in_world))
            .collect()
    }

    /// The simulated local rotation of every spring joint node after the last step:
    /// `(node, rotation)`, for callers that pose nodes by local rotations rather than world
    /// matrices. ([`step`](Self::step) itself also continues the motion over the time
    /// since that step.)
    pub fn local_rotations(&self) -> Vec<(usize, Quat)> {
        self.chains
            .iter()
            .flat_map(|c| c.joints.iter().map(|j| (j.node, j.rotation)))
            .collect()
    }

    /// Advances the simulation by `dt` seconds of the caller's clock and rewrites
    /// `node_world` (world matrix of every node, as [`Avatar::node_world_matrices`] gives)
    /// for the spring joints and their descendants.
    ///
    /// The first call, and the first after [`reset`](Self::reset) or a teleport, only places
    /// the tails at rest for the given pose; time starts counting from there.
    /// A slice of the wrong length is left untouched. A non-positive or non-finite `dt`
    /// advances nothing but still applies the current state. At most a few steps run per
    /// call; a longer stall drops the backlog rather than freeze the caller.
    pub fn step(&mut self, dt: f32, node_world: &mut [Mat4]) {
        if node_world.len() != self.parent.len() {
            return;
        }
        // Reuse the buffer of the call before last, so a frame allocates nothing.
        let mut input = std::mem::take(&mut self.input_scratch);
        input.clear();
        input.extend_from_slice(node_world);
        let jumped = self.previous_input.as_ref().is_none_or(|previous| {
            self.drivers.iter().any(|&n| {
                let moved = input[n].w_axis.truncate() - previous[n].w_axis.truncate();
                !moved.is_finite() || moved.length() > self.teleport_distance
            })
        });
        if jumped {
            self.reset_tails(&input);
        } else if dt.is_finite() && dt > 0.0 {
            self.advance(f64::from(dt), &input);
        }
        self.write_pose(&input, node_world);
        self.input_scratch = self.previous_input.replace(input).unwrap_or_default();
    }

    /// Runs the fixed steps that fit into the accumulated time.
    fn advance(&mut self, dt: f64, input: &[Mat4]) {
        let backlog = self.accumulator;
        self.accumulator += dt;
        let mut steps = 0;
        // The tolerance keeps 1/144-s calls from missing a step to rounding.
        while self.accumulator >= self.step_seconds - 1e-9 && steps < self.max_steps_per_call {
            steps += 1;
            self.accumulator -= self.step_seconds;
            // Where in this call's interval the step ends, 0 = previous call, 1 = this one.
            let alpha = ((steps as f64 * self.step_seconds - backlog) / dt).clamp(0.0, 1.0);
            self.interpolate_drivers(input, alpha as f32);
            self.simulate_step();
        }
        if steps == self.max_steps_per_call {
            self.accumulator = self.accumulator.min(self.step_seconds);
        }
    }

    /// Fills `work` with the input, drivers blended from the previous call's matrices.
    fn interpolate_drivers(&mut self, input: &[Mat4], alpha: f32) {
        self.work.clear();
        self.work.extend_from_slice(input);
        let Some(previous) = &self.previous_input else {
            return;
        };
        for &n in &self.drivers {
            let (s0, r0, t0) = previous[n].to_scale_rotation_translation();
            let (s1, r1, t1) = input[n].to_scale_rotation_translation();
            self.work[n] = Mat4::from_scale_rotation_translation(
                s0.lerp(s1, alpha),
                r0.slerp(r1, alpha),
                t0.lerp(t1, alpha),
            );
        }
    }

    /// One fixed step of every chain, root to tip (the spec's update loop).
    fn simulate_step(&mut self) {
        let h = self.step_seconds as f32;
        // `world` starts as the interpolated input; simulated joints overwrite their entry so
        // their children see the new rotation.
        let mut world = std::mem::take(&mut self.work);
        for chain in &mut self.chains {
            let center = chain.center.map(|c| world[c]);
            let center_inverse = center.map(|c| c.inverse());
            let to_world = |p: Vec3| center.map_or(p, |c| c.transform_point3(p));
            let from_world = |p: Vec3| center_inverse.map_or(p, |c| c.transform_point3(p));
            let shapes: Vec<WorldShape> = chain
                .colliders
                .iter()
                .map(|&c| world_shape(&self.colliders[c], &world[self.colliders[c].node]))
                .collect();
            for joint in &mut chain.joints {
                // The simulated parent joint if there is one (written below), else the input.
                let parent_world = world[joint.parent];
                let rest_world = parent_world * joint.rest_local();
                let head = rest_world.w_axis.truncate();
                let scale = uniform_scale(&rest_world);
                let rest_tail = rest_world.transform_point3(joint.tail_in_node);
                let length = (rest_tail - head).length();
                let rest_direction = (rest_tail - head).normalize_or(Vec3::Y);
                let p = joint.params;
                let current = to_world(joint.current_tail);
                let previous = to_world(joint.previous_tail);
                let inertia = (current - previous) * (1.0 - p.drag_force);
                let stiffness = rest_direction * (h * p.stiffness * scale);
                let external = p.gravity_dir * (h * p.gravity_power * scale);
                let mut next = current + inertia + stiffness + external;
                next = head + (next - head).normalize_or(rest_direction) * length;
                let hit_radius = p.hit_radius * scale;
                next = collide(&shapes, next, hit_radius, head, length, rest_direction);
                if !next.is_finite() {
                    next = rest_tail;
                }
                joint.previous_tail = joint.current_tail;
                joint.current_tail = from_world(next);
                joint.tail_in_world = next;
                let to = rest_world
                    .inverse()
                    .transform_point3(next)
                    .normalize_or(joint.bone_axis);
                joint.previous_rotation = joint.rotation;
                joint.rotation = (joint.rest_rotation
                    * Quat::from_rotation_arc(joint.bone_axis, to))
                .normalize();
                world[joint.node] = parent_world * joint.simulated_local();
            }
        }
        self.work = world;
    }

    /// Every tail at rest for the given pose, no motion remembered.
    fn reset_tails(&mut self, input: &[Mat4]) {
        let mut world = input.to_vec();
        for chain in &mut self.chains {
            let center_inverse = chain.center.map(|c| world[c].inverse());
            for joint in &mut chain.joints {
                let rest_world = world[joint.parent] * joint.rest_local();
                let tail = rest_world.transform_point3(joint.tail_in_node);
                let in_center = center_inverse.map_or(tail, |c| c.transform_point3(tail));
                joint.current_tail = in_center;
                joint.previous_tail = in_center;
                joint.tail_in_world = tail;
                joint.rotation = joint.rest_rotation;
                joint.previous_rotation = joint.rest_rotation;
                world[joint.node] = rest_world;
            }
        }
        self.accumulator = 0.0;
    }

    /// Writes the simulated rotations onto the caller's pose: joints get parent × simulated
    /// local (continued by the time accumulated since the last step), their other
    /// descendants keep their local transform from the input.
    fn write_pose(&self, input: &[Mat4], out: &mut [Mat4]) {
        let ahead = (self.accumulator / self.step_seconds).clamp(0.0, 1.0) as f32;
        for &(node, joint) in &self.rewritten {
            let Some(parent) = self.parent[node] else {
                continue;
            };
            out[node] = match joint {
                Some((c, j)) => {
                    let joint = &self.chains[c].joints[j];
                    out[parent] * joint.local_with(joint.extrapolated_rotation(ahead))
                }
                None => out[parent] * input[parent].inverse() * input[node],
            };
        }
    }
}

/// Pushes a tail out of the colliders while keeping it `length` from `head`: pushes and
/// length restorations alternate until nothing moves. If the two cannot both hold (a tail
/// wedged between colliders), staying outside wins over the exact bone length, so the
/// chain never shows inside the body.
fn collide(
    shapes: &[WorldShape],
    mut tail: Vec3,
    hit_radius: f32,
    head: Vec3,
    length: f32,
    fallback_direction: Vec3,
) -> Vec3 {
    for _ in 0..COLLISION_PASSES {
        let mut moved = false;
        for shape in shapes {
            if let Some(out) = shape.push_out(tail, hit_radius) {
                tail = head + (out - head).normalize_or(fallback_direction) * length;
                moved = true;
            }
        }
        if !moved {
            return tail;
        }
    }
    for shape in shapes {
        if let Some(out) = shape.push_out(tail, hit_radius) {
            tail = out;
        }
    }
    tail
}
