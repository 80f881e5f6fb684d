// MToon surface pass: skinned, morphed vertices lit with the MToon 1.0 model.
// Prepended at build time: common/frame.wgsl, common/skinning.wgsl, common/mtoon_material.wgsl.

struct SurfaceVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) world_tangent: vec4<f32>,
};

@vertex
fn vs_main(v: VertexInput) -> SurfaceVarying {
    let skinned = skin_vertex(v);
    var out: SurfaceVarying;
    out.clip_position = frame.clip_from_world * vec4<f32>(skinned.position, 1.0);
    out.world_position = skinned.position;
    out.world_normal = skinned.normal;
    out.world_tangent = skinned.tangent;
    out.uv = v.uv;
    return out;
}

@fragment
fn fs_main(in: SurfaceVarying, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    let uv = animated_uv(in.uv);
    var n = safe_normalize(in.world_normal, vec3<f32>(0.0, 1.0, 0.0));
    // Double-sided materials light their back faces with the flipped normal.
    if !front_facing {
        n = -n;
    }
    let normal_sample = textureSample(normal_texture, material_sampler, uv).xyz * 2.0 - vec3<f32>(1.0);
    if material.has_normal_texture != 0u {
        let t = safe_normalize(in.world_tangent.xyz - n * dot(n, in.world_tangent.xyz), vec3<f32>(1.0, 0.0, 0.0));
        let b = cross(n, t) * select(-1.0, 1.0, in.world_tangent.w >= 0.0);
        let scaled = vec3<f32>(normal_sample.xy * material.normal_scale, normal_sample.z);
        n = safe_normalize(t * scaled.x + b * scaled.y + n * scaled.z, n);
    }
    let view_dir = safe_normalize(frame.camera_position.xyz - in.world_position, vec3<f32>(0.0, 0.0, 1.0));

    var input: MtoonInput;
    input.uv = uv;
    input.normal = n;
    input.view_dir = view_dir;
    let shaded = mtoon_shade(input);

    let alpha = alpha_by_mode(shaded.alpha);
    // The scene target holds premultiplied linear colour.
    return vec4<f32>(shaded.color * alpha, alpha);
}
