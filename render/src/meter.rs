//! The k_stiff meter drawn into the stream view: a panel with a label ("STIFF 5") and a bar
//! whose length follows K on the 1..9 scale. Layout is computed on the CPU in whole pixels
//! (so edges are hard and a chroma key stays exact); the GPU only fills rectangles.

use glam::Vec2;

use crate::font;

/// Where and whether an avatar's meter appears. Position and size are fractions of the
/// stream view (so they survive a change of output resolution).
#[derive(Clone, Debug, PartialEq)]
pub struct MeterConfig {
    /// Draw it at all.
    pub visible: bool,
    /// Top-left corner of the panel: x as a fraction of the width, y of the height.
    pub position: Vec2,
    /// Panel width (fraction of the width) and height (fraction of the height).
    pub size: Vec2,
    /// Text before the value.
    pub label: String,
}

impl Default for MeterConfig {
    /// Bottom-left corner, a quarter of the width wide.
    fn default() -> Self {
        Self {
            visible: true,
            position: Vec2::new(0.03, 0.86),
            size: Vec2::new(0.26, 0.09),
            label: "STIFF".to_owned(),
        }
    }
}

/// The K scale: 1 (soft) to 9 (stiff).
pub const K_MIN: f32 = 1.0;
/// See [`K_MIN`].
pub const K_MAX: f32 = 9.0;

/// An axis-aligned rectangle in pixels (origin top-left) with an sRGB-encoded colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelRect {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// sRGB-encoded RGBA bytes.
    pub color: [u8; 4],
}

/// Panel colour (opaque so nothing blends with the background).
pub const PANEL_COLOR: [u8; 4] = [24, 26, 34, 255];
/// Empty part of the bar.
pub const TRACK_COLOR: [u8; 4] = [58, 62, 76, 255];
const TEXT_COLOR: [u8; 4] = [240, 240, 245, 255];
const TICK_COLOR: [u8; 4] = [150, 155, 170, 255];

/// A meter laid out for one K value on one output size.
#[derive(Clone, Debug, PartialEq)]
pub struct MeterLayout {
    /// Every rectangle in drawing order: panel, track, fill, ticks, label pixels.
    pub rects: Vec<PixelRect>,
    /// The empty bar (its full length is K = 9).
    pub track: PixelRect,
    /// The filled part of the bar.
    pub fill: PixelRect,
}

impl MeterLayout {
    /// Lays out `config` for `k` (clamped to 1..9) on a `width`×`height` view; `None` when
    /// hidden or too small to draw.
    pub fn new(config: &MeterConfig, k: f32, width: u32, height: u32) -> Option<Self> {
        if !config.visible || !k.is_finite() {
            return None;
        }
        let k = k.clamp(K_MIN, K_MAX);
        let px = |f: f32, total: u32| (f.clamp(0.0, 1.0) * total as f32).round() as u32;
        let x0 = px(config.position.x, width);
        let y0 = px(config.position.y, height);
        let panel_w = px(config.size.x, width).min(width.saturating_sub(x0));
        let panel_h = px(config.size.y, height).min(height.saturating_sub(y0));
        if panel_w < 24 || panel_h < 10 {
            return None;
        }
        let pad = (panel_h / 6).max(2);
        let inner_h = panel_h - 2 * pad;
        let text = format!("{} {}", config.label, format_k(k));
        let mut scale = ((inner_h as f32 * 0.62) / font::GLYPH_HEIGHT as f32)
            .floor()
            .max(1.0) as u32;
        // The label may take at most half the panel; shrink it, or give up when even
        // one-pixel glyphs do not fit.
        while scale > 1 && font::text_width(&text) * scale > panel_w / 2 {
            scale -= 1;
        }
        let text_w = font::text_width(&text) * scale;
        if text_w + 4 * pad + 9 > panel_w {
            return None;
        }
        let text_h = font::GLYPH_HEIGHT * scale;
        let text_x = x0 + pad;
        let text_y = y0 + pad + (inner_h.saturating_sub(text_h)) / 2;
        let bar_x = text_x + text_w + 2 * pad;
        let bar_end = x0 + panel_w - pad;
        let bar_w = bar_end.saturating_sub(bar_x);
        let bar_h = (inner_h / 2).max(3);
        let bar_y = y0 + pad + (inner_h - bar_h) / 2 - inner_h / 10;
        let fill_w = ((k / K_MAX) * bar_w as f32).round() as u32;

        let panel = PixelRect {
            x: x0,
            y: y0,
            width: panel_w,
            height: panel_h,
            color: PANEL_COLOR,
        };
        let track = PixelRect {
            x: bar_x,
            y: bar_y,
            width: bar_w,
            height: bar_h,
            color: TRACK_COLOR,
        };
        let fill = PixelRect {
            x: bar_x,
            y: bar_y,
            width: fill_w,
            height: bar_h,
            color: fill_color(k),
        };
        let mut rects = vec![panel, track, fill];
        // A tick under the bar at each whole K.
        let tick_h = (bar_h / 3).max(1);
        for i in 1..=9u32 {
            let tx = bar_x + ((i as f32 / K_MAX) * bar_w as f32).round() as u32 - 1;
            rects.push(PixelRect {
                x: tx,
                y: bar_y + bar_h + 1,
                width: 1,
                height: tick_h,
                color: TICK_COLOR,
            });
        }
        push_text(&mut rects, &text, text_x, text_y, scale);
        Some(Self { rects, track, fill })
    }
}

