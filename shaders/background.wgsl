// Composites the resolved scene (premultiplied linear colour) over the stream background and
// writes sRGB-encoded bytes into the stream texture (an Rgba8Unorm target, so the key colour
// lands exactly). Prepended at build time: common/color.wgsl and
// common/fullscreen.wgsl.

struct Composite {
    // x: mode (0 transparent premultiplied, 1 chroma key, 2 image); y: coverage threshold for
    // the chroma key; z, w: unused.
    mode: vec4<f32>,
    // The key colour as stored bytes / 255 (already sRGB-encoded).
    key_color: vec4<f32>,
    // Maps output uv to image uv (aspect fill): image_uv = uv * xy + zw.
    image_fit: vec4<f32>,
};

// Storage, not uniform: fs_main branches on it (render/src/pipeline.rs, branch_params_entry).
@group(0) @binding(0) var<storage, read> composite: Composite;
@group(0) @binding(1) var scene_texture: texture_2d<f32>;
@group(0) @binding(2) var background_texture: texture_2d<f32>;
@group(0) @binding(3) var background_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32) -> FullscreenVarying {
    return fullscreen_triangle(vertex_index);
}

@fragment
fn fs_main(in: FullscreenVarying) -> @location(0) vec4<f32> {
    let scene = textureLoad(scene_texture, vec2<i32>(in.clip_position.xy), 0);
    let alpha = clamp(scene.a, 0.0, 1.0);
    let straight = scene.rgb / max(alpha, 1e-6);
    let mode = u32(composite.mode.x + 0.5);
    let image = textureSample(background_texture, background_sampler, in.uv * composite.image_fit.xy + composite.image_fit.zw);
    if mode == 1u {
        // Chroma key: a hard coverage threshold, so every pixel is either exactly the key or
        // the avatar's own (un-premultiplied) colour; nothing is blended with the key.
        if alpha < composite.mode.y {
            return vec4<f32>(composite.key_color.rgb, 1.0);
        }
        return vec4<f32>(linear_to_srgb(straight), 1.0);
    }
    if mode == 2u {
        // The image texture is sRGB: sampling already decoded it to linear.
        let over = scene.rgb + image.rgb * (1.0 - alpha);
        return vec4<f32>(linear_to_srgb(over), 1.0);
    }
    // Transparent: premultiplied alpha in the encoded space, what capture software expects.
    return vec4<f32>(linear_to_srgb(straight) * alpha, alpha);
}
