//! Range checks for settings read from a file. The file is the user's, maybe edited by
//! hand: a number outside its range (`max_count = 4294967295` makes one throw queue
//! gigabytes) is clamped into it, or a non-finite one reset to its default, with a notice
//! naming the key. The file itself is never rewritten here.

use pliant_sim::{Balance, GainRule, RootGains, SimConfig};

use super::schema::{AvatarSettings, Settings};
use crate::api::{ApiConfig, K_STIFF_RANGE, RateLimit};

/// Collects clamped values and what was changed.
struct Checker {
    notices: Vec<String>,
}

impl Checker {
    fn f32(&mut self, key: &str, value: &mut f32, lo: f32, hi: f32, default: f32) {
        let fixed = if value.is_finite() {
            value.clamp(lo, hi)
        } else {
            default
        };
        if fixed.to_bits() != value.to_bits() {
            self.notices.push(format!(
                "setting {key} = {value} is outside {lo}..={hi}; using {fixed}"
            ));
            *value = fixed;
        }
    }

    fn int<T>(&mut self, key: &str, value: &mut T, lo: T, hi: T)
    where
        T: Copy + Ord + std::fmt::Display,
    {
        let fixed = (*value).clamp(lo, hi);
        if fixed != *value {
            self.notices.push(format!(
                "setting {key} = {value} is outside {lo}..={hi}; using {fixed}"
            ));
            *value = fixed;
        }
    }

    fn rate(&mut self, key: &str, rate: &mut RateLimit, default: RateLimit) {
        self.f32(
            &format!("{key}.per_second"),
            &mut rate.per_second,
            0.0,
            100_000.0,
            default.per_second,
        );
        self.f32(
            &format!("{key}.burst"),
            &mut rate.burst,
            0.0,
            100_000.0,
            default.burst,
        );
    }

    fn api(&mut self, api: &mut ApiConfig) {
        let d = ApiConfig::default();
        self.rate("api.request_rate", &mut api.request_rate, d.request_rate);
        self.rate("api.command_rate", &mut api.command_rate, d.command_rate);
        let day = 24.0 * 3600.0;
        self.f32(
            "api.item_cooldown_s",
            &mut api.item_cooldown_s,
            0.0,
            day,
            0.0,
        );
        self.f32(
            "api.trigger_cooldown_s",
            &mut api.trigger_cooldown_s,
            0.0,
            day,
            0.0,
        );
        self.int("api.max_body_bytes", &mut api.max_body_bytes, 256, 1 << 20);
        self.int("api.max_count", &mut api.max_count, 1, 1000);
        self.f32(
            "api.min_interval_s",
            &mut api.min_interval_s,
            0.0,
            60.0,
            d.min_interval_s,
        );
        self.f32(
            "api.max_interval_s",
            &mut api.max_interval_s,
            api.min_interval_s,
            60.0,
            d.max_interval_s,
        );
        self.int("api.hit_history", &mut api.hit_history, 0, 1000);
        self.int("api.worker_threads", &mut api.worker_threads, 1, 16);
    }

    fn gains(&mut self, key: &str, gains: &mut GainRule, default: GainRule) {
        let hi = 1.0e7;
        self.f32(
            &format!("{key}.p_ratio"),
            &mut gains.p_ratio,
            0.0,
            hi,
            default.p_ratio,
        );
        self.f32(
            &format!("{key}.p_min"),
            &mut gains.p_min,
            0.0,
            hi,
            default.p_min,
        );
    }

    fn root(&mut self, key: &str, root: &mut RootGains, default: RootGains) {
        let hi = 1.0e8;
        self.f32(
            &format!("{key}.linear_p"),
            &mut root.linear_p,
            0.0,
            hi,
            default.linear_p,
        );
        self.f32(
            &format!("{key}.linear_d"),
            &mut root.linear_d,
            0.0,
            hi,
            default.linear_d,
        );
        self.f32(
            &format!("{key}.angular_p"),
            &mut root.angular_p,
            0.0,
            hi,
            default.angular_p,
        );
        self.f32(
            &format!("{key}.angular_d"),
            &mut root.angular_d,
            0.0,
            hi,
            default.angular_d,
        );
    }

