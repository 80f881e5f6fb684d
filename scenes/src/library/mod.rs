//! The paper's §4.2 scenes as scripts: two avatars facing each other 0.6–0.9 m apart, the
//! partner's (and the subject's) head and hand paths built from their skeletons, so every
//! scene fits any avatar. All distances below are for the 1.6 m mannequin and scale with
//! each avatar's height.

mod falling_objects;
mod joined_hands;
mod push_away;
mod stage;
mod strikes;

use pliant_avatar::Skeleton;
use serde::{Deserialize, Serialize};

use crate::script::SceneScript;
use joined_hands::JoinedHands;

/// The scenes of the paper's §4.2 that the library plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneId {
    /// 1. High five: the subject's right and the partner's left palm meet; both move.
    HighFive,
    /// 2. Weak slap on the subject's left cheek (subject k_stiff 1 and 9).
    SlapWeak,
    /// 3. Strong slap, the same path 2.5× faster (subject k_stiff 1 and 9).
    SlapStrong,
    /// 4. Handshake: right hands joined by the paper's spring; the partner shakes, the
    ///    subject's hand is dragged along.
    Handshake,
    /// 5. Pulling by the hand: joined right hands, both pull back; the braced subject
    ///    (k_stiff 9) against the relaxed partner (k_stiff 1).
    Pull,
    /// 6. A weak punch into the subject's chest.
    Punch,
    /// 7. Brushing away a stroking hand: the partner strokes the subject's arm, the
    ///    subject brushes it off; the partner's k_stiff mirrors the subject's and the
    ///    stiffer one wins.
    BrushAway,
    /// 8. Refusing a hug: the partner steps in and wraps its arms round the subject, the
    ///    braced subject pushes it away by the chest (several contacts; the pushed feet
    ///    slide).
    Hug,
    /// 9. Falling objects on the subject's head: a 1 kg ball, a 3 kg cube, the 10 kg
    ///    weight, then k_stiff raised to 9 and the weight again.
    FallingObjects,
}

impl SceneId {
    /// Every scene, in the paper's order.
    pub const ALL: [SceneId; 9] = [
        SceneId::HighFive,
        SceneId::SlapWeak,
        SceneId::SlapStrong,
        SceneId::Handshake,
        SceneId::Pull,
        SceneId::Punch,
        SceneId::BrushAway,
        SceneId::Hug,
        SceneId::FallingObjects,
    ];

