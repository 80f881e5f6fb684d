//! Collab panel: host a two-PC collab or join one, and watch the link (round-trip time,
//! loss). A guest's own avatar is drawn from the host's result, and the panel says so.

use super::context::PanelCx;
use crate::gui::command::UiCommand;
use crate::runtime::{CollabChoice, Command};

/// The default collab port.
const DEFAULT_PORT: u16 = 40900;

/// The Collab panel.
#[derive(Debug)]
pub struct CollabPanel {
    port: String,
    lan: bool,
    join: String,
    token: String,
    error: Option<String>,
}

impl Default for CollabPanel {
    fn default() -> Self {
        CollabPanel {
            port: DEFAULT_PORT.to_string(),
            lan: false,
            join: format!("127.0.0.1:{DEFAULT_PORT}"),
            token: String::new(),
            error: None,
        }
    }
}

impl CollabPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        ui.heading("Collab over two PCs");
        ui.label(
            "One pliant hosts the scene and simulates both performers and the gifts; the \
             other joins and sends its performer. Both stream windows show the same scene, \
             each from its own camera.",
        );
        let link = cx.snapshot.and_then(|s| s.stats.collab.clone());
        if let Some(link) = &link {
            ui.separator();
            ui.label(format!("This pliant is the {}.", link.role.name()));
            let peer = link
                .peer
                .map_or_else(|| "none yet".into(), |p| p.to_string());
            ui.label(format!(
                "Peer: {peer} ({})",
                if link.connected {
                    "connected"
                } else {
                    "not heard from"
                }
            ));
            let rtt = link
                .rtt_ms
                .map_or_else(|| "–".into(), |ms| format!("{ms:.0} ms"));
            ui.label(format!("Round trip {rtt}, loss {:.1} %", link.loss * 100.0));
            if let Some(why) = &link.refused {
                ui.colored_label(ui.visuals().error_fg_color, format!("Refused: {why}"));
            }
            if link.role == pliant_input::collab::Role::Guest {
                ui.colored_label(
                    ui.visuals().warn_fg_color,
                    "Your avatar is drawn from the host's result: it moves with the round \
                     trip's delay, and gifts and scenes play on the host.",
                );
            }
            if ui.button("End the collab").clicked() {
                cx.send(Command::StopCollab);
            }
            return;
        }
        ui.separator();
        ui.horizontal(|ui| {
            ui.label("Token");
            ui.add(egui::TextEdit::singleline(&mut self.token).password(true))
                .on_hover_text(
                    "A host asks its guest for this token (empty: the API token, if any); \
                     a guest sends the host's. Needed beyond this PC.",
                );
        });
        let token = (!self.token.trim().is_empty()).then(|| self.token.trim().to_owned());
        ui.horizontal(|ui| {
            ui.label("Host on UDP port");
            ui.add(egui::TextEdit::singleline(&mut self.port).desired_width(60.0));
            ui.checkbox(&mut self.lan, "Other PCs may join")
                .on_hover_text("Listen on every network interface; needs a token");
            if ui.button("Host").clicked() {
                match self.port.trim().parse::<u16>() {
                    Ok(port) => {
                        self.error = None;
                        cx.send(UiCommand::StartCollab {
                            choice: CollabChoice::Host {
                                port,
                                lan: self.lan,
                            },
                            token: token.clone().or_else(|| cx.settings.api.token.clone()),
                        });
                    }
                    Err(_) => self.error = Some(format!("{:?} is not a port", self.port)),
                }
            }
        });
        ui.horizontal(|ui| {
            ui.label("Join host:port");
            ui.text_edit_singleline(&mut self.join);
            if ui.button("Join").clicked() {
                self.error = None;
                cx.send(UiCommand::StartCollab {
                    choice: CollabChoice::Join(self.join.trim().to_owned()),
                    token: token.clone(),
                });
            }
        });
        if let Some(error) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, error);
        }
    }
}
