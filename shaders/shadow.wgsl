// Soft blob shadows: one floor-aligned quad per avatar or object, darkening with a radial
// falloff. Prepended at build time: common/frame.wgsl.

struct BlobInstance {
    @location(0) center: vec3<f32>,
    @location(1) radius: f32,
    @location(2) opacity: f32,
};

struct BlobVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) opacity: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32, blob: BlobInstance) -> BlobVarying {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[vertex_index % 6u];
    let world = blob.center + vec3<f32>(corner.x * blob.radius, 0.0, corner.y * blob.radius);
    var out: BlobVarying;
    out.clip_position = frame.clip_from_world * vec4<f32>(world, 1.0);
    out.local = corner;
    out.opacity = blob.opacity;
    return out;
}

@fragment
fn fs_main(in: BlobVarying) -> @location(0) vec4<f32> {
    let d = length(in.local);
    let falloff = 1.0 - smoothstep(0.0, 1.0, d);
    let alpha = in.opacity * falloff * falloff;
    // Premultiplied black.
    return vec4<f32>(0.0, 0.0, 0.0, alpha);
}
