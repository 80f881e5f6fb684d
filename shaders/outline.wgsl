// MToon outline pass: an inverted hull pushed out along the skinned (and morphed) normal,
// drawn with front faces culled. Prepended at build time: common/frame.wgsl,
// common/skinning.wgsl, common/mtoon_material.wgsl.

struct OutlineVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
};

@vertex
fn vs_main(v: VertexInput) -> OutlineVarying {
    let skinned = skin_vertex(v);
    let uv = animated_uv(v.uv);
    let width_scale = textureSampleLevel(outline_width_texture, material_sampler, uv, 0.0).g;
    let width = material.outline_width * width_scale;
    var world = skinned.position;
    var out: OutlineVarying;
    if material.outline_mode == OUTLINE_WORLD {
        // World coordinates: the width is in metres.
        world = world + skinned.normal * width;
        out.clip_position = frame.clip_from_world * vec4<f32>(world, 1.0);
    } else if material.outline_mode == OUTLINE_SCREEN {
        // Screen coordinates: the width is a fraction of the screen height, so the offset grows
        // with the distance to the camera (clip w) and shrinks with the focal length.
        let clip = frame.clip_from_world * vec4<f32>(world, 1.0);
        let offset_world = skinned.normal * width * clip.w / max(frame.viewport.z, 1e-5);
        out.clip_position = frame.clip_from_world * vec4<f32>(world + offset_world, 1.0);
    } else {
        // No outline: collapse the hull so nothing rasterises.
        out.clip_position = vec4<f32>(0.0, 0.0, -2.0, 1.0);
    }
    // A tiny push back keeps the hull from fighting the surface where the width is ~0.
    out.clip_position.z = out.clip_position.z + 1e-6 * out.clip_position.w;
    out.world_position = world;
    out.world_normal = skinned.normal;
    out.uv = v.uv;
    return out;
}

@fragment
fn fs_main(in: OutlineVarying) -> @location(0) vec4<f32> {
    let uv = animated_uv(in.uv);
    // The hull's visible faces are its back faces: light them with the outward normal, as
    // three-vrm does by negating the already-flipped normal.
    let n = safe_normalize(in.world_normal, vec3<f32>(0.0, 1.0, 0.0));
    let view_dir = safe_normalize(frame.camera_position.xyz - in.world_position, vec3<f32>(0.0, 0.0, 1.0));
    var input: MtoonInput;
    input.uv = uv;
    input.normal = n;
    input.view_dir = view_dir;
    let lit = mtoon_shade(input);
    let color = material.outline_color * mix(vec3<f32>(1.0), lit.color, material.outline_lighting_mix);
    let alpha = alpha_by_mode(lit.alpha);
    return vec4<f32>(color * alpha, alpha);
}
