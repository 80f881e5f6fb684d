//! The VMC sender: slot 0's simulated pose sent to another app (a VMC protocol receiver such
//! as a streaming tool) at a fixed rate, in the avatar's own space.

use std::net::SocketAddr;

use pliant_input::vmc::VmcSender;
use pliant_sim::World;

use super::notice::Notices;
use super::stage::Stage;

/// VMC output rate, Hz.
const VMC_OUT_HZ: f64 = 60.0;

/// The sender, while one runs.
pub(crate) struct VmcOutput {
    sender: Option<(VmcSender, SocketAddr)>,
    last_sent_s: f64,
}

impl VmcOutput {
    /// No sender.
    pub(crate) fn off() -> Self {
        VmcOutput {
            sender: None,
            last_sent_s: f64::NEG_INFINITY,
        }
    }

    /// Starts sending slot 0's avatar to `target` (`None` stops). A socket that cannot
    /// open is a notice.
    pub(crate) fn set_target(
        &mut self,
        target: Option<SocketAddr>,
        stage: &Stage,
        notices: &Notices,
    ) {
        self.sender = None;
        let (Some(target), Some(p)) = (target, stage.performers().first()) else {
            return;
        };
        match VmcSender::new(target, p.avatar.skeleton.clone()) {
            Ok(sender) => self.sender = Some((sender, target)),
            Err(e) => notices.error(format!("cannot send VMC to {target}: {e}")),
        }
    }

    /// Where it sends, for the stats.
    pub(crate) fn target_label(&self) -> Option<String> {
        self.sender.as_ref().map(|(_, target)| target.to_string())
    }

    /// After a step: sends the pose when the next frame is due.
    pub(crate) fn send(&mut self, world: &World, stage: &Stage) {
        let time = world.time();
        let Some((sender, _)) = &self.sender else {
            return;
        };
        if time - self.last_sent_s < 1.0 / VMC_OUT_HZ {
            return;
        }
        self.last_sent_s = time;
        let Some(body) = stage.lead_body() else {
            return;
        };
        let mut pose = body.pose.clone();
        pose.hips_position -= body.placement;
        if let Err(e) = sender.send_pose(&pose, time as f32) {
            tracing::debug!("VMC send failed: {e}");
        }
    }
}
