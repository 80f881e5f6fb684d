// Debug overlays (off by default): coloured world-space lines and points drawn over the scene
// without depth testing. Prepended at build time: common/frame.wgsl.

struct LineVertex {
    @location(0) position: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct LineVarying {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(v: LineVertex) -> LineVarying {
    var out: LineVarying;
    out.clip_position = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.color = v.color;
    return out;
}

@fragment
fn fs_main(in: LineVarying) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color.rgb * in.color.a, in.color.a);
}
