//! Reading T.I.T.S. messages the way T.I.T.S. does: it is a .NET app whose JSON reader
//! ignores the case of names, so clients send `triggerId` (the C# client library),
//! `triggerID` (the public API README) or `TriggerID` and all of them work. Every name is
//! looked up exactly first and then ignoring ASCII case; fields are read from `data`, or
//! beside it for clients that put them there (the README's obsolete top-level
//! `sendImage`).

use serde_json::Value;

/// `object[name]`, the exact name first, then the first key equal to it ignoring ASCII case.
pub(super) fn member<'a>(object: &'a Value, name: &str) -> Option<&'a Value> {
    let map = object.as_object()?;
    map.get(name).or_else(|| {
        map.iter()
            .find(|(key, _)| key.eq_ignore_ascii_case(name))
            .map(|(_, value)| value)
    })
}

/// A request field: in `data`, or at the top level beside it.
pub(super) fn field<'a>(message: &'a Value, name: &str) -> Option<&'a Value> {
    member(message, "data")
        .and_then(|data| member(data, name))
        .or_else(|| member(message, name))
}

/// A request field as a non-empty string (`None` when absent, empty or not a string).
pub(super) fn text_field<'a>(message: &'a Value, name: &str) -> Option<&'a str> {
    field(message, name)
        .and_then(Value::as_str)
        .map(str::trim)
        .filter(|s| !s.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn fields_are_found_in_data_or_beside_it() {
        let message = json!({ "data": { "items": [1] }, "delayTime": 0.1 });
        assert_eq!(field(&message, "items"), Some(&json!([1])));
        assert_eq!(field(&message, "delayTime"), Some(&json!(0.1)));
        assert_eq!(field(&message, "amountOfThrows"), None);
    }

    #[test]
    fn names_match_in_any_case_the_exact_one_first() {
        let message = json!({ "Data": { "triggerId": "a", "TRIGGERNAME": "b" }, "RequestId": 7 });
        assert_eq!(text_field(&message, "triggerID"), Some("a"));
        assert_eq!(text_field(&message, "triggerName"), Some("b"));
        assert_eq!(member(&message, "requestID"), Some(&json!(7)));
        let both = json!({ "itemid": "lower", "itemID": "exact" });
        assert_eq!(member(&both, "itemID"), Some(&json!("exact")));
        assert_eq!(member(&json!([1]), "x"), None);
        assert_eq!(
            text_field(&json!({ "data": { "itemID": "  " } }), "itemID"),
            None
        );
    }
}
