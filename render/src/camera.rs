//! Stream camera: a pinhole camera, the three framings (full body, upper body, face)
//! computed from the posed mesh's extent ([`crate::body_bounds`]; bone positions only when
//! an avatar has no mesh), so the shot follows the avatar's size and proportions, and the
//! streamer's own direction on top ([`CameraView`]: orbit, zoom, pan).

use glam::{Mat4, Quat, Vec2, Vec3};
use pliant_avatar::HumanoidBone;

use crate::body_bounds::{BodyBounds, PosedBounds};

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
        Self::frame_body(framing, None, bone_in_world, aspect)
    }

    /// [`Camera::framing`] from the posed mesh's extent where it is known (`mesh`), bone
    /// positions filling in what it lacks (the hips and neck heights of a bust shot).
    pub fn frame_body(
        framing: CameraFraming,
        mesh: Option<&PosedBounds>,
        bone_in_world: impl Fn(HumanoidBone) -> Option<Vec3>,
        aspect: f32,
    ) -> Self {
        let extent = FramingExtent::measure(framing, &bone_in_world, mesh);
        let fov_y = DEFAULT_FOV_Y;
        let half_height = 0.5 * (extent.top - extent.bottom) * (1.0 + 2.0 * FRAMING_MARGIN);
        // Wide poses (T-pose arms) must also fit horizontally.
        let half_width = 0.5 * extent.width * (1.0 + 2.0 * FRAMING_MARGIN) / aspect.max(1e-3);
        let half = half_height.max(half_width).max(0.05);
        // The extent's front (nearest the camera) projects largest: measure the distance
        // from there, so a deep head or belly does not spill over the edge.
        let distance = half / (0.5 * fov_y).tan() + (extent.front_z - extent.centre_z).max(0.0);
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
    /// [`Camera::frame_body`] for an avatar posed by `node_world` (its node world
    /// matrices): its mesh measured here, bone positions from the humanoid nodes' world
    /// translations. Measures the whole mesh: per-frame callers keep a [`BodyBounds`].
    pub fn frame_avatar(
        framing: CameraFraming,
        avatar: &pliant_avatar::Avatar,
        node_world: &[glam::Mat4],
        aspect: f32,
    ) -> Self {
        let mesh = BodyBounds::new(avatar).posed(node_world);
        Self::frame_body(
            framing,
            mesh.as_ref(),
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
    /// The framed part's nearest depth to a camera in front (+Z).
    front_z: f32,
}

impl FramingExtent {
    fn measure(
        framing: CameraFraming,
        bone: &impl Fn(HumanoidBone) -> Option<Vec3>,
        mesh: Option<&PosedBounds>,
    ) -> Self {
        if let Some(mesh) = mesh {
            return Self::from_mesh(framing, bone, mesh);
        }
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
        let centre_z = match framing {
            CameraFraming::Face => head.z,
            _ => hips.z,
        };
        Self {
            top,
            bottom: bottom.min(top - 0.1),
            width,
            centre_x: hips.x,
            centre_z,
            front_z: centre_z,
        }
    }
}

impl FramingExtent {
    /// The extent of what is drawn. Full body: the whole mesh. Upper body: the top of the
    /// head to a little below the hips. Face: the head's box, but no lower than 1.5 head
    /// widths below its top (long hair is skinned to the head too) and at least a quarter
    /// of the head's height below the neck joint, so the chin of a big head stays in.
    fn from_mesh(
        framing: CameraFraming,
        bone: &impl Fn(HumanoidBone) -> Option<Vec3>,
        mesh: &PosedBounds,
    ) -> Self {
        use HumanoidBone as B;
        let all = mesh.all;
        let height = all.size().y.max(0.05);
        let head = mesh.head.unwrap_or(head_guess(all));
        let torso = mesh.torso.unwrap_or(all);
        let hips = bone(B::Hips).unwrap_or(all.centre());
        let neck = bone(B::Neck)
            .or_else(|| bone(B::UpperChest))
            .map_or(head.min.y, |p| p.y);
        match framing {
            CameraFraming::FullBody => FramingExtent {
                top: all.max.y,
                bottom: all.min.y,
                width: all.size().x,
                centre_x: all.centre().x,
                centre_z: hips.z,
                front_z: all.max.z,
            },
            CameraFraming::UpperBody => {
                let top = head.max.y.max(torso.max.y);
                let bottom = hips.y - 0.04 * height;
                FramingExtent {
                    top,
                    bottom: bottom.min(top - 0.05),
                    width: (torso.size().x * 1.6)
                        .max(head.size().x * 1.3)
                        .min(all.size().x),
                    centre_x: torso.centre().x,
                    centre_z: hips.z,
                    front_z: head.max.z.max(torso.max.z),
                }
            }
            CameraFraming::Face => {
                let top = head.max.y;
                let head_height = (top - neck).max(0.02);
                let skull = head.min.y.max(top - 1.5 * head.size().x.max(0.02));
                let bottom = skull.min(neck - 0.25 * head_height);
                FramingExtent {
                    top,
                    bottom: bottom.min(top - 0.05),
                    width: head.size().x * 1.6,
                    centre_x: head.centre().x,
                    centre_z: head.centre().z,
                    front_z: head.max.z,
                }
            }
        }
    }
}

/// The top seventh of the body, for meshes with no head vertices.
fn head_guess(all: crate::body_bounds::Aabb) -> crate::body_bounds::Aabb {
    let mut head = all;
    head.min.y = all.max.y - all.size().y / 7.0;
    head
}

/// The streamer's direction of a framed shot: orbit about the framed centre, zoom and pan.
/// The default changes nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    /// Turn about the vertical axis, radians (positive: the camera moves to the avatar's
    /// left, +X).
    pub yaw: f32,
    /// Tilt, radians (positive: the camera moves up and looks down).
    pub pitch: f32,
    /// Magnification (2 = twice as close); kept within 0.2..=8.
    pub zoom: f32,
    /// Shift of the picture, in fractions of the framed height (x right, y up).
    pub pan: Vec2,
}

impl Default for CameraView {
    fn default() -> Self {
        CameraView {
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            pan: Vec2::ZERO,
        }
    }
}

impl CameraView {
    /// Most tilt either way: past it up flips.
    pub const MAX_PITCH: f32 = 1.4;
    /// The zoom range.
    pub const ZOOM_RANGE: (f32, f32) = (0.2, 8.0);

    /// This view with its values brought into range (NaN becomes the default).
    #[must_use]
    pub fn clamped(self) -> Self {
        let finite = |v: f32, d: f32| if v.is_finite() { v } else { d };
        CameraView {
            yaw: finite(self.yaw, 0.0).rem_euclid(std::f32::consts::TAU),
            pitch: finite(self.pitch, 0.0).clamp(-Self::MAX_PITCH, Self::MAX_PITCH),
            zoom: finite(self.zoom, 1.0).clamp(Self::ZOOM_RANGE.0, Self::ZOOM_RANGE.1),
            pan: Vec2::new(
                finite(self.pan.x, 0.0).clamp(-2.0, 2.0),
                finite(self.pan.y, 0.0).clamp(-2.0, 2.0),
            ),
        }
    }
}

impl Camera {
    /// This (framed) camera moved by `view`: the eye orbits the target, the distance is
    /// divided by the zoom, and eye and target shift together by the pan.
    #[must_use]
    pub fn directed(self, view: CameraView) -> Self {
        let view = view.clamped();
        let offset = self.eye - self.target;
        let distance = offset.length().max(1e-3);
        let half_height = distance * (0.5 * self.fov_y).tan();
        let turn = Quat::from_rotation_y(view.yaw);
        let forward = (turn * offset).normalize_or_zero();
        let right = Vec3::Y.cross(forward).normalize_or(Vec3::X);
        let tilt = Quat::from_axis_angle(right, -view.pitch);
        let offset = tilt * (turn * offset) / view.zoom;
        let up = forward.cross(right).normalize_or(Vec3::Y);
        let shift = -(right * view.pan.x + up * view.pan.y) * half_height * 2.0;
        let target = self.target + shift;
        let distance = offset.length();
        Camera {
            eye: target + offset,
            target,
            near: (distance * 0.05).max(0.01),
            far: distance * 20.0 + 10.0,
            ..self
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
    fn the_default_view_changes_nothing_and_zoom_halves_the_distance() {
        let framed = Camera::framing(CameraFraming::UpperBody, mannequin_bone, 16.0 / 9.0);
        let same = framed.directed(CameraView::default());
        assert!((same.eye - framed.eye).length() < 1e-5);
        let zoomed = framed.directed(CameraView {
            zoom: 2.0,
            ..CameraView::default()
        });
        let dist = |c: &Camera| (c.eye - c.target).length();
        assert!((dist(&zoomed) * 2.0 - dist(&framed)).abs() < 1e-4);
        // A quarter turn puts the camera on the avatar's left (+X), still looking at it.
        let side = framed.directed(CameraView {
            yaw: std::f32::consts::FRAC_PI_2,
            ..CameraView::default()
        });
        assert!(side.eye.x - side.target.x > 0.9 * dist(&framed));
        // Panning right moves the picture right, as a drag would: the old centre too.
        let panned = framed.directed(CameraView {
            pan: Vec2::new(0.25, 0.0),
            ..CameraView::default()
        });
        let px = panned
            .project_to_pixel(framed.target, 1920, 1080)
            .expect("in front");
        assert!(px.0 > 960.0 + 100.0, "{px:?}");
        let wild = CameraView {
            yaw: f32::NAN,
            pitch: 9.0,
            zoom: 0.0,
            pan: Vec2::splat(f32::INFINITY),
        }
        .clamped();
        assert_eq!(wild.yaw, 0.0);
        assert_eq!(wild.pitch, CameraView::MAX_PITCH);
        assert_eq!(wild.zoom, CameraView::ZOOM_RANGE.0);
        assert_eq!(wild.pan, Vec2::ZERO);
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
