//! Is the loaded file a plausible body? IK and physics assume metres and a human-sized
//! skeleton: a file whose legs are 1e20 m long parses fine but turns every length in the
//! solvers into infinity. Such files are refused here, at the door, with the bone or node
//! at fault, instead of failing later inside IK or the sim.

use glam::{Mat4, Vec3};

use crate::gltf_io::LoadError;
use crate::{Avatar, HumanoidBone};

/// Shortest and tallest plausible avatar, metres.
pub(crate) const HEIGHT_RANGE_M: (f32, f32) = (0.1, 10.0);
/// Longest plausible humanoid bone (parent joint to joint), metres.
const MAX_BONE_M: f32 = 10.0;
/// Farthest any node may sit from the origin at rest, metres.
const MAX_NODE_DISTANCE_M: f32 = 1000.0;
/// Largest scale a node's rest world matrix may carry (per axis).
const MAX_NODE_SCALE: f32 = 1.0e4;
/// Largest extent of the rest mesh, metres.
const MAX_MESH_EXTENT_M: f32 = 100.0;
/// Largest vertex coordinate or morph delta in the file's own units (meshes in centimetres
/// under a 0.01 scale are common, so this is looser than the metre bounds).
const MAX_VERTEX_COORD: f32 = 1.0e5;
/// Range of an inverse bind matrix's determinant (its volume scale): outside it the matrix
/// is degenerate or absurd.
const IBM_DETERMINANT_RANGE: (f32, f32) = (1.0e-12, 1.0e12);

fn refuse(reason: String) -> Result<(), LoadError> {
    Err(LoadError::Implausible(reason))
}

/// Checks the whole avatar; the first problem found is the error.
pub(crate) fn check(avatar: &Avatar) -> Result<(), LoadError> {
    check_nodes(&avatar.rest_node_world_matrices())?;
    check_skeleton(avatar)?;
    check_meshes(avatar)?;
    check_skins(avatar)
}

fn check_nodes(rest_world: &[Mat4]) -> Result<(), LoadError> {
    for (n, m) in rest_world.iter().enumerate() {
        if !m.is_finite() {
            return refuse(format!(
                "node {n}'s rest transform is infinite (translations or scales too large)"
            ));
        }
        let distance = m.w_axis.truncate().length();
        if distance > MAX_NODE_DISTANCE_M {
            return refuse(format!(
                "node {n} sits {distance:.3e} m from the origin (at most {MAX_NODE_DISTANCE_M} m)"
            ));
        }
        let scale = m
            .x_axis
            .length()
            .max(m.y_axis.length())
            .max(m.z_axis.length());
        if scale > MAX_NODE_SCALE {
            return refuse(format!(
                "node {n} is scaled {scale:.3e}× (at most {MAX_NODE_SCALE:e}×)"
            ));
        }
    }
    Ok(())
}

fn in_height_range(height: f32) -> bool {
    height.is_finite() && (HEIGHT_RANGE_M.0..=HEIGHT_RANGE_M.1).contains(&height)
}

fn check_skeleton(avatar: &Avatar) -> Result<(), LoadError> {
    let skeleton = &avatar.skeleton;
    for bone in HumanoidBone::ALL {
        if !skeleton.has(bone) {
            continue;
        }
        let length = skeleton.offset_from_parent(bone).length();
        if !length.is_finite() || length > MAX_BONE_M {
            return refuse(format!(
                "bone {bone} is {length:.3e} m long (at most {MAX_BONE_M} m)"
            ));
        }
    }
    let (lo, hi) = HEIGHT_RANGE_M;
    let height = skeleton.height();
    if !in_height_range(height) {
        return refuse(format!(
            "the skeleton is {height:.3e} m tall (a body is {lo}–{hi} m)"
        ));
    }
    let height = avatar.height();
    if !in_height_range(height) {
        return refuse(format!(
            "the mesh is {height:.3e} m tall (a body is {lo}–{hi} m)"
        ));
    }
    if let Some((min, max)) = avatar.rest_mesh_bounds() {
        let extent = (max - min).max_element();
        if !extent.is_finite() || extent > MAX_MESH_EXTENT_M {
            return refuse(format!(
                "the mesh spans {extent:.3e} m (at most {MAX_MESH_EXTENT_M} m)"
            ));
        }
    }
    Ok(())
}

fn too_far(points: &[Vec3]) -> Option<usize> {
    points
        .iter()
        .position(|p| !p.is_finite() || p.abs().max_element() > MAX_VERTEX_COORD)
}

fn check_meshes(avatar: &Avatar) -> Result<(), LoadError> {
    for (m, mesh) in avatar.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(v) = too_far(&primitive.positions) {
                return refuse(format!(
                    "mesh {m} primitive {p} vertex {v} lies beyond ±{MAX_VERTEX_COORD:e}"
                ));
            }
            for (t, target) in primitive.morph_targets.iter().enumerate() {
                if let Some(v) = too_far(&target.positions) {
                    return refuse(format!(
                        "mesh {m} primitive {p} morph target {t} moves vertex {v} beyond ±{MAX_VERTEX_COORD:e}"
                    ));
                }
            }
        }
    }
    Ok(())
}

fn check_skins(avatar: &Avatar) -> Result<(), LoadError> {
    let (lo, hi) = IBM_DETERMINANT_RANGE;
    for (s, skin) in avatar.skins.iter().enumerate() {
        for (j, ibm) in skin.inverse_bind_matrices.iter().enumerate() {
            let det = ibm.determinant().abs();
            let translation = ibm.w_axis.truncate().abs().max_element();
            if !ibm.is_finite() || !(lo..=hi).contains(&det) || translation > MAX_VERTEX_COORD {
                return refuse(format!(
                    "skin {s} joint {j} has a degenerate inverse bind matrix (determinant {det:.3e}, translation {translation:.3e})"
                ));
            }
        }
    }
    Ok(())
}
