//! A loaded [`Avatar`] (or glTF prop) on the GPU: primitives, materials, textures and one
//! [`Deformation`] per mesh instance. Uploaded once; each frame only writes joint palettes
//! and morph weights.

use glam::{Mat4, Vec2, Vec3, Vec4};
use pliant_avatar::material::{ColorSpace, Filter, Sampler, TextureRef, Wrap};
use pliant_avatar::{Avatar, HumanoidBone, Primitive};

use crate::mesh::gpu::{GpuMesh, MorphDelta};
use crate::mesh::{MeshData, Vertex};
use crate::mtoon::{GpuMaterial, MaterialTextures, MtoonLayouts, MtoonParams};
use crate::skinning::{ActiveMorph, Deformation};
use crate::texture::{self, DefaultTextures, GpuTexture, TextureSource};

pub(crate) struct GpuPrimitive {
    pub(crate) mesh: GpuMesh,
    pub(crate) material: usize,
}

pub(crate) struct GpuInstance {
    pub(crate) node: usize,
    pub(crate) mesh: usize,
    pub(crate) skin: Option<usize>,
    pub(crate) deformation: Deformation,
    /// One skinning bind group per primitive of the mesh.
    pub(crate) bind_groups: Vec<wgpu::BindGroup>,
}

/// An avatar or prop ready to draw.
pub(crate) struct GpuModel {
    pub(crate) meshes: Vec<Vec<GpuPrimitive>>,
    pub(crate) morph_counts: Vec<usize>,
    pub(crate) instances: Vec<GpuInstance>,
    pub(crate) materials: Vec<GpuMaterial>,
    pub(crate) skins: Vec<pliant_avatar::Skin>,
    pub(crate) node_count: usize,
    pub(crate) rest_node_world: Vec<Mat4>,
    pub(crate) hips_node: Option<usize>,
    pub(crate) expressions: Vec<pliant_avatar::Expression>,
    /// Half the avatar's horizontal extent at rest (blob shadow size), metres.
    pub(crate) footprint_radius: f32,
    _textures: Vec<GpuTexture>,
    /// Scratch for this frame's palettes.
    palette_scratch: Vec<Mat4>,
    morph_scratch: Vec<ActiveMorph>,
}

