//! The scene target every scene pass draws into: its colour and depth formats and its MSAA
//! sample count. The MToon, outline, shadow, debug-line and k_stiff-meter pipelines and the
//! stream view's attachments are all built against these.

/// The scene target's colour format: linear, premultiplied, with headroom for bright rims.
pub(crate) const SCENE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The scene depth format.
pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// MSAA sample count of the scene target.
pub(crate) const SAMPLE_COUNT: u32 = 4;