    fn balance(&mut self, key: &str, balance: &mut Balance) {
        let d = Balance::default();
        let checks: [(&str, &mut f32, f32, f32, f32); 6] = [
            ("trigger_m", &mut balance.trigger_m, 0.001, 1.0, d.trigger_m),
            (
                "root_frequency",
                &mut balance.root_frequency,
                0.5,
                50.0,
                d.root_frequency,
            ),
            (
                "step_threshold",
                &mut balance.step_threshold,
                0.01,
                2.0,
                d.step_threshold,
            ),
            ("settle_m", &mut balance.settle_m, 0.0, 0.5, d.settle_m),
            ("swing_s", &mut balance.swing_s, 0.05, 2.0, d.swing_s),
            ("lift", &mut balance.lift, 0.0, 0.5, d.lift),
        ];
        for (name, value, lo, hi, default) in checks {
            self.f32(&format!("{key}.{name}"), value, lo, hi, default);
        }
        self.root(
            &format!("{key}.foot_gains"),
            &mut balance.foot_gains,
            d.foot_gains,
        );
    }

    fn sim(&mut self, key: &str, sim: &mut SimConfig) {
        let d = SimConfig::default();
        self.f32(
            &format!("{key}.body.total_mass_kg"),
            &mut sim.body.total_mass_kg,
            1.0,
            500.0,
            d.body.total_mass_kg,
        );
        self.f32(
            &format!("{key}.body.friction"),
            &mut sim.body.friction,
            0.0,
            10.0,
            d.body.friction,
        );
        self.f32(
            &format!("{key}.body.restitution"),
            &mut sim.body.restitution,
            0.0,
            1.0,
            d.body.restitution,
        );
        self.gains(&format!("{key}.weak"), &mut sim.weak, d.weak);
        self.gains(&format!("{key}.strong"), &mut sim.strong, d.strong);
        self.root(&format!("{key}.root"), &mut sim.root, d.root);
        if let (Some(pin), Some(default)) =
            (sim.foot_pinning.as_mut(), d.foot_pinning.or(Some(d.root)))
        {
            self.root(&format!("{key}.foot_pinning"), pin, default);
        }
        if let Some(balance) = sim.balance.as_mut() {
            self.balance(&format!("{key}.balance"), balance);
        }
        self.f32(
            &format!("{key}.tracking_gain_factor"),
            &mut sim.tracking_gain_factor,
            0.0,
            1.0e5,
            d.tracking_gain_factor,
        );
        self.f32(
            &format!("{key}.k_stiff"),
            &mut sim.k_stiff,
            K_STIFF_RANGE.0,
            K_STIFF_RANGE.1,
            d.k_stiff,
        );
        self.f32(
            &format!("{key}.switch_blend_s"),
            &mut sim.switch_blend_s,
            0.0,
            10.0,
            d.switch_blend_s,
        );
    }

    fn avatar(&mut self, key: &str, avatar: &mut AvatarSettings) {
        self.sim(&format!("{key}.sim"), &mut avatar.sim);
    }
}

