// MToon material parameters (bind group 2) and textures (bind group 3), and the MToon
// lighting model (VRMC_materials_mtoon-1.0), shared by the surface and outline passes.
// Mirrors `MaterialUniforms` in render/src/mtoon/material.rs.

struct Material {
    base_color: vec4<f32>,
    // rgb: shadeColorFactor (linear); a unused.
    shade_color: vec4<f32>,
    // rgb: emissiveFactor * emissive strength; a unused.
    emissive: vec4<f32>,
    // rgb: matcapFactor; a unused.
    matcap_factor: vec4<f32>,
    // parametricRimColorFactor.
    rim_color: vec3<f32>,
    rim_lighting_mix: f32,
    // outlineColorFactor.
    outline_color: vec3<f32>,
    outline_lighting_mix: f32,
    // KHR_texture_transform as a 2x3 matrix: uv' = (row0.xy . uv + row0.z, row1.xy . uv + row1.z).
    uv_row0: vec4<f32>,
    uv_row1: vec4<f32>,
    shading_shift: f32,
    shading_toony: f32,
    gi_equalization: f32,
    shading_shift_texture_scale: f32,
    rim_fresnel_power: f32,
    rim_lift: f32,
    alpha_cutoff: f32,
    normal_scale: f32,
    // Metres or a fraction of the screen height, by outline_mode.
    outline_width: f32,
    // OUTLINE_NONE, OUTLINE_WORLD or OUTLINE_SCREEN.
    outline_mode: u32,
    // ALPHA_OPAQUE, ALPHA_MASK or ALPHA_BLEND.
    alpha_mode: u32,
    // 1: KHR_materials_unlit fallback (base colour only).
    unlit: u32,
    // UV scroll speed (UV/s).
    uv_scroll: vec2<f32>,
    // UV rotation speed (rad/s).
    uv_rotation_speed: f32,
    // 1: the normal texture is used.
    has_normal_texture: u32,
};

const OUTLINE_NONE: u32 = 0u;
const OUTLINE_WORLD: u32 = 1u;
const OUTLINE_SCREEN: u32 = 2u;

const ALPHA_OPAQUE: u32 = 0u;
const ALPHA_MASK: u32 = 1u;
const ALPHA_BLEND: u32 = 2u;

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
    let scroll = material.uv_scroll * time * mask;
    let angle = material.uv_rotation_speed * time * mask;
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
    if material.unlit != 0u {
        out.color = base.rgb;
        return out;
    }
    let n = input.normal;
    let v = input.view_dir;
    let l = frame.light_direction.xyz;

    var shading = dot(n, l) + material.shading_shift
        + textureSample(shading_shift_texture, material_sampler, uv).r * material.shading_shift_texture_scale;
    shading = linearstep(-1.0 + material.shading_toony, 1.0 - material.shading_toony, shading);
    let shade = material.shade_color.rgb * textureSample(shade_multiply_texture, material_sampler, uv).rgb;
    var color = mix(shade, base.rgb, shading) * frame.light_color.rgb;

    let equalized = (raw_gi(vec3<f32>(0.0, 1.0, 0.0)) + raw_gi(vec3<f32>(0.0, -1.0, 0.0))) * 0.5;
    let gi = mix(raw_gi(n), equalized, material.gi_equalization);
    color = color + gi * base.rgb;

    // Rim: matcap from a view-space basis plus a parametric fresnel term.
    let x_axis = safe_normalize(vec3<f32>(v.z, 0.0, -v.x), vec3<f32>(1.0, 0.0, 0.0));
    let y_axis = cross(v, x_axis);
    let matcap_uv = vec2<f32>(dot(x_axis, n), -dot(y_axis, n)) * 0.495 + vec2<f32>(0.5);
    let matcap = material.matcap_factor.rgb * textureSample(matcap_texture, material_sampler, matcap_uv).rgb;
    let fresnel = pow(
        clamp(1.0 - dot(n, v) + material.rim_lift, 0.0, 1.0),
        max(material.rim_fresnel_power, 1e-5),
    );
    var rim = matcap + material.rim_color * fresnel;
    rim = rim * textureSample(rim_multiply_texture, material_sampler, uv).rgb;
    let lighting = frame.light_color.rgb * shading + gi;
    rim = rim * mix(vec3<f32>(1.0), lighting, material.rim_lighting_mix);
    color = color + rim;

    color = color + material.emissive.rgb * textureSample(emissive_texture, material_sampler, uv).rgb;
    out.color = color;
    return out;
}

// The fragment's alpha under the material's alpha mode: OPAQUE draws it solid, MASK discards
// it below the cutoff and draws the rest solid, BLEND keeps it. Fragment stage only.
fn alpha_by_mode(alpha: f32) -> f32 {
    if material.alpha_mode == ALPHA_OPAQUE {
        return 1.0;
    }
    if material.alpha_mode == ALPHA_MASK {
        if alpha < material.alpha_cutoff {
            discard;
        }
        return 1.0;
    }
    return alpha;
}
