//! Calibration: the uniform scale that fits the avatar to the performer, from one sample of
//! the tracked points while the performer stands in a T-pose.
//!
//! Two measurements: the head joint's height above the floor and the wrist-to-wrist span.
//! Each gives a ratio to the avatar's rest value; the scale is their mean (or the one that
//! exists, if the other is unusable). Apply it with [`pliant_avatar::Skeleton::scaled`].

use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

/// One sample of the tracked points with the performer in a T-pose (same conventions as
/// [`crate::ThreePointTargets`]: joints, not devices).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TPoseSample {
    /// Head joint.
    pub head: RigidTransform,
    /// Left wrist joint.
    pub left_hand: RigidTransform,
    /// Right wrist joint.
    pub right_hand: RigidTransform,
    /// Height of the floor the performer stands on (metres).
    pub floor_height: f32,
}

/// Why a calibration sample was rejected.
#[derive(Debug, thiserror::Error, Clone, Copy, PartialEq)]
pub enum CalibrationError {
    /// The skeleton's own head height and wrist span are unusable (zero or not finite).
    #[error("the skeleton has no usable head height or wrist span")]
    DegenerateSkeleton,
    /// Neither the head height nor the arm span of the sample is usable (non-finite, or
    /// giving a scale outside 0.2..5).
    #[error(
        "the T-pose sample gives no plausible scale (head height {head_height} m, span {span} m)"
    )]
    ImplausibleSample {
        /// Measured head height above the floor.
        head_height: f32,
        /// Measured wrist-to-wrist span.
        span: f32,
    },
}

/// Scales outside this range are taken as a bad sample, not a performer.
const PLAUSIBLE_SCALE: std::ops::RangeInclusive<f32> = 0.2..=5.0;

/// The uniform scale to apply to `skeleton` so it matches the performer in `sample`.
///
/// # Example
/// ```
/// use glam::{Quat, Vec3};
/// use pliant_avatar::{RigidTransform, mannequin};
/// use pliant_ik::{TPoseSample, calibrate};
/// let skeleton = mannequin::skeleton();
/// // A performer exactly 10 % larger than the mannequin.
/// let at = |p: Vec3| RigidTransform::new(p * 1.1, Quat::IDENTITY);
/// let sample = TPoseSample {
///     head: at(Vec3::new(0.0, 1.45, 0.0)),
///     left_hand: at(Vec3::new(0.64, 1.33, 0.0)),
///     right_hand: at(Vec3::new(-0.64, 1.33, 0.0)),
///     floor_height: 0.0,
/// };
/// assert!((calibrate(&skeleton, &sample)? - 1.1).abs() < 1e-4);
/// # Ok::<(), pliant_ik::CalibrationError>(())
/// ```
pub fn calibrate(skeleton: &Skeleton, sample: &TPoseSample) -> Result<f32, CalibrationError> {
    let avatar_head = skeleton
        .rest_position(HumanoidBone::Head)
        .map(|p| p.y)
        .unwrap_or(0.0);
    let avatar_span = skeleton.wrist_span();
    let usable = |v: f32| v.is_finite() && v > 1e-3;
    if !usable(avatar_head) && !usable(avatar_span) {
        return Err(CalibrationError::DegenerateSkeleton);
    }
    let head_height = sample.head.translation.y - sample.floor_height;
    let span = (sample.left_hand.translation - sample.right_hand.translation).length();
    let ratio = |measured: f32, avatar: f32| {
        let r = measured / avatar;
        (usable(avatar) && r.is_finite() && PLAUSIBLE_SCALE.contains(&r)).then_some(r)
    };
    match (ratio(head_height, avatar_head), ratio(span, avatar_span)) {
        (Some(h), Some(s)) => Ok(0.5 * (h + s)),
        (Some(one), None) | (None, Some(one)) => Ok(one),
        (None, None) => Err(CalibrationError::ImplausibleSample { head_height, span }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    fn sample(head_y: f32, span: f32) -> TPoseSample {
        let at = |p: Vec3| RigidTransform::new(p, Quat::IDENTITY);
        TPoseSample {
            head: at(Vec3::new(0.3, head_y + 0.1, 2.0)),
            left_hand: at(Vec3::new(0.3 + span / 2.0, head_y, 2.0)),
            right_hand: at(Vec3::new(0.3 - span / 2.0, head_y, 2.0)),
            floor_height: 0.1,
        }
    }

    #[test]
    fn scale_averages_height_and_span() {
        let s = pliant_avatar::mannequin::skeleton();
        // Head 10 % higher, span 20 % wider than the mannequin (1.45 m, 1.28 m).
        let scale = calibrate(&s, &sample(1.45 * 1.1, 1.28 * 1.2)).unwrap();
        assert!((scale - 1.15).abs() < 1e-4, "{scale}");
    }

    #[test]
    fn one_bad_measurement_falls_back_to_the_other() {
        let s = pliant_avatar::mannequin::skeleton();
        let mut bad_hands = sample(1.45 * 0.9, 1.28);
        bad_hands.left_hand.translation = Vec3::NAN;
        assert!((calibrate(&s, &bad_hands).unwrap() - 0.9).abs() < 1e-4);
        let nonsense = sample(-3.0, 100.0);
        assert!(matches!(
            calibrate(&s, &nonsense),
            Err(CalibrationError::ImplausibleSample { .. })
        ));
    }
}