/// `settings` with every number in its range, and a notice for each value that was
/// clamped or reset.
///
/// # Example
/// ```
/// let mut settings = pliant_app::settings::Settings::default();
/// settings.api.max_count = u32::MAX;
/// let (settings, notices) = pliant_app::settings::validated(settings);
/// assert_eq!(settings.api.max_count, 1000);
/// assert!(notices[0].contains("api.max_count"));
/// ```
#[must_use]
pub fn validated(mut settings: Settings) -> (Settings, Vec<String>) {
    let mut c = Checker {
        notices: Vec::new(),
    };
    let d = Settings::default();
    c.f32(
        "sim_rate_hz",
        &mut settings.sim_rate_hz,
        30.0,
        1000.0,
        d.sim_rate_hz,
    );
    c.int("gifts.count", &mut settings.gifts.count, 1, 1000);
    c.f32(
        "gifts.interval_s",
        &mut settings.gifts.interval_s,
        0.0,
        60.0,
        d.gifts.interval_s,
    );
    c.f32(
        "gifts.cooldown_s",
        &mut settings.gifts.cooldown_s,
        0.0,
        3600.0,
        d.gifts.cooldown_s,
    );
    c.int("gifts.object_cap", &mut settings.gifts.object_cap, 1, 1000);
    c.int("stream.width", &mut settings.stream.width, 16, 8192);
    c.int("stream.height", &mut settings.stream.height, 16, 8192);
    // User items are range-checked when added to the catalogue (an error notice each).
    c.api(&mut settings.api);
    c.avatar("avatar", &mut settings.avatar);
    if let Some(second) = settings.second_avatar.as_mut() {
        c.avatar("second_avatar", second);
    }
    (settings, c.notices)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_need_no_change_and_absurd_values_are_clamped() {
        let (_, notices) = validated(Settings::default());
        assert!(notices.is_empty(), "{notices:?}");
        let mut s = Settings::default();
        s.api.max_count = u32::MAX;
        s.gifts.object_cap = u32::MAX;
        s.api.max_body_bytes = usize::MAX;
        s.sim_rate_hz = f32::NAN;
        s.avatar.sim.k_stiff = 1e30;
        s.api.request_rate.per_second = f32::INFINITY;
        let (s, notices) = validated(s);
        assert_eq!(s.api.max_count, 1000);
        assert_eq!(s.gifts.object_cap, 1000);
        assert_eq!(s.api.max_body_bytes, 1 << 20);
        assert_eq!(s.sim_rate_hz, Settings::default().sim_rate_hz);
        assert_eq!(s.avatar.sim.k_stiff, 9.0);
        assert_eq!(notices.len(), 6, "{notices:?}");
    }

    #[test]
    fn bad_balance_values_are_clamped_or_reset_and_named() {
        let mut s = Settings::default();
        let balance = s.avatar.sim.balance.as_mut().expect("on by default");
        balance.trigger_m = f32::NAN;
        balance.swing_s = 0.0;
        balance.root_frequency = 1e9;
        balance.lift = -1.0;
        balance.foot_gains.linear_p = f32::INFINITY;
        let (s, notices) = validated(s);
        let d = Balance::default();
        let balance = s.avatar.sim.balance.expect("kept on");
        assert_eq!(
            balance.trigger_m, d.trigger_m,
            "NaN falls back to the default"
        );
        assert_eq!(balance.swing_s, 0.05);
        assert_eq!(balance.root_frequency, 50.0);
        assert_eq!(balance.lift, 0.0);
        assert_eq!(balance.foot_gains.linear_p, d.foot_gains.linear_p);
        assert_eq!(
            (balance.step_threshold, balance.settle_m),
            (d.step_threshold, d.settle_m)
        );
        assert_eq!(notices.len(), 5, "{notices:?}");
        for key in [
            "trigger_m",
            "swing_s",
            "root_frequency",
            "lift",
            "foot_gains.linear_p",
        ] {
            let key = format!("avatar.sim.balance.{key}");
            assert!(
                notices.iter().any(|n| n.contains(&key)),
                "{key}: {notices:?}"
            );
        }
        // Off stays off; a partial table in the file fills in the rest.
        let mut off = Settings::default();
        off.avatar.sim.balance = None;
        let (off, notices) = validated(off);
        assert!(off.avatar.sim.balance.is_none() && notices.is_empty());
        let sim: SimConfig =
            toml::from_str("[balance]\nswing_s = 99.0\n").expect("a partial balance parses");
        let mut s = Settings::default();
        s.avatar.sim = sim;
        let (s, notices) = validated(s);
        let balance = s.avatar.sim.balance.expect("on");
        assert_eq!((balance.swing_s, balance.trigger_m), (2.0, d.trigger_m));
        assert_eq!(notices.len(), 1, "{notices:?}");
    }
}
