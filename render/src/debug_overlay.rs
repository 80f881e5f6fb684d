//! Debug overlays, off by default (an empty [`DebugOverlay`] draws nothing): collider
//! shapes and the input (target) pose as a ghost skeleton as lines, contact points as small
//! crosses with their impulses as arrows. Drawn over the scene without depth testing.

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::mtoon::MtoonLayouts;
use crate::pipeline::SimplePipeline;
use crate::scene_target::SCENE_FORMAT;
use crate::shader::ShaderKind;

/// A coloured world-space segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DebugLine {
    /// Start, world metres.
    pub from: Vec3,
    /// End, world metres.
    pub to: Vec3,
    /// Linear RGBA.
    pub color: Vec4,
}

/// Lines to draw over the scene this frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DebugOverlay {
    /// Every segment.
    pub lines: Vec<DebugLine>,
}

/// Colliders in light blue.
pub const COLLIDER_COLOR: Vec4 = Vec4::new(0.3, 0.8, 1.0, 1.0);
/// The ghost target skeleton in translucent white.
pub const GHOST_COLOR: Vec4 = Vec4::new(1.0, 1.0, 1.0, 0.6);
/// Contacts in red.
pub const CONTACT_COLOR: Vec4 = Vec4::new(1.0, 0.2, 0.2, 1.0);

impl DebugOverlay {
    /// Whether nothing is to be drawn.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// One segment.
    pub fn line(&mut self, from: Vec3, to: Vec3, color: Vec4) {
        self.lines.push(DebugLine { from, to, color });
    }

    /// A wire sphere: three great circles.
    pub fn sphere(&mut self, center: Vec3, radius: f32, color: Vec4) {
        for axis in [
            Quat::IDENTITY,
            Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
        ] {
            self.circle(
                center,
                axis * Vec3::X * radius,
                axis * Vec3::Y * radius,
                color,
            );
        }
    }

    /// A wire capsule between two centres.
    pub fn capsule(&mut self, a: Vec3, b: Vec3, radius: f32, color: Vec4) {
        let axis = (b - a).normalize_or(Vec3::Y);
        let side = axis.any_orthonormal_vector() * radius;
        let other = axis.cross(side);
        for offset in [side, -side, other, -other] {
            self.line(a + offset, b + offset, color);
        }
        self.sphere(a, radius, color);
        self.sphere(b, radius, color);
    }

    /// A wire box with half extents `half` in the frame `world_from_box`.
    pub fn cuboid(&mut self, world_from_box: Mat4, half: Vec3, color: Vec4) {
        let corner = |i: u32| {
            let s = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            world_from_box.transform_point3(s * half)
        };
        for (a, b) in [
            (0, 1),
            (2, 3),
            (4, 5),
            (6, 7),
            (0, 2),
            (1, 3),
            (4, 6),
            (5, 7),
            (0, 4),
            (1, 5),
            (2, 6),
            (3, 7),
        ] {
            self.line(corner(a), corner(b), color);
        }
    }

    /// A skeleton as segments between joint positions (e.g. the IK target pose).
    pub fn skeleton(&mut self, bones: &[(Vec3, Vec3)], color: Vec4) {
        for &(from, to) in bones {
            self.line(from, to, color);
        }
    }

    /// A contact point as a cross, with its impulse (N·s) drawn as a segment scaled by
    /// `metres_per_impulse`.
    pub fn contact(&mut self, point: Vec3, impulse: Vec3, metres_per_impulse: f32, color: Vec4) {
        let s = 0.03;
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            self.line(point - axis * s, point + axis * s, color);
        }
        if impulse.length_squared() > 0.0 {
            self.line(point, point + impulse * metres_per_impulse, color);
        }
    }

    fn circle(&mut self, center: Vec3, u: Vec3, v: Vec3, color: Vec4) {
        const STEPS: u32 = 24;
        let point = |i: u32| {
            let t = i as f32 / STEPS as f32 * std::f32::consts::TAU;
            center + u * t.cos() + v * t.sin()
        };
        for i in 0..STEPS {
            self.line(point(i), point(i + 1), color);
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct LineVertex {
    position: [f32; 3],
    color: [f32; 4],
}

const MAX_LINES: usize = 16 * 1024;

pub(crate) struct DebugOverlayPass {
    pipeline: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    count: u32,
    scratch: Vec<LineVertex>,
}

impl DebugOverlayPass {
    pub(crate) fn new(device: &wgpu::Device, layouts: &MtoonLayouts) -> Self {
        let module = ShaderKind::DebugOverlay.create_module(device);
        let pipeline = SimplePipeline {
            label: "debug overlay pipeline",
            layout: &layouts.frame,
            module: &module,
            vertex_buffer: Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<LineVertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4],
            }),
            topology: wgpu::PrimitiveTopology::LineList,
            // Lines show through the avatar: debugging needs to see hidden bones.
            scene_depth_test: Some(wgpu::CompareFunction::Always),
            format: SCENE_FORMAT,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        }
        .build(device);
        let vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("debug lines"),
            size: (MAX_LINES * 2 * std::mem::size_of::<LineVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            pipeline,
            vertices,
            count: 0,
            scratch: Vec::new(),
        }
    }

    pub(crate) fn prepare(&mut self, queue: &wgpu::Queue, overlay: &DebugOverlay) {
        self.scratch.clear();
        for line in overlay.lines.iter().take(MAX_LINES) {
            if !(line.from.is_finite() && line.to.is_finite()) {
                continue;
            }
            let color = line.color.to_array();
            self.scratch.push(LineVertex {
                position: line.from.to_array(),
                color,
            });
            self.scratch.push(LineVertex {
                position: line.to.to_array(),
                color,
            });
        }
        self.count = self.scratch.len() as u32;
        if !self.scratch.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&self.scratch));
        }
    }

    /// Records the lines; group 0 (frame) must be bound.
    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.count, 0..1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_overlay_is_off_and_shapes_add_closed_wires() {
        let mut overlay = DebugOverlay::default();
        assert!(overlay.is_empty());
        overlay.sphere(Vec3::ZERO, 0.5, COLLIDER_COLOR);
        assert_eq!(overlay.lines.len(), 72);
        for l in &overlay.lines {
            assert!((l.from.length() - 0.5).abs() < 1e-5);
        }
        overlay.cuboid(Mat4::IDENTITY, Vec3::ONE, COLLIDER_COLOR);
        assert_eq!(overlay.lines.len(), 84);
    }
}
