//! The API's safeguards: the access token, per-client rate limits and per-item/per-trigger
//! cooldowns. All state is behind short-held mutexes; nothing here awaits.

use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::config::RateLimit;
use crate::sync::MutexExt as _;

/// Clients tracked before idle ones are forgotten (bounds memory under address spraying).
const MAX_TRACKED_CLIENTS: usize = 4096;

/// A fresh random token: 32 hex digits from the operating system's generator.
pub fn generate_token() -> Result<String, getrandom::Error> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes)?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// Compares two byte strings in time that depends only on their lengths, so a wrong token
/// reveals nothing about how much of it was right.
pub fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Pulls the token from an `Authorization: Bearer <token>` header value.
pub fn bearer_token(header: &str) -> Option<&str> {
    let (scheme, token) = header.trim().split_once(' ')?;
    scheme.eq_ignore_ascii_case("bearer").then(|| token.trim())
}

/// Pulls `token=<value>` out of a URL query string (no percent-decoding: generated
/// tokens are hex).
pub fn query_token(query: &str) -> Option<&str> {
    query
        .split('&')
        .filter_map(|pair| pair.split_once('='))
        .find_map(|(key, value)| (key == "token").then_some(value))
}

#[derive(Clone, Copy, Debug)]
struct Bucket {
    tokens: f32,
    refilled: Instant,
}

/// Token buckets per client address.
#[derive(Debug)]
pub struct RateLimiter {
    limit: RateLimit,
    buckets: Mutex<HashMap<IpAddr, Bucket>>,
}

impl RateLimiter {
    /// A limiter enforcing `limit` per client.
    pub fn new(limit: RateLimit) -> Self {
        RateLimiter {
            limit,
            buckets: Mutex::new(HashMap::new()),
        }
    }

    /// Takes one token for `client`; on refusal returns the seconds until one is available.
    pub fn check(&self, client: IpAddr, now: Instant) -> Result<(), f32> {
        if self.limit.is_off() {
            return Ok(());
        }
        let rate = self.limit.per_second;
        let burst = self.limit.burst.max(1.0);
        let mut buckets = self.buckets.lock_unpoisoned();
        if buckets.len() >= MAX_TRACKED_CLIENTS && !buckets.contains_key(&client) {
            // A bucket refilled to the brim is the same as no bucket: forget those.
            let full_after = Duration::try_from_secs_f32(burst / rate).unwrap_or(Duration::MAX);
            buckets.retain(|_, b| now.saturating_duration_since(b.refilled) < full_after);
        }
        let bucket = buckets.entry(client).or_insert(Bucket {
            tokens: burst,
            refilled: now,
        });
        let elapsed = now.saturating_duration_since(bucket.refilled).as_secs_f32();
        bucket.tokens = (bucket.tokens + elapsed * rate).min(burst);
        bucket.refilled = now;
        if bucket.tokens >= 1.0 {
            bucket.tokens -= 1.0;
            Ok(())
        } else {
            Err((1.0 - bucket.tokens) / rate)
        }
    }
}

/// When each item or trigger (by key) may be used again.
#[derive(Debug, Default)]
pub struct Cooldowns {
    ready_at: Mutex<HashMap<String, Instant>>,
}

impl Cooldowns {
    /// Seconds until `key` is ready, or 0 when it is.
    pub fn remaining(&self, key: &str, now: Instant) -> f32 {
        let ready_at = self.ready_at.lock_unpoisoned();
        ready_at
            .get(key)
            .map_or(0.0, |t| t.saturating_duration_since(now).as_secs_f32())
    }

    /// If `key` is ready, starts its cooldown of `seconds` (nothing when `seconds <= 0`)
    /// and returns `Ok`; otherwise returns the seconds left.
    pub fn try_start(&self, key: &str, seconds: f32, now: Instant) -> Result<(), f32> {
        if seconds.is_nan() || seconds <= 0.0 {
            return Ok(());
        }
        let mut ready_at = self.ready_at.lock_unpoisoned();
        if let Some(t) = ready_at.get(key) {
            let left = t.saturating_duration_since(now).as_secs_f32();
            if left > 0.0 {
                return Err(left);
            }
        }
        let seconds = seconds.min(24.0 * 3600.0);
        let cooldown = Duration::try_from_secs_f32(seconds).unwrap_or_default();
        ready_at.insert(key.to_owned(), now + cooldown);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::Ipv4Addr;

    #[test]
    fn tokens_compare_and_parse() {
        assert!(constant_time_eq(b"abc", b"abc"));
        assert!(!constant_time_eq(b"abc", b"abd"));
        assert!(!constant_time_eq(b"abc", b"abcd"));
        assert_eq!(bearer_token("Bearer s3cret"), Some("s3cret"));
        assert_eq!(bearer_token("bearer  s3cret "), Some("s3cret"));
        assert_eq!(bearer_token("Basic s3cret"), None);
        assert_eq!(query_token("a=1&token=xyz&b=2"), Some("xyz"));
        assert_eq!(query_token("tokens=xyz"), None);
        let token = generate_token().expect("os randomness");
        assert_eq!(token.len(), 32);
        assert_ne!(token, generate_token().expect("os randomness"));
    }

    #[test]
    fn bucket_allows_burst_then_refills_at_rate() {
        let limiter = RateLimiter::new(RateLimit {
            per_second: 2.0,
            burst: 3.0,
        });
        let client = IpAddr::V4(Ipv4Addr::LOCALHOST);
        let other = IpAddr::V4(Ipv4Addr::new(127, 0, 0, 2));
        let t0 = Instant::now();
        for _ in 0..3 {
            assert!(limiter.check(client, t0).is_ok());
        }
        let wait = limiter.check(client, t0).expect_err("burst used up");
        assert!((wait - 0.5).abs() < 1e-3, "{wait}");
        assert!(limiter.check(other, t0).is_ok(), "per client");
        assert!(
            limiter
                .check(client, t0 + Duration::from_millis(500))
                .is_ok()
        );
        assert!(
            limiter
                .check(client, t0 + Duration::from_millis(500))
                .is_err()
        );
    }

    #[test]
    fn off_limit_lets_everything_through() {
        let limiter = RateLimiter::new(RateLimit::OFF);
        let t0 = Instant::now();
        for _ in 0..10_000 {
            assert!(limiter.check(IpAddr::V4(Ipv4Addr::LOCALHOST), t0).is_ok());
        }
    }

    #[test]
    fn cooldown_blocks_until_it_expires() {
        let cooldowns = Cooldowns::default();
        let t0 = Instant::now();
        assert!(cooldowns.try_start("box", 2.0, t0).is_ok());
        let left = cooldowns
            .try_start("box", 2.0, t0 + Duration::from_millis(500))
            .expect_err("cooling down");
        assert!((left - 1.5).abs() < 1e-3);
        assert!(cooldowns.try_start("ball", 2.0, t0).is_ok(), "per key");
        assert!(
            cooldowns
                .try_start("box", 2.0, t0 + Duration::from_secs(2))
                .is_ok()
        );
        assert!(cooldowns.try_start("free", 0.0, t0).is_ok());
        assert_eq!(cooldowns.remaining("free", t0), 0.0);
    }
}
