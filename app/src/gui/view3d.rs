//! The 3-D view: `pliant_render`'s stream view drawn inside egui through an egui-wgpu paint
//! callback. Each window builds a [`FrameRequest`] from the newest snapshot (blending the last
//! two steps); the callback's prepare hook uploads what is new, writes the frame's buffers
//! and encodes the stream passes (once per distinct frame, however many windows show it);
//! its paint hook only draws the finished stream texture into the window's pass. Spring
//! bones swing on the drawn pose ([`springs`]); a replaced avatar's GPU model is freed.

mod springs;

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::{Mat4, Vec2, Vec3, Vec4};
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_input::SourceClock;
use pliant_render::{
    AvatarFrame, Background, BodyBounds, Camera, CameraFraming, CameraView, FrameData, GiftMesh,
    GiftObject, ItemTextureId, MeterConfig, ModelId, PosedBounds, Renderer,
};

use self::springs::SpringBones;
use crate::api::GiftShape;
use crate::runtime::{LatencyProbe, SnapshotCell};
use crate::settings::{BackgroundSetting, CameraShot, FramingSetting, StreamSettings};
use crate::sync::MutexExt as _;

/// Mesh bounds by drawn body (slot, twin, model generation).
type BoundsCache = HashMap<(usize, bool, u64), Arc<BodyBounds>>;

/// One avatar to draw.
pub(crate) struct AvatarDraw {
    /// (slot, twin, model generation): one GPU model per drawn body.
    pub key: (usize, bool, u64),
    pub model: Arc<Avatar>,
    pub node_world: Vec<Mat4>,
    pub expressions: Vec<(String, f32)>,
    pub k_stiff: f32,
    pub meter: Option<MeterConfig>,
}

/// One gift to draw.
pub(crate) struct GiftDraw {
    pub item_id: String,
    pub png: Arc<[u8]>,
    pub shape: GiftShape,
    pub world_from_object: Mat4,
    pub size: Vec3,
}

/// Everything one frame needs, built on the UI side, consumed in the paint callback.
pub(crate) struct FrameRequest {
    /// Frames with the same key look the same (rendered once).
    pub key: (u64, u8),
    pub size: (u32, u32),
    pub avatars: Vec<AvatarDraw>,
    pub gifts: Vec<GiftDraw>,
    pub camera: Camera,
    pub background: Background,
    pub background_image: Option<PathBuf>,
    pub time_s: f32,
}

/// What the stream shows, shared by the control window and the stream window (which may
/// run while the control window is minimized, so it builds its own frames).
#[derive(Clone)]
pub(crate) struct SceneView {
    cell: SnapshotCell,
    probe: Arc<LatencyProbe>,
    clock: SourceClock,
    stream: Arc<Mutex<StreamSettings>>,
    started: Instant,
    /// Shared by every window's view of the scene: the chains step once per view time.
    springs: Arc<Mutex<SpringBones>>,
    /// Mesh bounds per drawn body (measured once per model), for the camera.
    bounds: Arc<Mutex<BoundsCache>>,
}

impl SceneView {
    pub(crate) fn new(
        cell: SnapshotCell,
        probe: Arc<LatencyProbe>,
        clock: SourceClock,
        stream: StreamSettings,
    ) -> Self {
        SceneView {
            cell,
            probe,
            clock,
            stream: Arc::new(Mutex::new(stream)),
            started: Instant::now(),
            springs: Arc::default(),
            bounds: Arc::default(),
        }
    }

    /// Replaces the stream settings (resolution, background, meter).
    pub(crate) fn set_stream_settings(&self, stream: StreamSettings) {
        *self.stream.lock_unpoisoned() = stream;
    }

    /// The stream settings in force.
    pub(crate) fn stream_settings(&self) -> StreamSettings {
        self.stream.lock_unpoisoned().clone()
    }

