//! Which of the paper's controllers an evaluation runs.

use pliant_sim::Controller;

/// One controller or all four (`--method oneway|pd-weak|pd-strong|pliant|all`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Methods {
    /// Every controller, in the paper's order.
    #[default]
    All,
    /// Just this one.
    One(Controller),
}

impl Methods {
    /// Parses `all` or a controller name (case-insensitive).
    ///
    /// # Example
    /// ```
    /// use pliant_eval::Methods;
    /// use pliant_sim::Controller;
    /// assert_eq!(Methods::parse("all"), Some(Methods::All));
    /// assert_eq!(Methods::parse("PD-WEAK"), Some(Methods::One(Controller::PdWeak)));
    /// assert_eq!(Methods::parse("nope"), None);
    /// ```
    pub fn parse(name: &str) -> Option<Methods> {
        if name.eq_ignore_ascii_case("all") {
            return Some(Methods::All);
        }
        Controller::from_name(name).map(Methods::One)
    }

    /// The controllers to run.
    pub fn controllers(self) -> Vec<Controller> {
        match self {
            Methods::All => Controller::ALL.to_vec(),
            Methods::One(c) => vec![c],
        }
    }
}
