//! Expression weights as VMC blendshapes: `/VMC/Ext/Blend/Val name weight` under the VRM
//! 0.x preset names receivers know, then one `/VMC/Ext/Blend/Apply`.
//!
//! Every preset is sent every frame (0 when not showing), and a custom name keeps being
//! sent as 0 for one frame after it stops, because a receiver holds the last value it got.

use std::collections::{BTreeMap, BTreeSet};

use rosc::{OscMessage, OscType};

/// The VRM 0.x preset names, in the order sent, each with its VRM 1.0 name.
pub const PRESETS: [(&str, &str); 18] = [
    ("Neutral", "neutral"),
    ("A", "aa"),
    ("I", "ih"),
    ("U", "ou"),
    ("E", "ee"),
    ("O", "oh"),
    ("Blink", "blink"),
    ("Blink_L", "blinkLeft"),
    ("Blink_R", "blinkRight"),
    ("Joy", "happy"),
    ("Angry", "angry"),
    ("Sorrow", "sad"),
    ("Fun", "relaxed"),
    ("Surprised", "surprised"),
    ("LookUp", "lookUp"),
    ("LookDown", "lookDown"),
    ("LookLeft", "lookLeft"),
    ("LookRight", "lookRight"),
];

/// Longest blendshape name sent, in bytes: a longer custom name is left out, so one
/// message always fits a datagram.
pub const MAX_BLEND_NAME: usize = 256;

/// Most custom names sent in one frame (and remembered to send as 0 once they stop).
pub const MAX_CUSTOM_NAMES: usize = 64;

/// The OSC address of one blendshape value.
pub const BLEND_VAL: &str = "/VMC/Ext/Blend/Val";

/// The OSC address that makes the values sent before it take effect.
pub const BLEND_APPLY: &str = "/VMC/Ext/Blend/Apply";

/// The name a receiver knows an expression by: the VRM 0.x preset for a VRM 1.0 (or 0.x)
/// preset name in any case, a custom name as it is.
pub fn vmc_blend_name(name: &str) -> &str {
    PRESETS
        .iter()
        .find(|(v0, v1)| v0.eq_ignore_ascii_case(name) || v1.eq_ignore_ascii_case(name))
        .map_or(name, |(v0, _)| v0)
}

/// The blendshape part of the frames sent to one receiver.
#[derive(Clone, Debug, Default)]
pub struct BlendOut {
    /// Custom names sent in the last frame.
    custom_sent: BTreeSet<String>,
}

impl BlendOut {
    /// The messages for this frame's weights (VRM 1.0 or custom names, any order): one
    /// `Blend/Val` per preset, per custom name showing or shown last frame, then `Apply`.
    /// Weights are clamped to 0..1; non-finite ones count as 0.
    pub fn messages(&mut self, weights: &[(String, f32)]) -> Vec<OscMessage> {
        let mut presets = [0.0_f32; PRESETS.len()];
        let mut custom: BTreeMap<&str, f32> = BTreeMap::new();
        for (name, weight) in weights {
            let weight = if weight.is_finite() {
                weight.clamp(0.0, 1.0)
            } else {
                0.0
            };
            let sent = vmc_blend_name(name);
            if let Some(i) = PRESETS.iter().position(|(v0, _)| *v0 == sent) {
                presets[i] = presets[i].max(weight);
            } else if !sent.is_empty() && sent.len() <= MAX_BLEND_NAME {
                let entry = custom.entry(sent).or_insert(0.0);
                *entry = entry.max(weight);
            }
        }
        for gone in &self.custom_sent {
            custom.entry(gone.as_str()).or_insert(0.0);
        }
        let custom: Vec<(&str, f32)> = custom.into_iter().take(MAX_CUSTOM_NAMES).collect();
        let mut messages: Vec<OscMessage> = PRESETS
            .iter()
            .zip(presets)
            .map(|((name, _), weight)| value(name, weight))
            .chain(custom.iter().map(|(name, weight)| value(name, *weight)))
            .collect();
        messages.push(OscMessage {
            addr: BLEND_APPLY.into(),
            args: Vec::new(),
        });
        self.custom_sent = custom
            .iter()
            .filter(|(_, weight)| *weight > 0.0)
            .map(|(name, _)| (*name).to_owned())
            .collect();
        messages
    }
}

fn value(name: &str, weight: f32) -> OscMessage {
    OscMessage {
        addr: BLEND_VAL.into(),
        args: vec![OscType::String(name.to_owned()), OscType::Float(weight)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sent(messages: &[OscMessage]) -> Vec<(String, f32)> {
        messages
            .iter()
            .filter_map(|m| match m.args.as_slice() {
                [OscType::String(n), OscType::Float(w)] => Some((n.clone(), *w)),
                _ => None,
            })
            .collect()
    }

    fn weight_of(messages: &[OscMessage], name: &str) -> Option<f32> {
        sent(messages)
            .into_iter()
            .find(|(n, _)| n == name)
            .map(|(_, w)| w)
    }

    #[test]
    fn vrm1_names_become_vrm0_presets_and_custom_names_stay() {
        assert_eq!(vmc_blend_name("happy"), "Joy");
        assert_eq!(vmc_blend_name("blinkLeft"), "Blink_L");
        assert_eq!(vmc_blend_name("BLINKRIGHT"), "Blink_R");
        assert_eq!(vmc_blend_name("relaxed"), "Fun");
        assert_eq!(vmc_blend_name("sorrow"), "Sorrow");
        assert_eq!(vmc_blend_name("surprised"), "Surprised");
        assert_eq!(vmc_blend_name("MyWink"), "MyWink");
    }

    #[test]
    fn every_preset_is_sent_then_apply_and_stopped_names_go_to_zero() {
        let mut out = BlendOut::default();
        let first = out.messages(&[
            ("happy".into(), 0.75),
            ("aa".into(), 2.0),
            ("blink".into(), f32::NAN),
            ("MyWink".into(), 0.5),
            ("x".repeat(MAX_BLEND_NAME + 1), 1.0),
        ]);
        assert_eq!(first.len(), PRESETS.len() + 1 + 1);
        assert_eq!(first.last().map(|m| m.addr.as_str()), Some(BLEND_APPLY));
        assert_eq!(weight_of(&first, "Joy"), Some(0.75));
        assert_eq!(weight_of(&first, "A"), Some(1.0));
        assert_eq!(weight_of(&first, "Blink"), Some(0.0));
        assert_eq!(weight_of(&first, "Neutral"), Some(0.0));
        assert_eq!(weight_of(&first, "MyWink"), Some(0.5));
        let second = out.messages(&[]);
        assert_eq!(weight_of(&second, "MyWink"), Some(0.0), "zeroed once");
        assert_eq!(weight_of(&second, "Joy"), Some(0.0));
        let third = out.messages(&[]);
        assert_eq!(weight_of(&third, "MyWink"), None, "then forgotten");
        assert_eq!(third.len(), PRESETS.len() + 1);
    }
}
