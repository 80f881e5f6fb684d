//! The scene's lights: one directional key light and a two-colour hemisphere ambient (the
//! "GI" MToon equalizes). The defaults are tuned for a stream: a key from the upper front,
//! slightly off-axis so faces get a gentle toon shadow on one side, and enough ambient that
//! the shade side never goes muddy.

use glam::{Mat4, Vec3};

use crate::camera::Camera;

/// Directional key light plus hemisphere ambient, all linear RGB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Unit direction from the scene towards the key light, world space.
    pub key_direction: Vec3,
    /// Key light colour × intensity.
    pub key_color: Vec3,
    /// Ambient arriving from above.
    pub sky_color: Vec3,
    /// Ambient arriving from below (floor bounce).
    pub ground_color: Vec3,
}

impl Default for Lighting {
    fn default() -> Self {
        Self {
            key_direction: Vec3::new(-0.5, 0.55, 0.67).normalize_or(Vec3::Z),
            // Key + equalized ambient sum to about 1 on the lit side, so base colours
            // show as authored instead of washing out.
            key_color: Vec3::new(1.0, 0.97, 0.93) * 0.78,
            sky_color: Vec3::new(0.29, 0.30, 0.34),
            ground_color: Vec3::new(0.19, 0.18, 0.17),
        }
    }
}

/// The per-frame uniform block every 3D pass reads (`Frame` in shaders/common/frame.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct FrameUniforms {
    view_from_world: [[f32; 4]; 4],
    clip_from_world: [[f32; 4]; 4],
    camera_position: [f32; 4],
    light_direction: [f32; 4],
    light_color: [f32; 4],
    sky_color: [f32; 4],
    ground_color: [f32; 4],
    viewport: [f32; 4],
}

impl FrameUniforms {
    pub(crate) fn new(
        camera: &Camera,
        lighting: &Lighting,
        width: u32,
        height: u32,
        time_s: f32,
    ) -> Self {
        let aspect = width as f32 / height.max(1) as f32;
        let clip_from_view: Mat4 = camera.clip_from_view(aspect);
        let direction = lighting.key_direction.normalize_or(Vec3::Y);
        Self {
            view_from_world: camera.view_from_world().to_cols_array_2d(),
            clip_from_world: (clip_from_view * camera.view_from_world()).to_cols_array_2d(),
            camera_position: camera.eye.extend(time_s).to_array(),
            light_direction: direction.extend(0.0).to_array(),
            light_color: lighting.key_color.extend(1.0).to_array(),
            sky_color: lighting.sky_color.extend(1.0).to_array(),
            ground_color: lighting.ground_color.extend(1.0).to_array(),
            viewport: [width as f32, height as f32, clip_from_view.y_axis.y, 0.0],
        }
    }
}
