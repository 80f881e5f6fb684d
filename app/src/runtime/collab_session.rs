//! The collab link inside the sim loop. On the host, slot 1 is the guest's performer: its
//! source is the link's newest pose, and after every step the host sends the simulated
//! scene (both avatars, the gifts) to the guest. On the guest, the local world holds no
//! bodies: slot 0 is still read and solved as usual, but its tracked pose goes to the host,
//! and the snapshot shows the host's scene instead of a local one.

use std::sync::Arc;

use pliant_avatar::Avatar;
use pliant_sim::{Controller, World};

use super::notice::Notices;
use super::snapshot::{AvatarView, GiftView, SourceView};
use super::stage::Stage;
use crate::api::{GiftShape, SharedCatalogue};
use crate::sync::RwLockExt as _;
use pliant_input::collab::wire::Message;
use pliant_input::collab::{CollabLink, RemoteAvatar, RemoteGift, Role};

/// Scene updates per second, each way.
const SEND_HZ: f64 = 60.0;

/// Model generation of the built-in model the guest draws an unknown host avatar with
/// (far from the stage's own generations, so the renderer never confuses them).
const PEER_MODEL_GENERATION: u64 = u64::MAX / 2;

/// A running collab, host or guest.
pub(crate) struct CollabSession {
    link: Arc<CollabLink>,
    last_sent_s: f64,
    frame: i32,
    /// The model the guest draws the host's performer with when it has no second avatar.
    peer_model: Option<Arc<Avatar>>,
}

impl CollabSession {
    /// A session over a started link.
    pub(crate) fn new(link: Arc<CollabLink>, notices: &Notices) -> Self {
        let peer_model = match link.role() {
            Role::Host => None,
            Role::Guest => match Avatar::builtin_default() {
                Ok(avatar) => Some(Arc::new(avatar)),
                Err(e) => {
                    notices.error(format!("cannot load the built-in avatar: {e}"));
                    None
                }
            },
        };
        CollabSession {
            link,
            last_sent_s: f64::NEG_INFINITY,
            frame: 0,
            peer_model,
        }
    }

    /// The link.
    pub(crate) fn link(&self) -> &Arc<CollabLink> {
        &self.link
    }

    /// This end's role.
    pub(crate) fn role(&self) -> Role {
        self.link.role()
    }

    /// Before the performers are driven. Host: slot 1 reads the guest (again, if a new
    /// avatar or source replaced it) and takes the guest's k_stiff.
    pub(crate) fn before_drive(&mut self, stage: &mut Stage) {
        if self.role() != Role::Host {
            return;
        }
        let Some(guest) = stage.performers_mut().get_mut(1) else {
            return;
        };
        if !guest.source.is_collab() {
            guest.set_remote_source(Arc::clone(&self.link));
        }
        if let (Some(remote), _) = self.link.performer()
            && remote.k_stiff.is_finite()
            && (remote.k_stiff - guest.k_manual).abs() > 1e-3
        {
            guest.set_k_manual(remote.k_stiff);
        }
    }

    /// After a step: the host sends the scene, the guest its performer, when due.
    pub(crate) fn after_step(
        &mut self,
        world: &World,
        stage: &Stage,
        avatars: &[AvatarView],
        gifts: &[GiftView],
    ) {
        let now_s = world.time();
        if now_s - self.last_sent_s < 1.0 / SEND_HZ {
            return;
        }
        self.last_sent_s = now_s;
        match self.role() {
            Role::Host => self.send_scene(avatars, gifts),
            Role::Guest => {
                let Some(performer) = stage.performers().first() else {
                    return;
                };
                if let Some(pose) = &performer.target_pose {
                    self.link.send(&[Message::Performer {
                        pose: pose.clone(),
                        k_stiff: performer.k_stiff,
                    }]);
                }
            }
        }
    }