    /// The frame for now, from the newest snapshot; reports its latency.
    pub(crate) fn request(&self) -> Option<Arc<FrameRequest>> {
        let snapshot = self.cell.latest()?;
        let stream = self.stream_settings();
        let now = Instant::now();
        let alpha = snapshot.alpha_at(now);
        let mut avatars = Vec::new();
        let mut meter_index = 0;
        let time_s = self.started.elapsed().as_secs_f64();
        let mut springs = self.springs.lock_unpoisoned();
        for view in &snapshot.avatars {
            let pose = view.pose_at(alpha);
            let key = (view.slot, view.twin, view.model_generation);
            let mut node_world = view.model.node_world_matrices(&pose);
            springs.apply(key, &view.model, time_s, &mut node_world);
            let meter = (stream.meter && !view.twin).then(|| {
                let mut meter = MeterConfig::default();
                if meter_index > 0 {
                    meter.position = Vec2::new(0.71, meter.position.y);
                }
                meter_index += 1;
                meter
            });
            avatars.push(AvatarDraw {
                key,
                model: Arc::clone(&view.model),
                node_world,
                expressions: view.expressions.clone(),
                k_stiff: view.k_stiff,
                meter,
            });
        }
        springs.retain(|key| avatars.iter().any(|a| a.key == *key));
        drop(springs);
        let gifts = snapshot
            .gifts
            .iter()
            .map(|g| GiftDraw {
                item_id: g.item_id.clone(),
                png: Arc::clone(&g.png),
                shape: g.shape,
                world_from_object: Mat4::from_rotation_translation(
                    g.transform.rotation,
                    g.transform.translation,
                ),
                size: 2.0 * g.half_extents,
            })
            .collect();
        let size = (stream.width.max(16), stream.height.max(16));
        let mesh = self.posed_bounds(&avatars);
        let camera = frame_everyone(
            &avatars,
            mesh.as_ref(),
            &stream.camera,
            size.0 as f32 / size.1 as f32,
        );
        let (background, background_image) = match &stream.background {
            BackgroundSetting::Transparent => (Background::Transparent, None),
            BackgroundSetting::Chroma { rgb } => (Background::Chroma(*rgb), None),
            BackgroundSetting::Image { path } => (Background::Image, Some(path.clone())),
        };
        self.probe
            .report(snapshot.newest_sample_s, self.clock.now());
        Some(Arc::new(FrameRequest {
            key: (snapshot.seq, (alpha * 8.0) as u8),
            size,
            avatars,
            gifts,
            camera,
            background,
            background_image,
            time_s: time_s as f32,
        }))
    }
}

impl SceneView {
    /// The union of every drawn body's posed mesh bounds (measured once per model).
    fn posed_bounds(&self, avatars: &[AvatarDraw]) -> Option<PosedBounds> {
        let mut cache = self.bounds.lock_unpoisoned();
        cache.retain(|key, _| avatars.iter().any(|a| a.key == *key));
        let mut union: Option<PosedBounds> = None;
        for a in avatars {
            let bounds = cache
                .entry(a.key)
                .or_insert_with(|| Arc::new(BodyBounds::new(&a.model)));
            let Some(posed) = bounds.posed(&a.node_world) else {
                continue;
            };
            union = Some(match union {
                None => posed,
                Some(u) => PosedBounds {
                    all: u.all.union(posed.all),
                    head: merge(u.head, posed.head),
                    torso: merge(u.torso, posed.torso),
                },
            });
        }
        union
    }
}

fn merge(
    a: Option<pliant_render::Aabb>,
    b: Option<pliant_render::Aabb>,
) -> Option<pliant_render::Aabb> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.union(b)),
        (a, b) => a.or(b),
    }
}

/// The render crate's framing and view of a saved camera shot.
pub(crate) fn camera_parts(shot: &CameraShot) -> (CameraFraming, CameraView) {
    let framing = match shot.framing {
        FramingSetting::Full => CameraFraming::FullBody,
        FramingSetting::Upper => CameraFraming::UpperBody,
        FramingSetting::Face => CameraFraming::Face,
    };
    let view = CameraView {
        yaw: shot.yaw_deg.to_radians(),
        pitch: shot.pitch_deg.to_radians(),
        zoom: shot.zoom,
        pan: Vec2::from(shot.pan),
    };
    (framing, view.clamped())
}

/// The stream camera: the shot's preset framed over every drawn body (their mesh bounds
/// together; bones for what the mesh lacks, left-side bones from the leftmost body, and so
/// on), then the shot's orbit, zoom and pan.
fn frame_everyone(
    avatars: &[AvatarDraw],
    mesh: Option<&PosedBounds>,
    shot: &CameraShot,
    aspect: f32,
) -> Camera {
    if avatars.is_empty() {
        return Camera::default();
    }
    let (framing, view) = camera_parts(shot);
    let bone_positions = |bone: HumanoidBone| -> Vec<Vec3> {
        avatars
            .iter()
            .filter_map(|a| {
                a.model
                    .humanoid
                    .node(bone)
                    .and_then(|n| a.node_world.get(n))
                    .map(|m| m.w_axis.truncate())
            })
            .collect()
    };
    Camera::frame_body(
        framing,
        mesh,
        |bone| {
            let points = bone_positions(bone);
            if points.is_empty() {
                return None;
            }
            match bone.side() {
                pliant_avatar::Side::Left => {
                    points.iter().copied().max_by(|a, b| a.x.total_cmp(&b.x))
                }
                pliant_avatar::Side::Right => {
                    points.iter().copied().min_by(|a, b| a.x.total_cmp(&b.x))
                }
                _ => {
                    let sum: Vec3 = points.iter().copied().sum();
                    Some(sum / points.len() as f32)
                }
            }
        },
        aspect,
    )
    .directed(view)
}

/// The renderer and what it has uploaded; lives in egui-wgpu's callback resources.
pub(crate) struct ViewResources {
    renderer: Renderer,
    models: HashMap<(usize, bool, u64), ModelId>,
    textures: HashMap<String, Option<ItemTextureId>>,
    last_key: Option<(u64, u8)>,
    background_image: Option<PathBuf>,
}

