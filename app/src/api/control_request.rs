//! Checks a control request (`POST /api/avatars/{index}`, `/ws` `avatar`) against the newest
//! published state: which avatars exist and which expressions each has.

use pliant_sim::Controller;
use serde_json::{Map, Value};

use super::control::{AvatarControl, ExpressionOrder, K_STIFF_RANGE};
use super::error::RequestError;
use super::link::ApiState;

/// The fields a control request may carry.
const FIELDS: [&str; 3] = ["k_stiff", "method", "expression"];

/// Checks a request body for the avatar `index` against `state`: 404 when no such avatar,
/// 400 naming the field for a bad value or an unknown field.
pub(crate) fn parse_control(
    index: usize,
    body: &Map<String, Value>,
    state: &ApiState,
) -> Result<AvatarControl, RequestError> {
    let Some(avatar) = state.avatars.iter().find(|a| a.slot == index) else {
        return Err(RequestError::not_found(format!(
            "no avatar {index} (there are {})",
            state.avatars.iter().filter(|a| !a.twin).count()
        )));
    };
    if let Some(unknown) = body.keys().find(|k| !FIELDS.contains(&k.as_str())) {
        return Err(RequestError::bad_field(
            unknown,
            "unknown field: use k_stiff, method or expression",
        ));
    }
    let k_stiff = body.get("k_stiff").map(parse_k_stiff).transpose()?;
    let method = body.get("method").map(parse_method).transpose()?;
    let expression = body
        .get("expression")
        .map(|e| parse_expression(e, &avatar.expressions))
        .transpose()?;
    if k_stiff.is_none() && method.is_none() && expression.is_none() {
        return Err(RequestError::bad_request(
            "nothing to change: send k_stiff, method or expression",
        ));
    }
    Ok(AvatarControl {
        index,
        k_stiff,
        method,
        expression,
    })
}

fn number(value: &Value) -> Option<f32> {
    value.as_f64().map(|n| n as f32).filter(|n| n.is_finite())
}

/// A k_stiff within [`K_STIFF_RANGE`], or a 400 naming `k_stiff`.
pub(crate) fn parse_k_stiff(value: &Value) -> Result<f32, RequestError> {
    let (lo, hi) = K_STIFF_RANGE;
    number(value)
        .filter(|k| (lo..=hi).contains(k))
        .ok_or_else(|| {
            RequestError::bad_field("k_stiff", format!("expected a number from {lo} to {hi}"))
        })
}

fn parse_method(value: &Value) -> Result<Controller, RequestError> {
    value
        .as_str()
        .and_then(Controller::from_name)
        .ok_or_else(|| {
            RequestError::bad_field("method", "expected oneway, pd-weak, pd-strong or pliant")
        })
}

fn parse_expression(value: &Value, names: &[String]) -> Result<ExpressionOrder, RequestError> {
    let Some(fields) = value.as_object() else {
        return Err(RequestError::bad_field(
            "expression",
            "expected an object {\"name\", \"weight\", \"hold_s\"}",
        ));
    };
    if let Some(unknown) = fields
        .keys()
        .find(|k| !["name", "weight", "hold_s"].contains(&k.as_str()))
    {
        return Err(RequestError::bad_field(
            &format!("expression.{unknown}"),
            "unknown field: use name, weight or hold_s",
        ));
    }
    let asked = fields
        .get("name")
        .and_then(Value::as_str)
        .ok_or_else(|| RequestError::bad_field("expression.name", "expected a string"))?;
    let name = names
        .iter()
        .find(|n| n.eq_ignore_ascii_case(asked))
        .ok_or_else(|| {
            RequestError::bad_field(
                "expression.name",
                format!(
                    "{asked:?} is not an expression of this avatar (it has: {})",
                    names.join(", ")
                ),
            )
        })?;
    let weight = match fields.get("weight") {
        None => 1.0,
        Some(w) => number(w)
            .filter(|w| (0.0..=1.0).contains(w))
            .ok_or_else(|| {
                RequestError::bad_field("expression.weight", "expected a number from 0 to 1")
            })?,
    };
    let hold_s = match fields.get("hold_s") {
        None | Some(Value::Null) => None,
        Some(h) => Some(number(h).filter(|h| *h >= 0.0).ok_or_else(|| {
            RequestError::bad_field(
                "expression.hold_s",
                "expected a number of seconds, 0 or more",
            )
        })?),
    };
    Ok(ExpressionOrder {
        name: name.clone(),
        weight,
        hold_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    use crate::api::link::AvatarStatus;

    fn state() -> ApiState {
        ApiState {
            avatars: vec![AvatarStatus {
                name: "fox".into(),
                expressions: vec!["happy".into(), "MyWink".into()],
                ..AvatarStatus::default()
            }],
            ..ApiState::default()
        }
    }

    fn parse(body: Value) -> Result<AvatarControl, RequestError> {
        let body = body.as_object().cloned().unwrap_or_default();
        parse_control(0, &body, &state())
    }

    #[test]
    fn good_values_parse() {
        let control = parse(json!({"k_stiff": 5, "method": "PD-Strong",
            "expression": {"name": "mywink", "hold_s": 2}}))
        .expect("valid");
        assert_eq!(control.k_stiff, Some(5.0));
        assert_eq!(control.method, Some(Controller::PdStrong));
        let expression = control.expression.expect("expression");
        assert_eq!(
            (expression.name.as_str(), expression.weight),
            ("MyWink", 1.0)
        );
        assert_eq!(expression.hold_s, Some(2.0));
    }

    #[test]
    fn bad_values_name_their_field() {
        let field = |body: Value| parse(body).expect_err("refused").field;
        assert_eq!(field(json!({"k_stiff": "x"})), Some("k_stiff".into()));
        assert_eq!(field(json!({"k_stiff": 9.5})), Some("k_stiff".into()));
        assert_eq!(field(json!({"method": "fast"})), Some("method".into()));
        assert_eq!(field(json!({"kstiff": 5})), Some("kstiff".into()));
        let name = json!({"expression": {"name": "angry"}});
        assert_eq!(field(name), Some("expression.name".into()));
        let weight = json!({"expression": {"name": "happy", "weight": 2}});
        assert_eq!(field(weight), Some("expression.weight".into()));
        let hold = json!({"expression": {"name": "happy", "hold_s": -1}});
        assert_eq!(field(hold), Some("expression.hold_s".into()));
        assert_eq!(parse(json!({})).expect_err("empty").status, 400);
        let missing = parse_control(3, &Map::new(), &state()).expect_err("404");
        assert_eq!(missing.status, 404);
    }
}
