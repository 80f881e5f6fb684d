//! The paper's §4.2 scenes played live as presets: the scripted partner in slot 1 faces
//! the subject in slot 0, who follows either the scene's own script or the performer's
//! live motion. The scene is the evaluation's [`SceneDriver`] (the same scripts `pliant eval
//! scenes` measures), stepped by the sim thread; while it plays, the scene owns the avatars'
//! bodies and the usual side-by-side stage is put back when it stops.

use std::sync::Arc;

use glam::Vec3;
use pliant_avatar::{Avatar, HumanoidBone, Pose, PoseVelocity};
use pliant_eval::scenes::{
    ActorBinding, ENTRANCE_S, Role, SceneDriver, SceneId, SceneScript, entrance_pose, waiting_place,
};
use pliant_ik::SolverConfig;
use pliant_input::Liveness;
use pliant_sim::{AvatarConfig, AvatarId, Controller, GiftShape, World};

use super::Notice;
use super::performer::Body;
use super::sim_loop::SimLoop;
use super::snapshot::{AvatarView, SourceView};

/// Who moves the subject (slot 0) while a preset plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SubjectMotion {
    /// The scene's own script (the whole scene plays by itself).
    #[default]
    Scripted,
    /// The performer's live input (or whatever source slot 0 has).
    Performer,
}

/// A scene to play.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenePreset {
    /// Which scene.
    pub scene: SceneId,
    /// The subject's k_stiff at the start (1..9; the slaps are shown relaxed and braced).
    pub subject_k_stiff: f32,
    /// Who moves the subject.
    pub subject: SubjectMotion,
    /// Start over at the end.
    pub looping: bool,
}

impl ScenePreset {
    /// `scene` with its first k_stiff, scripted subject, looping.
    pub fn new(scene: SceneId) -> Self {
        Self {
            scene,
            subject_k_stiff: scene.subject_k_stiffs().first().copied().unwrap_or(1.0),
            subject: SubjectMotion::Scripted,
            looping: true,
        }
    }
}

/// A body the scene drives itself (the partner, and the subject when scripted).
struct SceneBody {
    id: AvatarId,
    role: Role,
    avatar: Arc<Avatar>,
    /// The pose it was added in and the script's first pose (the entrance blends them).
    added: Pose,
    start: Pose,
    pose: Pose,
    previous_pose: Pose,
}

/// A scene being played.
pub(crate) struct LiveScene {
    preset: ScenePreset,
    driver: SceneDriver,
    bodies: Vec<SceneBody>,
    subject: AvatarId,
    /// World time the entrance began.
    started_s: f64,
    entered: bool,
}

impl LiveScene {
    /// The scene's title for names and notices.
    fn title(&self) -> &'static str {
        self.preset.scene.title()
    }

    fn script(&self) -> &SceneScript {
        self.driver.script()
    }
}

/// Adds an actor's avatar at its waiting place (rest pose, ONEWAY until the entrance ends).
fn add_actor(
    world: &mut World,
    script: &SceneScript,
    role: Role,
    avatar: &Avatar,
    sim: &pliant_sim::SimConfig,
) -> Result<(AvatarId, Pose), String> {
    let actor = script.actor(role);
    let vertices = avatar.rest_vertices_by_bone();
    let vertices = (!vertices.iter().all(Vec::is_empty)).then_some(vertices);
    let rest_hips = avatar
        .skeleton
        .rest_position(HumanoidBone::Hips)
        .unwrap_or(Vec3::new(0.0, 0.9, 0.0));
    let place = waiting_place(actor);
    let mut sim = sim.clone();
    sim.k_stiff = actor.k_stiff;
    let id = world
        .add_avatar(
            &avatar.skeleton,
            vertices.as_deref(),
            AvatarConfig {
                controller: Controller::Oneway,
                sim,
                start_hips_position: Some(place.transform_point(rest_hips)),
            },
        )
        .map_err(|e| format!("cannot simulate the {}: {e}", role.name()))?;
    let mut added = avatar.skeleton.rest_pose();
    added.hips_position = place.transform_point(rest_hips);
    Ok((id, added))
}

impl SimLoop {
    /// Tells the UI (nobody may listen: headless).
    fn tell(&self, notice: Notice) {
        let _ = self.notices.send(notice);
    }

