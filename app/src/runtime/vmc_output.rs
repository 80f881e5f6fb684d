//! The VMC sender: slot 0's simulated pose and expressions sent to another app (a VMC
//! protocol receiver such as VSeeFace, Warudo, VNyan or VMagicMirror) at a fixed rate, in
//! the avatar's own space, bones in the file's rest or the normalized rig.
//!
//! The expressions are the weights the last published snapshot showed (one sim step
//! older than the pose): reading them fresh would advance the automatic blink twice a step.

use std::sync::Arc;

use pliant_avatar::Avatar;
use pliant_input::vmc::{SendRig, VmcSender};
use pliant_sim::World;

use super::notice::Notices;
use super::stage::Stage;
use crate::settings::{VmcOutTarget, check_not_own_input, is_this_host, vmc_input_port};

/// VMC output rate, Hz.
const VMC_OUT_HZ: f64 = 60.0;

/// A running sender and what it was made for.
struct Running {
    sender: VmcSender,
    target: VmcOutTarget,
    /// The avatar the sender's rig came from (a new avatar in slot 0 rebuilds it).
    avatar: Arc<Avatar>,
    /// Whether the target is this machine (checked once: it binds a socket).
    this_host: bool,
    /// Set while sending is paused because the target is pliant's own VMC input.
    paused_for_port: Option<u16>,
}

/// The sender, while one runs.
pub(crate) struct VmcOutput {
    running: Option<Running>,
    last_sent_s: f64,
}

/// The ports slot 0's and every other performer's VMC inputs listen on.
fn input_ports(stage: &Stage) -> impl Iterator<Item = u16> + '_ {
    stage
        .performers()
        .iter()
        .filter_map(|p| vmc_input_port(&p.source_setting))
}

impl VmcOutput {
    /// No sender.
    pub(crate) fn off() -> Self {
        VmcOutput {
            running: None,
            last_sent_s: f64::NEG_INFINITY,
        }
    }

    /// Starts sending slot 0's avatar to `target` (`None` stops). A socket that cannot
    /// open, or a target that is pliant's own VMC input on this machine, is a notice.
    pub(crate) fn set_target(
        &mut self,
        target: Option<VmcOutTarget>,
        stage: &Stage,
        notices: &Notices,
    ) {
        self.running = None;
        let (Some(target), Some(p)) = (target, stage.performers().first()) else {
            return;
        };
        let this_host = is_this_host(target.addr.ip());
        if let Err(refused) = check_not_own_input(target.addr, this_host, input_ports(stage)) {
            tracing::warn!("{refused}");
            notices.error(refused.to_string());
            return;
        }
        match VmcSender::for_avatar(target.addr, Arc::clone(&p.avatar), target.bones) {
            Ok(sender) => {
                tracing::info!(
                    "sending VMC to {} (bones: {})",
                    target.addr,
                    sender.bone_space().as_str()
                );
                self.running = Some(Running {
                    sender,
                    target,
                    avatar: Arc::clone(&p.avatar),
                    this_host,
                    paused_for_port: None,
                });
            }
            Err(e) => notices.error(format!("cannot send VMC to {}: {e}", target.addr)),
        }
    }

    /// Where it sends, for the stats.
    pub(crate) fn target_label(&self) -> Option<String> {
        self.running.as_ref().map(|r| match r.paused_for_port {
            Some(port) => format!(
                "{} (paused: pliant's VMC input is on {port})",
                r.target.addr
            ),
            None => r.target.addr.to_string(),
        })
    }

    /// After a step: sends the pose and expressions when the next frame is due.
    pub(crate) fn send(&mut self, world: &World, stage: &Stage) {
        let time = world.time();
        let Some(running) = &mut self.running else {
            return;
        };
        if time - self.last_sent_s < 1.0 / VMC_OUT_HZ {
            return;
        }
        self.last_sent_s = time;
        // An input switched to the target's port after the sender started: pause, once
        // with a warning, rather than feed the avatar back into itself.
        let own = check_not_own_input(running.target.addr, running.this_host, input_ports(stage));
        match (own, running.paused_for_port) {
            (Err(refused), None) => {
                tracing::warn!("{refused}");
                running.paused_for_port = Some(running.target.addr.port());
                return;
            }
            (Err(_), Some(_)) => return,
            (Ok(()), Some(_)) => {
                tracing::info!("sending VMC to {} again", running.target.addr);
                running.paused_for_port = None;
            }
            (Ok(()), None) => {}
        }
        let (Some(performer), Some(body)) = (stage.performers().first(), stage.lead_body()) else {
            return;
        };
        if !Arc::ptr_eq(&running.avatar, &performer.avatar) {
            running.sender.set_rig(SendRig::for_avatar(
                Arc::clone(&performer.avatar),
                running.target.bones,
            ));
            running.avatar = Arc::clone(&performer.avatar);
        }
        let mut pose = body.pose.clone();
        pose.hips_position -= body.placement;
        let weights = performer.expressions.last_weights();
        if let Err(e) = running.sender.send_frame(&pose, weights, time as f32) {
            tracing::debug!("VMC send failed: {e}");
        }
    }
}
