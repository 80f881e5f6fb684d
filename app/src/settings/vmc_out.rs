//! The VMC sender's settings and the one rule that keeps it from feeding pliant's own VMC
//! input: receiving apps (VSeeFace, Warudo, VNyan, VMagicMirror) listen on 39539, which is
//! also where pliant's VMC input listens by default, so a target on this machine whose port
//! a VMC input of pliant listens on is refused instead of sending the avatar back into
//! itself.

use std::net::{IpAddr, SocketAddr, UdpSocket};

use pliant_input::vmc::BoneSpace;

use super::schema::{Settings, SourceSetting};

/// Where the VMC sender sends and in which rest the bones go out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VmcOutTarget {
    /// The receiver's address.
    pub addr: SocketAddr,
    /// The rest the bone rotations are relative to.
    pub bones: BoneSpace,
}

impl VmcOutTarget {
    /// A target with the bones in the file's own rest (the VMC protocol's default).
    pub fn new(addr: SocketAddr) -> Self {
        VmcOutTarget {
            addr,
            bones: BoneSpace::FileRest,
        }
    }
}

/// Why a VMC output target is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VmcOutProblem {
    /// The text is not `host:port` with a numeric host.
    #[error("\"{0}\" is not an address like 127.0.0.1:39539")]
    NotAnAddress(String),
    /// The target is this machine, on the port pliant's own VMC input listens on.
    #[error(
        "not sending VMC to {target}: pliant's own VMC input listens on port {port} on this \
         machine and would receive its own avatar; set the input (Input panel, --vmc-port) \
         or the output to another port"
    )]
    OwnInput {
        /// The refused target.
        target: SocketAddr,
        /// The input's port.
        port: u16,
    },
}

/// Whether `ip` is this machine: loopback, unspecified, or an address a socket here can
/// bind to (one of this machine's interfaces).
pub fn is_this_host(ip: IpAddr) -> bool {
    ip.is_loopback() || ip.is_unspecified() || UdpSocket::bind(SocketAddr::new(ip, 0)).is_ok()
}

/// Refuses `target` when it is on this machine (`this_host`, from [`is_this_host`]) and
/// one of pliant's VMC inputs listens on its port.
pub fn check_not_own_input(
    target: SocketAddr,
    this_host: bool,
    input_ports: impl IntoIterator<Item = u16>,
) -> Result<(), VmcOutProblem> {
    let mut ports = input_ports.into_iter();
    match ports.find(|&port| this_host && port == target.port()) {
        Some(port) => Err(VmcOutProblem::OwnInput { target, port }),
        None => Ok(()),
    }
}

/// The port a source listens for VMC on, if it is a VMC source.
pub fn vmc_input_port(source: &SourceSetting) -> Option<u16> {
    match source {
        SourceSetting::Vmc { port, .. } => Some(*port),
        _ => None,
    }
}

impl Settings {
    /// The VMC sender's target from [`Settings::vmc_out`] and [`Settings::vmc_out_bones`].
    pub fn vmc_out_target(&self) -> Result<VmcOutTarget, VmcOutProblem> {
        let text = self.vmc_out.trim();
        let addr = text
            .parse()
            .map_err(|_| VmcOutProblem::NotAnAddress(text.to_owned()))?;
        Ok(VmcOutTarget {
            addr,
            bones: self.vmc_out_bones,
        })
    }

    /// The ports the performers' VMC inputs listen on.
    pub fn vmc_input_ports(&self) -> Vec<u16> {
        std::iter::once(&self.avatar)
            .chain(self.second_avatar.as_ref())
            .filter_map(|a| vmc_input_port(&a.source))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::AvatarSettings;

    #[test]
    fn the_default_target_is_the_receivers_port_and_the_files_rest() {
        let settings = Settings::default();
        let target = settings.vmc_out_target().expect("parses");
        assert_eq!(target.addr, SocketAddr::from(([127, 0, 0, 1], 39539)));
        assert_eq!(target.bones, BoneSpace::FileRest);
        let bad = Settings {
            vmc_out: "somewhere".into(),
            ..Settings::default()
        };
        assert!(matches!(
            bad.vmc_out_target(),
            Err(VmcOutProblem::NotAnAddress(_))
        ));
    }

    #[test]
    fn sending_into_the_own_vmc_input_on_this_machine_is_refused() {
        let mut settings = Settings::default();
        settings.avatar.source = SourceSetting::Vmc {
            port: 39539,
            lan: false,
        };
        settings.second_avatar = Some(AvatarSettings {
            source: SourceSetting::Vmc {
                port: 39541,
                lan: false,
            },
            ..AvatarSettings::default()
        });
        assert_eq!(settings.vmc_input_ports(), vec![39539, 39541]);
        let local = SocketAddr::from(([127, 0, 0, 1], 39539));
        assert!(is_this_host(local.ip()));
        let refused = check_not_own_input(local, true, settings.vmc_input_ports());
        assert!(matches!(
            refused,
            Err(VmcOutProblem::OwnInput { port: 39539, .. })
        ));
        assert!(
            refused
                .err()
                .is_some_and(|e| e.to_string().contains("another port"))
        );
        let other_port = SocketAddr::from(([127, 0, 0, 1], 39540));
        assert!(check_not_own_input(other_port, true, settings.vmc_input_ports()).is_ok());
        // Another machine's 39539 is that machine's receiver.
        assert!(check_not_own_input(local, false, settings.vmc_input_ports()).is_ok());
        assert!(is_this_host("0.0.0.0".parse().expect("ip")));
        // TEST-NET-1 is no address of this machine.
        assert!(!is_this_host("192.0.2.1".parse().expect("ip")));
    }
}
