//! Facial expressions: VRM 0.x blend-shape groups and VRM 1.0 expressions in one model, named
//! with VRM 1.0 preset names.

use std::collections::BTreeMap;

use glam::{Vec2, Vec4};
use serde::Deserialize;

use crate::warning::{LoadWarning, VrmPart, parse_or_warn};

use crate::{Node, color::srgb_to_linear};

/// The VRM 1.0 preset expression names.
pub const PRESET_NAMES: [&str; 18] = [
    "happy",
    "angry",
    "sad",
    "relaxed",
    "surprised",
    "aa",
    "ih",
    "ou",
    "ee",
    "oh",
    "blink",
    "blinkLeft",
    "blinkRight",
    "lookUp",
    "lookDown",
    "lookLeft",
    "lookRight",
    "neutral",
];

/// VRM 0.x preset names → VRM 1.0 (three-vrm's `v0v1PresetNameMap`).
const VRM0_PRESETS: [(&str, &str); 17] = [
    ("a", "aa"),
    ("e", "ee"),
    ("i", "ih"),
    ("o", "oh"),
    ("u", "ou"),
    ("blink", "blink"),
    ("joy", "happy"),
    ("angry", "angry"),
    ("sorrow", "sad"),
    ("fun", "relaxed"),
    ("lookup", "lookUp"),
    ("lookdown", "lookDown"),
    ("lookleft", "lookLeft"),
    ("lookright", "lookRight"),
    ("blink_l", "blinkLeft"),
    ("blink_r", "blinkRight"),
    ("neutral", "neutral"),
];

/// How an expression overrides the blink / lookAt / mouth groups while it is active.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExpressionOverride {
    /// No override.
    #[default]
    None,
    /// The group is fully suppressed while this expression has weight > 0.
    Block,
    /// The group is scaled by `1 - weight`.
    Blend,
}

/// A morph-target bind resolved to a node that draws the mesh.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MorphBind {
    /// The node whose mesh instance gets the weight.
    pub node: usize,
    /// The mesh drawn by that node.
    pub mesh: usize,
    /// Morph target index within the mesh.
    pub morph_index: usize,
    /// Weight at full expression, 0..1.
    pub weight: f32,
}

/// Which colour a material colour bind drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum MaterialColorKind {
    /// Base colour.
    Color,
    /// Emissive colour.
    EmissionColor,
    /// MToon shade colour.
    ShadeColor,
    /// MToon matcap colour.
    MatcapColor,
    /// MToon rim colour.
    RimColor,
    /// MToon outline colour.
    OutlineColor,
}

/// A material colour bind (data only; linear RGBA target).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MaterialColorBind {
    /// Material index.
    pub material: usize,
    /// Which colour.
    pub kind: MaterialColorKind,
    /// Target value at full expression (linear).
    pub target: Vec4,
}

/// A texture-transform bind (data only).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TextureTransformBind {
    /// Material index.
    pub material: usize,
    /// Target UV scale.
    pub scale: Vec2,
    /// Target UV offset.
    pub offset: Vec2,
}

/// One expression.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Expression {
    /// VRM 1.0 preset name (`"blink"`, `"aa"` ...) or the custom name.
    pub name: String,
    /// Whether `name` is one of [`PRESET_NAMES`].
    pub is_preset: bool,
    /// Morph target binds.
    pub morph_binds: Vec<MorphBind>,
    /// Material colour binds.
    pub material_color_binds: Vec<MaterialColorBind>,
    /// Texture transform binds.
    pub texture_transform_binds: Vec<TextureTransformBind>,
    /// If set, the weight snaps to 0 or 1 (threshold 0.5).
    pub is_binary: bool,
    /// Override of the blink expressions.
    pub override_blink: ExpressionOverride,
    /// Override of the lookAt expressions.
    pub override_look_at: ExpressionOverride,
    /// Override of the mouth expressions.
    pub override_mouth: ExpressionOverride,
}

