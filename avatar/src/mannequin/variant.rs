//! How a generated mannequin differs from the default: size, head size, rest pose, rest
//! rotations and which optional bones it has. Physics, IK and render evaluations run on a
//! [`Variant::family`] of these instead of one avatar.

/// Nominal standing height of the default mannequin, metres; [`Variant::height_m`] is
/// relative to it.
pub const DEFAULT_HEIGHT_M: f32 = 1.6;

/// Where the arms are in the file's rest (bind) pose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum RestStyle {
    /// Arms straight out to the sides, as VRM 1.0 asks.
    #[default]
    TPose,
    /// Arms 45° down from the shoulders, as many exports from modelling tools are bound.
    APose,
}

/// How a generated mannequin differs from the default (see [`super::generate_vrm`]).
///
/// Options combine freely. Build one from [`Variant::default_avatar`] with the `with_*`
/// methods; fields are public to read. Out-of-range numbers are clamped when the file is
/// generated (height 0.25–5 m, head scale 0.5–3, so every result stays a body the loader
/// accepts; a non-finite value means the default).
///
/// # Example
/// ```
/// use pliant_avatar::mannequin::{RestStyle, Variant, generate_vrm};
/// let chibi = Variant::default_avatar().with_height(0.9).with_head_scale(2.0);
/// assert_eq!(chibi.name(), "h090-head2x");
/// let bytes = generate_vrm(&chibi);
/// let avatar = pliant_avatar::Avatar::from_slice(&bytes).expect("a variant loads");
/// assert!(avatar.skeleton.height() < 1.2);
/// assert_eq!(Variant::default_avatar().with_rest(RestStyle::APose).name(), "apose");
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Variant {
    /// Nominal standing height with the default proportions, metres: the whole body is
    /// scaled uniformly by `height_m / 1.6` about the floor point between the feet. (The
    /// default's 1.6 m is its skeleton's height estimate; the hair tops out 3 % higher.) A
    /// larger head ([`Variant::head_scale`]) then stands taller than this.
    pub height_m: f32,
    /// Size of the head (skin, hair, face, ponytail and the neck-to-head bone) relative to the
    /// default, scaled about the neck joint so the head stays seated on the neck. 2 is a
    /// chibi/mascot head.
    pub head_scale: f32,
    /// The arms' rest pose: the node rest rotations hold it, the mesh is bound in it and the
    /// inverse bind matrices match.
    pub rest: RestStyle,
    /// Every joint node gets an arbitrary non-identity rest rotation, compensated in its
    /// children's translations and the inverse bind matrices, so the bind-pose shape is
    /// unchanged (as many VRM 1.0 exports are). VRM 1.0 humanoid normalization undoes it.
    pub rotated_rest: bool,
    /// Whether the optional humanoid bones (chest, upperChest, neck, shoulders, toes) exist.
    /// Without them only the 15 bones VRM 1.0 requires remain; the skin weights of a removed
    /// bone go to its nearest remaining ancestor.
    pub optional_bones: bool,
}

impl Default for Variant {
    fn default() -> Self {
        Self::default_avatar()
    }
}

impl Variant {
    /// The built-in default avatar: 1.6 m, default head, T-pose, identity rest rotations, all
    /// 22 bones. `generate_vrm(&Variant::default_avatar())` is [`super::DEFAULT_VRM`].
    pub fn default_avatar() -> Self {
        Self {
            height_m: DEFAULT_HEIGHT_M,
            head_scale: 1.0,
            rest: RestStyle::TPose,
            rotated_rest: false,
            optional_bones: true,
        }
    }

    /// This variant with another standing height (metres).
    #[must_use]
    pub fn with_height(mut self, height_m: f32) -> Self {
        self.height_m = height_m;
        self
    }

    /// This variant with another head size (1 = default).
    #[must_use]
    pub fn with_head_scale(mut self, head_scale: f32) -> Self {
        self.head_scale = head_scale;
        self
    }

    /// This variant with another rest pose.
    #[must_use]
    pub fn with_rest(mut self, rest: RestStyle) -> Self {
        self.rest = rest;
        self
    }

