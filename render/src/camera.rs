//! Stream camera: a pinhole camera and the three framings (full body, upper body, face)
//! computed from a skeleton's bone positions, so the shot follows the avatar's size.

use glam::{Mat4, Vec3};
use pliant_avatar::HumanoidBone;

/// Which part of the avatar fills the stream view.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CameraFraming {
    /// Head to toe.
    #[default]
    FullBody,
    /// Head to hips.
    UpperBody,
    /// Head and shoulders.
    Face,
}

impl CameraFraming {
    /// Parses `full`, `upper` or `face` (the CLI's spelling).
    pub fn from_name(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "full" | "full_body" | "fullbody" => Some(Self::FullBody),
            "upper" | "upper_body" | "upperbody" => Some(Self::UpperBody),
            "face" => Some(Self::Face),
            _ => None,
        }
    }
}

/// A perspective camera looking from `eye` at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Camera position, world metres.
    pub eye: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// World up (+Y).
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near plane distance, metres.
    pub near: f32,
    /// Far plane distance, metres.
    pub far: f32,
}

impl Default for Camera {
    /// Looks at a 1.6 m figure at the origin from the front.
    fn default() -> Self {
        Self {
            eye: Vec3::new(0.0, 0.85, 4.0),
            target: Vec3::new(0.0, 0.85, 0.0),
            up: Vec3::Y,
            fov_y: DEFAULT_FOV_Y,
            near: 0.05,
            far: 100.0,
        }
    }
}

/// A slightly long lens (about 50 mm on full frame) flatters faces and keeps proportions.
const DEFAULT_FOV_Y: f32 = 27.0_f32.to_radians();

impl Camera {
    /// `view_from_world`.
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// `clip_from_view` for a target of `aspect` = width / height (depth 0..1).
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(
            self.fov_y,
            aspect.max(1e-3),
            self.near,
            self.far,
        )
    }

    /// `clip_from_world`.
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        self.clip_from_view(aspect) * self.view_from_world()
    }

    /// Projects a world point to pixel coordinates (origin top-left) of a `width`×`height`
    /// target; `None` behind the camera.
    pub fn project_to_pixel(
        &self,
        point_in_world: Vec3,
        width: u32,
        height: u32,
    ) -> Option<(f32, f32)> {
        let clip =
            self.clip_from_world(width as f32 / height.max(1) as f32) * point_in_world.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((
            (ndc.x * 0.5 + 0.5) * width as f32,
            (0.5 - ndc.y * 0.5) * height as f32,
        ))
    }

    /// Frames an avatar from the front (+Z, which avatars face) so that the `framing`'s
    /// vertical extent fills the view with a margin. `bone_in_world` gives the world position
    /// of a humanoid bone, `None` for bones the avatar lacks.
    pub fn framing(
        framing: CameraFraming,
        bone_in_world: impl Fn(HumanoidBone) -> Option<Vec3>,
        aspect: f32,
    ) -> Self {
        let extent = FramingExtent::measure(framing, &bone_in_world);
        let fov_y = DEFAULT_FOV_Y;
        let half_height = 0.5 * (extent.top - extent.bottom) * (1.0 + 2.0 * FRAMING_MARGIN);
        // Wide poses (T-pose arms) must also fit horizontally.
        let half_width = 0.5 * extent.width * (1.0 + 2.0 * FRAMING_MARGIN) / aspect.max(1e-3);
        let half = half_height.max(half_width).max(0.05);
        let distance = half / (0.5 * fov_y).tan();
        let centre = Vec3::new(
            extent.centre_x,
            0.5 * (extent.top + extent.bottom),
            extent.centre_z,
        );
        Self {
            eye: centre + Vec3::Z * distance,
            target: centre,
            up: Vec3::Y,
            fov_y,
            near: (distance * 0.05).max(0.01),
            far: distance * 20.0 + 10.0,
        }
    }
}

impl Camera {
    /// [`Camera::framing`] for an avatar posed by `node_world` (its node world matrices):
    /// bone positions are the humanoid nodes' world translations.
    pub fn frame_avatar(
        framing: CameraFraming,
        avatar: &pliant_avatar::Avatar,
        node_world: &[glam::Mat4],
        aspect: f32,
    ) -> Self {
        Self::framing(
            framing,
            |bone| {
                avatar
                    .humanoid
                    .node(bone)
                    .and_then(|n| node_world.get(n))
                    .map(|m| m.w_axis.truncate())
            },
            aspect,
        )
    }
}

/// Empty space above and below the framed extent, as a fraction of it.
const FRAMING_MARGIN: f32 = 0.06;

/// The part of the body a framing must show, in world metres.
struct FramingExtent {
    top: f32,
    bottom: f32,
    width: f32,
    centre_x: f32,
    centre_z: f32,
}

