//! The renderer's error type.

/// Everything that can go wrong while setting up the GPU or rendering a frame.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter exists (no driver; on Linux install Mesa's Vulkan drivers for lavapipe).
    #[error(
        "no GPU adapter found (install a Vulkan driver, e.g. Mesa's lavapipe: mesa-vulkan-drivers)"
    )]
    NoAdapter,
    /// The adapter refused to open a device with the features and limits the renderer needs.
    #[error("could not open a GPU device: {0}")]
    Device(#[from] wgpu::RequestDeviceError),
    /// A frame size of zero or beyond the device's texture limit.
    #[error("invalid output size {width}x{height} (the device allows up to {max} pixels a side)")]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// The device's largest 2D texture side.
        max: u32,
    },
    /// Mapping the frame back to the CPU failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// The GPU reported a validation or out-of-memory error while rendering.
    #[error("the GPU rejected the frame: {0}")]
    Gpu(String),
    /// Encoding or writing an image failed.
    #[error("image: {0}")]
    Image(#[from] image::ImageError),
    /// An avatar's data cannot be drawn (e.g. node matrices that do not match its nodes).
    #[error("avatar data: {0}")]
    Avatar(String),
}