impl ViewResources {
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> Result<Self, pliant_render::RenderError> {
        Ok(ViewResources {
            renderer: Renderer::new(device, queue, format, size.0, size.1)?,
            models: HashMap::new(),
            textures: HashMap::new(),
            last_key: None,
            background_image: None,
        })
    }

    fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        request: &FrameRequest,
    ) {
        if self.last_key == Some(request.key) && self.renderer.stream_size() == request.size {
            return;
        }
        if let Err(e) = self.renderer.resize(device, request.size.0, request.size.1) {
            tracing::warn!("cannot resize the stream view: {e}");
        }
        if self.background_image != request.background_image {
            self.background_image = request.background_image.clone();
            if let Some(path) = &request.background_image {
                match image::open(path) {
                    Ok(picture) => {
                        self.renderer
                            .set_background_image(device, queue, &picture.to_rgba8());
                    }
                    Err(e) => tracing::warn!("background {}: {e}", path.display()),
                }
            }
        }
        let mut frame = FrameData {
            camera: request.camera,
            background: request.background,
            time_s: request.time_s,
            ..FrameData::default()
        };
        // A body no longer drawn (its avatar replaced: a new generation) frees its GPU model.
        let renderer = &mut self.renderer;
        self.models.retain(|key, id| {
            let drawn = request.avatars.iter().any(|a| a.key == *key);
            if !drawn {
                renderer.remove_model(*id);
            }
            drawn
        });
        for draw in &request.avatars {
            let renderer = &mut self.renderer;
            let model = *self
                .models
                .entry(draw.key)
                .or_insert_with(|| renderer.add_model(device, queue, &draw.model));
            let mut avatar = AvatarFrame::new(model, draw.node_world.clone());
            avatar.expressions = draw.expressions.clone();
            avatar.k_stiff = draw.k_stiff;
            match &draw.meter {
                Some(meter) => avatar.meter = meter.clone(),
                None => avatar.meter.visible = false,
            }
            frame.avatars.push(avatar);
        }
        for gift in &request.gifts {
            let texture = self.texture(device, queue, gift);
            let (shape, color) = match (gift.shape, texture) {
                (GiftShape::Box | GiftShape::PngBox, Some(t)) => {
                    (GiftMesh::TexturedBox(t), Vec4::ONE)
                }
                (GiftShape::Box | GiftShape::PngBox, None) => {
                    (GiftMesh::Box, Vec4::new(0.55, 0.3, 0.12, 1.0))
                }
                (GiftShape::Ball, _) => (GiftMesh::Ball, Vec4::new(0.8, 0.08, 0.08, 1.0)),
                (GiftShape::Plushie, _) => (GiftMesh::Ball, Vec4::new(0.85, 0.45, 0.6, 1.0)),
                (GiftShape::Weight, _) => (GiftMesh::TenTonWeight, Vec4::new(0.08, 0.08, 0.1, 1.0)),
            };
            frame.objects.push(GiftObject {
                shape,
                world_from_object: gift.world_from_object,
                size: gift.size,
                color,
                shadow: true,
            });
        }
        self.renderer.prepare(queue, &frame);
        self.renderer.encode(encoder);
        self.last_key = Some(request.key);
    }

    fn texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        gift: &GiftDraw,
    ) -> Option<ItemTextureId> {
        if let Some(t) = self.textures.get(&gift.item_id) {
            return *t;
        }
        let texture = image::load_from_memory(&gift.png).ok().map(|picture| {
            self.renderer
                .add_item_texture(device, queue, &picture.to_rgba8())
        });
        self.textures.insert(gift.item_id.clone(), texture);
        texture
    }
}

/// The paint callback of one window's 3-D view.
pub(crate) struct StreamPaint {
    pub request: Arc<FrameRequest>,
}

impl egui_wgpu::CallbackTrait for StreamPaint {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(view) = resources.get_mut::<ViewResources>() {
            view.render(device, queue, egui_encoder, &self.request);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(view) = resources.get::<ViewResources>() {
            view.renderer.paint(render_pass);
        }
    }
}

/// The largest rectangle of the stream's aspect inside `available`, centred.
pub(crate) fn fit_rect(available: egui::Rect, size: (u32, u32)) -> egui::Rect {
    let aspect = size.0 as f32 / size.1.max(1) as f32;
    let mut width = available.width();
    let mut height = width / aspect;
    if height > available.height() {
        height = available.height();
        width = height * aspect;
    }
    egui::Rect::from_center_size(available.center(), egui::vec2(width, height))
}

/// Draws the 3-D view into `rect` (or a note when there is no GPU view).
pub(crate) fn show(ui: &mut egui::Ui, rect: egui::Rect, scene: &SceneView, has_gpu: bool) {
    if !has_gpu {
        ui.painter()
            .rect_filled(rect, 4.0, egui::Color32::from_gray(30));
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "3-D view unavailable (no GPU renderer)",
            egui::FontId::proportional(14.0),
            egui::Color32::GRAY,
        );
        return;
    }
    if let Some(request) = scene.request() {
        let rect = fit_rect(rect, request.size);
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            StreamPaint { request },
        ));
    }
}
