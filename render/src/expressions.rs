//! Expression weights to morph-target weights: VRM expressions bind morph targets of
//! nodes; `isBinary` rounds at 0.5; `overrideBlink/LookAt/Mouth` block or scale down the
//! blink (`blink*`), look (`look*`) and mouth (`aa ih ou ee oh`) groups while the overriding
//! expression is on.

use pliant_avatar::Expression;
use pliant_avatar::expression::ExpressionOverride;

use crate::model::GpuInstance;

const BLINK: [&str; 3] = ["blink", "blinkleft", "blinkright"];
const LOOK: [&str; 4] = ["lookup", "lookdown", "lookleft", "lookright"];
const MOUTH: [&str; 5] = ["aa", "ih", "ou", "ee", "oh"];

/// Fills `out[instance][target]` from named expression weights.
pub(crate) fn morph_weights(
    expressions: &[Expression],
    requested: &[(String, f32)],
    instances: &[GpuInstance],
    morph_counts: &[usize],
    out: &mut Vec<Vec<f32>>,
) {
    out.resize_with(instances.len(), Vec::new);
    for (weights, instance) in out.iter_mut().zip(instances) {
        weights.clear();
        weights.resize(morph_counts.get(instance.mesh).copied().unwrap_or(0), 0.0);
    }
    let active: Vec<(&Expression, f32)> = requested
        .iter()
        .filter_map(|(name, w)| {
            let e = expressions
                .iter()
                .find(|e| e.name.eq_ignore_ascii_case(name))?;
            let w = if w.is_finite() {
                w.clamp(0.0, 1.0)
            } else {
                0.0
            };
            let w = if e.is_binary {
                if w > 0.5 { 1.0 } else { 0.0 }
            } else {
                w
            };
            Some((e, w))
        })
        .collect();
    // How much each overridable group survives the other expressions' overrides.
    let group_scale = |group: &[&str], pick: fn(&Expression) -> ExpressionOverride| {
        active
            .iter()
            .filter(|(e, w)| *w > 0.0 && !group.contains(&e.name.to_ascii_lowercase().as_str()))
            .map(|(e, w)| match pick(e) {
                ExpressionOverride::None => 1.0,
                ExpressionOverride::Block => 0.0,
                ExpressionOverride::Blend => 1.0 - w,
            })
            .fold(1.0_f32, f32::min)
    };
    let blink = group_scale(&BLINK, |e| e.override_blink);
    let look = group_scale(&LOOK, |e| e.override_look_at);
    let mouth = group_scale(&MOUTH, |e| e.override_mouth);
    for (expression, weight) in active {
        let lower = expression.name.to_ascii_lowercase();
        let scale = if BLINK.contains(&lower.as_str()) {
            blink
        } else if LOOK.contains(&lower.as_str()) {
            look
        } else if MOUTH.contains(&lower.as_str()) {
            mouth
        } else {
            1.0
        };
        let w = weight * scale;
        if w <= 0.0 {
            continue;
        }
        for bind in &expression.morph_binds {
            for (i, instance) in instances.iter().enumerate() {
                if instance.node == bind.node
                    && let Some(slot) = out[i].get_mut(bind.morph_index)
                {
                    *slot = (*slot + w * bind.weight).min(1.0);
                }
            }
        }
    }
}
