//! Skin weights as smooth functions of where a vertex is: bones of a chain hand over to
//! each other with a smoothstep a few centimetres wide around each joint, so bends fold
//! softly instead of tearing.

/// `(joint, weight)` pairs before they are packed into the 4 glTF slots.
pub(crate) type Influences = Vec<(u8, f64)>;

/// The classic smoothstep: 0 below `edge0`, 1 above `edge1`, a cubic in between.
pub(crate) fn smoothstep(edge0: f64, edge1: f64, x: f64) -> f64 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Weights along a chain: `joints[0]` owns everything before `boundaries[0]`, `joints[k]`
/// the span between `boundaries[k-1]` and `boundaries[k]`, the last joint the rest; each
/// handover is a smoothstep `half_width` either side of its boundary.
pub(crate) fn chain(along: f64, joints: &[u8], boundaries: &[f64], half_width: f64) -> Influences {
    // t[k] = how far the vertex has passed boundary k; weights are differences of these.
    let passed: Vec<f64> = boundaries
        .iter()
        .map(|&b| smoothstep(b - half_width, b + half_width, along))
        .collect();
    joints
        .iter()
        .enumerate()
        .map(|(k, &joint)| {
            let entered = if k == 0 {
                1.0
            } else {
                passed.get(k - 1).copied().unwrap_or(0.0)
            };
            let left = passed.get(k).copied().unwrap_or(0.0);
            (joint, (entered - left).max(0.0))
        })
        .filter(|&(_, w)| w > 0.0)
        .collect()
}

/// Gives `fraction` of the vertex to `joint`, scaling the others down.
pub(crate) fn blend_in(mut influences: Influences, joint: u8, fraction: f64) -> Influences {
    let fraction = fraction.clamp(0.0, 1.0);
    if fraction <= 0.0 {
        return influences;
    }
    for (_, w) in &mut influences {
        *w *= 1.0 - fraction;
    }
    influences.push((joint, fraction));
    influences
}

/// Packs influences into glTF's 4 slots: merges duplicates, keeps the 4 heaviest (ties by
/// joint index, so the result is deterministic) and normalizes so the `f32` weights sum to
/// 1 (the heaviest absorbs the rounding).
pub(crate) fn pack(influences: &[(u8, f64)], fallback: u8) -> ([u8; 4], [f32; 4]) {
    let mut merged: Vec<(u8, f64)> = Vec::with_capacity(influences.len());
    for &(joint, w) in influences {
        if w.is_nan() || w <= 0.0 {
            continue;
        }
        match merged.iter_mut().find(|(j, _)| *j == joint) {
            Some((_, sum)) => *sum += w,
            None => merged.push((joint, w)),
        }
    }
    merged.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    merged.truncate(4);
    let total: f64 = merged.iter().map(|&(_, w)| w).sum();
    if merged.is_empty() || total <= 0.0 {
        return ([fallback, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]);
    }
    let mut joints = [0u8; 4];
    let mut weights = [0.0f32; 4];
    for (slot, &(joint, w)) in merged.iter().enumerate() {
        joints[slot] = joint;
        weights[slot] = (w / total) as f32;
    }
    weights[0] = 1.0 - weights[1..].iter().sum::<f32>();
    (joints, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_hands_over_smoothly_and_sums_to_one() {
        let joints = [1, 2, 3];
        let boundaries = [0.2, 0.5];
        for i in 0..=100 {
            let s = i as f64 * 0.01;
            let w = chain(s, &joints, &boundaries, 0.04);
            let total: f64 = w.iter().map(|p| p.1).sum();
            assert!((total - 1.0).abs() < 1e-12, "{s}: {w:?}");
            assert!(w.len() <= 2);
        }
        assert_eq!(chain(0.0, &joints, &boundaries, 0.04), vec![(1, 1.0)]);
        assert_eq!(chain(0.35, &joints, &boundaries, 0.04), vec![(2, 1.0)]);
        assert_eq!(chain(0.9, &joints, &boundaries, 0.04), vec![(3, 1.0)]);
        let mid = chain(0.2, &joints, &boundaries, 0.04);
        assert!((mid[0].1 - 0.5).abs() < 1e-12 && (mid[1].1 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn pack_keeps_four_heaviest_and_normalizes() {
        let (j, w) = pack(
            &[(5, 0.1), (2, 0.4), (7, 0.2), (2, 0.1), (9, 0.05), (1, 0.15)],
            0,
        );
        assert_eq!(j, [2, 7, 1, 5]);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(w[0] > w[1] && w[1] > w[2] && w[2] > w[3]);
        assert_eq!(pack(&[], 4), ([4, 0, 0, 0], [1.0, 0.0, 0.0, 0.0]));
    }
}