    /// The command-line name (`high-five`).
    pub const fn name(self) -> &'static str {
        match self {
            SceneId::HighFive => "high-five",
            SceneId::SlapWeak => "slap-weak",
            SceneId::SlapStrong => "slap-strong",
            SceneId::Handshake => "handshake",
            SceneId::Pull => "pull",
            SceneId::Punch => "punch",
            SceneId::BrushAway => "brush-away",
            SceneId::Hug => "hug",
            SceneId::FallingObjects => "falling-objects",
        }
    }

    /// A title for menus.
    pub const fn title(self) -> &'static str {
        match self {
            SceneId::HighFive => "High five",
            SceneId::SlapWeak => "Weak slap",
            SceneId::SlapStrong => "Strong slap",
            SceneId::Handshake => "Handshake",
            SceneId::Pull => "Pulling by the hand",
            SceneId::Punch => "Punch (weak)",
            SceneId::BrushAway => "Brushing away a stroking hand",
            SceneId::Hug => "Refusing a hug",
            SceneId::FallingObjects => "Falling objects",
        }
    }

    /// Parses a command-line name (case-insensitive).
    ///
    /// # Example
    /// ```
    /// use pliant_scenes::SceneId;
    /// assert_eq!(SceneId::parse("handshake"), Some(SceneId::Handshake));
    /// assert_eq!(SceneId::parse("Hug"), Some(SceneId::Hug));
    /// assert_eq!(SceneId::parse("wave"), None);
    /// ```
    pub fn parse(name: &str) -> Option<SceneId> {
        Self::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name))
    }

    /// The subject k_stiff values the headless run plays this scene with (the slaps are
    /// played relaxed and braced, the brush-away braced against relaxed and the reverse).
    pub fn subject_k_stiffs(self) -> &'static [f32] {
        match self {
            SceneId::SlapWeak | SceneId::SlapStrong | SceneId::BrushAway => &[1.0, 9.0],
            SceneId::Pull | SceneId::Hug => &[9.0],
            _ => &[1.0],
        }
    }

    /// The scene's script for these two avatars with the subject at `subject_k_stiff`.
    pub fn script(
        self,
        subject: &Skeleton,
        partner: &Skeleton,
        subject_k_stiff: f32,
    ) -> SceneScript {
        let mut script = match self {
            SceneId::HighFive => strikes::high_five(subject, partner),
            SceneId::SlapWeak => strikes::slap(subject, partner, 1.0),
            SceneId::SlapStrong => strikes::slap(subject, partner, 2.5),
            SceneId::Handshake => joined_hands::joined_hands(subject, partner, JoinedHands::Shake),
            SceneId::Pull => joined_hands::joined_hands(subject, partner, JoinedHands::Pull),
            SceneId::Punch => strikes::punch(subject, partner),
            SceneId::BrushAway => push_away::brush_away(subject, partner),
            SceneId::Hug => push_away::hug(subject, partner),
            SceneId::FallingObjects => falling_objects::falling_objects(subject, partner),
        };
        script.actors[0].k_stiff = subject_k_stiff;
        if self == SceneId::BrushAway {
            // Braced against relaxed and the reverse: the stiffer one should win.
            script.actors[1].k_stiff = 10.0 - subject_k_stiff.clamp(1.0, 9.0);
        }
        script.label = if self.subject_k_stiffs().len() > 1 {
            format!("{}-k{}", self.name(), subject_k_stiff).replace('.', "p")
        } else {
            self.name().to_string()
        };
        script
    }

    /// Every variant the headless run plays (one per [`subject_k_stiffs`](Self::subject_k_stiffs)).
    pub fn scripts(self, subject: &Skeleton, partner: &Skeleton) -> Vec<SceneScript> {
        self.subject_k_stiffs()
            .iter()
            .map(|&k| self.script(subject, partner, k))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn every_scene_builds_finite_targets_in_time_order() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        for id in SceneId::ALL {
            assert_eq!(SceneId::parse(id.name()), Some(id));
            for script in id.scripts(&skeleton, &skeleton) {
                assert!(script.duration_s > 2.0);
                assert!(!script.probes.is_empty(), "{}", script.label);
                assert!(script.events.windows(2).all(|w| w[0].at_s <= w[1].at_s));
                for actor in &script.actors {
                    for path in [&actor.head, &actor.left_hand, &actor.right_hand] {
                        assert!(path.keys.windows(2).all(|w| w[0].at_s <= w[1].at_s));
                    }
                    for i in 0..=100 {
                        let t = script.duration_s * f64::from(i) / 100.0;
                        let targets = actor.targets_at(t);
                        for p in [targets.head, targets.left_hand, targets.right_hand] {
                            assert!(p.translation.is_finite() && p.rotation.is_finite());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_partner_faces_the_subject_and_slap_variants_differ_in_k_stiff() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let scripts = SceneId::SlapWeak.scripts(&skeleton, &skeleton);
        assert_eq!(scripts.len(), 2);
        assert_eq!(scripts[0].actors[0].k_stiff, 1.0);
        assert_eq!(scripts[1].actors[0].k_stiff, 9.0);
        assert_ne!(scripts[0].label, scripts[1].label);
        let partner = &scripts[0].actors[1];
        let facing = partner.world_from_actor.rotation * Vec3::Z;
        assert!(facing.z < -0.99, "{facing:?}");
        assert!(partner.world_from_actor.translation.z > 0.5);
    }
}
