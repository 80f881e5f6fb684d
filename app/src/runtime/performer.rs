//! One performer slot on the sim thread: its avatar, its input source, the IK that turns
//! 3-point input into a pose (direct bones when the input has a full body), calibration,
//! recording, k_stiff from the trigger, expressions, and the sim bodies that follow it (the
//! avatar, plus its ONEWAY twin in compare mode).

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use pliant_avatar::{Avatar, HumanoidBone, Pose, RigidTransform};
use pliant_ik::velocity::VelocityEstimator;
use pliant_ik::{
    BodySolver, CalibrationError, SolverConfig, TPoseSample, ThreePointTargets, calibrate,
};
use pliant_input::{SourceClock, StiffnessMapping, TrackingFrame};
use pliant_sim::{AvatarConfig, AvatarId, Controller, SimConfig, SimError, World};

use super::contact;
use super::expressions::Expressions;
use super::recorder::{InputRecorder, RecordError};
use super::snapshot::{AvatarView, SourceView};
use super::source::{InputSource, Sample, SourceError};
use crate::api::K_STIFF_RANGE;
use crate::settings::SourceSetting;
use pliant_input::collab::CollabLink;

/// Why a performer's body could not be put in the world.
#[derive(Debug, thiserror::Error)]
#[error("cannot simulate {name}: {source}")]
pub(crate) struct BodyError {
    /// The performer's display name.
    name: String,
    /// The sim's reason.
    source: SimError,
}

/// Why calibration did not happen.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CalibrateError {
    /// No frame has arrived from a live source.
    #[error("no live input to calibrate from")]
    NoInput,
    /// The newest frame lacks the head or a hand.
    #[error("calibration needs tracked head and hands")]
    Untracked,
    /// The T-pose could not be measured.
    #[error(transparent)]
    Measure(#[from] CalibrationError),
}

/// How a slot is set up, apart from its avatar: what a slot keeps when it gets another
/// avatar or the sim is rebuilt.
#[derive(Clone, Debug)]
pub(crate) struct SlotSetup {
    /// The motion source.
    pub source: SourceSetting,
    /// Controller of the main body.
    pub controller: Controller,
    /// Physics parameters.
    pub sim: SimConfig,
    /// Whether the trigger drives k_stiff.
    pub k_from_trigger: bool,
}

impl Default for SlotSetup {
    /// A new second slot: the head-turn motion under PLIANT, the trigger driving k_stiff.
    fn default() -> Self {
        SlotSetup {
            source: SourceSetting::Scripted {
                motion: pliant_ik::motions::Motion::HeadTurn,
            },
            controller: Controller::Pliant,
            sim: SimConfig::default(),
            k_from_trigger: true,
        }
    }
}

/// One sim body following a performer.
pub(crate) struct Body {
    /// The sim's id.
    pub id: AvatarId,
    /// World offset of this body's stage position.
    pub placement: Vec3,
    /// Whether this is the ONEWAY twin.
    pub twin: bool,
    /// Simulated pose after the last step, and the one before.
    pub pose: Pose,
    /// See [`Body::pose`].
    pub previous_pose: Pose,
}

/// A performer slot.
pub(crate) struct Performer {
    /// Slot number.
    pub slot: usize,
    /// The model.
    pub avatar: Arc<Avatar>,
    /// Changes with each new model.
    pub generation: u64,
    /// Display name.
    pub name: String,
    /// The input.
    pub source: InputSource,
    /// The setting the source was opened from.
    pub source_setting: SourceSetting,
    /// Controller of the main body.
    pub controller: Controller,
    /// Physics parameters.
    pub sim: SimConfig,
    /// Manual k_stiff (used when the trigger does not drive it).
    pub k_manual: f32,
    /// Whether the trigger drives k_stiff.
    pub k_from_trigger: bool,
    /// The trigger value of the newest frame.
    pub trigger: Option<f32>,
    /// k_stiff in force.
    pub k_stiff: f32,
    /// Facial expressions.
    pub expressions: Expressions,
    /// Bodies in the sim (main first).
    pub bodies: Vec<Body>,
    /// Calibration: performer size / avatar size (3-point input is divided by it).
    pub scale: f32,
    solver: BodySolver,
    velocity: VelocityEstimator,
    mapping: StiffnessMapping,
    last_frame: Option<TrackingFrame>,
    last_frame_time: f64,
    recorder: InputRecorder,
    /// Source-clock time of the newest sample used.
    pub newest_sample_s: f64,
    packets_window: (f64, u64),
    /// Packets per second over the last second.
    pub packets_per_s: f32,
    /// Whether the source delivered when last asked (a return from lost resyncs).
    was_live: bool,
    /// The tracking sims must restart at the input (a new source, or one that came back).
    resync_pending: bool,
    /// The newest tracked pose, avatar-local (before placement): what the bodies follow.
    pub target_pose: Option<Pose>,
}

