//! The verdict of one matrix case: which limits failed and the largest measured/limit
//! ratio, shared by the tracking, hit and barrage cases.

use serde_json::{Map, Value};

use super::MatrixCase;

/// Collects failed limits and the largest measured/limit ratio.
#[derive(Default)]
pub(super) struct Verdict {
    why: Vec<String>,
    worst: f64,
}

impl Verdict {
    /// `measured ≤ limit`, with a description for the failure.
    pub(super) fn at_most(&mut self, name: &str, measured: f64, limit: f64) {
        let ratio = if limit > 0.0 {
            measured / limit
        } else if measured <= limit {
            0.0
        } else {
            f64::INFINITY
        };
        let ratio = if ratio.is_nan() { f64::INFINITY } else { ratio };
        self.worst = self.worst.max(ratio);
        // NaN fails too.
        if !matches!(
            measured.partial_cmp(&limit),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        ) {
            self.why.push(format!("{name} {measured:.4} > {limit:.4}"));
        }
    }

    pub(super) fn fail(&mut self, why: impl Into<String>) {
        self.why.push(why.into());
        self.worst = f64::INFINITY;
    }

    /// The finished row.
    pub(super) fn case(self, avatar: &str, case: String, fields: Map<String, Value>) -> MatrixCase {
        MatrixCase {
            avatar: avatar.to_string(),
            case,
            pass: self.why.is_empty(),
            why: self.why.join("; "),
            worst_ratio: self.worst,
            fields,
        }
    }
}

pub(super) fn fields(value: Value) -> Map<String, Value> {
    match value {
        Value::Object(map) => map,
        _ => Map::new(),
    }
}