/// The canonical preset spelling of a name (case-insensitive), if it is a preset.
pub fn preset_name(name: &str) -> Option<&'static str> {
    PRESET_NAMES
        .iter()
        .copied()
        .find(|p| p.eq_ignore_ascii_case(name))
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Vrm1MorphBind {
    node: usize,
    index: usize,
    #[serde(default)]
    weight: f32,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Vrm1ColorBind {
    material: usize,
    #[serde(rename = "type")]
    kind: MaterialColorKind,
    target_value: [f32; 4],
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Vrm1TextureBind {
    material: usize,
    scale: Option<[f32; 2]>,
    offset: Option<[f32; 2]>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm1Expression {
    morph_target_binds: Vec<Vrm1MorphBind>,
    material_color_binds: Vec<Vrm1ColorBind>,
    texture_transform_binds: Vec<Vrm1TextureBind>,
    is_binary: bool,
    override_blink: ExpressionOverride,
    override_look_at: ExpressionOverride,
    override_mouth: ExpressionOverride,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Vrm1Expressions {
    preset: BTreeMap<String, Vrm1Expression>,
    custom: BTreeMap<String, Vrm1Expression>,
}

/// What the expression parsers need to know about the file.
pub(crate) struct Context<'a> {
    pub nodes: &'a [Node],
    pub morph_counts: &'a [usize],
    pub material_names: &'a [String],
}

/// Parses `VRMC_vrm.expressions`.
pub(crate) fn from_vrm1(
    value: Option<&serde_json::Value>,
    cx: &Context<'_>,
    warnings: &mut Vec<LoadWarning>,
) -> Vec<Expression> {
    let Some(parsed) = parse_or_warn::<Vrm1Expressions>(value, VrmPart::Vrm1Expressions, warnings)
    else {
        return Vec::new();
    };
    let materials = cx.material_names.len();
    let entries = parsed
        .preset
        .into_iter()
        .map(|(n, e)| (n, e, true))
        .chain(parsed.custom.into_iter().map(|(n, e)| (n, e, false)));
    entries
        .map(|(name, e, from_preset)| {
            let preset = from_preset.then(|| preset_name(&name)).flatten();
            let mut morph_binds = Vec::new();
            for b in e.morph_target_binds {
                let mesh = cx.nodes.get(b.node).and_then(|n| n.mesh);
                match mesh {
                    Some(mesh) if b.index < cx.morph_counts[mesh] => morph_binds.push(MorphBind {
                        node: b.node,
                        mesh,
                        morph_index: b.index,
                        weight: b.weight.clamp(0.0, 1.0),
                    }),
                    _ => warnings.push(LoadWarning::MorphBindMissing {
                        expression: name.clone(),
                        node: b.node,
                        target: b.index,
                    }),
                }
            }
            Expression {
                is_preset: preset.is_some(),
                name: preset.map_or(name.clone(), str::to_string),
                morph_binds,
                material_color_binds: e
                    .material_color_binds
                    .into_iter()
                    .filter(|b| b.material < materials)
                    .map(|b| MaterialColorBind {
                        material: b.material,
                        kind: b.kind,
                        target: Vec4::from(b.target_value),
                    })
                    .collect(),
                texture_transform_binds: e
                    .texture_transform_binds
                    .into_iter()
                    .filter(|b| b.material < materials)
                    .map(|b| TextureTransformBind {
                        material: b.material,
                        scale: Vec2::from(b.scale.unwrap_or([1.0; 2])),
                        offset: Vec2::from(b.offset.unwrap_or([0.0; 2])),
                    })
                    .collect(),
                is_binary: e.is_binary,
                override_blink: e.override_blink,
                override_look_at: e.override_look_at,
                override_mouth: e.override_mouth,
            }
        })
        .collect()
}

#[derive(Deserialize)]
struct Vrm0Bind {
    mesh: Option<usize>,
    index: Option<usize>,
    #[serde(default)]
    weight: f32,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Vrm0MaterialValue {
    material_name: Option<String>,
    property_name: Option<String>,
    #[serde(default)]
    target_value: Vec<f32>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm0Group {
    name: Option<String>,
    preset_name: Option<String>,
    binds: Vec<Vrm0Bind>,
    material_values: Vec<Vrm0MaterialValue>,
    is_binary: bool,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm0BlendShapeMaster {
    blend_shape_groups: Vec<Vrm0Group>,
}

/// Parses `VRM.blendShapeMaster` (VRM 0.x): preset names mapped to VRM 1.0, weights 0..100
/// scaled to 0..1, mesh binds expanded to every node that draws the mesh.
pub(crate) fn from_vrm0(
    value: Option<&serde_json::Value>,
    cx: &Context<'_>,
    warnings: &mut Vec<LoadWarning>,
) -> Vec<Expression> {
    let Some(parsed) =
        parse_or_warn::<Vrm0BlendShapeMaster>(value, VrmPart::Vrm0BlendShapeMaster, warnings)
    else {
        return Vec::new();
    };
    let mut out: Vec<Expression> = Vec::new();
    for group in parsed.blend_shape_groups {
        let preset = group.preset_name.as_deref().and_then(|p| {
            VRM0_PRESETS
                .iter()
                .find(|(v0, _)| v0.eq_ignore_ascii_case(p))
                .map(|(_, v1)| *v1)
        });
        let name = match preset {
            Some(p) => p.to_string(),
            None => group.name.clone().unwrap_or_default(),
        };
        if name.is_empty() || out.iter().any(|e| e.name == name) {
            warnings.push(LoadWarning::BlendShapeGroupName { name });
            continue;
        }
        let mut morph_binds = Vec::new();
        for b in &group.binds {
            let (Some(mesh), Some(index)) = (b.mesh, b.index) else {
                continue;
            };
            if cx
                .morph_counts
                .get(mesh)
                .is_none_or(|&count| index >= count)
            {
                warnings.push(LoadWarning::MorphTargetMissing {
                    expression: name.clone(),
                    mesh,
                    target: index,
                });
                continue;
            }
            for (node, _) in cx
                .nodes
                .iter()
                .enumerate()
                .filter(|(_, n)| n.mesh == Some(mesh))
            {
                morph_binds.push(MorphBind {
                    node,
                    mesh,
                    morph_index: index,
                    weight: (0.01 * b.weight).clamp(0.0, 1.0),
                });
            }
        }
        let mut material_color_binds = Vec::new();
        let mut texture_transform_binds = Vec::new();
        for v in &group.material_values {
            let Some(material) = v
                .material_name
                .as_deref()
                .and_then(|n| cx.material_names.iter().position(|m| m == n))
            else {
                continue;
            };
            let t = |i: usize, d: f32| v.target_value.get(i).copied().unwrap_or(d);
            let kind = match v.property_name.as_deref().unwrap_or("") {
                "_Color" => Some(MaterialColorKind::Color),
                "_EmissionColor" => Some(MaterialColorKind::EmissionColor),
                "_ShadeColor" => Some(MaterialColorKind::ShadeColor),
                "_RimColor" => Some(MaterialColorKind::RimColor),
                "_OutlineColor" => Some(MaterialColorKind::OutlineColor),
                "_MainTex_ST" => {
                    texture_transform_binds.push(TextureTransformBind {
                        material,
                        scale: Vec2::new(t(0, 1.0), t(1, 1.0)),
                        offset: Vec2::new(t(2, 0.0), 1.0 - t(1, 1.0) - t(3, 0.0)),
                    });
                    None
                }
                other => {
                    warnings.push(LoadWarning::UnsupportedMaterialProperty {
                        expression: name.clone(),
                        property: other.to_string(),
                    });
                    None
                }
            };
            if let Some(kind) = kind {
                // VRM 0.x colours are gamma-encoded like the material properties they drive.
                material_color_binds.push(MaterialColorBind {
                    material,
                    kind,
                    target: Vec4::new(
                        srgb_to_linear(t(0, 0.0)),
                        srgb_to_linear(t(1, 0.0)),
                        srgb_to_linear(t(2, 0.0)),
                        t(3, 1.0),
                    ),
                });
            }
        }
        out.push(Expression {
            is_preset: preset.is_some(),
            name,
            morph_binds,
            material_color_binds,
            texture_transform_binds,
            is_binary: group.is_binary,
            override_blink: ExpressionOverride::None,
            override_look_at: ExpressionOverride::None,
            override_mouth: ExpressionOverride::None,
        });
    }
    out
}
