//! The VMC receiver: a named socket thread that feeds datagrams into a shared [`VmcState`].
//!
//! All protocol logic lives in the pure decode and state layers; this file only moves bytes
//! from the socket (and, when recording, into a packet log). After each datagram the socket
//! thread publishes the new frame in a slot of its own, so the sim reads frames, liveness
//! and counters without ever waiting for a datagram to be applied.
//!
//! It listens on `127.0.0.1` unless told otherwise ([`VmcReceiverConfig::lan`]): VMC has no
//! authentication, so only a performer who sends from another PC should open it to the
//! network.

use std::fs::File;
use std::io::{self, BufWriter};
use std::net::{SocketAddr, UdpSocket};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use super::VmcError;
use super::state::{DeviceRoles, VmcCounters, VmcState};
use crate::frame::{LOST_AFTER_S, Liveness, SourceClock, TrackingFrame, TrackingSource};
use crate::recording::packets::{PacketLogHeader, PacketRecorder};
use crate::worker::{PollThread, lock_recovering};

/// The Marionette port VMC performers send to.
pub const DEFAULT_PORT: u16 = 39539;

/// Largest datagram read (the UDP maximum).
const MAX_DATAGRAM: usize = 65_536;

/// How long the socket thread blocks before checking for shutdown.
const POLL_INTERVAL: Duration = Duration::from_millis(50);

/// Receiver settings.
#[derive(Clone, Debug)]
pub struct VmcReceiverConfig {
    /// Address to listen on (default `127.0.0.1:39539`: this machine only).
    pub bind: SocketAddr,
    /// Which device plays which part.
    pub roles: DeviceRoles,
    /// Silence after which the source is shown as lost (default 0.5 s).
    pub lost_after_s: f64,
    /// The clock frames are stamped with.
    pub clock: SourceClock,
}

impl Default for VmcReceiverConfig {
    fn default() -> Self {
        Self {
            bind: SocketAddr::from(([127, 0, 0, 1], DEFAULT_PORT)),
            roles: DeviceRoles::default(),
            lost_after_s: LOST_AFTER_S,
            clock: SourceClock::start(),
        }
    }
}

impl VmcReceiverConfig {
    /// The defaults listening on `port` of this machine only (`127.0.0.1`).
    pub fn on_port(port: u16) -> Self {
        Self {
            bind: SocketAddr::from(([127, 0, 0, 1], port)),
            ..Self::default()
        }
    }

    /// The defaults listening on `port` of every interface, for senders on another PC of
    /// the local network.
    pub fn lan(port: u16) -> Self {
        Self {
            bind: SocketAddr::from(([0, 0, 0, 0], port)),
            ..Self::default()
        }
    }
}

type Recorder = PacketRecorder<BufWriter<File>>;

#[derive(Default)]
struct Shared {
    state: VmcState,
    recorder: Option<Recorder>,
    recording_error: Option<String>,
    published: Arc<Mutex<Published>>,
}

/// What the socket thread publishes after each datagram; held only to swap or copy.
#[derive(Clone, Debug, Default)]
struct Published {
    frame: Option<Arc<TrackingFrame>>,
    last_valid_at: Option<f64>,
    counters: VmcCounters,
}

/// A running VMC receiver. Dropping it stops the socket thread.
pub struct VmcReceiver {
    thread: PollThread<Shared>,
    published: Arc<Mutex<Published>>,
    local_addr: SocketAddr,
    clock: SourceClock,
    lost_after_s: f64,
}

impl VmcReceiver {
    /// Binds the socket and starts the receiving thread.
    pub fn start(config: VmcReceiverConfig) -> Result<Self, VmcError> {
        let socket = UdpSocket::bind(config.bind).map_err(|source| VmcError::Bind {
            addr: config.bind,
            source,
        })?;
        socket.set_read_timeout(Some(POLL_INTERVAL))?;
        let local_addr = socket.local_addr()?;
        let published = Arc::new(Mutex::new(Published::default()));
        let state = Shared {
            state: VmcState::with_roles(config.roles),
            published: Arc::clone(&published),
            ..Shared::default()
        };
        let clock = config.clock;
        let mut buffer = vec![0_u8; MAX_DATAGRAM];
        let thread = PollThread::spawn(
            format!("vmc-receiver-{}", local_addr.port()),
            state,
            move |shared| receive_one(&socket, &mut buffer, shared, clock),
        )?;
        Ok(Self {
            thread,
            published,
            local_addr,
            clock: config.clock,
            lost_after_s: config.lost_after_s,
        })
    }

