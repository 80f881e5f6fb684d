// The k_stiff meter: flat, pixel-aligned rectangles (panel, bar, ticks, bitmap-font label)
// drawn over the composited stream texture. Colours are sRGB-encoded and opaque, so over a
// chroma key they stay exact and hard-edged.

struct MeterView {
    // x, y: target size in pixels.
    size: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: MeterView;

struct MeterVertex {
    @location(0) position_px: vec2<f32>,
    @location(1) color: vec4<f32>,
};

struct MeterVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(v: MeterVertex) -> MeterVarying {
    var out: MeterVarying;
    let ndc = vec2<f32>(v.position_px.x / view.size.x * 2.0 - 1.0, 1.0 - v.position_px.y / view.size.y * 2.0);
    out.clip_position = vec4<f32>(ndc, 0.0, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: MeterVarying) -> @location(0) vec4<f32> {
    // Premultiplied, like the stream texture.
    return vec4<f32>(in.color.rgb * in.color.a, in.color.a);
}
