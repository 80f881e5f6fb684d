//! Facial expressions of one avatar: automatic blinking, blendshapes from VMC
//! (`/VMC/Ext/Blend/*`), expressions held by hotkeys, and shut eyes for a moment after a
//! hit on the head (KBonk's `closeEyes`). Weights are by VRM 1.0 name; the renderer ignores
//! names the model lacks.

use std::collections::{BTreeMap, BTreeSet};

use crate::api::ActiveExpression;

/// Seconds one blink takes (closing and opening).
const BLINK_S: f64 = 0.15;
/// Shortest and longest pause between automatic blinks.
const BLINK_GAP_S: (f64, f64) = (2.0, 6.0);
/// How long the eyes stay shut after a hit on the head.
const HIT_SHUT_S: f64 = 0.35;

/// VRM 0.x blend-shape names (as VMC performers send them) → VRM 1.0 names.
const VRM0_NAMES: [(&str, &str); 12] = [
    ("a", "aa"),
    ("i", "ih"),
    ("u", "ou"),
    ("e", "ee"),
    ("o", "oh"),
    ("joy", "happy"),
    ("sorrow", "sad"),
    ("fun", "relaxed"),
    ("blink_l", "blinkLeft"),
    ("blink_r", "blinkRight"),
    ("lookup", "lookUp"),
    ("lookdown", "lookDown"),
];

/// The VRM 1.0 name of a blendshape name a VMC performer sent.
pub(crate) fn vrm1_name(name: &str) -> String {
    if let Some(preset) = pliant_avatar::expression::preset_name(name) {
        return preset.to_owned();
    }
    VRM0_NAMES
        .iter()
        .find(|(v0, _)| v0.eq_ignore_ascii_case(name))
        .map_or_else(|| name.to_owned(), |(_, v1)| (*v1).to_owned())
}

/// One avatar's expression state.
#[derive(Debug)]
pub(crate) struct Expressions {
    /// Whether the avatar blinks by itself.
    pub auto_blink: bool,
    next_blink_s: f64,
    blink_started_s: Option<f64>,
    held: BTreeSet<String>,
    shut_until_s: f64,
    from_input: BTreeMap<String, f32>,
    /// The expression set through the API: name, weight, and when it goes back.
    ordered: Option<(String, f32, Option<f64>)>,
    /// What [`Expressions::weights`] gave last, for readers that must not advance the
    /// blink (the VMC sender).
    last: Vec<(String, f32)>,
    rng: fastrand::Rng,
}

impl Expressions {
    /// A state that blinks (or not) from `now_s` on.
    pub(crate) fn new(auto_blink: bool, now_s: f64, seed: u64) -> Self {
        let mut rng = fastrand::Rng::with_seed(seed);
        let next_blink_s = now_s + rng.f64() * BLINK_GAP_S.1;
        Expressions {
            auto_blink,
            next_blink_s,
            blink_started_s: None,
            held: BTreeSet::new(),
            shut_until_s: 0.0,
            from_input: BTreeMap::new(),
            ordered: None,
            last: Vec::new(),
            rng,
        }
    }

    /// Toggles an expression held by a hotkey.
    pub(crate) fn toggle(&mut self, name: &str) {
        let name = vrm1_name(name);
        if !self.held.remove(&name) {
            self.held.insert(name);
        }
    }

    /// Shows `name` at `weight` (0 takes the ordered expression away), for `hold_s` from
    /// `now_s` or until the next order; replaces the one ordered before.
    pub(crate) fn order(&mut self, name: &str, weight: f32, hold_s: Option<f32>, now_s: f64) {
        self.ordered = (weight > 0.0).then(|| {
            let until_s = hold_s.map(|h| now_s + f64::from(h));
            (name.to_owned(), weight.clamp(0.0, 1.0), until_s)
        });
    }

    /// The ordered expression showing at `now_s`, if any.
    pub(crate) fn ordered(&self, now_s: f64) -> Option<ActiveExpression> {
        let (name, weight, until_s) = self.ordered.as_ref()?;
        let left_s = until_s.map(|until| (until - now_s) as f32);
        if left_s.is_some_and(|left| left <= 0.0) {
            return None;
        }
        Some(ActiveExpression {
            name: name.clone(),
            weight: *weight,
            left_s,
        })
    }

    /// Shuts the eyes for a moment (a hit on the head).
    pub(crate) fn flinch(&mut self, now_s: f64) {
        self.shut_until_s = now_s + HIT_SHUT_S;
    }

    /// Takes the blendshapes of the newest input frame.
    pub(crate) fn set_input(&mut self, blendshapes: &BTreeMap<String, f32>) {
        self.from_input.clear();
        for (name, weight) in blendshapes {
            if weight.is_finite() {
                self.from_input
                    .insert(vrm1_name(name), weight.clamp(0.0, 1.0));
            }
        }
    }