impl Performer {
    /// Makes a performer and opens its source, falling back to the rest pose when the
    /// source cannot open (the error is returned for a notice).
    pub(crate) fn open(
        slot: usize,
        avatar: Arc<Avatar>,
        generation: u64,
        setup: SlotSetup,
        auto_blink: bool,
        clock: SourceClock,
        now_s: f64,
    ) -> (Performer, Option<SourceError>) {
        let (source, setting, error) =
            match InputSource::open(&setup.source, &avatar.skeleton, clock, now_s) {
                Ok(source) => (source, setup.source, None),
                Err(e) => (InputSource::Idle, SourceSetting::Idle, Some(e)),
            };
        let expressions = Expressions::new(auto_blink, now_s, 0x5eed + slot as u64);
        let performer = Performer::new(
            slot,
            avatar,
            generation,
            source,
            setting,
            setup.controller,
            setup.sim,
            setup.k_from_trigger,
            expressions,
        );
        (performer, error)
    }

    /// The slot's setup, to make it again around another avatar.
    pub(crate) fn setup(&self) -> SlotSetup {
        SlotSetup {
            source: self.source_setting.clone(),
            controller: self.controller,
            sim: self.sim.clone(),
            k_from_trigger: self.k_from_trigger,
        }
    }

    /// A performer with a model and an opened source.
    #[expect(
        clippy::too_many_arguments,
        reason = "a slot is made from all its parts once"
    )]
    pub(crate) fn new(
        slot: usize,
        avatar: Arc<Avatar>,
        generation: u64,
        source: InputSource,
        source_setting: SourceSetting,
        controller: Controller,
        sim: SimConfig,
        k_from_trigger: bool,
        expressions: Expressions,
    ) -> Self {
        let solver = BodySolver::new(&avatar.skeleton, SolverConfig::default());
        let name = display_name(&avatar);
        let k = sim.k_stiff.clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
        Performer {
            slot,
            name,
            generation,
            source,
            source_setting,
            controller,
            k_manual: k,
            k_stiff: k,
            sim,
            k_from_trigger,
            trigger: None,
            expressions,
            bodies: Vec::new(),
            scale: 1.0,
            solver,
            velocity: VelocityEstimator::new(0.05),
            mapping: StiffnessMapping::default(),
            last_frame: None,
            last_frame_time: f64::NEG_INFINITY,
            recorder: InputRecorder::default(),
            newest_sample_s: 0.0,
            packets_window: (0.0, 0),
            packets_per_s: 0.0,
            was_live: false,
            resync_pending: true,
            target_pose: None,
            avatar,
        }
    }

    /// Puts this performer's bodies in the world at `placements` (main, then twin).
    pub(crate) fn add_bodies(
        &mut self,
        world: &mut World,
        placements: &[Vec3],
        compare: bool,
    ) -> Result<(), BodyError> {
        self.remove_bodies(world);
        self.resync_pending = true;
        let vertices = self.avatar.rest_vertices_by_bone();
        let vertices = (!vertices.iter().all(Vec::is_empty)).then_some(vertices);
        let rest_hips = self
            .avatar
            .skeleton
            .rest_position(HumanoidBone::Hips)
            .unwrap_or(Vec3::new(0.0, 0.9, 0.0));
        for (k, &placement) in placements.iter().enumerate() {
            let twin = compare && k > 0;
            let controller = if twin {
                Controller::Oneway
            } else {
                self.controller
            };
            let mut sim = self.sim.clone();
            sim.k_stiff = self.k_stiff;
            let config = AvatarConfig {
                controller,
                sim,
                start_hips_position: Some(rest_hips + placement),
            };
            let id = world
                .add_avatar(&self.avatar.skeleton, vertices.as_deref(), config)
                .map_err(|source| BodyError {
                    name: self.name.clone(),
                    source,
                })?;
            let mut pose = self.avatar.skeleton.rest_pose();
            pose.hips_position += placement;
            self.bodies.push(Body {
                id,
                placement,
                twin,
                previous_pose: pose.clone(),
                pose,
            });
        }
        Ok(())
    }

    /// Removes this performer's bodies from the world.
    pub(crate) fn remove_bodies(&mut self, world: &mut World) {
        for body in self.bodies.drain(..) {
            world.remove_avatar(body.id);
        }
    }

    /// Opens a new source (the old one stops when dropped).
    pub(crate) fn set_source(
        &mut self,
        setting: SourceSetting,
        clock: SourceClock,
        now_s: f64,
    ) -> Result<(), SourceError> {
        let source = InputSource::open(&setting, &self.avatar.skeleton, clock, now_s)?;
        self.source = source;
        self.source_setting = setting;
        self.solver.reset();
        self.velocity.reset();
        self.last_frame = None;
        self.last_frame_time = f64::NEG_INFINITY;
        self.resync_pending = true;
        Ok(())
    }

    /// Makes this slot the collab guest's performer, read from `link`.
    pub(crate) fn set_remote_source(&mut self, link: Arc<CollabLink>) {
        self.source = InputSource::Collab(link);
        self.source_setting = SourceSetting::Idle;
        self.velocity.reset();
        self.last_frame = None;
        self.last_frame_time = f64::NEG_INFINITY;
        self.resync_pending = true;
    }

    /// Sets the manual k_stiff (clamped to the range) and takes it off the trigger.
    pub(crate) fn set_k_manual(&mut self, k: f32) {
        if k.is_finite() {
            self.k_manual = k.clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
            self.k_from_trigger = false;
            self.k_stiff = self.k_manual;
        }
    }

    /// Reads the source at source time `now_s` and gives every body its target at world
    /// time `world_time`.
    pub(crate) fn drive(&mut self, world: &mut World, now_s: f64) {
        self.update_packet_rate(now_s);
        let live = !matches!(
            self.source.liveness(now_s),
            pliant_input::Liveness::Lost { .. } | pliant_input::Liveness::NeverSeen
        );
        if live && !self.was_live {
            // Back from lost (or the first data): the tracking sims held the old motion.
            self.resync_pending = true;
        }
        self.was_live = live;
        let Some(sample) = self.source.sample(&self.avatar.skeleton, now_s) else {
            return;
        };
        let solved = match sample {
            Sample::Targets(targets) => {
                self.newest_sample_s = now_s;
                self.trigger = None;
                Some(self.solver.solve(now_s, targets.as_ref()))
            }
            Sample::Frame(frame) => self.solve_frame(*frame, now_s),
        };
        let Some((pose, velocity)) = solved.map(|s| (s.pose, s.velocity)) else {
            return;
        };
        self.target_pose = Some(pose.clone());
        self.update_k_stiff(world);
        let resync = std::mem::take(&mut self.resync_pending);
        for body in &self.bodies {
            let mut placed = pose.clone();
            placed.hips_position += body.placement;
            // The one live input path (the evaluations' causal mode uses the same call).
            let _ = world.set_live_target(body.id, &placed, &velocity);
            if resync {
                let _ = world.resync_tracking(body.id);
            }
        }
    }

    /// A new frame from a device or file: recorded, its trigger and blendshapes taken,
    /// then solved (IK for 3-point input, direct bones for a full body). `None` when the
    /// frame is not newer than the last one.
    fn solve_frame(&mut self, frame: TrackingFrame, now_s: f64) -> Option<pliant_ik::SolvedPose> {
        if frame.timestamp <= self.last_frame_time || !frame.is_finite() {
            return None;
        }
        self.last_frame_time = frame.timestamp;
        self.newest_sample_s = frame.timestamp;
        self.recorder.record(&frame);
        self.trigger = frame
            .right
            .trigger
            .or(frame.left.trigger)
            .filter(|t| t.is_finite());
        if self.k_from_trigger && self.trigger.is_some() {
            self.k_stiff = self
                .mapping
                .k_stiff(&frame)
                .clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
        }
        self.expressions.set_input(&frame.blendshapes);
        let solved = if let Some(body) = &frame.body {
            let velocity = self.velocity.update(now_s, body);
            pliant_ik::SolvedPose {
                pose: body.clone(),
                velocity,
            }
        } else {
            let targets = self.targets_of(&frame)?;
            self.solver.solve(now_s, &targets)
        };
        self.last_frame = Some(frame);
        Some(solved)
    }

    /// 3-point targets from a frame, divided by the calibration scale.
    fn targets_of(&self, frame: &TrackingFrame) -> Option<ThreePointTargets> {
        let scale = if self.scale.is_finite() && self.scale > 0.0 {
            self.scale
        } else {
            1.0
        };
        let fit = |t: RigidTransform| RigidTransform::new(t.translation / scale, t.rotation);
        let mut targets = ThreePointTargets::rest(&self.avatar.skeleton);
        targets.head = fit(frame.head?);
        targets.left_hand = fit(frame.left_hand?);
        targets.right_hand = fit(frame.right_hand?);
        Some(targets)
    }

    fn update_k_stiff(&mut self, world: &mut World) {
        if !(self.k_from_trigger && self.trigger.is_some()) {
            self.k_stiff = self.k_manual;
        }
        for body in self.bodies.iter().filter(|b| !b.twin) {
            if world
                .k_stiff(body.id)
                .is_ok_and(|k| (k - self.k_stiff).abs() > 1e-4)
            {
                let _ = world.set_k_stiff(body.id, self.k_stiff);
            }
        }
    }

    fn update_packet_rate(&mut self, now_s: f64) {
        let Some(count) = self.source.packet_count() else {
            self.packets_per_s = 0.0;
            return;
        };
        let (since, at_start) = self.packets_window;
        let elapsed = now_s - since;
        if elapsed >= 1.0 {
            self.packets_per_s = (count.saturating_sub(at_start)) as f32 / elapsed as f32;
            self.packets_window = (now_s, count);
        }
    }

    /// Scales 3-point input so the performer's T-pose matches the avatar's.
    pub(crate) fn calibrate(&mut self) -> Result<f32, CalibrateError> {
        let frame = self.last_frame.as_ref().ok_or(CalibrateError::NoInput)?;
        let (Some(head), Some(left_hand), Some(right_hand)) =
            (frame.head, frame.left_hand, frame.right_hand)
        else {
            return Err(CalibrateError::Untracked);
        };
        let sample = TPoseSample {
            head,
            left_hand,
            right_hand,
            floor_height: 0.0,
        };
        let scale = calibrate(&self.avatar.skeleton, &sample)?;
        self.scale = scale;
        self.solver.reset();
        Ok(scale)
    }

    /// Starts recording every new input frame to `path`.
    pub(crate) fn start_recording(&mut self, path: &Path) -> Result<(), RecordError> {
        self.recorder.start(path, self.source.describe())
    }

    /// Stops recording; returns the number of frames written.
    pub(crate) fn stop_recording(&mut self) -> Result<u64, RecordError> {
        self.recorder.stop()
    }

    /// Reads the simulated poses back after a step.
    pub(crate) fn read_back(&mut self, world: &World) {
        for body in &mut self.bodies {
            if let Ok(pose) = world.simulated_pose(body.id)
                && pose.is_finite()
            {
                body.previous_pose = std::mem::replace(&mut body.pose, pose);
            }
        }
    }

    /// The world position of a bone of the main body (a throw's target).
    pub(crate) fn bone_in_world(&self, body: &Body, bone: HumanoidBone) -> Vec3 {
        let world = self.avatar.skeleton.world_transforms(&body.pose);
        let bone = if self.avatar.skeleton.has(bone) {
            bone
        } else {
            HumanoidBone::Head
        };
        world
            .get(bone.index())
            .map_or(body.pose.hips_position, |t| t.translation)
    }

    /// Views of this performer's bodies for the snapshot.
    pub(crate) fn views(&mut self, world: &World, now_s: f64) -> Vec<AvatarView> {
        let expressions = self.expressions.weights(now_s);
        let source = SourceView {
            description: self.source.describe(),
            liveness: self.source.liveness(now_s),
            packets_per_s: self.packets_per_s,
            playback: self.source.playback(),
            recording: self.recorder.is_recording(),
            scale: self.scale,
        };
        let total_mass_kg = self
            .bodies
            .first()
            .and_then(|b| world.body_masses(b.id).ok())
            .map_or(0.0, |m| m.iter().map(|(_, kg)| kg).sum());
        self.bodies
            .iter()
            .map(|body| AvatarView {
                slot: self.slot,
                twin: body.twin,
                name: if body.twin {
                    format!("{} (ONEWAY)", self.name)
                } else {
                    self.name.clone()
                },
                model: Arc::clone(&self.avatar),
                model_generation: self.generation,
                pose: body.pose.clone(),
                previous_pose: body.previous_pose.clone(),
                controller: world.controller(body.id).unwrap_or(self.controller),
                k_stiff: world.k_stiff(body.id).unwrap_or(self.k_stiff),
                trigger: self.trigger,
                k_from_trigger: self.k_from_trigger,
                expressions: expressions.clone(),
                ordered_expression: self.expressions.ordered(now_s),
                total_mass_kg,
                p_ratio: self.sim.weak.p_ratio,
                source: source.clone(),
                displacement_m: self.target_pose.as_ref().map_or(0.0, |target| {
                    contact::displacement_m(
                        &self.avatar.skeleton,
                        &body.pose,
                        target,
                        body.placement,
                    )
                }),
                touching: Vec::new(),
                balance: world.balance_status(body.id).ok().flatten(),
            })
            .collect()
    }
}