impl FramingExtent {
    fn measure(framing: CameraFraming, bone: &impl Fn(HumanoidBone) -> Option<Vec3>) -> Self {
        use HumanoidBone as B;
        let hips = bone(B::Hips).unwrap_or(Vec3::new(0.0, 0.9, 0.0));
        let head = bone(B::Head).unwrap_or(hips + Vec3::Y * 0.55);
        let neck = bone(B::Neck)
            .or_else(|| bone(B::UpperChest))
            .unwrap_or(head - Vec3::Y * 0.1);
        // The skull reaches about 2.5 neck lengths above the head joint (real and stylised
        // heads alike), clamped for rigs with odd neck bones.
        let head_size = ((head - neck).length() * 2.5).clamp(0.16, 0.35);
        let head_top = head.y + head_size;
        let feet = [B::LeftToes, B::RightToes, B::LeftFoot, B::RightFoot]
            .iter()
            .filter_map(|&b| bone(b))
            .map(|p| p.y)
            .fold(f32::INFINITY, f32::min);
        // Soles sit a little below the lowest foot joint.
        let floor = if feet.is_finite() { feet - 0.03 } else { 0.0 };
        let hands: Vec<Vec3> = [B::LeftHand, B::RightHand]
            .iter()
            .filter_map(|&b| bone(b))
            .collect();
        let arm_span = hands
            .iter()
            .map(|p| (p.x - hips.x).abs())
            .fold(0.0_f32, f32::max)
            * 2.0
            + 0.2;
        let shoulder_width = [B::LeftUpperArm, B::RightUpperArm]
            .iter()
            .filter_map(|&b| bone(b))
            .map(|p| (p.x - hips.x).abs())
            .fold(0.1_f32, f32::max)
            * 2.0;
        // Raised hands stay in a full-body shot.
        let hands_top = hands.iter().map(|p| p.y + 0.12).fold(head_top, f32::max);
        let (top, bottom, width) = match framing {
            CameraFraming::FullBody => (hands_top, floor, arm_span),
            CameraFraming::UpperBody => {
                (head_top, hips.y - 0.05, arm_span.min(shoulder_width * 2.2))
            }
            CameraFraming::Face => (head_top + 0.06, neck.y - 0.12, shoulder_width * 1.2),
        };
        Self {
            top,
            bottom: bottom.min(top - 0.1),
            width,
            centre_x: hips.x,
            centre_z: match framing {
                CameraFraming::Face => head.z,
                _ => hips.z,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::mannequin;

    fn mannequin_bone(b: HumanoidBone) -> Option<Vec3> {
        mannequin::skeleton().rest_position(b)
    }

    #[test]
    fn full_body_framing_shows_head_and_feet() {
        let camera = Camera::framing(CameraFraming::FullBody, mannequin_bone, 16.0 / 9.0);
        let (w, h) = (1920, 1080);
        let head = camera
            .project_to_pixel(Vec3::new(0.0, 1.6, 0.0), w, h)
            .unwrap();
        let floor = camera.project_to_pixel(Vec3::ZERO, w, h).unwrap();
        assert!(
            head.1 > 0.0 && head.1 < 0.15 * h as f32,
            "head top at y={}",
            head.1
        );
        assert!(
            floor.1 < h as f32 && floor.1 > 0.85 * h as f32,
            "floor at y={}",
            floor.1
        );
        let hand = camera
            .project_to_pixel(Vec3::new(0.64, 1.33, 0.0), w, h)
            .unwrap();
        assert!(
            hand.0 > 0.5 * w as f32 && hand.0 < w as f32,
            "left hand on screen right: {}",
            hand.0
        );
    }

    #[test]
    fn closer_framings_zoom_in() {
        let aspect = 16.0 / 9.0;
        let full = Camera::framing(CameraFraming::FullBody, mannequin_bone, aspect);
        let upper = Camera::framing(CameraFraming::UpperBody, mannequin_bone, aspect);
        let face = Camera::framing(CameraFraming::Face, mannequin_bone, aspect);
        let dist = |c: &Camera| (c.eye - c.target).length();
        assert!(dist(&full) > dist(&upper) && dist(&upper) > dist(&face));
        // The face framing centres near the head.
        assert!(
            (face.target.y - 1.5).abs() < 0.15,
            "face centre {}",
            face.target.y
        );
        let head = face
            .project_to_pixel(Vec3::new(0.0, 1.52, 0.0), 1920, 1080)
            .unwrap();
        assert!((head.1 - 540.0).abs() < 300.0);
    }

    #[test]
    fn framing_names_parse() {
        assert_eq!(
            CameraFraming::from_name("upper"),
            Some(CameraFraming::UpperBody)
        );
        assert_eq!(CameraFraming::from_name("FACE"), Some(CameraFraming::Face));
        assert_eq!(CameraFraming::from_name("legs"), None);
    }
}
