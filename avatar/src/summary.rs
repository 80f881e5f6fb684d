//! A short description of an avatar for `pliant inspect` (JSON and text).

use std::fmt;

use crate::{Avatar, AvatarFormat, HumanoidBone, Meta};

/// What `pliant inspect` prints about an avatar.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AvatarSummary {
    /// `"vrm0"`, `"vrm1"` or `"gltf"`.
    pub format: AvatarFormat,
    /// Number of mapped humanoid bones.
    pub humanoid_bones: usize,
    /// Bones the file's own VRM version requires that are absent (VRM 0.x also requires
    /// chest and neck, which pliant can do without).
    pub missing_required: Vec<String>,
    /// Number of skins.
    pub skins: usize,
    /// Joints summed over skins.
    pub joints: usize,
    /// Number of meshes.
    pub meshes: usize,
    /// Vertices summed over mesh primitives.
    pub vertices: usize,
    /// Morph targets summed over meshes (a mesh's primitives share one target list).
    pub morph_targets: usize,
    /// Expression names (VRM 1.0 preset names where they map).
    pub expressions: Vec<String>,
    /// Number of spring-bone chains.
    pub spring_chains: usize,
    /// Number of materials with MToon parameters.
    pub materials_mtoon: usize,
    /// Standing height, metres (floor to the top of the rest mesh, see [`Avatar::height`]).
    pub height_m: f32,
    /// The facing after normalization: always `"+Z"`.
    pub facing: &'static str,
    /// Metadata and licence.
    pub meta: Meta,
    /// Licence restrictions in words.
    pub license_warnings: Vec<String>,
    /// Problems found and worked around while loading.
    pub warnings: Vec<String>,
}

impl Avatar {
    /// The summary `pliant inspect` prints.
    pub fn summary(&self) -> AvatarSummary {
        let required_by_file = |b: HumanoidBone| {
            b.is_required()
                || (self.format == AvatarFormat::Vrm0
                    && matches!(b, HumanoidBone::Chest | HumanoidBone::Neck))
        };
        AvatarSummary {
            format: self.format,
            humanoid_bones: self.humanoid.len(),
            missing_required: HumanoidBone::ALL
                .iter()
                .filter(|&&b| required_by_file(b) && self.humanoid.node(b).is_none())
                .map(|b| b.vrm1_name().to_string())
                .collect(),
            skins: self.skins.len(),
            joints: self.skins.iter().map(|s| s.joints.len()).sum(),
            meshes: self.meshes.len(),
            vertices: self
                .meshes
                .iter()
                .flat_map(|m| &m.primitives)
                .map(|p| p.positions.len())
                .sum(),
            morph_targets: self.meshes.iter().map(|m| m.morph_target_count()).sum(),
            expressions: self.expressions.iter().map(|e| e.name.clone()).collect(),
            spring_chains: self.spring_chains.len(),
            materials_mtoon: self.materials.iter().filter(|m| m.mtoon.is_some()).count(),
            height_m: self.height(),
            facing: "+Z",
            meta: self.meta.clone(),
            license_warnings: self.meta.license_warnings(),
            warnings: self.warnings.iter().map(ToString::to_string).collect(),
        }
    }
}

impl fmt::Display for AvatarSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = if self.meta.name.is_empty() {
            "(unnamed)"
        } else {
            &self.meta.name
        };
        writeln!(
            f,
            "{name} ({}, faces {})",
            self.format.as_str(),
            self.facing
        )?;
        if !self.meta.authors.is_empty() {
            writeln!(f, "  authors:        {}", self.meta.authors.join(", "))?;
        }
        write!(f, "  humanoid bones: {}", self.humanoid_bones)?;
        if self.missing_required.is_empty() {
            writeln!(f)?;
        } else {
            writeln!(f, " (missing: {})", self.missing_required.join(", "))?;
        }
        writeln!(f, "  height:         {:.3} m", self.height_m)?;
        writeln!(
            f,
            "  skins:          {} ({} joints)",
            self.skins, self.joints
        )?;
        writeln!(
            f,
            "  meshes:         {} ({} vertices, {} morph targets)",
            self.meshes, self.vertices, self.morph_targets
        )?;
        writeln!(f, "  materials:      {} MToon", self.materials_mtoon)?;
        writeln!(f, "  spring chains:  {}", self.spring_chains)?;
        writeln!(
            f,
            "  expressions:    {}",
            if self.expressions.is_empty() {
                "none".to_string()
            } else {
                self.expressions.join(", ")
            }
        )?;
        let licence = [
            ("avatar permission", &self.meta.avatar_permission),
            ("commercial usage", &self.meta.commercial_usage),
            ("credit", &self.meta.credit_notation),
            ("modification", &self.meta.modification),
            ("licence (VRM 0.x)", &self.meta.vrm0_license_name),
            ("licence URL", &self.meta.license_url),
        ];
        for (label, value) in licence {
            if let Some(v) = value {
                writeln!(f, "  {label}: {v}")?;
            }
        }
        for w in &self.license_warnings {
            writeln!(f, "  licence: {w}")?;
        }
        for w in &self.warnings {
            writeln!(f, "  warning: {w}")?;
        }
        Ok(())
    }
}