impl GpuModel {
    pub(crate) fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layouts: &MtoonLayouts,
        defaults: &DefaultTextures,
        avatar: &Avatar,
    ) -> Self {
        let textures: Vec<GpuTexture> = avatar
            .textures
            .iter()
            .enumerate()
            .map(|(i, t)| match avatar.images.get(t.image) {
                Some(image) => texture::upload(
                    device,
                    queue,
                    &format!("texture {i} ({})", image.name),
                    TextureSource {
                        width: image.width,
                        height: image.height,
                        rgba: &image.rgba8,
                        srgb: image.color_space == ColorSpace::Srgb,
                    },
                ),
                None => texture::upload(
                    device,
                    queue,
                    "missing image",
                    TextureSource {
                        width: 0,
                        height: 0,
                        rgba: &[],
                        srgb: true,
                    },
                ),
            })
            .collect();
        let mut samplers: Vec<(Sampler, wgpu::Sampler)> = Vec::new();
        let mut materials: Vec<GpuMaterial> = avatar
            .materials
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let params = MtoonParams::from_material(m);
                let view =
                    |slot: Option<TextureRef>, fallback: &'_ GpuTexture| -> wgpu::TextureView {
                        slot.and_then(|r| textures.get(r.texture))
                            .unwrap_or(fallback)
                            .view
                            .clone()
                    };
                let mtoon = m.mtoon.clone().unwrap_or_default();
                // Without MToon the shade multiply follows the base colour texture, as a
                // plain PBR material's shadow would.
                let shade_slot = if m.mtoon.is_some() {
                    mtoon.shade_multiply_texture
                } else {
                    m.base_color_texture
                };
                let views = [
                    view(m.base_color_texture, &defaults.white_srgb),
                    view(shade_slot, &defaults.white_srgb),
                    view(mtoon.shading_shift_texture, &defaults.black_linear),
                    view(m.normal_texture, &defaults.flat_normal),
                    view(m.emissive_texture, &defaults.white_srgb),
                    view(mtoon.matcap_texture, &defaults.black_srgb),
                    view(mtoon.rim_multiply_texture, &defaults.white_srgb),
                    view(mtoon.outline_width_multiply_texture, &defaults.white_linear),
                    view(mtoon.uv_animation_mask_texture, &defaults.white_linear),
                ];
                let sampler_settings = m
                    .base_color_texture
                    .and_then(|r| avatar.textures.get(r.texture))
                    .map_or(Sampler::GLTF_DEFAULT, |t| t.sampler);
                let index = match samplers.iter().position(|(s, _)| *s == sampler_settings) {
                    Some(i) => i,
                    None => {
                        samplers.push((sampler_settings, create_sampler(device, sampler_settings)));
                        samplers.len() - 1
                    }
                };
                let sampler = &samplers[index].1;
                let slots = MaterialTextures {
                    base_color: &views[0],
                    shade_multiply: &views[1],
                    shading_shift: &views[2],
                    normal: &views[3],
                    emissive: &views[4],
                    matcap: &views[5],
                    rim_multiply: &views[6],
                    outline_width: &views[7],
                    uv_animation_mask: &views[8],
                };
                GpuMaterial::new(
                    device,
                    layouts,
                    &format!("material {i} ({})", m.name),
                    params,
                    &slots,
                    sampler,
                )
            })
            .collect();
        // The glTF default material, for primitives without one.
        let default_material = materials.len();
        {
            let sampler = create_sampler(device, Sampler::GLTF_DEFAULT);
            let slots = default_slots(defaults);
            materials.push(GpuMaterial::new(
                device,
                layouts,
                "default material",
                MtoonParams::toon(Vec4::ONE),
                &slots,
                &sampler,
            ));
        }

        let meshes: Vec<Vec<GpuPrimitive>> = avatar
            .meshes
            .iter()
            .enumerate()
            .map(|(mi, mesh)| {
                mesh.primitives
                    .iter()
                    .enumerate()
                    .map(|(pi, p)| {
                        let needs_tangents = p
                            .material
                            .and_then(|m| avatar.materials.get(m))
                            .is_some_and(|m| m.normal_texture.is_some());
                        let (data, deltas) = primitive_data(p, needs_tangents);
                        GpuPrimitive {
                            mesh: GpuMesh::upload(
                                device,
                                &format!("mesh {mi} ({}) primitive {pi}", mesh.name),
                                &data,
                                &deltas,
                            ),
                            material: p
                                .material
                                .filter(|&m| m < default_material)
                                .unwrap_or(default_material),
                        }
                    })
                    .collect()
            })
            .collect();
        let morph_counts: Vec<usize> = avatar
            .meshes
            .iter()
            .map(|m| m.morph_target_count())
            .collect();

        let instances = avatar
            .mesh_instances
            .iter()
            .filter(|inst| inst.mesh < meshes.len() && inst.node < avatar.nodes.len())
            .map(|inst| {
                let joints = inst
                    .skin
                    .and_then(|s| avatar.skins.get(s))
                    .map_or(1, |s| s.joints.len());
                let deformation = Deformation::new(
                    device,
                    queue,
                    &format!("node {} deformation", inst.node),
                    joints,
                    morph_counts[inst.mesh],
                );
                let bind_groups = meshes[inst.mesh]
                    .iter()
                    .map(|p| deformation.bind_group(device, &layouts.skinning, &p.mesh))
                    .collect();
                GpuInstance {
                    node: inst.node,
                    mesh: inst.mesh,
                    skin: inst.skin.filter(|&s| s < avatar.skins.len()),
                    deformation,
                    bind_groups,
                }
            })
            .collect();

        let rest_node_world = avatar.rest_node_world_matrices();
        let footprint_radius = footprint(avatar);
        Self {
            meshes,
            morph_counts,
            instances,
            materials,
            skins: avatar.skins.clone(),
            node_count: avatar.nodes.len(),
            rest_node_world,
            hips_node: avatar.humanoid.node(HumanoidBone::Hips),
            expressions: avatar.expressions.clone(),
            footprint_radius,
            _textures: textures,
            palette_scratch: Vec::new(),
            morph_scratch: Vec::new(),
        }
    }

    /// Writes every instance's joint palette and morph weights for this frame.
    /// `morph_weights[mesh_instance][target]`; missing entries mean zero.
    pub(crate) fn write_deformations(
        &mut self,
        queue: &wgpu::Queue,
        node_world: &[Mat4],
        morph_weights: &[Vec<f32>],
    ) {
        for (i, instance) in self.instances.iter().enumerate() {
            self.palette_scratch.clear();
            match instance.skin.and_then(|s| self.skins.get(s)) {
                Some(skin) => self.palette_scratch.extend(
                    skin.joints
                        .iter()
                        .zip(&skin.inverse_bind_matrices)
                        .map(|(&joint, ibm)| {
                            node_world.get(joint).map_or(Mat4::IDENTITY, |w| *w * *ibm)
                        }),
                ),
                None => self.palette_scratch.push(
                    node_world
                        .get(instance.node)
                        .copied()
                        .unwrap_or(Mat4::IDENTITY),
                ),
            }
            let weights = morph_weights.get(i).map_or(&[][..], |w| w.as_slice());
            crate::skinning::active_morphs(weights, &mut self.morph_scratch);
            instance
                .deformation
                .write(queue, &self.palette_scratch, &self.morph_scratch);
        }
    }
}

