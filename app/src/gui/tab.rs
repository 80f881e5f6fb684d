//! The control window's panel tabs, in the order they are shown.

/// The panel tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Tab {
    Avatar,
    Input,
    Physics,
    Scenes,
    Output,
    Collab,
    Gifts,
    Stats,
    Log,
}

impl Tab {
    pub(crate) const ALL: [Tab; 9] = [
        Tab::Avatar,
        Tab::Input,
        Tab::Physics,
        Tab::Scenes,
        Tab::Output,
        Tab::Collab,
        Tab::Gifts,
        Tab::Stats,
        Tab::Log,
    ];

    pub(crate) fn label(self) -> &'static str {
        match self {
            Tab::Avatar => "Avatar",
            Tab::Input => "Input",
            Tab::Physics => "Physics",
            Tab::Scenes => "Scenes",
            Tab::Output => "Output",
            Tab::Collab => "Collab",
            Tab::Gifts => "Gifts",
            Tab::Stats => "Stats",
            Tab::Log => "Log",
        }
    }
}