    /// The weights at `now_s`.
    pub(crate) fn weights(&mut self, now_s: f64) -> Vec<(String, f32)> {
        let mut weights: BTreeMap<String, f32> = self.from_input.clone();
        for name in &self.held {
            weights.insert(name.clone(), 1.0);
        }
        if let Some(ordered) = self.ordered(now_s) {
            let entry = weights.entry(ordered.name).or_insert(0.0);
            *entry = entry.max(ordered.weight);
        } else {
            self.ordered = None;
        }
        let blink = if now_s < self.shut_until_s {
            1.0
        } else {
            self.auto_blink_weight(now_s)
        };
        if blink > 0.0 {
            let entry = weights.entry("blink".to_owned()).or_insert(0.0);
            *entry = entry.max(blink);
        }
        self.last = weights.into_iter().collect();
        self.last.clone()
    }

    /// The weights [`Expressions::weights`] gave last (empty before the first call).
    pub(crate) fn last_weights(&self) -> &[(String, f32)] {
        &self.last
    }

    fn auto_blink_weight(&mut self, now_s: f64) -> f32 {
        if !self.auto_blink {
            self.blink_started_s = None;
            return 0.0;
        }
        if self.blink_started_s.is_none() && now_s >= self.next_blink_s {
            self.blink_started_s = Some(now_s);
            let (lo, hi) = BLINK_GAP_S;
            self.next_blink_s = now_s + lo + self.rng.f64() * (hi - lo);
        }
        let Some(started) = self.blink_started_s else {
            return 0.0;
        };
        let t = (now_s - started) / BLINK_S;
        if !(0.0..1.0).contains(&t) {
            self.blink_started_s = None;
            return 0.0;
        }
        // Triangle: shut at the middle of the blink.
        (1.0 - (2.0 * t - 1.0).abs()) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weight(weights: &[(String, f32)], name: &str) -> f32 {
        weights
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0.0, |(_, w)| *w)
    }

    #[test]
    fn auto_blink_closes_the_eyes_now_and_then() {
        let mut e = Expressions::new(true, 0.0, 7);
        let mut shut = 0;
        let mut t = 0.0;
        while t < 20.0 {
            if weight(&e.weights(t), "blink") > 0.5 {
                shut += 1;
            }
            t += 1.0 / 120.0;
        }
        // 20 s with a blink every 2..6 s: at least 3 blinks, each over half shut for ~5 frames.
        assert!(shut >= 3, "only {shut} shut frames");
        let mut off = Expressions::new(false, 0.0, 7);
        assert!((0..2400).all(|i| weight(&off.weights(f64::from(i) / 120.0), "blink") == 0.0));
    }

    #[test]
    fn hotkeys_input_and_hits_combine() {
        let mut e = Expressions::new(false, 0.0, 1);
        e.toggle("happy");
        let input = BTreeMap::from([("A".to_owned(), 0.5), ("Joy".to_owned(), 2.0)]);
        e.set_input(&input);
        let w = e.weights(1.0);
        assert_eq!(weight(&w, "happy"), 1.0);
        assert_eq!(weight(&w, "aa"), 0.5);
        e.toggle("happy");
        e.set_input(&BTreeMap::new());
        assert_eq!(weight(&e.weights(1.0), "happy"), 0.0);
        e.flinch(2.0);
        assert_eq!(weight(&e.weights(2.1), "blink"), 1.0);
        assert_eq!(weight(&e.weights(3.0), "blink"), 0.0);
        assert_eq!(vrm1_name("BLINKLEFT"), "blinkLeft");
        assert_eq!(vrm1_name("Blink_R"), "blinkRight");
        assert_eq!(vrm1_name("MyCustom"), "MyCustom");
    }

    #[test]
    fn an_ordered_expression_goes_back_after_its_hold() {
        let mut e = Expressions::new(false, 0.0, 1);
        e.order("MyWink", 0.5, Some(2.0), 1.0);
        assert_eq!(weight(&e.weights(2.5), "MyWink"), 0.5);
        assert_eq!(e.ordered(2.5).and_then(|o| o.left_s), Some(0.5));
        assert_eq!(weight(&e.weights(3.1), "MyWink"), 0.0);
        assert!(e.ordered(3.1).is_none());
        e.order("happy", 1.0, None, 4.0);
        assert_eq!(weight(&e.weights(100.0), "happy"), 1.0);
        e.order("happy", 0.0, None, 101.0);
        assert_eq!(weight(&e.weights(101.0), "happy"), 0.0);
    }
}
