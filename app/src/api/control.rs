//! The control API's values: an avatar's k_stiff, controller and expression as
//! `POST /api/avatars/{index}` and `/ws` `avatar` messages set them. A checked request
//! (see `control_request`) becomes one [`ApiCommand::Avatar`](super::ApiCommand) the sim
//! thread applies between steps.

use pliant_sim::Controller;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// The k_stiff range the runtime allows (as the control window's slider).
pub const K_STIFF_RANGE: (f32, f32) = (1.0, 9.0);

/// An expression to show, set through the API.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExpressionOrder {
    /// The expression's name as the avatar spells it (VRM 1.0 preset or custom).
    pub name: String,
    /// Weight, 0..=1; 0 clears the expression set through the API.
    pub weight: f32,
    /// Seconds until the expression goes back; `None` holds it until the next order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_s: Option<f32>,
}

/// The expression set through the API that is showing now (`GET /api/state`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActiveExpression {
    /// Its name.
    pub name: String,
    /// Its weight.
    pub weight: f32,
    /// Seconds until it goes back; `None` while it is held.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_s: Option<f32>,
}

/// What to change on one avatar; at least one field is set.
#[derive(Clone, Debug, PartialEq)]
pub struct AvatarControl {
    /// The avatar slot (0 = the first performer).
    pub index: usize,
    /// New k_stiff, within [`K_STIFF_RANGE`].
    pub k_stiff: Option<f32>,
    /// New controller.
    pub method: Option<Controller>,
    /// Expression to show.
    pub expression: Option<ExpressionOrder>,
}

impl AvatarControl {
    /// What was applied, as the reply shows it.
    pub fn applied(&self) -> Value {
        let mut applied = json!({});
        if let Some(k) = self.k_stiff {
            applied["k_stiff"] = json!(k);
        }
        if let Some(method) = self.method {
            applied["method"] = json!(method.name());
        }
        if let Some(expression) = &self.expression {
            applied["expression"] = json!(expression);
        }
        json!({ "index": self.index, "applied": applied })
    }
}