    /// Starts a preset: the stage is cleared, the subject and the partner are added facing
    /// each other, and the entrance begins. Errors come back as notices and the stage is
    /// put back.
    pub(crate) fn play_scene(&mut self, preset: ScenePreset) {
        self.drop_scene();
        for p in &mut self.performers {
            p.remove_bodies(&mut self.world);
        }
        match self.start_scene(preset) {
            Ok(()) => self.tell(Notice::Info(format!(
                "playing the scene: {}",
                preset.scene.title()
            ))),
            Err(e) => {
                self.tell(Notice::Error(format!(
                    "cannot play {}: {e}",
                    preset.scene.title()
                )));
                self.relayout();
            }
        }
    }

    fn start_scene(&mut self, preset: ScenePreset) -> Result<(), String> {
        let subject_model = self
            .performers
            .first()
            .map(|p| Arc::clone(&p.avatar))
            .ok_or("no performer in slot 0")?;
        let partner_model = self
            .performers
            .get(1)
            .map_or_else(|| Arc::clone(&subject_model), |p| Arc::clone(&p.avatar));
        let sim = self.performers[0].sim.clone();
        let script = preset.scene.script(
            &subject_model.skeleton,
            &partner_model.skeleton,
            preset.subject_k_stiff.clamp(1.0, 9.0),
        );
        let performer_subject = preset.subject == SubjectMotion::Performer;
        let (subject, subject_added) = add_actor(
            &mut self.world,
            &script,
            Role::Subject,
            &subject_model,
            &sim,
        )?;
        let (partner, partner_added) = match add_actor(
            &mut self.world,
            &script,
            Role::Partner,
            &partner_model,
            &sim,
        ) {
            Ok(added) => added,
            Err(e) => {
                self.world.remove_avatar(subject);
                return Err(e);
            }
        };
        let mut driver = SceneDriver::new(
            script,
            [
                ActorBinding {
                    id: subject,
                    skeleton: &subject_model.skeleton,
                    scripted: !performer_subject,
                },
                ActorBinding {
                    id: partner,
                    skeleton: &partner_model.skeleton,
                    scripted: true,
                },
            ],
            SolverConfig::default(),
        );
        let mut bodies = Vec::with_capacity(2);
        if performer_subject {
            // The performer drives the subject straight away, under its own controller.
            let controller = self.performers[0].controller;
            self.world
                .set_controller(subject, controller)
                .map_err(|e| e.to_string())?;
            self.performers[0].bodies.push(Body {
                id: subject,
                placement: Vec3::ZERO,
                twin: false,
                pose: subject_added.clone(),
                previous_pose: subject_added,
            });
        } else {
            let (start, _) = driver.solve(Role::Subject, 0.0);
            bodies.push(SceneBody {
                id: subject,
                role: Role::Subject,
                avatar: Arc::clone(&subject_model),
                added: subject_added.clone(),
                start,
                pose: subject_added.clone(),
                previous_pose: subject_added,
            });
        }
        let (start, _) = driver.solve(Role::Partner, 0.0);
        bodies.push(SceneBody {
            id: partner,
            role: Role::Partner,
            avatar: partner_model,
            added: partner_added.clone(),
            start,
            pose: partner_added.clone(),
            previous_pose: partner_added,
        });
        self.scene = Some(LiveScene {
            preset,
            driver,
            bodies,
            subject,
            started_s: self.world.time(),
            entered: false,
        });
        Ok(())
    }

    /// Stops the preset and puts the usual stage back.
    pub(crate) fn stop_scene(&mut self) {
        if self.scene.is_some() {
            self.drop_scene();
            self.relayout();
        }
    }

    /// Removes the scene's springs, gifts and bodies (the stage is not rebuilt).
    pub(crate) fn drop_scene(&mut self) {
        let Some(mut scene) = self.scene.take() else {
            return;
        };
        scene.driver.finish(&mut self.world);
        for body in &scene.bodies {
            self.world.remove_avatar(body.id);
        }
        if let Some(p) = self.performers.first_mut()
            && p.bodies.iter().any(|b| b.id == scene.subject)
        {
            p.remove_bodies(&mut self.world);
        }
    }

