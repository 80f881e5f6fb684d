//! The WGSL sources of every pass, embedded at build time from the top-level `shaders/`
//! folder. WGSL has no includes, so a pass's module is its shared `common/` pieces followed
//! by its own file; [`ShaderKind::source`] does that concatenation.

const COLOR: &str = include_str!("../../shaders/common/color.wgsl");
const FRAME: &str = include_str!("../../shaders/common/frame.wgsl");
const FULLSCREEN: &str = include_str!("../../shaders/common/fullscreen.wgsl");
const SKINNING: &str = include_str!("../../shaders/common/skinning.wgsl");
const MTOON_MATERIAL: &str = include_str!("../../shaders/common/mtoon_material.wgsl");

const MTOON: &str = include_str!("../../shaders/mtoon.wgsl");
const OUTLINE: &str = include_str!("../../shaders/outline.wgsl");
const BACKGROUND: &str = include_str!("../../shaders/background.wgsl");
const METER: &str = include_str!("../../shaders/meter.wgsl");
const SHADOW: &str = include_str!("../../shaders/shadow.wgsl");
const DEBUG_OVERLAY: &str = include_str!("../../shaders/debug_overlay.wgsl");
const STREAM_VIEW: &str = include_str!("../../shaders/stream_view.wgsl");

/// One render pass's shader module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShaderKind {
    Mtoon,
    Outline,
    Background,
    Meter,
    Shadow,
    DebugOverlay,
    StreamView,
}

impl ShaderKind {
    /// Every pass, for validation.
    #[cfg(test)]
    pub(crate) const ALL: [ShaderKind; 7] = [
        ShaderKind::Mtoon,
        ShaderKind::Outline,
        ShaderKind::Background,
        ShaderKind::Meter,
        ShaderKind::Shadow,
        ShaderKind::DebugOverlay,
        ShaderKind::StreamView,
    ];

    /// The module's label (its file name).
    pub(crate) fn label(self) -> &'static str {
        match self {
            ShaderKind::Mtoon => "mtoon.wgsl",
            ShaderKind::Outline => "outline.wgsl",
            ShaderKind::Background => "background.wgsl",
            ShaderKind::Meter => "meter.wgsl",
            ShaderKind::Shadow => "shadow.wgsl",
            ShaderKind::DebugOverlay => "debug_overlay.wgsl",
            ShaderKind::StreamView => "stream_view.wgsl",
        }
    }

    /// The complete WGSL source: shared pieces first, then the pass's own file.
    pub(crate) fn source(self) -> String {
        let parts: &[&str] = match self {
            ShaderKind::Mtoon => &[COLOR, FRAME, SKINNING, MTOON_MATERIAL, MTOON],
            ShaderKind::Outline => &[COLOR, FRAME, SKINNING, MTOON_MATERIAL, OUTLINE],
            ShaderKind::Background => &[COLOR, FULLSCREEN, BACKGROUND],
            ShaderKind::Meter => &[METER],
            ShaderKind::Shadow => &[FRAME, SHADOW],
            ShaderKind::DebugOverlay => &[FRAME, DEBUG_OVERLAY],
            ShaderKind::StreamView => &[COLOR, FULLSCREEN, STREAM_VIEW],
        };
        parts.join("\n")
    }

    /// Compiles the module on `device`.
    pub(crate) fn create_module(self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(self.label()),
            source: wgpu::ShaderSource::Wgsl(self.source().into()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::naga;

    /// Parses and validates every pass with naga, so a typo fails here rather than at startup.
    #[test]
    fn every_shader_parses_and_validates() {
        for kind in ShaderKind::ALL {
            let source = kind.source();
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{}: {}", kind.label(), e.emit_to_string(&source)));
            let mut validator = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            );
            validator
                .validate(&module)
                .unwrap_or_else(|e| panic!("{}: {}", kind.label(), e.emit_to_string(&source)));
            for entry in ["vs_main", "fs_main"] {
                assert!(
                    module.entry_points.iter().any(|e| e.name == entry),
                    "{} lacks {entry}",
                    kind.label()
                );
            }
        }
    }
}
