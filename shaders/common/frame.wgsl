// Per-frame values shared by every 3D pass (bind group 0). Mirrors `FrameUniforms` in
// render/src/frame_uniforms.rs; keep the two in the same field order.

struct Frame {
    view_from_world: mat4x4<f32>,
    clip_from_world: mat4x4<f32>,
    // xyz: camera position in world; w: time in seconds (UV animation).
    camera_position: vec4<f32>,
    // xyz: unit direction from surfaces towards the key light; w: unused.
    light_direction: vec4<f32>,
    // rgb: key light colour (linear, includes intensity).
    light_color: vec4<f32>,
    // rgb: ambient from above (sky) and from below (ground), linear.
    sky_color: vec4<f32>,
    ground_color: vec4<f32>,
    // x, y: target size in pixels; z: clip_from_view[1][1] (screen-space outline width); w: unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
