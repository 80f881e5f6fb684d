//! The paper's §4.2 scenes played live as presets: the scripted partner in slot 1 faces
//! the subject in slot 0, who follows either the scene's own script or the performer's
//! live motion. The scene is the scenes crate's [`SceneDriver`] (the same scripts `pliant eval
//! scenes` measures), stepped by the sim thread; while it plays, the scene owns the avatars'
//! bodies and the usual side-by-side stage is put back when it stops.

use std::sync::Arc;

use glam::Vec3;
use pliant_avatar::{Avatar, HumanoidBone, Pose, PoseVelocity};
use pliant_ik::SolverConfig;
use pliant_input::Liveness;
use pliant_scenes::{
    ActorBinding, ENTRANCE_S, Role, SceneDriver, SceneScript, entrance_pose, waiting_place,
};
use pliant_sim::{AvatarConfig, AvatarId, Controller, GiftId, SimConfig, SimError, World};

use super::command::{ScenePreset, SubjectMotion};
use super::performer::{Body, Performer};
use super::snapshot::{AvatarView, SourceView};

/// Why a scene cannot start, or stopped.
#[derive(Debug, thiserror::Error)]
pub(crate) enum SceneError {
    /// Slot 0 is empty, so there is no subject.
    #[error("no performer in slot 0")]
    NoSubject,
    /// The sim refused an actor's body.
    #[error("cannot simulate the {role}: {source}")]
    Actor {
        /// The actor's role name.
        role: &'static str,
        /// The sim's reason.
        source: SimError,
    },
    /// The performer's controller could not be put on the subject.
    #[error("{0}")]
    Controller(SimError),
    /// The script failed while playing.
    #[error("scene {title}: {source}")]
    Script {
        /// The scene's title.
        title: &'static str,
        /// The script's reason.
        source: pliant_scenes::SceneError,
    },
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

/// Adds an actor's avatar at its waiting place (rest pose, ONEWAY until the entrance ends).
fn add_actor(
    world: &mut World,
    script: &SceneScript,
    role: Role,
    avatar: &Avatar,
    sim: &SimConfig,
) -> Result<(AvatarId, Pose), SceneError> {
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
        .map_err(|source| SceneError::Actor {
            role: role.name(),
            source,
        })?;
    let mut added = avatar.skeleton.rest_pose();
    added.hips_position = place.transform_point(rest_hips);
    Ok((id, added))
}

impl LiveScene {
    /// Starts a preset on a cleared stage: the subject and the partner are added facing each
    /// other and the entrance begins. With a performer subject, slot 0 gets the subject's
    /// body (so the performer drives it); the scene keeps the bodies it scripts.
    pub(crate) fn start(
        preset: ScenePreset,
        world: &mut World,
        performers: &mut [Performer],
    ) -> Result<LiveScene, SceneError> {
        let subject_model = performers
            .first()
            .map(|p| Arc::clone(&p.avatar))
            .ok_or(SceneError::NoSubject)?;
        let partner_model = performers
            .get(1)
            .map_or_else(|| Arc::clone(&subject_model), |p| Arc::clone(&p.avatar));
        let sim = performers[0].sim.clone();
        let script = preset.scene.script(
            &subject_model.skeleton,
            &partner_model.skeleton,
            preset
                .subject_k_stiff
                .clamp(crate::api::K_STIFF_RANGE.0, crate::api::K_STIFF_RANGE.1),
        );
        let performer_subject = preset.subject == SubjectMotion::Performer;
        let (subject, subject_added) =
            add_actor(world, &script, Role::Subject, &subject_model, &sim)?;
        let (partner, partner_added) =
            match add_actor(world, &script, Role::Partner, &partner_model, &sim) {
                Ok(added) => added,
                Err(e) => {
                    world.remove_avatar(subject);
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
            let controller = performers[0].controller;
            world
                .set_controller(subject, controller)
                .map_err(SceneError::Controller)?;
            performers[0].bodies.push(Body {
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
        Ok(LiveScene {
            preset,
            driver,
            bodies,
            subject,
            started_s: world.time(),
            entered: false,
        })
    }

    /// The scene's name (`handshake`), as `/api/state` shows it.
    pub(crate) fn name(&self) -> &'static str {
        self.preset.scene.name()
    }

    /// The subject's body (slot 0's role in the scene).
    pub(crate) fn subject(&self) -> AvatarId {
        self.subject
    }

    /// The scene's title for names and notices.
    pub(crate) fn title(&self) -> &'static str {
        self.preset.scene.title()
    }

    fn script(&self) -> &SceneScript {
        self.driver.script()
    }

    /// Removes the scene's springs, gifts and bodies, and the subject's body from slot 0
    /// when the performer drove it (the stage is not rebuilt).
    pub(crate) fn finish(mut self, world: &mut World, performers: &mut [Performer]) {
        self.driver.finish(world);
        for body in &self.bodies {
            world.remove_avatar(body.id);
        }
        if let Some(p) = performers.first_mut()
            && p.bodies.iter().any(|b| b.id == self.subject)
        {
            p.remove_bodies(world);
        }
    }

    /// Before a step: the entrance, or the script's events and targets. Returns the gifts
    /// the script spawned in this step.
    pub(crate) fn drive(&mut self, world: &mut World) -> Result<Vec<GiftId>, SceneError> {
        let dt = f64::from(world.dt());
        let stamp = world.time() + dt;
        let t = world.time() - self.started_s;
        if t + dt <= ENTRANCE_S {
            let still = PoseVelocity::default();
            for body in &self.bodies {
                let actor = self.driver.script().actor(body.role);
                let pose = entrance_pose(actor, &body.added, &body.start, t + dt);
                let _ = world.set_target(body.id, stamp, &pose, &still);
            }
            return Ok(Vec::new());
        }
        if !self.entered {
            self.entered = true;
            for body in &self.bodies {
                let controller = self.driver.script().actor(body.role).controller;
                let _ = world.set_controller(body.id, controller);
            }
        }
        let mut scene_t = t - ENTRANCE_S;
        if scene_t > self.script().duration_s && self.preset.looping {
            self.driver.restart(world);
            self.started_s = world.time() - ENTRANCE_S;
            scene_t = 0.0;
        }
        let fired =
            self.driver
                .before_step(world, scene_t)
                .map_err(|source| SceneError::Script {
                    title: self.title(),
                    source,
                })?;
        Ok(fired.iter().filter_map(|e| e.gift).collect())
    }

    /// After a step: read the scene's own bodies back.
    pub(crate) fn read_back(&mut self, world: &World) {
        for body in &mut self.bodies {
            if let Ok(pose) = world.simulated_pose(body.id)
                && pose.is_finite()
            {
                body.previous_pose = std::mem::replace(&mut body.pose, pose);
            }
        }
    }

    /// Views of the scene's own bodies for the snapshot.
    pub(crate) fn views(&self, world: &World, performers: &[Performer]) -> Vec<AvatarView> {
        self.bodies
            .iter()
            .map(|body| {
                let total_mass_kg = world
                    .body_masses(body.id)
                    .map_or(0.0, |m| m.iter().map(|(_, kg)| kg).sum());
                let slot = body.role.index();
                let generation = performers
                    .get(slot)
                    .map_or(0, |p| p.generation)
                    .wrapping_add(1 << 32);
                let actor = self.script().actor(body.role);
                AvatarView {
                    slot,
                    twin: false,
                    name: format!("{} ({})", body.role.name(), self.title()),
                    model: Arc::clone(&body.avatar),
                    model_generation: generation,
                    pose: body.pose.clone(),
                    previous_pose: body.previous_pose.clone(),
                    controller: world.controller(body.id).unwrap_or(actor.controller),
                    k_stiff: world.k_stiff(body.id).unwrap_or(actor.k_stiff),
                    trigger: None,
                    k_from_trigger: false,
                    expressions: Vec::new(),
                    ordered_expression: None,
                    total_mass_kg,
                    p_ratio: performers.first().map_or(30.0, |p| p.sim.weak.p_ratio),
                    source: SourceView {
                        description: format!("scene {}", self.script().label),
                        liveness: Liveness::Live,
                        packets_per_s: 0.0,
                        playback: None,
                        recording: false,
                        scale: 1.0,
                    },
                    // The scenes report their contact through `pliant eval scenes`.
                    displacement_m: 0.0,
                    touching: Vec::new(),
                    balance: world.balance_status(body.id).ok().flatten(),
                }
            })
            .collect()
    }
}
