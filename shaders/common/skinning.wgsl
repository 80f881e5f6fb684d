// Vertex layout, GPU skinning and morph targets (bind group 1), shared by the MToon surface
// pass and the outline pass so both see the same deformed mesh.

struct VertexInput {
    @builtin(vertex_index) vertex_index: u32,
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) joints: vec4<u32>,
    @location(5) weights: vec4<f32>,
};

// One morph target's offsets for one vertex.
struct MorphDelta {
    position: vec4<f32>,
    normal: vec4<f32>,
};

// A morph target with a non-zero weight this frame.
struct ActiveMorph {
    target_index: u32,
    weight: f32,
};

// This frame's non-zero morph weights of one mesh instance.
struct ActiveMorphs {
    count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    entries: array<ActiveMorph>,
};

struct MorphInfo {
    // Vertices of the primitive (the stride between targets in `morph_deltas`).
    vertex_count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
};

// world_from_vertex per joint (`node_world[joint] * inverse_bind[joint]`); for an unskinned
// mesh a single entry holding the node's world matrix.
@group(1) @binding(0) var<storage, read> joint_matrices: array<mat4x4<f32>>;
@group(1) @binding(1) var<storage, read> morph_deltas: array<MorphDelta>;
@group(1) @binding(2) var<storage, read> active_morphs: ActiveMorphs;
@group(1) @binding(3) var<uniform> morph_info: MorphInfo;

struct SkinnedVertex {
    position: vec3<f32>,
    normal: vec3<f32>,
    tangent: vec4<f32>,
};

fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let len2 = dot(v, v);
    if len2 < 1e-20 {
        return fallback;
    }
    return v * inverseSqrt(len2);
}

// Morphs first (in the mesh's bind space), then linear blend skinning with up to 4 weights.
fn skin_vertex(v: VertexInput) -> SkinnedVertex {
    var position = v.position;
    var normal = v.normal;
    let active_count = min(active_morphs.count, arrayLength(&active_morphs.entries));
    for (var i = 0u; i < active_count; i = i + 1u) {
        let morph = active_morphs.entries[i];
        let delta = morph_deltas[morph.target_index * morph_info.vertex_count + v.vertex_index];
        position = position + morph.weight * delta.position.xyz;
        normal = normal + morph.weight * delta.normal.xyz;
    }
    let total = v.weights.x + v.weights.y + v.weights.z + v.weights.w;
    // Weights that do not sum to one (exporter rounding) are renormalised; none at all means
    // the vertex follows joint 0.
    var w = v.weights;
    if total > 1e-6 {
        w = w / total;
    } else {
        w = vec4<f32>(1.0, 0.0, 0.0, 0.0);
    }
    let skin = joint_matrices[v.joints.x] * w.x
        + joint_matrices[v.joints.y] * w.y
        + joint_matrices[v.joints.z] * w.z
        + joint_matrices[v.joints.w] * w.w;
    let world = skin * vec4<f32>(position, 1.0);
    let linear = mat3x3<f32>(skin[0].xyz, skin[1].xyz, skin[2].xyz);
    var out: SkinnedVertex;
    out.position = world.xyz / max(world.w, 1e-6);
    out.normal = safe_normalize(linear * normal, vec3<f32>(0.0, 1.0, 0.0));
    out.tangent = vec4<f32>(safe_normalize(linear * v.tangent.xyz, vec3<f32>(1.0, 0.0, 0.0)), v.tangent.w);
    return out;
}
