// MToon material parameters (bind group 2) and textures (bind group 3), and the MToon
// lighting model (VRMC_materials_mtoon-1.0), shared by the surface and outline passes.
// Mirrors `MaterialUniforms` in render/src/mtoon/material.rs.

struct Material {
    base_color: vec4<f32>,
    // rgb: shadeColorFactor (linear).
    shade_color: vec4<f32>,
    // rgb: emissiveFactor * emissive strength.
    emissive: vec4<f32>,
    // rgb: matcapFactor.
    matcap_factor: vec4<f32>,
    // rgb: parametricRimColorFactor; w: rimLightingMixFactor.
    rim_color: vec4<f32>,
    // rgb: outlineColorFactor; w: outlineLightingMixFactor.
    outline_color: vec4<f32>,
    // KHR_texture_transform as a 2x3 matrix: uv' = (row0.xy . uv + row0.z, row1.xy . uv + row1.z).
    uv_row0: vec4<f32>,
    uv_row1: vec4<f32>,
    // x: shadingShiftFactor, y: shadingToonyFactor, z: giEqualizationFactor, w: shadingShiftTexture.scale.
    shading: vec4<f32>,
    // x: parametricRimFresnelPowerFactor, y: parametricRimLiftFactor, z: alphaCutoff, w: normal scale.
    rim_params: vec4<f32>,
    // x: outline width, y: outline mode (0 none, 1 world, 2 screen), z: alpha mode (0 opaque,
    // 1 mask, 2 blend), w: 1 = unlit (KHR_materials_unlit fallback).
    modes: vec4<f32>,
    // x, y: UV scroll speed (UV/s); z: UV rotation speed (rad/s); w: 1 = has normal texture.
    uv_animation: vec4<f32>,
};

// Storage, not uniform: the shaders branch on it (render/src/pipeline.rs, branch_params_entry).
@group(2) @binding(0) var<storage, read> material: Material;

@group(3) @binding(0) var base_color_texture: texture_2d<f32>;
@group(3) @binding(1) var shade_multiply_texture: texture_2d<f32>;
@group(3) @binding(2) var shading_shift_texture: texture_2d<f32>;
@group(3) @binding(3) var normal_texture: texture_2d<f32>;
@group(3) @binding(4) var emissive_texture: texture_2d<f32>;
@group(3) @binding(5) var matcap_texture: texture_2d<f32>;
@group(3) @binding(6) var rim_multiply_texture: texture_2d<f32>;
@group(3) @binding(7) var outline_width_texture: texture_2d<f32>;
@group(3) @binding(8) var uv_animation_mask_texture: texture_2d<f32>;
@group(3) @binding(9) var material_sampler: sampler;

fn texture_transform(uv: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(
        dot(material.uv_row0.xy, uv) + material.uv_row0.z,
        dot(material.uv_row1.xy, uv) + material.uv_row1.z,
    );
}

// UV animation (scroll, then rotation about the centre), masked by the mask texture's B,
// applied before KHR_texture_transform as the spec orders it.
fn animated_uv(uv: vec2<f32>) -> vec2<f32> {
    let time = frame.camera_position.w;
    let mask = textureSampleLevel(uv_animation_mask_texture, material_sampler, texture_transform(uv), 0.0).b;
    let scroll = material.uv_animation.xy * time * mask;
    let angle = material.uv_animation.z * time * mask;
    let c = cos(angle);
    let s = sin(angle);
    let centred = uv + scroll - vec2<f32>(0.5);
    let rotated = vec2<f32>(c * centred.x - s * centred.y, s * centred.x + c * centred.y) + vec2<f32>(0.5);
    return texture_transform(rotated);
}

fn linearstep(a: f32, b: f32, t: f32) -> f32 {
    return clamp((t - a) / max(b - a, 1e-5), 0.0, 1.0);
}

// The hemisphere ambient used as glTF's "GI".
fn raw_gi(n: vec3<f32>) -> vec3<f32> {
    return mix(frame.ground_color.rgb, frame.sky_color.rgb, n.y * 0.5 + 0.5);
}

struct MtoonInput {
    uv: vec2<f32>,
    normal: vec3<f32>,
    view_dir: vec3<f32>,
};

struct MtoonOutput {
    color: vec3<f32>,
    alpha: f32,
};

// The MToon 1.0 surface colour for one directional light plus ambient.
fn mtoon_shade(input: MtoonInput) -> MtoonOutput {
    let uv = input.uv;
    let base_sample = textureSample(base_color_texture, material_sampler, uv);
    let base = material.base_color * base_sample;
    var out: MtoonOutput;
    out.alpha = base.a;
    if material.modes.w > 0.5 {
        out.color = base.rgb;
        return out;
    }
    let n = input.normal;
    let v = input.view_dir;
    let l = frame.light_direction.xyz;

    var shading = dot(n, l) + material.shading.x
        + textureSample(shading_shift_texture, material_sampler, uv).r * material.shading.w;
    shading = linearstep(-1.0 + material.shading.y, 1.0 - material.shading.y, shading);
    let shade = material.shade_color.rgb * textureSample(shade_multiply_texture, material_sampler, uv).rgb;
    var color = mix(shade, base.rgb, shading) * frame.light_color.rgb;

    let equalized = (raw_gi(vec3<f32>(0.0, 1.0, 0.0)) + raw_gi(vec3<f32>(0.0, -1.0, 0.0))) * 0.5;
    let gi = mix(raw_gi(n), equalized, material.shading.z);
    color = color + gi * base.rgb;

    // Rim: matcap from a view-space basis plus a parametric fresnel term.
    let x_axis = safe_normalize(vec3<f32>(v.z, 0.0, -v.x), vec3<f32>(1.0, 0.0, 0.0));
    let y_axis = cross(v, x_axis);
    let matcap_uv = vec2<f32>(dot(x_axis, n), -dot(y_axis, n)) * 0.495 + vec2<f32>(0.5);
    let matcap = material.matcap_factor.rgb * textureSample(matcap_texture, material_sampler, matcap_uv).rgb;
    let fresnel = pow(
        clamp(1.0 - dot(n, v) + material.rim_params.y, 0.0, 1.0),
        max(material.rim_params.x, 1e-5),
    );
    var rim = matcap + material.rim_color.rgb * fresnel;
    rim = rim * textureSample(rim_multiply_texture, material_sampler, uv).rgb;
    let lighting = frame.light_color.rgb * shading + gi;
    rim = rim * mix(vec3<f32>(1.0), lighting, material.rim_color.w);
    color = color + rim;

    color = color + material.emissive.rgb * textureSample(emissive_texture, material_sampler, uv).rgb;
    out.color = color;
    return out;
}