/// Every texture slot bound to its neutral default (white colour, flat normal, no matcap).
pub(crate) fn default_slots(defaults: &DefaultTextures) -> MaterialTextures<'_> {
    MaterialTextures {
        base_color: &defaults.white_srgb.view,
        shade_multiply: &defaults.white_srgb.view,
        shading_shift: &defaults.black_linear.view,
        normal: &defaults.flat_normal.view,
        emissive: &defaults.white_srgb.view,
        matcap: &defaults.black_srgb.view,
        rim_multiply: &defaults.white_srgb.view,
        outline_width: &defaults.white_linear.view,
        uv_animation_mask: &defaults.white_linear.view,
    }
}

pub(crate) fn create_sampler(device: &wgpu::Device, s: Sampler) -> wgpu::Sampler {
    let filter = |f: Filter| match f {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    };
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("material sampler"),
        address_mode_u: wrap(s.wrap_u),
        address_mode_v: wrap(s.wrap_v),
        address_mode_w: wgpu::AddressMode::Repeat,
        mag_filter: filter(s.mag_filter),
        // Filtering-layout bindings need a filtering sampler; nearest is still honoured.
        min_filter: filter(s.min_filter),
        mipmap_filter: if s.mipmaps {
            wgpu::MipmapFilterMode::Linear
        } else {
            wgpu::MipmapFilterMode::Nearest
        },
        lod_min_clamp: 0.0,
        lod_max_clamp: if s.mipmaps { 32.0 } else { 0.0 },
        compare: None,
        anisotropy_clamp: 1,
        border_color: None,
    })
}

