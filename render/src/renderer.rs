//! The [`Renderer`]: builds every pipeline, layout and buffer once in [`Renderer::new`];
//! [`Renderer::resize`] rebuilds the size-bound targets; [`Renderer::prepare`] writes a
//! frame's buffers; [`Renderer::encode`] records the stream passes (scene → composite +
//! meter) and [`Renderer::paint`] draws the finished stream texture into a host pass. This
//! split matches egui-wgpu's callback (`prepare` + `encode` in its prepare hook, `paint`
//! in its paint hook); nothing is created per frame. Models are added and removed through
//! [`model_slots`].

mod model_slots;

use glam::{Mat4, Vec3};
use pliant_avatar::Avatar;
use wgpu::util::DeviceExt;

use crate::frame_data::{FrameData, GiftMesh, ItemTextureId, ModelId};
use crate::lighting::FrameUniforms;
use crate::meter::{MeterLayout, MeterPass};
use crate::model::GpuModel;
use crate::mtoon::{AlphaClass, MtoonLayouts, MtoonPipelines};
use crate::objects::{ObjectLibrary, ObjectTextures};
use crate::outline::OutlinePipelines;
use crate::shadow::{Blob, ShadowPass};
use crate::stream_view::{PresentPass, STREAM_FORMAT, StreamTargets};
use crate::texture::DefaultTextures;
use crate::timing::GpuTimer;
use crate::{RenderError, background::CompositePass, debug_overlay::DebugOverlayPass};

/// Where a draw's geometry and bindings come from.
#[derive(Clone, Copy, Debug)]
enum DrawSource {
    Model {
        model: usize,
        instance: usize,
        primitive: usize,
    },
    Object {
        slot: usize,
        mesh: usize,
        textures: ObjectTextures,
    },
}

#[derive(Clone, Copy, Debug)]
struct DrawItem {
    class: AlphaClass,
    queue_offset: i32,
    /// Distance from the camera, metres.
    depth: f32,
    double_sided: bool,
    outline: bool,
    source: DrawSource,
}

/// Draws avatars, gift objects, shadows, the meter and debug overlays into a fixed-size
/// stream texture.
pub struct Renderer {
    layouts: MtoonLayouts,
    pipelines: MtoonPipelines,
    outlines: OutlinePipelines,
    defaults: DefaultTextures,
    frame_uniforms: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    models: model_slots::ModelSlots,
    objects: ObjectLibrary,
    shadow: ShadowPass,
    debug: DebugOverlayPass,
    composite: CompositePass,
    meter: MeterPass,
    present: PresentPass,
    targets: StreamTargets,
    timer: Option<GpuTimer>,
    draws: Vec<DrawItem>,
    blobs: Vec<Blob>,
    meter_layouts: Vec<MeterLayout>,
    morph_weights: Vec<Vec<f32>>,
    prop_nodes: Vec<Mat4>,
}