    /// This variant with or without non-identity rest rotations on every joint node.
    #[must_use]
    pub fn with_rotated_rest(mut self, rotated_rest: bool) -> Self {
        self.rotated_rest = rotated_rest;
        self
    }

    /// This variant with or without the optional humanoid bones.
    #[must_use]
    pub fn with_optional_bones(mut self, optional_bones: bool) -> Self {
        self.optional_bones = optional_bones;
        self
    }

    /// A short file-name-safe name: `default`, or the differences joined by `-` in a fixed
    /// order: `h090` (height in cm), `head2x`, `apose`, `rotated`, `required-bones`.
    pub fn name(&self) -> String {
        let mut parts = Vec::new();
        let height = self.height_scale() * f64::from(DEFAULT_HEIGHT_M);
        if self.height_scale() != 1.0 {
            parts.push(format!("h{:03}", (height * 100.0).round() as i64));
        }
        let head = self.head_factor();
        if head != 1.0 {
            let text = format!("{head:.2}");
            let text = text.trim_end_matches('0').trim_end_matches('.');
            parts.push(format!("head{}x", text.replace('.', "p")));
        }
        if self.rest == RestStyle::APose {
            parts.push("apose".to_owned());
        }
        if self.rotated_rest {
            parts.push("rotated".to_owned());
        }
        if !self.optional_bones {
            parts.push("required-bones".to_owned());
        }
        if parts.is_empty() {
            "default".to_owned()
        } else {
            parts.join("-")
        }
    }

    /// The standard test family, default first: heights 0.9 m and 2.0 m, a head twice as
    /// large, the A-pose, rotated rest frames, only the required bones, and two combinations
    /// (a 0.9 m chibi; A-pose with rotated rest frames and only the required bones).
    pub fn family() -> Vec<Variant> {
        let base = Self::default_avatar();
        vec![
            base.clone(),
            base.clone().with_height(0.9),
            base.clone().with_height(2.0),
            base.clone().with_head_scale(2.0),
            base.clone().with_rest(RestStyle::APose),
            base.clone().with_rotated_rest(true),
            base.clone().with_optional_bones(false),
            base.clone().with_height(0.9).with_head_scale(2.0),
            base.with_rest(RestStyle::APose)
                .with_rotated_rest(true)
                .with_optional_bones(false),
        ]
    }

    /// The uniform body scale, clamped; exactly 1 for the default height.
    pub(crate) fn height_scale(&self) -> f64 {
        if !self.height_m.is_finite() {
            return 1.0;
        }
        // Divided in f32 so the default height gives exactly 1.
        f64::from(self.height_m.clamp(0.25, 5.0) / DEFAULT_HEIGHT_M)
    }

    /// The head scale, clamped; exactly 1 for the default head.
    pub(crate) fn head_factor(&self) -> f64 {
        if !self.head_scale.is_finite() {
            return 1.0;
        }
        f64::from(self.head_scale.clamp(0.5, 3.0))
    }

    /// Whether the generated file is the default avatar's.
    pub(crate) fn is_default_shape(&self) -> bool {
        self.height_scale() == 1.0
            && self.head_factor() == 1.0
            && self.rest == RestStyle::TPose
            && !self.rotated_rest
            && self.optional_bones
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_names_are_unique_and_default_comes_first() {
        let family = Variant::family();
        assert_eq!(family[0], Variant::default_avatar());
        assert_eq!(family[0].name(), "default");
        let mut names: Vec<String> = family.iter().map(Variant::name).collect();
        assert_eq!(names[1], "h090");
        assert_eq!(names[3], "head2x");
        assert_eq!(names[8], "apose-rotated-required-bones");
        names.sort();
        names.dedup();
        assert_eq!(names.len(), family.len());
    }

    #[test]
    fn odd_numbers_are_clamped_or_ignored() {
        let v = Variant::default_avatar()
            .with_height(f32::NAN)
            .with_head_scale(1.5);
        assert_eq!(v.height_scale(), 1.0);
        assert_eq!(v.name(), "head1p5x");
        assert!(Variant::default_avatar().with_height(-3.0).height_scale() > 0.0);
        assert!(Variant::default_avatar().is_default_shape());
        assert!(
            !Variant::default_avatar()
                .with_height(1.7)
                .is_default_shape()
        );
    }
}