/// "5" for whole values, "5.5" otherwise.
fn format_k(k: f32) -> String {
    if (k - k.round()).abs() < 0.05 {
        format!("{}", k.round() as i32)
    } else {
        format!("{k:.1}")
    }
}

/// Teal at K = 1 (soft), warm yellow at K = 5, hot red-orange at K = 9 (stiff).
pub fn fill_color(k: f32) -> [u8; 4] {
    const STOPS: [[f32; 3]; 3] = [
        [60.0, 200.0, 170.0],
        [250.0, 200.0, 60.0],
        [240.0, 80.0, 50.0],
    ];
    let t = ((k - K_MIN) / (K_MAX - K_MIN)).clamp(0.0, 1.0) * 2.0;
    let (a, b, f) = if t <= 1.0 {
        (STOPS[0], STOPS[1], t)
    } else {
        (STOPS[1], STOPS[2], t - 1.0)
    };
    let mix = |i: usize| (a[i] + (b[i] - a[i]) * f).round() as u8;
    [mix(0), mix(1), mix(2), 255]
}

/// Adds the label as one rectangle per horizontal run of lit font pixels.
fn push_text(rects: &mut Vec<PixelRect>, text: &str, x: u32, y: u32, scale: u32) {
    let width = font::text_width(text) as usize;
    let mut lit = vec![false; width * font::GLYPH_HEIGHT as usize];
    font::for_each_lit_pixel(text, |px, py| lit[py as usize * width + px as usize] = true);
    for row in 0..font::GLYPH_HEIGHT as usize {
        let mut col = 0;
        while col < width {
            if !lit[row * width + col] {
                col += 1;
                continue;
            }
            let start = col;
            while col < width && lit[row * width + col] {
                col += 1;
            }
            rects.push(PixelRect {
                x: x + start as u32 * scale,
                y: y + row as u32 * scale,
                width: (col - start) as u32 * scale,
                height: scale,
                color: TEXT_COLOR,
            });
        }
    }
}

/// One corner of a meter rectangle, as the meter shader reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct MeterVertex {
    position_px: [f32; 2],
    color: [f32; 4],
}

/// Most rectangles drawn per frame over all meters; more are dropped with a warning.
const MAX_RECTS: usize = 4096;

/// The meter's GPU side: a pipeline onto the stream texture and one vertex buffer that is
/// rewritten every frame.
pub(crate) struct MeterPass {
    pipeline: wgpu::RenderPipeline,
    view_buffer: wgpu::Buffer,
    view_bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    vertex_count: u32,
    scratch: Vec<MeterVertex>,
}

