//! How a performer's [`SimConfig`] is written to the settings file. TOML has no null: a
//! mechanism that is on by default (the balance, the load reflex) and switched off (`None`)
//! would be left out of the file and come back on at the next start. So an off mechanism is
//! written as `balance = false`; reading takes `false` as off, `true` as on with its
//! defaults, and a table as its values (missing ones filled in).

use pliant_sim::SimConfig;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The mechanisms whose default is on, by their key in [`SimConfig`].
const SWITCHED: [&str; 2] = ["balance", "load_reflex"];

/// `sim` with `key = false` beside it for each mechanism that is off.
#[derive(Serialize)]
struct Written<'a> {
    #[serde(flatten)]
    sim: &'a SimConfig,
    #[serde(skip_serializing_if = "Option::is_none")]
    balance: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    load_reflex: Option<bool>,
}

/// Writes `sim` with `false` for each mechanism that is off.
pub(super) fn serialize<S: Serializer>(sim: &SimConfig, serializer: S) -> Result<S::Ok, S::Error> {
    Written {
        sim,
        balance: sim.balance.is_none().then_some(false),
        load_reflex: sim.load_reflex.is_none().then_some(false),
    }
    .serialize(serializer)
}

/// Reads a [`SimConfig`] whose switched mechanisms may be `true` or `false`.
pub(super) fn deserialize<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<SimConfig, D::Error> {
    let mut table = toml::Table::deserialize(deserializer)?;
    let mut off = [false; SWITCHED.len()];
    for (off, key) in off.iter_mut().zip(SWITCHED) {
        if let Some(&toml::Value::Boolean(on)) = table.get(key) {
            *off = !on;
            table.remove(key);
        }
    }
    let mut sim: SimConfig = toml::Value::Table(table)
        .try_into()
        .map_err(serde::de::Error::custom)?;
    if off[0] {
        sim.balance = None;
    }
    if off[1] {
        sim.load_reflex = None;
    }
    Ok(sim)
}

#[cfg(test)]
mod tests {
    use pliant_sim::Balance;

    use crate::settings::Settings;

    #[test]
    fn a_mechanism_switched_off_stays_off_through_the_file() {
        let mut settings = Settings::default();
        settings.avatar.sim.balance = None;
        let text = toml::to_string_pretty(&settings).expect("writes");
        assert!(text.contains("balance = false"), "{text}");
        assert!(!text.contains("load_reflex = false"), "{text}");
        let back: Settings = toml::from_str(&text).expect("reads");
        assert_eq!(back, settings);
        assert!(back.avatar.sim.balance.is_none());
        assert!(back.avatar.sim.load_reflex.is_some());

        // On, the values are a table; `true` means the defaults; a partial table fills in.
        let on = toml::to_string_pretty(&Settings::default()).expect("writes");
        assert!(on.contains("[avatar.sim.balance]"), "{on}");
        // Numbers keep their short form (no f64 noise in the file).
        assert!(on.contains("trigger_m = 0.02\n"), "{on}");
        assert_eq!(
            toml::from_str::<Settings>(&on).expect("reads"),
            Settings::default()
        );
        let text = "[avatar.sim]\nbalance = true\nload_reflex = false\nk_stiff = 3.0\n";
        let back: Settings = toml::from_str(text).expect("reads");
        assert_eq!(back.avatar.sim.balance, Some(Balance::default()));
        assert!(back.avatar.sim.load_reflex.is_none());
        assert_eq!(back.avatar.sim.k_stiff, 3.0);
        let text = "[avatar.sim.balance]\nswing_s = 0.4\n";
        let back: Settings = toml::from_str(text).expect("reads");
        let balance = back.avatar.sim.balance.expect("on");
        assert_eq!(
            (balance.swing_s, balance.lift),
            (0.4, Balance::default().lift)
        );
        // A wrong type is an error, not a silent default.
        assert!(toml::from_str::<Settings>("[avatar.sim]\nbalance = 3\n").is_err());
        assert!(toml::from_str::<Settings>("[avatar.sim]\nk_stiff = \"stiff\"\n").is_err());
    }
}
