//! The VMC protocol (OSC over UDP, sh-akira's VirtualMotionCapture protocol V3.1): a pure
//! decode layer, the accumulated frame state, the socket receiver and the sender (bones in the
//! file's own rest or the normalized rig, expressions as VRM 0.x blendshapes).

mod args;
pub mod decode;
mod malformed;
pub mod mirror;
pub mod receiver;
pub mod roles;
pub mod sender;
pub mod state;
pub mod unity_bones;

pub use decode::{DeviceKind, MalformedError, VmcMessage, decode_datagram};
pub use receiver::{DEFAULT_PORT, VmcReceiver, VmcReceiverConfig};
pub use sender::{
    BoneSpace, DEFAULT_MAX_DATAGRAM, MARIONETTE_PORT, SendRig, VmcSender, encode_frame,
};
pub use state::{DeviceRoles, PerformerStatus, VmcCounters, VmcState};

/// Errors of the VMC socket layer.
#[derive(Debug, thiserror::Error)]
pub enum VmcError {
    /// The UDP socket could not be bound.
    #[error("cannot bind UDP {addr}: {source}")]
    Bind {
        /// The address tried.
        addr: std::net::SocketAddr,
        /// The OS error.
        source: std::io::Error,
    },
    /// Any other socket or file error.
    #[error("VMC I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// A frame could not be encoded.
    #[error("cannot encode VMC frame: {0}")]
    Encode(String),
    /// The raw packet recording failed.
    #[error("VMC packet recording failed: {0}")]
    Recording(String),
}