impl Renderer {
    /// Builds the renderer for a stream of `width`×`height` pixels, to be shown in host
    /// passes of `host_format` (e.g. egui's target format).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        host_format: wgpu::TextureFormat,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        check_size(device, width, height)?;
        let layouts = MtoonLayouts::new(device);
        let pipelines = MtoonPipelines::new(device, &layouts);
        let outlines = OutlinePipelines::new(device, &layouts);
        let defaults = DefaultTextures::new(device, queue);
        let frame_uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame uniforms"),
            contents: bytemuck::bytes_of(&FrameUniforms::new(
                &Default::default(),
                &Default::default(),
                width,
                height,
                0.0,
            )),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &layouts.frame,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_uniforms.as_entire_binding(),
            }],
        });
        let objects = ObjectLibrary::new(device, queue, &layouts, &defaults);
        let shadow = ShadowPass::new(device, &layouts);
        let debug = DebugOverlayPass::new(device, &layouts);
        let mut composite = CompositePass::new(device, queue, STREAM_FORMAT);
        let meter = MeterPass::new(device, STREAM_FORMAT);
        let mut present = PresentPass::new(device, queue, host_format);
        let targets = StreamTargets::new(device, width, height);
        composite.bind_scene(device, &targets.resolved);
        present.bind_stream(device, &targets.stream_view);
        let timer = GpuTimer::new(device);
        Ok(Self {
            layouts,
            pipelines,
            outlines,
            defaults,
            frame_uniforms,
            frame_bind_group,
            models: model_slots::ModelSlots::default(),
            objects,
            shadow,
            debug,
            composite,
            meter,
            present,
            targets,
            timer,
            draws: Vec::new(),
            blobs: Vec::new(),
            meter_layouts: Vec::new(),
            morph_weights: Vec::new(),
            prop_nodes: Vec::new(),
        })
    }

    /// Changes the stream resolution (rebuilds the size-bound targets only).
    pub fn resize(
        &mut self,
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        check_size(device, width, height)?;
        if (width, height) != self.stream_size() {
            self.targets = StreamTargets::new(device, width, height);
            self.composite.bind_scene(device, &self.targets.resolved);
            self.present.bind_stream(device, &self.targets.stream_view);
        }
        Ok(())
    }

    /// The stream resolution.
    pub fn stream_size(&self) -> (u32, u32) {
        (self.targets.width, self.targets.height)
    }

    /// The finished stream texture (`Rgba8Unorm`, sRGB-encoded premultiplied colour).
    pub fn stream_texture(&self) -> &wgpu::Texture {
        &self.targets.stream
    }

    /// A view of [`Renderer::stream_texture`] (to register with egui, for example).
    pub fn stream_view(&self) -> &wgpu::TextureView {
        &self.targets.stream_view
    }

    /// Uploads an avatar or glTF prop (once, at load time; [`Renderer::remove_model`] frees
    /// it).
    pub fn add_model(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        avatar: &Avatar,
    ) -> ModelId {
        self.models.insert(GpuModel::upload(
            device,
            queue,
            &self.layouts,
            &self.defaults,
            avatar,
        ))
    }

    /// Uploads a viewer's item image for [`GiftMesh::TexturedBox`] and [`GiftMesh::Billboard`].
    pub fn add_item_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
    ) -> ItemTextureId {
        ItemTextureId(self.objects.add_item_texture(
            device,
            queue,
            &self.layouts,
            &self.defaults,
            image,
        ))
    }

    /// Sets the image shown with [`crate::Background::Image`].
    pub fn set_background_image(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
    ) {
        self.composite.set_image(device, queue, image);
        self.composite.bind_scene(device, &self.targets.resolved);
    }

    /// Writes this frame's buffers. Avatars whose node matrices do not match their model
    /// are skipped with a warning rather than drawn wrong.
    pub fn prepare(&mut self, queue: &wgpu::Queue, frame: &FrameData) {
        let (width, height) = self.stream_size();
        let uniforms =
            FrameUniforms::new(&frame.camera, &frame.lighting, width, height, frame.time_s);
        queue.write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));
        let view_from_world = frame.camera.view_from_world();
        let depth_of = |p: Vec3| -view_from_world.transform_point3(p).z;
        self.draws.clear();
        self.blobs.clear();
        self.meter_layouts.clear();
        let mut drawn_models = vec![false; self.models.len()];

        for avatar in &frame.avatars {
            let Some(model) = self.models.get_mut(avatar.model.0) else {
                tracing::warn!(
                    model = avatar.model.0,
                    "frame names an unknown model; skipped"
                );
                continue;
            };
            if avatar.node_world.len() != model.node_count || drawn_models[avatar.model.0] {
                tracing::warn!(
                    got = avatar.node_world.len(),
                    expected = model.node_count,
                    "avatar node matrices do not match the model (or it is drawn twice); skipped"
                );
                continue;
            }
            drawn_models[avatar.model.0] = true;
            crate::expressions::morph_weights(
                &model.expressions,
                &avatar.expressions,
                &model.instances,
                &model.morph_counts,
                &mut self.morph_weights,
            );
            model.write_deformations(queue, &avatar.node_world, &self.morph_weights);
            let hips = model
                .hips_node
                .and_then(|n| avatar.node_world.get(n))
                .map_or(Vec3::ZERO, |m| m.w_axis.truncate());
            push_model_draws(&mut self.draws, avatar.model.0, model, depth_of(hips));
            if avatar.shadow {
                let rest_hips = model
                    .hips_node
                    .and_then(|n| model.rest_node_world.get(n))
                    .map_or(hips, |m| m.w_axis.truncate());
                self.blobs.extend(Blob::under(
                    hips,
                    model.footprint_radius,
                    hips.y - rest_hips.y,
                ));
            }
            self.meter_layouts.extend(MeterLayout::new(
                &avatar.meter,
                avatar.k_stiff,
                width,
                height,
            ));
        }

        let mut slot = 0;
        for object in &frame.objects {
            let center = object.world_from_object.transform_point3(Vec3::ZERO);
            if let GiftMesh::Prop(id) = object.shape {
                let Some(model) = self.models.get_mut(id.0) else {
                    continue;
                };
                if drawn_models[id.0] || !object.world_from_object.is_finite() {
                    continue;
                }
                drawn_models[id.0] = true;
                let world_from_prop =
                    object.world_from_object * Mat4::from_scale(Vec3::splat(object.size.x));
                self.prop_nodes.clear();
                self.prop_nodes
                    .extend(model.rest_node_world.iter().map(|m| world_from_prop * *m));
                self.morph_weights.clear();
                model.write_deformations(queue, &self.prop_nodes, &self.morph_weights);
                push_model_draws(&mut self.draws, id.0, model, depth_of(center));
                if object.shadow {
                    self.blobs.extend(Blob::under(
                        center,
                        0.5 * object.size.x,
                        center.y - 0.5 * object.size.x,
                    ));
                }
                continue;
            }
            if slot >= self.objects.slots.len() {
                tracing::warn!(
                    "more than {} gift objects; the rest are not drawn",
                    self.objects.slots.len()
                );
                break;
            }
            let Some(prepared) = self.objects.prepare(queue, slot, object, frame.camera.eye) else {
                continue;
            };
            slot += 1;
            let class = prepared.params.alpha_class();
            self.draws.push(DrawItem {
                class,
                queue_offset: 0,
                depth: depth_of(prepared.center),
                double_sided: prepared.params.double_sided,
                outline: false,
                source: DrawSource::Object {
                    slot: prepared.slot,
                    mesh: prepared.mesh as usize,
                    textures: prepared.textures,
                },
            });
            if object.shadow {
                let half = 0.5 * object.size.abs().max_element();
                self.blobs
                    .extend(Blob::under(prepared.center, half, prepared.center.y - half));
            }
        }

        // MToon order: class, then render queue offset, then depth (front to back for
        // opaque work, back to front for blending).
        self.draws.sort_by(|a, b| {
            a.class
                .cmp(&b.class)
                .then(a.queue_offset.cmp(&b.queue_offset))
                .then_with(|| {
                    if a.class.blends() {
                        b.depth.total_cmp(&a.depth)
                    } else {
                        a.depth.total_cmp(&b.depth)
                    }
                })
        });
        self.shadow.prepare(queue, &self.blobs);
        self.debug.prepare(queue, &frame.debug);
        self.composite
            .prepare(queue, frame.background, width, height);
        self.meter
            .prepare(queue, self.meter_layouts.iter(), width, height);
    }

    /// Records the stream passes into `encoder`: the MSAA scene (shadows, surfaces in MToon
    /// order, outlines, debug lines) resolved, then the composite over the background and
    /// the meter into the stream texture.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder) {
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("scene pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.msaa_color,
                    depth_slice: None,
                    resolve_target: Some(&self.targets.resolved),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Discard,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.targets.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: self.timer.as_ref().map(|t| t.begin_writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            self.shadow.paint(&mut pass);
            let opaque_end = self
                .draws
                .iter()
                .position(|d| d.class.blends())
                .unwrap_or(self.draws.len());
            let (opaque, blended) = self.draws.split_at(opaque_end);
            for draw in opaque {
                self.draw(&mut pass, draw, false);
            }
            for draw in opaque.iter().filter(|d| d.outline) {
                self.draw(&mut pass, draw, true);
            }
            for draw in blended {
                self.draw(&mut pass, draw, false);
                if draw.outline {
                    self.draw(&mut pass, draw, true);
                }
            }
            self.debug.paint(&mut pass);
        }
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("composite pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.targets.stream_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: self.timer.as_ref().map(|t| t.end_writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.composite.paint(&mut pass);
            self.meter.paint(&mut pass);
        }
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
    }

    /// Draws the finished stream texture over the host pass's current viewport (egui's
    /// paint callback sets it to the panel's rectangle).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.present.paint(pass);
    }

    /// The GPU timer, when the device supports timestamp queries.
    pub fn gpu_timer(&self) -> Option<&GpuTimer> {
        self.timer.as_ref()
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, draw: &DrawItem, outline: bool) {
        let pipeline = if outline {
            self.outlines.get(draw.class)
        } else {
            self.pipelines.surface(draw.class, draw.double_sided)
        };
        let (mesh, skin, material, textures) = match draw.source {
            DrawSource::Model {
                model,
                instance,
                primitive,
            } => {
                let Some(model) = self.models.get(model) else {
                    return;
                };
                let inst = &model.instances[instance];
                let prim = &model.meshes[inst.mesh][primitive];
                let mat = &model.materials[prim.material];
                (
                    &prim.mesh,
                    &inst.bind_groups[primitive],
                    &mat.uniform_bind_group,
                    &mat.texture_bind_group,
                )
            }
            DrawSource::Object {
                slot,
                mesh,
                textures,
            } => {
                let s = &self.objects.slots[slot];
                (
                    &self.objects.meshes[mesh],
                    &s.skin_bind_groups[mesh],
                    &s.material_bind_group,
                    self.objects.texture_bind_group(textures),
                )
            }
        };
        if mesh.index_count == 0 {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_bind_group(1, skin, &[]);
        pass.set_bind_group(2, material, &[]);
        pass.set_bind_group(3, textures, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, 0..1);
    }
}

fn push_model_draws(draws: &mut Vec<DrawItem>, model_index: usize, model: &GpuModel, depth: f32) {
    for (i, instance) in model.instances.iter().enumerate() {
        for (p, primitive) in model.meshes[instance.mesh].iter().enumerate() {
            let params = &model.materials[primitive.material].params;
            draws.push(DrawItem {
                class: params.alpha_class(),
                queue_offset: params.render_queue_offset,
                depth,
                double_sided: params.double_sided,
                outline: params.has_outline(),
                source: DrawSource::Model {
                    model: model_index,
                    instance: i,
                    primitive: p,
                },
            });
        }
    }
}

fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<(), RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::InvalidSize { width, height, max });
    }
    Ok(())
}