/// A primitive's vertices in the renderer's layout plus its morph deltas.
fn primitive_data(p: &Primitive, needs_tangents: bool) -> (MeshData, Vec<MorphDelta>) {
    let count = p.positions.len();
    let generated;
    let tangents: Option<&[Vec4]> = match &p.tangents {
        Some(t) if t.len() == count => Some(t),
        _ if needs_tangents => {
            generated = uv_tangents(&p.positions, &p.normals, &p.uv0, &p.indices);
            Some(&generated)
        }
        _ => None,
    };
    let vertices = (0..count)
        .map(|v| Vertex {
            position: p.positions[v].to_array(),
            normal: p.normals.get(v).copied().unwrap_or(Vec3::Y).to_array(),
            uv: p.uv0.get(v).copied().unwrap_or(Vec2::ZERO).to_array(),
            tangent: tangents
                .and_then(|t| t.get(v))
                .copied()
                .unwrap_or(Vec4::new(1.0, 0.0, 0.0, 1.0))
                .to_array(),
            joints: p.joints.get(v).copied().unwrap_or([0; 4]),
            weights: p.weights.get(v).copied().unwrap_or([1.0, 0.0, 0.0, 0.0]),
        })
        .collect();
    let mut deltas = Vec::with_capacity(p.morph_targets.len() * count);
    for target in &p.morph_targets {
        for v in 0..count {
            let dp = target.positions.get(v).copied().unwrap_or(Vec3::ZERO);
            let dn = target.normals.get(v).copied().unwrap_or(Vec3::ZERO);
            deltas.push(MorphDelta {
                position: dp.extend(0.0).to_array(),
                normal: dn.extend(0.0).to_array(),
            });
        }
    }
    (
        MeshData {
            vertices,
            indices: p.indices.clone(),
        },
        deltas,
    )
}

/// Per-vertex tangents accumulated from triangle UV derivatives (enough for the normal maps
/// of stylised avatars; files that need MikkTSpace exactly should store their tangents).
fn uv_tangents(positions: &[Vec3], normals: &[Vec3], uvs: &[Vec2], indices: &[u32]) -> Vec<Vec4> {
    let mut tan = vec![Vec3::ZERO; positions.len()];
    let mut bitan = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        let (Some(&pa), Some(&pb), Some(&pc)) =
            (positions.get(a), positions.get(b), positions.get(c))
        else {
            continue;
        };
        let uv = |i: usize| uvs.get(i).copied().unwrap_or(Vec2::ZERO);
        let (e1, e2) = (pb - pa, pc - pa);
        let (d1, d2) = (uv(b) - uv(a), uv(c) - uv(a));
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 {
            continue;
        }
        let r = 1.0 / det;
        let t = (e1 * d2.y - e2 * d1.y) * r;
        let bt = (e2 * d1.x - e1 * d2.x) * r;
        for i in [a, b, c] {
            tan[i] += t;
            bitan[i] += bt;
        }
    }
    (0..positions.len())
        .map(|i| {
            let n = normals.get(i).copied().unwrap_or(Vec3::Y);
            let t = (tan[i] - n * n.dot(tan[i])).normalize_or(n.any_orthonormal_vector());
            let w = if n.cross(t).dot(bitan[i]) < 0.0 {
                -1.0
            } else {
                1.0
            };
            t.extend(w)
        })
        .collect()
}

/// Half the larger horizontal extent of the skinned rest vertices (or the node positions).
fn footprint(avatar: &Avatar) -> f32 {
    let by_bone = avatar.rest_vertices_by_bone();
    let hips = avatar
        .skeleton
        .rest_position(HumanoidBone::Hips)
        .unwrap_or(Vec3::ZERO);
    // The legs and feet stand on the floor; arms in a T-pose would make the shadow too wide.
    let mut radius: f32 = 0.0;
    for bone in [
        HumanoidBone::Hips,
        HumanoidBone::LeftUpperLeg,
        HumanoidBone::RightUpperLeg,
        HumanoidBone::LeftFoot,
        HumanoidBone::RightFoot,
        HumanoidBone::LeftToes,
        HumanoidBone::RightToes,
    ] {
        for p in &by_bone[bone.index()] {
            radius = radius.max(Vec2::new(p.x - hips.x, p.z - hips.z).length());
        }
    }
    if radius <= 0.0 {
        0.3 * avatar.skeleton.height().max(0.5) / 1.6
    } else {
        radius
    }
}
