//! Raw VMC packet logs: every datagram with its receive time (format in the module docs
//! above), replayable into the receiver's own decode path or back onto a socket.

use std::io::{BufRead, Read, Write};
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use super::RecordingError;
use crate::vmc::VmcState;

/// Format name in the header line.
pub const PACKET_FORMAT: &str = "pliant-vmc-packets";
/// The version this build writes and reads.
pub const PACKET_VERSION: u32 = 1;
/// Largest datagram a record may hold.
const MAX_RECORD: u32 = 65_536;
/// Longest header line accepted.
const MAX_HEADER: u64 = 4096;

/// The header line of a packet log.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PacketLogHeader {
    /// Always [`PACKET_FORMAT`].
    pub format: String,
    /// Format version.
    pub version: u32,
    /// The UDP port the datagrams arrived on, if known.
    pub port: Option<u16>,
}

impl PacketLogHeader {
    /// A version-1 header.
    pub fn new(port: Option<u16>) -> Self {
        Self {
            format: PACKET_FORMAT.into(),
            version: PACKET_VERSION,
            port,
        }
    }
}

/// One recorded datagram.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordedPacket {
    /// Nanoseconds since the recording started.
    pub t_ns: u64,
    /// The datagram's bytes as received.
    pub bytes: Vec<u8>,
}

/// Appends datagrams to a packet log.
pub struct PacketRecorder<W: Write> {
    out: W,
    started_at: f64,
    records: u64,
}

impl<W: Write> PacketRecorder<W> {
    /// Writes the header; `started_at` is the recording start on the caller's clock (s).
    pub fn new(
        mut out: W,
        header: PacketLogHeader,
        started_at: f64,
    ) -> Result<Self, RecordingError> {
        serde_json::to_writer(&mut out, &header).map_err(std::io::Error::from)?;
        out.write_all(b"\n")?;
        Ok(Self {
            out,
            started_at,
            records: 0,
        })
    }

    /// Appends one datagram received at `now` (same clock as `started_at`).
    pub fn record(&mut self, now: f64, bytes: &[u8]) -> Result<(), RecordingError> {
        let len = u32::try_from(bytes.len())
            .ok()
            .filter(|&l| l <= MAX_RECORD)
            .ok_or(RecordingError::Oversized {
                record: self.records as usize,
                len: u32::MAX,
            })?;
        let t_ns = ((now - self.started_at).max(0.0) * 1e9) as u64;
        self.out.write_all(&t_ns.to_le_bytes())?;
        self.out.write_all(&len.to_le_bytes())?;
        self.out.write_all(bytes)?;
        self.records += 1;
        Ok(())
    }

    /// Flushes; returns the number of records written.
    pub fn finish(mut self) -> Result<u64, RecordingError> {
        self.out.flush()?;
        Ok(self.records)
    }
}

/// Reads a whole packet log.
pub fn read_packet_log(
    mut input: impl BufRead,
) -> Result<(PacketLogHeader, Vec<RecordedPacket>), RecordingError> {
    let mut line = Vec::new();
    (&mut input).take(MAX_HEADER).read_until(b'\n', &mut line)?;
    let bad = |detail: String| RecordingError::BadHeader {
        expected: PACKET_FORMAT,
        detail,
    };
    if line.last() != Some(&b'\n') {
        return Err(bad("no header line".into()));
    }
    let header: PacketLogHeader = serde_json::from_slice(&line).map_err(|e| bad(e.to_string()))?;
    if header.format != PACKET_FORMAT {
        return Err(bad(format!("format is {:?}", header.format)));
    }
    if header.version != PACKET_VERSION {
        return Err(RecordingError::UnsupportedVersion {
            format: PACKET_FORMAT,
            found: header.version,
            supported: PACKET_VERSION,
        });
    }
    let mut packets = Vec::new();
    loop {
        let record = packets.len();
        let mut prefix = [0_u8; 12];
        match read_full(&mut input, &mut prefix)? {
            0 => break,
            12 => {}
            _ => return Err(RecordingError::Truncated { record }),
        }
        let t_ns = u64::from_le_bytes([
            prefix[0], prefix[1], prefix[2], prefix[3], prefix[4], prefix[5], prefix[6], prefix[7],
        ]);
        let len = u32::from_le_bytes([prefix[8], prefix[9], prefix[10], prefix[11]]);
        if len > MAX_RECORD {
            return Err(RecordingError::Oversized { record, len });
        }
        let mut bytes = vec![0_u8; len as usize];
        if read_full(&mut input, &mut bytes)? != bytes.len() {
            return Err(RecordingError::Truncated { record });
        }
        packets.push(RecordedPacket { t_ns, bytes });
    }
    Ok((header, packets))
}

/// Reads until `buf` is full or the input ends; returns the bytes read.
fn read_full(input: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match input.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// Feeds recorded datagrams into a receiver state, stamped `start + t` seconds: the same
/// decode code the live socket uses.
pub fn replay_into_state(state: &mut VmcState, packets: &[RecordedPacket], start: f64) {
    for packet in packets {
        state.apply_datagram(&packet.bytes, start + packet.t_ns as f64 * 1e-9);
    }
}

/// Sends recorded datagrams to `target` with their recorded spacing divided by `speed`
/// (`f64::INFINITY` = as fast as possible). Returns the number of datagrams sent.
pub fn replay_to_socket(
    packets: &[RecordedPacket],
    target: SocketAddr,
    speed: f64,
) -> std::io::Result<usize> {
    let bind = if target.is_ipv4() {
        SocketAddr::from(([0, 0, 0, 0], 0))
    } else {
        SocketAddr::from(([0_u16; 8], 0))
    };
    let socket = UdpSocket::bind(bind)?;
    let started = Instant::now();
    for packet in packets {
        if speed.is_finite() && speed > 0.0 {
            let due = Duration::from_secs_f64(packet.t_ns as f64 * 1e-9 / speed);
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        socket.send_to(&packet.bytes, target)?;
    }
    Ok(packets.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_round_trips_and_cut_logs_are_errors() {
        let mut bytes = Vec::new();
        {
            let mut r = PacketRecorder::new(&mut bytes, PacketLogHeader::new(Some(39539)), 5.0)
                .expect("header");
            r.record(5.0, b"abc").expect("record");
            r.record(5.25, &[0xFF; 3]).expect("record");
            assert_eq!(r.finish().expect("finish"), 2);
        }
        let (header, packets) = read_packet_log(bytes.as_slice()).expect("reads");
        assert_eq!(header.port, Some(39539));
        assert_eq!(
            packets[0],
            RecordedPacket {
                t_ns: 0,
                bytes: b"abc".to_vec()
            }
        );
        assert_eq!(packets[1].t_ns, 250_000_000);
        for cut in 1..bytes.len() {
            let r = read_packet_log(&bytes[..cut]);
            let whole_records = cut == bytes.len() - 15 || cut == bytes.len() - 30;
            assert!(r.is_err() || whole_records, "cut at {cut} should fail");
        }
        let mut huge = bytes[..bytes.len() - 15].to_vec();
        huge.extend(0_u64.to_le_bytes());
        huge.extend(u32::MAX.to_le_bytes());
        assert!(matches!(
            read_packet_log(huge.as_slice()),
            Err(RecordingError::Oversized { .. })
        ));
        assert!(
            read_packet_log(&b"{\"format\":\"other\",\"version\":1,\"port\":null}\n"[..]).is_err()
        );
    }
}