impl MeterPass {
    pub(crate) fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat) -> Self {
        let module = crate::shader::ShaderKind::Meter.create_module(device);
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("meter view layout"),
            entries: &[crate::pipeline::uniform_entry(
                0,
                wgpu::ShaderStages::VERTEX,
            )],
        });
        let view_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("meter view"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let view_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("meter view"),
            layout: &bind_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: view_buffer.as_entire_binding(),
            }],
        });
        let pipeline = crate::pipeline::SimplePipeline {
            label: "meter pipeline",
            layout: &bind_layout,
            module: &module,
            vertex_buffer: Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<MeterVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4],
            }),
            topology: wgpu::PrimitiveTopology::TriangleList,
            // Drawn over the composited stream, after the scene: no depth.
            scene_depth_test: None,
            format: target_format,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        }
        .build(device);
        let vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("meter vertices"),
            size: (MAX_RECTS * 6 * std::mem::size_of::<MeterVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            pipeline,
            view_buffer,
            view_bind_group,
            vertices,
            vertex_count: 0,
            scratch: Vec::new(),
        }
    }

    /// Writes this frame's rectangles.
    pub(crate) fn prepare<'a>(
        &mut self,
        queue: &wgpu::Queue,
        layouts: impl Iterator<Item = &'a MeterLayout>,
        width: u32,
        height: u32,
    ) {
        self.scratch.clear();
        let mut dropped = 0usize;
        for layout in layouts {
            for rect in &layout.rects {
                if self.scratch.len() + 6 > MAX_RECTS * 6 {
                    dropped += 1;
                    continue;
                }
                push_rect(&mut self.scratch, rect);
            }
        }
        if dropped > 0 {
            tracing::warn!(dropped, "meter: too many rectangles this frame");
        }
        self.vertex_count = self.scratch.len() as u32;
        queue.write_buffer(
            &self.view_buffer,
            0,
            bytemuck::cast_slice(&[width as f32, height as f32, 0.0, 0.0]),
        );
        if !self.scratch.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&self.scratch));
        }
    }

    /// Records the draw into a pass on the stream texture.
    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.vertex_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.view_bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.vertex_count, 0..1);
    }
}

fn push_rect(out: &mut Vec<MeterVertex>, rect: &PixelRect) {
    let color = rect.color.map(|c| c as f32 / 255.0);
    let (x0, y0) = (rect.x as f32, rect.y as f32);
    let (x1, y1) = (x0 + rect.width as f32, y0 + rect.height as f32);
    for (x, y) in [(x0, y0), (x1, y0), (x1, y1), (x0, y0), (x1, y1), (x0, y1)] {
        out.push(MeterVertex {
            position_px: [x, y],
            color,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_length_is_proportional_to_k() {
        let config = MeterConfig::default();
        let full = MeterLayout::new(&config, 9.0, 1920, 1080).unwrap();
        assert_eq!(full.fill.width, full.track.width);
        let mut previous = 0;
        for k in 1..=9 {
            let layout = MeterLayout::new(&config, k as f32, 1920, 1080).unwrap();
            let expected = k as f32 / 9.0 * layout.track.width as f32;
            assert!((layout.fill.width as f32 - expected).abs() <= 1.0);
            assert!(layout.fill.width > previous);
            previous = layout.fill.width;
        }
        // Out-of-range values clamp rather than overflow the track.
        let over = MeterLayout::new(&config, 40.0, 1920, 1080).unwrap();
        assert_eq!(over.fill.width, over.track.width);
    }

    #[test]
    fn hidden_or_tiny_meters_draw_nothing() {
        let hidden = MeterConfig {
            visible: false,
            ..MeterConfig::default()
        };
        assert!(MeterLayout::new(&hidden, 5.0, 1920, 1080).is_none());
        assert!(MeterLayout::new(&MeterConfig::default(), 5.0, 16, 16).is_none());
        assert!(MeterLayout::new(&MeterConfig::default(), f32::NAN, 1920, 1080).is_none());
    }

    #[test]
    fn everything_stays_inside_the_panel() {
        let config = MeterConfig {
            position: Vec2::new(0.6, 0.85),
            ..MeterConfig::default()
        };
        let layout = MeterLayout::new(&config, 7.5, 640, 360).unwrap();
        let panel = layout.rects[0];
        for r in &layout.rects {
            assert!(r.x >= panel.x && r.y >= panel.y, "{r:?}");
            assert!(r.x + r.width <= 640 && r.y + r.height <= 360, "{r:?}");
        }
        assert_eq!(format_k(7.5), "7.5");
        assert_eq!(format_k(3.0), "3");
    }
}