/// The avatar's name from its meta, or "default" for a nameless one.
pub(crate) fn display_name(avatar: &Avatar) -> String {
    let name = avatar.meta.name.trim();
    if name.is_empty() {
        "default".into()
    } else {
        name.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use pliant_input::hid::{DeviceModel, HidSource};
    use pliant_sim::WorldConfig;

    use super::*;
    use crate::runtime::source::hid::HidMotion;
    use crate::runtime::source::replay::{Replay, ds4_usb, wait_until};

    #[test]
    fn the_performer_takes_k_stiff_from_a_replayed_pad_trigger() {
        let avatar = Arc::new(pliant_avatar::Avatar::builtin_default().expect("default avatar"));
        let clock = SourceClock::start();
        let replay = Replay {
            reports: (0..20).map(|_| ds4_usb(0, 153, [0, 0, 0])).collect(),
            gap: Duration::from_millis(1),
        };
        let device =
            HidSource::spawn(replay, DeviceModel::DualShock4, "pad".into(), clock).expect("spawn");
        let motion = HidMotion::new(device, &avatar.skeleton);
        wait_until("the reports", || motion.report_count() == 20);
        let setting = crate::settings::SourceSetting::Idle;
        let mut performer = Performer::new(
            0,
            Arc::clone(&avatar),
            0,
            InputSource::Hid(Box::new(motion)),
            setting,
            Controller::Pliant,
            SimConfig::default(),
            true,
            Expressions::new(false, 0.0, 1),
        );
        let mut world = World::new(WorldConfig::default());
        performer
            .add_bodies(&mut world, &[Vec3::ZERO], false)
            .expect("bodies");
        performer.drive(&mut world, clock.now());
        // R2 = 153/255 = 0.6 → k_stiff = 1 + 8·0.6 = 5.8, in the performer and in the sim.
        assert!(
            (performer.k_stiff - 5.8).abs() < 1e-4,
            "{}",
            performer.k_stiff
        );
        let body = performer.bodies.first().expect("main body").id;
        assert!((world.k_stiff(body).expect("k") - 5.8).abs() < 1e-4);
        assert!(performer.source.describe().starts_with("HID pad (gamepad)"));
    }
}
