//! Every tunable number of the simulation, in one serde struct whose `Default` is the paper's
//! values (§3.2–3.4) plus the mechanisms beyond it documented in `sim/README.md`
//! ([`SimConfig::paper`] turns those off).

use serde::{Deserialize, Serialize};

/// The four controllers the paper compares (§4); selectable per avatar at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Controller {
    /// The input pose is played kinematically: the avatar pushes objects, nothing moves it.
    Oneway,
    /// PD only, `P_ratio = 30`.
    PdWeak,
    /// PD only, `P_ratio = 2100`.
    PdStrong,
    /// The method: tracking-sim feedforward torque plus the weak PD.
    #[default]
    Pliant,
}

impl Controller {
    /// All four, in the paper's order.
    pub const ALL: [Controller; 4] = [
        Controller::Oneway,
        Controller::PdWeak,
        Controller::PdStrong,
        Controller::Pliant,
    ];

    /// The lower-kebab name used in configs and on the command line (`"pd-weak"`).
    pub const fn name(self) -> &'static str {
        match self {
            Controller::Oneway => "oneway",
            Controller::PdWeak => "pd-weak",
            Controller::PdStrong => "pd-strong",
            Controller::Pliant => "pliant",
        }
    }

    /// Parses a lower-kebab name (`"pliant"`); case-insensitive.
    pub fn from_name(name: &str) -> Option<Controller> {
        Self::ALL
            .into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name))
    }

    /// Whether this controller runs the tracking simulation.
    pub const fn uses_feedforward(self) -> bool {
        matches!(self, Controller::Pliant)
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Joint gain rule of eq. 5–6: `P_i = max(P_ratio · I_i, P_min)`, `D_i = 2·sqrt(P_i · I_i)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GainRule {
    /// `P_ratio` in 1/s² (stiffness per unit subtree inertia).
    pub p_ratio: f32,
    /// `P_min` in N·m/rad.
    pub p_min: f32,
}

/// Root (hips) PD on world position and orientation, eq. 2–3.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RootGains {
    /// `P_wf`, N/m.
    pub linear_p: f32,
    /// `D_wf`, N·s/m.
    pub linear_d: f32,
    /// `P_wt`, N·m/rad.
    pub angular_p: f32,
    /// `D_wt`, N·m·s/rad.
    pub angular_d: f32,
}

impl RootGains {
    /// All four gains multiplied by `factor`.
    pub fn scaled(self, factor: f32) -> Self {
        Self {
            linear_p: self.linear_p * factor,
            linear_d: self.linear_d * factor,
            angular_p: self.angular_p * factor,
            angular_d: self.angular_d * factor,
        }
    }
}

/// How the body model is built from an avatar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BodyConfig {
    /// Total mass of the simulated body, kg (paper: 50).
    pub total_mass_kg: f32,
    /// Friction coefficient of the avatar's colliders.
    pub friction: f32,
    /// Restitution of the avatar's colliders.
    pub restitution: f32,
}

impl Default for BodyConfig {
    fn default() -> Self {
        Self {
            total_mass_kg: 50.0,
            friction: 0.6,
            restitution: 0.0,
        }
    }
}

/// Everything about one avatar's simulation. `Default` = the paper.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimConfig {
    /// Body model (mass, surface).
    pub body: BodyConfig,
    /// Main-sim joint gains of PD-WEAK and PLIANT (paper: P_ratio 30, P_min 10).
    pub weak: GainRule,
    /// Joint gains of PD-STRONG (paper: P_ratio 2100, P_min 10).
    pub strong: GainRule,
    /// Root PD of the main sim (paper: 50000 / 5000, 5000 / 500).
    pub root: RootGains,
    /// Factor on the weak gains (P and D, joints and root) in the tracking sim (paper: 1000).
    pub tracking_gain_factor: f32,
    /// Tracking-sim damping: `false` (paper) multiplies D by `tracking_gain_factor` like P;
    /// `true` re-applies eq. 6 to the multiplied stiffness (critical damping,
    /// D ×sqrt(factor)). The paper's choice is ζ ≈ 32: a velocity servo that corrects
    /// position errors with time constant D/P (0.14 s at the elbow).
    pub tracking_critical_damping: bool,
    /// Also feed the tracking sim's root force/torque forward (the paper only names the
    /// joints; the root's share keeps the stiff root PD from lagging under fast root motion).
    pub feedforward_root: bool,
    /// The main sim's drive keeps the linear momentum its first-order step would lose or
    /// gain (`sim/src/articulated/momentum.rs`), so a free-floating body keeps what a hit gave
    /// it (on by default; solver accuracy, not a change of the method, so `--paper` keeps
    /// it).
    pub momentum_bookkeeping: bool,
    /// Initial stiffness multiplier of the main sim's PD gains (paper: 1..9).
    pub k_stiff: f32,
    /// Extra position/orientation PD pulling feet and shanks to the input (paper §5, hug).
    pub foot_pinning: Option<RootGains>,
    /// Collisions between the avatar's own bodies (paper: off).
    pub self_collision: bool,
    /// Seconds over which a switch to ONEWAY blends the simulated pose into the input.
    pub switch_blend_s: f32,
    /// Input handling and blow-up limits.
    pub limits: Limits,
    /// Beyond the paper: stiffen the body while a load holds it away from the performer's
    /// pose (`None` = the paper's constant weak PD). See [`LoadReflex`].
    pub load_reflex: Option<LoadReflex>,
    /// Beyond the paper (§5): keep balance under heavy pushes — a compliant root, planted
    /// feet, steps (`None` = the paper's root PD). See [`Balance`].
    pub balance: Option<Balance>,
}

/// A balance layer (beyond the paper, §5; PLIANT only): the paper nails the hips to the
/// performer's root with a stiff PD, so a heavy push folds the spine around a fixed pelvis
/// and the feet never move. With this, a push that would carry the root more than
/// [`Balance::trigger_m`] makes the root compliant (horizontally a soft, critically damped
/// spring to the tracked root; vertically and in rotation the paper's PD), holds every
/// foot that carries weight where it stands (a world PD on the foot, the legs re-solved
/// to reach it), and steps — one foot at a time, swung to where the pushed body will need
/// it — whenever a foot stands too far from that place; as the root comes back, the feet
/// step back under the performer's stance, and the layer lets go. Smaller pushes, and every
/// contact-free moment, leave the paper's root untouched. What pushes counts: gifts (a
/// partner's touch is the performers' to act out, as for the load reflex).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Balance {
    /// A push wakes the balance when, with the compliant root, it would carry the root at
    /// least this far, m.
    pub trigger_m: f32,
    /// Natural frequency of the compliant root's spring to the tracked root (critically
    /// damped), rad/s, for legs 0.8 m long at k_stiff 1 (it goes as 1/√length, as a
    /// pendulum's, and as √k_stiff): about how fast the body comes back.
    pub root_frequency: f32,
    /// A foot steps when the place it should stand is farther than this from where it
    /// stands, in leg lengths.
    pub step_threshold: f32,
    /// Once the body has come to rest, a foot still farther than this from its place takes
    /// one more small step, m.
    pub settle_m: f32,
    /// Seconds a foot is in the air per step.
    pub swing_s: f32,
    /// How high a step lifts the foot, in leg lengths (short steps lift less).
    pub lift: f32,
    /// The world PD that holds a planted foot and carries a swinging one.
    pub foot_gains: RootGains,
    /// How much the trunk braces while the body takes a push: a factor on the P of the
    /// trunk's and shoulders' joints (D grows with its square root), as the load reflex
    /// stiffens them (1 = not at all).
    pub brace: f32,
}

impl Default for Balance {
    fn default() -> Self {
        Self {
            trigger_m: 0.02,
            root_frequency: 4.5,
            step_threshold: 0.1,
            settle_m: 0.006,
            swing_s: 0.3,
            lift: 0.08,
            foot_gains: RootGains {
                linear_p: 20_000.0,
                linear_d: 2_000.0,
                angular_p: 2_000.0,
                angular_d: 200.0,
            },
            brace: 4.0,
        }
    }
}

/// A load reflex (beyond the paper; PLIANT only): the paper's weak PD cannot carry a load
/// — a 10 kg gift resting on the back bends the spine by ~20° and the body stays folded
/// under it for as long as it lies there. A person would tense up, straighten and let it
/// slide off. So: when the main body has been held away from where the tracking sim says
/// it would be without contact (that difference is caused by contact alone) for longer
/// than a reaction time, the stiffness of the trunk and the shoulders rises in proportion
/// to the load, until the deflection is down to [`LoadReflex::deflection_rad`]; when the
/// load goes, it relaxes. A partner's touch alone is not a load (a push or a hug is the
/// performers' to act out, with the paper's weak PD); a gift pressing on the body is.
///
/// The load is measured as the deflection the un-stiffened PD would show under it (the
/// deflection times the stiffening in force), so the reflex does not let go as soon as it
/// has straightened the body. A hit's peak comes before the reaction time and is unchanged;
/// the way back after it is faster.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LoadReflex {
    /// The body counts as loaded when a joint is deflected from the tracking pose by more
    /// than this at k_stiff 1 (at k_stiff k, by a k-th of it), rad.
    pub onset_rad: f32,
    /// How long the body must stay loaded before the reflex starts, s.
    pub reaction_s: f32,
    /// The deflection the reflex holds the body to under a load at k_stiff 1 (at k_stiff k,
    /// a k-th of it), rad per joint.
    pub deflection_rad: f32,
    /// Largest stiffening (a factor on the joints' P; D grows with its square root, so the
    /// damping ratio is kept).
    pub max_stiffening: f32,
    /// Time constant of the load estimate and of relaxing after the load is gone, s.
    pub time_constant_s: f32,
    /// Largest `ω·dt` a stiffened joint may reach (ω = √(P/I), its PD's natural
    /// frequency with eq. 5's inertia I; dt the step). Contacts reach the PDs one step late,
    /// so a joint that closes its error within a step squeezes whatever it presses against
    /// harder every step instead of settling on it: a cube wedged between head and shoulder
    /// stayed clamped there. Light joints (neck, head) reach this well before
    /// `max_stiffening`.
    pub max_step_frequency: f32,
}

impl Default for LoadReflex {
    fn default() -> Self {
        Self {
            onset_rad: 0.02,
            reaction_s: 0.35,
            deflection_rad: 0.004,
            max_stiffening: 50.0,
            time_constant_s: 0.15,
            max_step_frequency: 1.0,
        }
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            body: BodyConfig::default(),
            weak: GainRule {
                p_ratio: 30.0,
                p_min: 10.0,
            },
            strong: GainRule {
                p_ratio: 2100.0,
                p_min: 10.0,
            },
            root: RootGains {
                linear_p: 50_000.0,
                linear_d: 5_000.0,
                angular_p: 5_000.0,
                angular_d: 500.0,
            },
            tracking_gain_factor: 1000.0,
            tracking_critical_damping: false,
            feedforward_root: true,
            momentum_bookkeeping: true,
            k_stiff: 1.0,
            foot_pinning: None,
            self_collision: false,
            switch_blend_s: 0.25,
            limits: Limits::default(),
            load_reflex: Some(LoadReflex::default()),
            balance: Some(Balance::default()),
        }
    }
}

impl SimConfig {
    /// The paper's simulation exactly: every mechanism beyond it off (the load reflex, the
    /// root feedforward, the balance). What `--paper` selects.
    pub fn paper() -> Self {
        Self {
            load_reflex: None,
            balance: None,
            feedforward_root: false,
            ..Self::default()
        }
    }

    /// This configuration with every mechanism beyond the paper off (other values kept).
    pub fn without_extensions(mut self) -> Self {
        let paper = Self::paper();
        self.load_reflex = paper.load_reflex;
        self.balance = paper.balance;
        self.feedforward_root = paper.feedforward_root;
        self
    }
}

/// Sanity limits for inputs and for detecting a blown-up simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Limits {
    /// Fastest believable hips motion between two targets, m/s; faster jumps are clamped.
    pub max_root_speed: f32,
    /// Largest accepted target angular speed of a joint, rad/s (clamped beyond).
    pub max_joint_speed: f32,
    /// How long the last target is extrapolated with its velocity before it is held, s.
    /// Default 0: the newest sample is held. Extrapolating a live sample lowers the lag
    /// while the performer moves steadily, but every stop then overshoots by speed × horizon
    /// (5 cm at 5 m/s and 10 ms) and the body has to come back; holding adds nothing to the
    /// input's own latency and never overshoots.
    pub max_extrapolation_s: f32,
    /// Fastest a joint of the simulated body turns relative to its parent, rad/s: a light
    /// part struck off centre is slowed to this (a pitcher's shoulder peaks near 120). A
    /// joint whose goal turns faster may turn up to twice its goal's speed.
    pub max_body_joint_speed: f32,
    /// A body faster than this (m/s) counts as blown up and resets the avatar.
    pub blowup_speed: f32,
    /// A body spinning faster than this (rad/s) counts as blown up.
    pub blowup_angular_speed: f32,
    /// A body farther than this from its input pose (m) counts as blown up.
    pub blowup_distance: f32,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_root_speed: 15.0,
            max_joint_speed: 60.0,
            max_extrapolation_s: 0.0,
            max_body_joint_speed: 120.0,
            blowup_speed: 60.0,
            blowup_angular_speed: 400.0,
            blowup_distance: 5.0,
        }
    }
}

/// Per-avatar settings given to [`crate::World::add_avatar`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct AvatarConfig {
    /// Initial controller.
    pub controller: Controller,
    /// The simulation parameters.
    pub sim: SimConfig,
    /// Where the hips start; `None` = the skeleton's rest position.
    pub start_hips_position: Option<glam::Vec3>,
}

/// World-wide settings given to [`crate::World::new`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WorldConfig {
    /// Fixed physics rate, Hz.
    pub rate_hz: f32,
    /// Gravity on objects (never on avatars), m/s².
    pub gravity: glam::Vec3,
    /// Whether there is a floor at y = 0.
    pub floor: bool,
    /// PGS iterations of the main world (contacts, the ball joints' point constraints,
    /// springs; the joint PDs are solved exactly by the articulated-body solver).
    pub main_pgs_iterations: usize,
    /// Hard cap on live gift objects; the oldest is removed first.
    pub max_gifts: usize,
    /// Gifts below this height (m) are despawned.
    pub despawn_below_y: f32,
    /// Gifts farther than this from the origin (m) are despawned.
    pub despawn_distance: f32,
    /// A contact between a gift and an avatar bone that transfers at least this impulse
    /// (N·s) in one step starts a hit event.
    pub hit_min_impulse: f32,
    /// Most fixed steps one [`crate::World::advance`] call runs (the rest of the time is
    /// dropped so a stall cannot snowball).
    pub max_steps_per_advance: usize,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            rate_hz: 120.0,
            gravity: glam::Vec3::new(0.0, -9.81, 0.0),
            floor: true,
            main_pgs_iterations: 16,
            max_gifts: 200,
            despawn_below_y: -5.0,
            despawn_distance: 100.0,
            hit_min_impulse: 0.05,
            max_steps_per_advance: 16,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_names_round_trip_through_serde() {
        for c in Controller::ALL {
            let json = serde_json::to_string(&c).expect("serialize");
            assert_eq!(json, format!("\"{}\"", c.name()));
            let back: Controller = serde_json::from_str(&json).expect("deserialize");
            assert_eq!(back, c);
            assert_eq!(Controller::from_name(c.name()), Some(c));
        }
        assert_eq!(
            Controller::from_name("PD-STRONG"),
            Some(Controller::PdStrong)
        );
    }

    #[test]
    fn defaults_are_the_papers_and_a_partial_config_fills_in() {
        let c: SimConfig = serde_json::from_str(r#"{"k_stiff": 9.0}"#).expect("parse");
        assert_eq!(c.k_stiff, 9.0);
        assert_eq!(c.weak.p_ratio, 30.0);
        assert_eq!(c.strong.p_ratio, 2100.0);
        assert_eq!(c.root.linear_p, 50_000.0);
        assert_eq!(c.root.angular_d, 500.0);
        assert_eq!(c.tracking_gain_factor, 1000.0);
        assert_eq!(c.body.total_mass_kg, 50.0);
    }
}
