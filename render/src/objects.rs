//! Gift objects: the built-in meshes (box, ball, billboard quad, "10 t" weight), viewers'
//! item images, and a fixed pool of per-object slots (joint palette + material uniforms)
//! so a frame with many objects creates nothing.

use glam::{Mat4, Quat, Vec3, Vec4};
use wgpu::util::DeviceExt;

use crate::font;
use crate::frame_data::{GiftMesh, GiftObject};
use crate::mesh::gpu::GpuMesh;
use crate::mesh::shapes;
use crate::mtoon::{MaterialTextures, MtoonLayouts, MtoonParams};
use crate::skinning::Deformation;
use crate::texture::{self, DefaultTextures, GpuTexture, TextureSource};

/// Most gift objects drawn per frame; further ones are skipped with a warning.
pub const MAX_OBJECTS: usize = 128;

/// The built-in meshes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BuiltinMesh {
    Box = 0,
    Ball = 1,
    Quad = 2,
    Weight = 3,
}

pub(crate) struct ObjectSlot {
    deformation: Deformation,
    /// Skinning bind group per built-in mesh.
    pub(crate) skin_bind_groups: Vec<wgpu::BindGroup>,
    uniforms: wgpu::Buffer,
    pub(crate) material_bind_group: wgpu::BindGroup,
}

/// Which texture set an object samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ObjectTextures {
    Plain,
    WeightLabel,
    Item(usize),
}

pub(crate) struct ObjectLibrary {
    pub(crate) meshes: Vec<GpuMesh>,
    pub(crate) slots: Vec<ObjectSlot>,
    plain_textures: wgpu::BindGroup,
    label_textures: wgpu::BindGroup,
    item_textures: Vec<(GpuTexture, wgpu::BindGroup)>,
    _label: GpuTexture,
    sampler: wgpu::Sampler,
}

/// One object as drawn this frame.
pub(crate) struct PreparedObject {
    pub(crate) slot: usize,
    pub(crate) mesh: BuiltinMesh,
    pub(crate) textures: ObjectTextures,
    pub(crate) params: MtoonParams,
    pub(crate) center: Vec3,
}