    fn send_scene(&mut self, avatars: &[AvatarView], gifts: &[GiftView]) {
        self.frame = self.frame.wrapping_add(1);
        let mut messages = Vec::with_capacity(3 + gifts.len());
        messages.push(Message::Frame {
            frame: self.frame,
            gifts: gifts.len() as i32,
        });
        for view in avatars.iter().filter(|a| !a.twin) {
            messages.push(Message::Avatar(RemoteAvatar {
                slot: view.slot as u32,
                name: view.name.clone(),
                method: view.controller.name().into(),
                k_stiff: view.k_stiff,
                displacement_m: view.displacement_m,
                touching: view
                    .touching
                    .iter()
                    .filter(|&&s| s < 32)
                    .fold(0, |bits, &s| bits | (1 << s)),
                pose: view.pose.clone(),
            }));
        }
        messages.extend(gifts.iter().map(|g| Message::Gift {
            frame: self.frame,
            gift: RemoteGift {
                id: g.id,
                item_id: g.item_id.clone(),
                transform: g.transform,
                half_extents: g.half_extents,
            },
        }));
        self.link.send(&messages);
    }

    /// Guest: the host's scene as the snapshot shows it at source time `now_s` (`None` before the first update:
    /// the guest then shows its own avatars). Host slot 1 is this guest, drawn with slot
    /// 0's model; the host's performer gets slot 1's model, or the built-in one.
    pub(crate) fn remote_views(
        &self,
        stage: &Stage,
        catalogue: &SharedCatalogue,
        now_s: f64,
    ) -> Option<(Vec<AvatarView>, Vec<GiftView>)> {
        if self.role() != Role::Guest {
            return None;
        }
        let scene = self.link.scene()?;
        let status = self.link.status();
        let performers = stage.performers();
        let mut avatars = Vec::new();
        for remote in scene.avatars.values() {
            let own = remote.slot == 1;
            let local = performers.get(if own { 0 } else { 1 });
            let (model, generation) = match (local, &self.peer_model) {
                (Some(p), _) => (Arc::clone(&p.avatar), p.generation),
                (None, Some(model)) => (Arc::clone(model), PEER_MODEL_GENERATION),
                (None, None) => continue,
            };
            avatars.push(AvatarView {
                slot: if own { 0 } else { 1 },
                twin: false,
                name: remote.name.clone(),
                model,
                model_generation: generation,
                pose: remote.pose.clone(),
                previous_pose: remote.pose.clone(),
                controller: Controller::from_name(&remote.method).unwrap_or(Controller::Pliant),
                k_stiff: remote.k_stiff,
                trigger: None,
                k_from_trigger: false,
                expressions: Vec::new(),
                ordered_expression: None,
                total_mass_kg: 0.0,
                p_ratio: 0.0,
                source: SourceView {
                    description: if own {
                        "you, simulated by the collab host".into()
                    } else {
                        format!(
                            "collab host at {}",
                            status.peer.map_or_else(|| "?".into(), |p| p.to_string())
                        )
                    },
                    liveness: pliant_input::Liveness::from_last_seen(
                        Some(scene.updated_s),
                        now_s,
                        pliant_input::LOST_AFTER_S,
                    ),
                    packets_per_s: 0.0,
                    playback: None,
                    recording: false,
                    scale: 1.0,
                },
                displacement_m: remote.displacement_m,
                touching: (0..32)
                    .filter(|s| remote.touching & (1 << s) != 0)
                    .map(|s| s as usize)
                    .collect(),
                // The host simulates it; the link does not carry the balance.
                balance: None,
            });
        }
        avatars.sort_by_key(|a| a.slot);
        let catalogue = catalogue.read_unpoisoned();
        let gifts = scene
            .gifts
            .values()
            .map(|(_, g)| {
                let item = catalogue.find_item(&g.item_id);
                GiftView {
                    id: g.id,
                    item_id: g.item_id.clone(),
                    shape: item.map_or(GiftShape::Box, |i| i.shape),
                    png: item.map_or_else(|| Arc::from(Vec::new()), |i| Arc::clone(&i.png)),
                    transform: g.transform,
                    half_extents: g.half_extents,
                }
            })
            .collect();
        Some((avatars, gifts))
    }
}
