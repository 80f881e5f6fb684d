//! Everything the gift API can be configured with, in one serde struct with safe defaults.

use std::net::{IpAddr, Ipv4Addr};

use serde::{Deserialize, Serialize};

/// A token-bucket rate: `per_second` tokens refill continuously, at most `burst` are banked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RateLimit {
    /// Sustained requests per second a client may make. `0` disables the limit.
    pub per_second: f32,
    /// How many requests a client may make at once after being idle.
    pub burst: f32,
}

impl RateLimit {
    /// A limit that lets everything through.
    pub const OFF: RateLimit = RateLimit {
        per_second: 0.0,
        burst: 0.0,
    };

    /// Whether this limit lets everything through.
    pub fn is_off(&self) -> bool {
        self.per_second.is_nan() || self.per_second <= 0.0
    }
}

impl Default for RateLimit {
    fn default() -> Self {
        RateLimit {
            per_second: 5.0,
            burst: 10.0,
        }
    }
}

/// Configuration of the gift API servers (HTTP + `/ws`, and the T.I.T.S.-compatible socket).
///
/// Defaults: HTTP on `127.0.0.1:8787`, T.I.T.S. on `127.0.0.1:42069`, no token (loopback
/// only), a per-client rate limit, no cooldowns. Binding any non-loopback address makes a
/// token mandatory; one is generated when [`ApiConfig::token`] is `None`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ApiConfig {
    /// Address both servers bind to. Anything but loopback requires a token.
    pub bind: IpAddr,
    /// HTTP port (REST, `/ws`, viewer page). `0` picks a free port.
    pub http_port: u16,
    /// T.I.T.S.-compatible WebSocket port. `0` picks a free port.
    pub tits_port: u16,
    /// Whether to serve the T.I.T.S.-compatible socket at all.
    pub tits_enabled: bool,
    /// LAN mode of the T.I.T.S. socket: listen on every interface and answer without a
    /// token (T.I.T.S. clients cannot send one), so a bot on another machine can throw.
    /// Anyone on the network can then throw; rate limits, cooldowns and the browser-origin
    /// check stay on. Off by default; the HTTP server keeps `bind` and its token rules.
    pub tits_lan: bool,
    /// The access token; `None` generates one when a token is required.
    pub token: Option<String>,
    /// Require the token even on loopback.
    pub require_token: bool,
    /// Limit on every HTTP request and WebSocket message, per client address.
    pub request_rate: RateLimit,
    /// Limit on commands (throw, clear, trigger) from any surface, per client address.
    pub command_rate: RateLimit,
    /// Seconds before the same item may be thrown again (by anyone); `0` = off.
    pub item_cooldown_s: f32,
    /// Seconds before the same trigger may fire again; `0` = off (a trigger's own
    /// `cooldown_s` applies too; the longer wins).
    pub trigger_cooldown_s: f32,
    /// Largest accepted HTTP request body or WebSocket message, in bytes.
    pub max_body_bytes: usize,
    /// Most items one request may throw (KBonk caps barrages at 50).
    pub max_count: u32,
    /// Shortest allowed interval between throws of a barrage, in seconds.
    pub min_interval_s: f32,
    /// Longest allowed interval between throws of a barrage, in seconds.
    pub max_interval_s: f32,
    /// How many recent hits `/api/hits` and the viewer page keep.
    pub hit_history: usize,
    /// Web origins (`scheme://host:port`) besides the API's own whose pages may call the
    /// HTTP API from a browser; `"*"` allows any. Other cross-origin browser requests are
    /// refused, so a web page the streamer visits cannot throw or clear. Bots send no
    /// `Origin` and are unaffected. The T.I.T.S. socket refuses every browser origin not
    /// listed here (T.I.T.S. clients send none).
    pub allowed_origins: Vec<String>,
    /// Worker threads of the API's own tokio runtime.
    pub worker_threads: usize,
}

