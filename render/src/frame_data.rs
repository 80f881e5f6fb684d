//! What one frame shows: the renderer's whole input contract. Nothing here knows physics;
//! avatars arrive as node world matrices (from `Avatar::node_world_matrices` of a pose),
//! gifts as shapes with world transforms.

use glam::{Mat4, Vec3, Vec4};

use crate::background::Background;
use crate::camera::Camera;
use crate::debug_overlay::DebugOverlay;
use crate::lighting::Lighting;
use crate::meter::MeterConfig;

/// A model uploaded with [`crate::Renderer::add_model`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ModelId(pub(crate) usize);

/// An item image uploaded with [`crate::Renderer::add_item_texture`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ItemTextureId(pub(crate) usize);

/// Everything drawn in one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameData {
    /// The stream camera.
    pub camera: Camera,
    /// Key light and ambient.
    pub lighting: Lighting,
    /// What is behind the scene.
    pub background: Background,
    /// The avatars.
    pub avatars: Vec<AvatarFrame>,
    /// Gift objects.
    pub objects: Vec<GiftObject>,
    /// Debug lines and points (empty, so off, by default).
    pub debug: DebugOverlay,
    /// Seconds since start (MToon UV animation).
    pub time_s: f32,
}

/// One avatar's state this frame.
#[derive(Clone, Debug)]
pub struct AvatarFrame {
    /// Which uploaded model.
    pub model: ModelId,
    /// World matrix of every glTF node of the model (`Avatar::node_world_matrices`).
    pub node_world: Vec<Mat4>,
    /// Expression weights by VRM 1.0 name (`blink`, `aa`, `happy`, ...), 0..1.
    pub expressions: Vec<(String, f32)>,
    /// The stiffness value k_stiff shown by the meter, 1..9.
    pub k_stiff: f32,
    /// Where the meter is drawn.
    pub meter: MeterConfig,
    /// Whether the avatar casts a blob shadow on the floor.
    pub shadow: bool,
}

impl AvatarFrame {
    /// A frame of `model` with these node matrices, no expression, K = 5, default meter.
    pub fn new(model: ModelId, node_world: Vec<Mat4>) -> Self {
        Self {
            model,
            node_world,
            expressions: Vec::new(),
            k_stiff: 5.0,
            meter: MeterConfig::default(),
            shadow: true,
        }
    }
}

/// How a gift object is drawn: which mesh, and which texture on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GiftMesh {
    /// A box; `size` is its full extent per axis.
    Box,
    /// A ball; `size.x` is its diameter.
    Ball,
    /// The cartoon "10 t" weight; `size` is its bounding box.
    TenTonWeight,
    /// A box with the item image on every face.
    TexturedBox(ItemTextureId),
    /// A quad showing the item image, always turned to the camera; `size.x`×`size.y`.
    Billboard(ItemTextureId),
    /// An uploaded glTF model; `size.x` scales it uniformly.
    Prop(ModelId),
}

/// One thrown object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GiftObject {
    /// Its shape.
    pub shape: GiftMesh,
    /// Rigid world transform of the object's centre.
    pub world_from_object: Mat4,
    /// Size in metres (see [`GiftMesh`]).
    pub size: Vec3,
    /// Linear RGBA colour (multiplies the item image for textured shapes; alpha < 1 blends).
    pub color: Vec4,
    /// Whether it casts a blob shadow.
    pub shadow: bool,
}

impl GiftObject {
    /// An object of `shape` at `position`, upright, with the given size and colour.
    pub fn new(shape: GiftMesh, position: Vec3, size: Vec3, color: Vec4) -> Self {
        Self {
            shape,
            world_from_object: Mat4::from_translation(position),
            size,
            color,
            shadow: true,
        }
    }
}
