// Draws the finished stream texture into a host's render pass (an egui panel, a window):
// one fullscreen triangle over the viewport the host has set. Prepended at build time:
// common/color.wgsl and common/fullscreen.wgsl.

struct Present {
    // x: 1 when the host target is an sRGB format (the hardware encodes, so we decode first).
    target_is_srgb: vec4<f32>,
};

// Storage, not uniform: fs_main branches on it (render/src/pipeline.rs, branch_params_entry).
@group(0) @binding(0) var<storage, read> present: Present;
@group(0) @binding(1) var stream_texture: texture_2d<f32>;
@group(0) @binding(2) var stream_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32) -> FullscreenVarying {
    return fullscreen_triangle(vertex_index);
}

@fragment
fn fs_main(in: FullscreenVarying) -> @location(0) vec4<f32> {
    let texel = textureSample(stream_texture, stream_sampler, in.uv);
    if present.target_is_srgb.x > 0.5 {
        let alpha = texel.a;
        let straight = texel.rgb / max(alpha, 1e-6);
        return vec4<f32>(srgb_to_linear(straight) * alpha, alpha);
    }
    return texel;
}
