//! Binding the servers' sockets. On loopback each server listens on both `127.0.0.1` and
//! `[::1]` (same port), because a client that dials `localhost` may try `::1` first and
//! would otherwise wait for a timeout or fail. The second family is a convenience: a
//! machine without IPv6 (or with the port taken there) logs it and serves on the first.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, TcpListener};

use super::error::ApiError;

/// One bound, non-blocking listener and where it listens.
pub(crate) struct Bound {
    pub(crate) listener: TcpListener,
    pub(crate) addr: SocketAddr,
}

fn bind_one(addr: SocketAddr) -> Result<Bound, ApiError> {
    let listener = TcpListener::bind(addr).map_err(|source| ApiError::Bind { addr, source })?;
    listener
        .set_nonblocking(true)
        .map_err(|source| ApiError::Bind { addr, source })?;
    let addr = listener
        .local_addr()
        .map_err(|source| ApiError::Bind { addr, source })?;
    Ok(Bound { listener, addr })
}

/// The loopback of the other family, where `ip` is a loopback address or (LAN mode) every
/// IPv4 interface, whose IPv6 loopback is not covered by an IPv4 socket.
fn companion(ip: IpAddr) -> Option<IpAddr> {
    match ip {
        IpAddr::V4(v4) if v4.is_loopback() || v4.is_unspecified() => {
            Some(IpAddr::V6(Ipv6Addr::LOCALHOST))
        }
        IpAddr::V6(v6) if v6.is_loopback() => Some(IpAddr::V4(Ipv4Addr::LOCALHOST)),
        _ => None,
    }
}

/// Binds `ip:port` (an error when that fails) and, for loopback, the other family's
/// loopback on the same port (a warning when that fails). With port 0 the second socket
/// takes the port the first was given. `what` names the server in the log.
pub(crate) fn bind_all(what: &str, ip: IpAddr, port: u16) -> Result<Vec<Bound>, ApiError> {
    let first = bind_one(SocketAddr::new(ip, port))?;
    let mut bound = Vec::with_capacity(2);
    if let Some(other) = companion(ip) {
        let addr = SocketAddr::new(other, first.addr.port());
        match bind_one(addr) {
            Ok(second) => bound.push(second),
            Err(e) => tracing::warn!("{what}: {e}; serving on {} only", first.addr),
        }
    }
    bound.insert(0, first);
    Ok(bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_binds_both_families_on_one_port() {
        let bound = bind_all("test", IpAddr::V4(Ipv4Addr::LOCALHOST), 0).expect("binds");
        let first = bound[0].addr;
        assert!(first.is_ipv4() && first.port() != 0);
        // Where this machine has IPv6, the second socket shares the port.
        if let Some(second) = bound.get(1) {
            assert_eq!(
                second.addr,
                SocketAddr::new(Ipv6Addr::LOCALHOST.into(), first.port())
            );
        }
        assert!(bound.len() <= 2);
    }

    #[test]
    fn other_addresses_bind_once() {
        assert_eq!(companion(IpAddr::V4(Ipv4Addr::new(192, 168, 1, 20))), None);
        assert_eq!(
            companion(IpAddr::V6(Ipv6Addr::LOCALHOST)),
            Some(IpAddr::V4(Ipv4Addr::LOCALHOST))
        );
    }
}