    /// The address actually bound (useful with port 0).
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// The clock the receiver stamps with.
    pub fn clock(&self) -> SourceClock {
        self.clock
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.thread.lock()
    }

    fn published(&self) -> Published {
        self.published
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// The latest frame (held after the sender stops), or `None` before any valid message.
    pub fn frame(&self) -> Option<TrackingFrame> {
        self.published().frame.map(Arc::unwrap_or_clone)
    }

    /// Running counters.
    pub fn counters(&self) -> VmcCounters {
        self.published().counters
    }

    /// Runs `f` on the current state (bones, status, errors).
    pub fn with_state<R>(&self, f: impl FnOnce(&VmcState) -> R) -> R {
        f(&self.lock().state)
    }

    /// Starts logging every datagram received from now on to `path` (raw VMC recording).
    pub fn start_recording(&self, path: &Path) -> Result<(), VmcError> {
        let file = File::create(path)?;
        let header = PacketLogHeader::new(Some(self.local_addr.port()));
        let recorder = PacketRecorder::new(BufWriter::new(file), header, self.clock.now())
            .map_err(|e| VmcError::Recording(e.to_string()))?;
        let mut shared = self.lock();
        shared.recorder = Some(recorder);
        shared.recording_error = None;
        Ok(())
    }

    /// Stops logging and flushes the file; returns how many datagrams were written.
    pub fn stop_recording(&self) -> Result<u64, VmcError> {
        let mut shared = self.lock();
        if let Some(e) = shared.recording_error.take() {
            shared.recorder = None;
            return Err(VmcError::Recording(e));
        }
        match shared.recorder.take() {
            Some(recorder) => recorder
                .finish()
                .map_err(|e| VmcError::Recording(e.to_string())),
            None => Ok(0),
        }
    }

    /// Stops the thread and waits for it.
    pub fn stop(mut self) {
        self.thread.shutdown();
    }
}

impl TrackingSource for VmcReceiver {
    fn describe(&self) -> String {
        if self.local_addr.ip().is_unspecified() {
            format!(
                "VMC on port {}, every network interface (LAN)",
                self.local_addr.port()
            )
        } else {
            format!("VMC on {}", self.local_addr)
        }
    }

    fn frame_at(&mut self, _now: f64) -> Option<TrackingFrame> {
        self.frame()
    }

    fn liveness(&self, now: f64) -> Liveness {
        Liveness::from_last_seen(self.published().last_valid_at, now, self.lost_after_s)
    }
}

/// Waits up to one poll interval for a datagram and applies it (and logs it when recording).
fn receive_one(
    socket: &UdpSocket,
    buffer: &mut [u8],
    shared: &Mutex<Shared>,
    clock: SourceClock,
) -> ControlFlow<()> {
    match socket.recv_from(buffer) {
        Ok((len, _from)) => {
            let now = clock.now();
            let bytes = &buffer[..len];
            let mut guard = lock_recovering(shared);
            let shared = &mut *guard;
            shared.state.apply_datagram(bytes, now);
            let published = Published {
                frame: shared.state.frame().map(Arc::new),
                last_valid_at: shared.state.last_valid_at(),
                counters: shared.state.counters(),
            };
            *shared
                .published
                .lock()
                .unwrap_or_else(PoisonError::into_inner) = published;
            if let Some(recorder) = shared.recorder.as_mut()
                && let Err(e) = recorder.record(now, bytes)
            {
                tracing::warn!("VMC packet recording stopped: {e}");
                shared.recording_error = Some(e.to_string());
                shared.recorder = None;
            }
        }
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
            ) => {}
        Err(e) => {
            // e.g. ICMP port-unreachable echoes on some platforms: keep listening.
            tracing::debug!("VMC receive error: {e}");
            std::thread::sleep(POLL_INTERVAL);
        }
    }
    ControlFlow::Continue(())
}