impl ObjectLibrary {
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &MtoonLayouts,
        defaults: &DefaultTextures,
    ) -> Self {
        let meshes = vec![
            GpuMesh::upload(device, "box", &shapes::unit_box(), &[]),
            GpuMesh::upload(device, "ball", &shapes::unit_ball(), &[]),
            GpuMesh::upload(device, "billboard", &shapes::unit_quad(), &[]),
            GpuMesh::upload(device, "10 t weight", &shapes::ten_ton_weight(), &[]),
        ];
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("object sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let (w, h, label_pixels) = weight_label_image();
        let label = texture::upload(
            device,
            queue,
            "10 t label",
            TextureSource {
                width: w,
                height: h,
                rgba: &label_pixels,
                srgb: true,
            },
        );
        let plain_textures = texture_set(
            device,
            layouts,
            defaults,
            &defaults.white_srgb.view,
            &sampler,
            "plain object textures",
        );
        let label_textures = texture_set(
            device,
            layouts,
            defaults,
            &label.view,
            &sampler,
            "10 t label textures",
        );
        let slots = (0..MAX_OBJECTS)
            .map(|i| {
                let deformation = Deformation::new(device, queue, &format!("object {i}"), 1, 0);
                let skin_bind_groups = meshes
                    .iter()
                    .map(|m| deformation.bind_group(device, &layouts.skinning, m))
                    .collect();
                let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("object material"),
                    contents: bytemuck::bytes_of(&MtoonParams::toon(Vec4::ONE).uniforms()),
                    usage: crate::pipeline::BRANCH_PARAMS_USAGE,
                });
                let material_bind_group =
                    layouts.uniform_bind_group(device, "object material", &uniforms);
                ObjectSlot {
                    deformation,
                    skin_bind_groups,
                    uniforms,
                    material_bind_group,
                }
            })
            .collect();
        Self {
            meshes,
            slots,
            plain_textures,
            label_textures,
            item_textures: Vec::new(),
            _label: label,
            sampler,
        }
    }

    /// Uploads a viewer's item image; returns its index.
    pub(crate) fn add_item_texture(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &MtoonLayouts,
        defaults: &DefaultTextures,
        image: &image::RgbaImage,
    ) -> usize {
        let texture = texture::upload(
            device,
            queue,
            "item image",
            TextureSource {
                width: image.width(),
                height: image.height(),
                rgba: image.as_raw(),
                srgb: true,
            },
        );
        let set = texture_set(
            device,
            layouts,
            defaults,
            &texture.view,
            &self.sampler,
            "item textures",
        );
        self.item_textures.push((texture, set));
        self.item_textures.len() - 1
    }

    pub(crate) fn texture_bind_group(&self, textures: ObjectTextures) -> &wgpu::BindGroup {
        match textures {
            ObjectTextures::Plain => &self.plain_textures,
            ObjectTextures::WeightLabel => &self.label_textures,
            ObjectTextures::Item(i) => self
                .item_textures
                .get(i)
                .map_or(&self.plain_textures, |(_, set)| set),
        }
    }

    /// Writes slot `slot` for `object` (props are not handled here).
    pub(crate) fn prepare(
        &self,
        queue: &wgpu::Queue,
        slot: usize,
        object: &GiftObject,
        camera_eye: Vec3,
    ) -> Option<PreparedObject> {
        let (mesh, textures) = match object.shape {
            GiftMesh::Box => (BuiltinMesh::Box, ObjectTextures::Plain),
            GiftMesh::Ball => (BuiltinMesh::Ball, ObjectTextures::Plain),
            GiftMesh::TenTonWeight => (BuiltinMesh::Weight, ObjectTextures::WeightLabel),
            GiftMesh::TexturedBox(id) => (BuiltinMesh::Box, ObjectTextures::Item(id.0)),
            GiftMesh::Billboard(id) => (BuiltinMesh::Quad, ObjectTextures::Item(id.0)),
            GiftMesh::Prop(_) => return None,
        };
        let slot_data = self.slots.get(slot)?;
        let size = match object.shape {
            GiftMesh::Ball => Vec3::splat(object.size.x),
            GiftMesh::Billboard(_) => Vec3::new(object.size.x, object.size.y, 1.0),
            _ => object.size,
        };
        if !size.is_finite() || !object.world_from_object.is_finite() {
            return None;
        }
        let center = object.world_from_object.transform_point3(Vec3::ZERO);
        let world_from_object = match object.shape {
            // Billboards face the camera, staying upright.
            GiftMesh::Billboard(_) => {
                let to_camera = camera_eye - center;
                let yaw = to_camera.x.atan2(to_camera.z);
                Mat4::from_rotation_translation(Quat::from_rotation_y(yaw), center)
            }
            _ => object.world_from_object,
        };
        let palette = [world_from_object * Mat4::from_scale(size)];
        slot_data.deformation.write(queue, &palette, &[]);
        let mut params = MtoonParams::toon(object.color);
        if matches!(object.shape, GiftMesh::TenTonWeight) {
            // Cast iron: dark, with a crisp shade and a cool rim.
            params.shading_toony = 0.85;
            params.rim_color = Vec3::splat(0.2);
        }
        if matches!(object.shape, GiftMesh::Billboard(_)) {
            // An image, not a surface: unlit, both sides, alpha from the picture.
            params.unlit = true;
            params.double_sided = true;
            params.alpha_mode = pliant_avatar::material::AlphaMode::Blend;
        }
        queue.write_buffer(
            &slot_data.uniforms,
            0,
            bytemuck::bytes_of(&params.uniforms()),
        );
        Some(PreparedObject {
            slot,
            mesh,
            textures,
            params,
            center,
        })
    }
}

fn texture_set(
    device: &wgpu::Device,
    layouts: &MtoonLayouts,
    defaults: &DefaultTextures,
    base: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
    label: &str,
) -> wgpu::BindGroup {
    let slots = MaterialTextures {
        base_color: base,
        shade_multiply: base,
        ..crate::model::default_slots(defaults)
    };
    layouts.texture_bind_group(device, label, &slots, sampler)
}

/// The weight's front-face texture: dark "10 t" lettering on a white ground
/// (white, so the object's colour tints the metal), as (width, height, RGBA).
pub(crate) fn weight_label_image() -> (u32, u32, Vec<u8>) {
    let text = "10 t";
    let scale = 6;
    let margin = 8;
    let w = font::text_width(text) * scale + 2 * margin;
    let h = font::GLYPH_HEIGHT * scale + 2 * margin;
    // Trapezoid face is wider than tall; pad the texture to its aspect (1.0 : 0.7).
    let height = ((w as f32) * 0.7) as u32;
    let height = height.max(h);
    let mut rgba = vec![255u8; (w * height * 4) as usize];
    let top = (height - font::GLYPH_HEIGHT * scale) / 2;
    font::for_each_lit_pixel(text, |x, y| {
        for dy in 0..scale {
            for dx in 0..scale {
                let px = margin + x * scale + dx;
                let py = top + y * scale + dy;
                let i = ((py * w + px) * 4) as usize;
                // Dark lettering reads on any tint.
                rgba[i..i + 3].copy_from_slice(&[40, 40, 44]);
            }
        }
    });
    (w, height, rgba)
}
