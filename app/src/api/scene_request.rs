//! Checks a scene request (`POST /api/scene`, `/ws` `scene`): the preset by name or title,
//! the subject's k_stiff, who moves the subject, looping, or a stop.

use pliant_scenes::SceneId;
use serde_json::{Map, Value};

use super::control_request::parse_k_stiff;
use super::error::RequestError;
use super::scene::{SceneOrder, ScenePlay};

/// The fields a scene request may carry.
const FIELDS: [&str; 5] = ["preset", "stop", "k_stiff", "subject", "loop"];

/// Every preset name, for error messages.
fn preset_names() -> String {
    SceneId::ALL.map(SceneId::name).join(", ")
}

/// Finds a scene by its name (`handshake`) or its title (`Refusing a hug`), any case.
fn find_scene(name: &str) -> Option<SceneId> {
    let name = name.trim();
    SceneId::parse(name).or_else(|| {
        SceneId::ALL
            .into_iter()
            .find(|s| s.title().eq_ignore_ascii_case(name))
    })
}

/// Checks a scene request body: 400 naming the field for a bad value or an unknown field,
/// 404 (with `field: "preset"`) for a preset that does not exist.
pub(crate) fn parse_scene(body: &Map<String, Value>) -> Result<SceneOrder, RequestError> {
    if let Some(unknown) = body.keys().find(|k| !FIELDS.contains(&k.as_str())) {
        return Err(RequestError::bad_field(
            unknown,
            "unknown field: use preset, stop, k_stiff, subject or loop",
        ));
    }
    let stop = match body.get("stop") {
        None | Some(Value::Null) => false,
        Some(Value::Bool(stop)) => *stop,
        Some(_) => return Err(RequestError::bad_field("stop", "expected true or false")),
    };
    let scene = match body.get("preset") {
        None if stop => None,
        None => {
            return Err(RequestError::bad_field(
                "preset",
                format!(
                    "missing: name a preset ({}), or send null to stop",
                    preset_names()
                ),
            ));
        }
        Some(Value::Null) => None,
        Some(Value::String(name)) => Some(find_scene(name).ok_or_else(|| RequestError {
            field: Some("preset".into()),
            ..RequestError::not_found(format!(
                "preset: no preset {name:?} (there are: {})",
                preset_names()
            ))
        })?),
        Some(_) => {
            return Err(RequestError::bad_field(
                "preset",
                "expected a preset name or null",
            ));
        }
    };
    let Some(scene) = scene else {
        return Ok(SceneOrder::Stop);
    };
    if stop {
        return Err(RequestError::bad_field(
            "stop",
            "send either a preset or stop, not both",
        ));
    }
    let subject_k_stiff = match body.get("k_stiff") {
        None | Some(Value::Null) => scene.subject_k_stiffs().first().copied().unwrap_or(1.0),
        Some(k) => parse_k_stiff(k)?,
    };
    let performer = match body
        .get("subject")
        .map(|s| s.as_str().map(str::to_ascii_lowercase))
    {
        None => false,
        Some(Some(s)) if s == "scripted" => false,
        Some(Some(s)) if s == "performer" => true,
        Some(_) => {
            return Err(RequestError::bad_field(
                "subject",
                "expected scripted or performer",
            ));
        }
    };
    let looping = match body.get("loop") {
        None | Some(Value::Null) => true,
        Some(Value::Bool(looping)) => *looping,
        Some(_) => return Err(RequestError::bad_field("loop", "expected true or false")),
    };
    Ok(SceneOrder::Play(ScenePlay {
        scene,
        subject_k_stiff,
        performer,
        looping,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::StatusCode;
    use serde_json::json;

    fn parse(body: Value) -> Result<SceneOrder, RequestError> {
        parse_scene(body.as_object().expect("an object"))
    }

    #[test]
    fn presets_start_with_the_panels_defaults() {
        let Ok(SceneOrder::Play(play)) = parse(json!({ "preset": "Handshake" })) else {
            panic!("a preset plays");
        };
        assert_eq!(play.scene, SceneId::Handshake);
        assert_eq!(play.subject_k_stiff, 1.0);
        assert!(!play.performer && play.looping);
        let Ok(SceneOrder::Play(play)) = parse(
            json!({ "preset": "refusing a hug", "subject": "Performer", "loop": false, "k_stiff": 3 }),
        ) else {
            panic!("a title plays too");
        };
        assert_eq!(play.scene, SceneId::Hug);
        assert_eq!(play.subject_k_stiff, 3.0);
        assert!(play.performer && !play.looping);
    }

    #[test]
    fn null_or_stop_stops() {
        assert_eq!(parse(json!({ "preset": null })), Ok(SceneOrder::Stop));
        assert_eq!(parse(json!({ "stop": true })), Ok(SceneOrder::Stop));
        assert_eq!(SceneOrder::Stop.applied(), json!({ "scene": null }));
    }

    #[test]
    fn refusals_name_the_field() {
        let unknown = parse(json!({ "preset": "wave" })).expect_err("no such preset");
        assert_eq!(unknown.status, StatusCode::NOT_FOUND);
        assert_eq!(unknown.field.as_deref(), Some("preset"));
        for (body, field) in [
            (json!({}), "preset"),
            (json!({ "preset": 5 }), "preset"),
            (json!({ "preset": "hug", "k_stiff": 12 }), "k_stiff"),
            (json!({ "preset": "hug", "subject": "cat" }), "subject"),
            (json!({ "preset": "hug", "loop": "yes" }), "loop"),
            (json!({ "preset": "hug", "stop": true }), "stop"),
            (json!({ "stop": "now" }), "stop"),
            (json!({ "preset": "hug", "speed": 2 }), "speed"),
        ] {
            let refusal = parse(body.clone()).expect_err("refused");
            assert_eq!(refusal.status, StatusCode::BAD_REQUEST, "{body}");
            assert_eq!(refusal.field.as_deref(), Some(field), "{body}");
        }
    }
}