    /// Before a step: the entrance, or the script's events and targets.
    pub(crate) fn drive_scene(&mut self) {
        let Some(scene) = self.scene.as_mut() else {
            return;
        };
        let dt = f64::from(self.world.dt());
        let stamp = self.world.time() + dt;
        let t = self.world.time() - scene.started_s;
        if t + dt <= ENTRANCE_S {
            let still = PoseVelocity::default();
            for body in &scene.bodies {
                let actor = scene.driver.script().actor(body.role);
                let pose = entrance_pose(actor, &body.added, &body.start, t + dt);
                let _ = self.world.set_target(body.id, stamp, &pose, &still);
            }
            return;
        }
        if !scene.entered {
            scene.entered = true;
            for body in &scene.bodies {
                let controller = scene.driver.script().actor(body.role).controller;
                let _ = self.world.set_controller(body.id, controller);
            }
        }
        let mut scene_t = t - ENTRANCE_S;
        if scene_t > scene.script().duration_s && scene.preset.looping {
            scene.driver.restart(&mut self.world);
            scene.started_s = self.world.time() - ENTRANCE_S;
            scene_t = 0.0;
        }
        let fired = match scene.driver.before_step(&mut self.world, scene_t) {
            Ok(fired) => fired,
            Err(e) => {
                let text = format!("scene {}: {e}", scene.title());
                self.tell(Notice::Error(text));
                self.stop_scene();
                return;
            }
        };
        for gift in fired.iter().filter_map(|e| e.gift) {
            self.register_scene_gift(gift);
        }
    }

    /// Gives a gift the scene spawned a catalogue item, so it is drawn and counted.
    fn register_scene_gift(&mut self, id: pliant_sim::GiftId) {
        let Some(info) = self.world.gifts().into_iter().find(|g| g.id == id) else {
            return;
        };
        let (base, name) = match info.shape {
            GiftShape::Ball { .. } => ("ball", "ball"),
            GiftShape::Weight { .. } => ("weight-10t", "weight"),
            GiftShape::Box { .. } | GiftShape::Convex { .. } => ("box", "cube"),
        };
        let catalogue = self
            .catalogue
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let Some(item) = catalogue.find_item(base).map(|i| {
            let mut item = crate::api::GiftItem::clone(i);
            item.mass_kg = info.mass_kg;
            item.size_m = 2.0 * info.half_extents.max_element();
            item.name = format!("{:.0} kg {name}", info.mass_kg);
            Arc::new(item)
        }) else {
            return;
        };
        drop(catalogue);
        self.gifts.spawned(id, item);
    }

    /// After a step: read the scene's own bodies back.
    pub(crate) fn read_back_scene(&mut self) {
        let Some(scene) = self.scene.as_mut() else {
            return;
        };
        for body in &mut scene.bodies {
            if let Ok(pose) = self.world.simulated_pose(body.id)
                && pose.is_finite()
            {
                body.previous_pose = std::mem::replace(&mut body.pose, pose);
            }
        }
    }

    /// Views of the scene's own bodies for the snapshot.
    pub(crate) fn scene_views(&self) -> Vec<AvatarView> {
        let Some(scene) = &self.scene else {
            return Vec::new();
        };
        scene
            .bodies
            .iter()
            .map(|body| {
                let total_mass_kg = self
                    .world
                    .body_masses(body.id)
                    .map_or(0.0, |m| m.iter().map(|(_, kg)| kg).sum());
                let slot = body.role.index();
                let generation = self
                    .performers
                    .get(slot)
                    .map_or(0, |p| p.generation)
                    .wrapping_add(1 << 32);
                let actor = scene.script().actor(body.role);
                AvatarView {
                    slot,
                    twin: false,
                    name: format!("{} ({})", body.role.name(), scene.title()),
                    model: Arc::clone(&body.avatar),
                    model_generation: generation,
                    pose: body.pose.clone(),
                    previous_pose: body.previous_pose.clone(),
                    controller: self.world.controller(body.id).unwrap_or(actor.controller),
                    k_stiff: self.world.k_stiff(body.id).unwrap_or(actor.k_stiff),
                    trigger: None,
                    k_from_trigger: false,
                    expressions: Vec::new(),
                    total_mass_kg,
                    p_ratio: self.performers.first().map_or(30.0, |p| p.sim.weak.p_ratio),
                    source: SourceView {
                        description: format!("scene {}", scene.script().label),
                        liveness: Liveness::Live,
                        packets_per_s: 0.0,
                        playback: None,
                        recording: false,
                        scale: 1.0,
                    },
                }
            })
            .collect()
    }
}