impl Default for ApiConfig {
    fn default() -> Self {
        ApiConfig {
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            http_port: 8787,
            tits_port: 42069,
            tits_enabled: true,
            tits_lan: false,
            token: None,
            require_token: false,
            request_rate: RateLimit {
                per_second: 50.0,
                burst: 100.0,
            },
            command_rate: RateLimit::default(),
            item_cooldown_s: 0.0,
            trigger_cooldown_s: 0.0,
            max_body_bytes: 16 * 1024,
            max_count: 50,
            min_interval_s: 0.01,
            max_interval_s: 5.0,
            hit_history: 20,
            allowed_origins: Vec::new(),
            worker_threads: 2,
        }
    }
}

impl ApiConfig {
    /// Whether requests must carry the token: always when bound beyond loopback.
    pub fn token_required(&self) -> bool {
        self.require_token || !self.bind.is_loopback()
    }

    /// The address the T.I.T.S. socket binds: every IPv4 interface in LAN mode, else `bind`.
    pub fn tits_bind(&self) -> IpAddr {
        if self.tits_lan {
            IpAddr::V4(Ipv4Addr::UNSPECIFIED)
        } else {
            self.bind
        }
    }

    /// A configuration for tests and tools: both servers on ephemeral loopback ports.
    pub fn ephemeral() -> Self {
        ApiConfig {
            http_port: 0,
            tits_port: 0,
            ..ApiConfig::default()
        }
    }

    /// Clamps a requested throw count into `0..=max_count`.
    pub fn clamp_count(&self, count: u32) -> u32 {
        count.min(self.max_count)
    }

    /// Clamps a requested interval into `[min_interval_s, max_interval_s]`; non-finite
    /// values fall back to the minimum.
    pub fn clamp_interval(&self, interval_s: f32) -> f32 {
        let lo = self.min_interval_s.max(0.0);
        let hi = self.max_interval_s.max(lo);
        if interval_s.is_finite() {
            interval_s.clamp(lo, hi)
        } else {
            lo
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_bind_loopback_without_token() {
        let config = ApiConfig::default();
        assert_eq!(config.http_port, 8787);
        assert_eq!(config.tits_port, 42069);
        assert!(config.bind.is_loopback());
        assert!(!config.token_required());
        assert_eq!(config.item_cooldown_s, 0.0);
        assert!(!config.command_rate.is_off());
    }

    #[test]
    fn non_loopback_bind_requires_token() {
        let config = ApiConfig {
            bind: IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            ..ApiConfig::default()
        };
        assert!(config.token_required());
    }

    #[test]
    fn lan_mode_opens_only_the_tits_socket() {
        let config = ApiConfig {
            tits_lan: true,
            ..ApiConfig::default()
        };
        assert!(!ApiConfig::default().tits_lan);
        assert_eq!(config.tits_bind(), IpAddr::V4(Ipv4Addr::UNSPECIFIED));
        assert!(config.bind.is_loopback());
        assert!(
            !config.token_required(),
            "the HTTP server stays on loopback"
        );
    }

    #[test]
    fn partial_json_fills_in_defaults() {
        let config: ApiConfig =
            serde_json::from_str(r#"{"http_port": 9000, "command_rate": {"per_second": 1}}"#)
                .expect("valid config");
        assert_eq!(config.http_port, 9000);
        assert_eq!(config.tits_port, 42069);
        assert_eq!(config.command_rate.per_second, 1.0);
        assert_eq!(config.command_rate.burst, RateLimit::default().burst);
    }

    #[test]
    fn clamps_counts_and_intervals() {
        let config = ApiConfig::default();
        assert_eq!(config.clamp_count(1_000_000), 50);
        assert_eq!(config.clamp_count(3), 3);
        assert_eq!(config.clamp_interval(-1.0), 0.01);
        assert_eq!(config.clamp_interval(100.0), 5.0);
        assert_eq!(config.clamp_interval(f32::NAN), 0.01);
        assert_eq!(config.clamp_interval(0.2), 0.2);
    }
}
