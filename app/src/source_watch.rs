//! Logs a live input source that goes silent: one warning when a VMC (or HID) source that
//! was sending stops, one info line when it comes back, nothing in between however long it
//! stays silent. Fed from the runtime's snapshots by the GUI and the headless server.

use pliant_input::Liveness;

use crate::runtime::Snapshot;

/// What was last seen per performer slot.
#[derive(Debug, Default)]
pub struct SourceWatch {
    /// (slot, description) of the sources last seen live.
    live: Vec<(usize, String)>,
    /// Those that went silent since.
    lost: Vec<(usize, String)>,
}

impl SourceWatch {
    /// Looks at a snapshot's sources (twins skipped) and logs transitions.
    pub fn observe_snapshot(&mut self, snapshot: &Snapshot) {
        let sources = snapshot
            .avatars
            .iter()
            .filter(|a| !a.twin)
            .map(|a| (a.slot, a.source.description.as_str(), a.source.liveness));
        for line in self.observe(sources) {
            match line {
                Transition::Silent(text) => tracing::warn!("{text}"),
                Transition::Back(text) => tracing::info!("{text}"),
            }
        }
    }

    /// The transitions since the last call for `(slot, description, liveness)` items.
    pub fn observe<'a>(
        &mut self,
        sources: impl Iterator<Item = (usize, &'a str, Liveness)>,
    ) -> Vec<Transition> {
        let mut out = Vec::new();
        let mut still_live = Vec::new();
        for (slot, description, liveness) in sources {
            let key = (slot, description.to_owned());
            let was_live = self.live.contains(&key);
            match liveness {
                Liveness::Live => {
                    if !was_live && self.lost_before(&key) {
                        out.push(Transition::Back(format!(
                            "performer {} input {description} is sending again",
                            slot + 1
                        )));
                    }
                    still_live.push(key);
                }
                Liveness::Lost { silent_for } if was_live => {
                    out.push(Transition::Silent(format!(
                        "performer {} input {description} went silent (nothing for {silent_for:.1} s); holding the last pose",
                        slot + 1
                    )));
                    self.lost.push(key);
                }
                _ => {}
            }
        }
        self.live = still_live;
        out
    }

    fn lost_before(&mut self, key: &(usize, String)) -> bool {
        let before = self.lost.contains(key);
        self.lost.retain(|k| k != key);
        before
    }
}

/// A change worth a log line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Transition {
    /// A live source stopped sending (a warning).
    Silent(String),
    /// A silent source sends again (info).
    Back(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_source_going_silent_is_reported_once_and_its_return_once() {
        let mut watch = SourceWatch::default();
        let vmc = "VMC on 0.0.0.0:39539";
        let lost = |s| Liveness::Lost { silent_for: s };
        assert!(
            watch
                .observe([(0, vmc, Liveness::NeverSeen)].into_iter())
                .is_empty()
        );
        assert!(
            watch
                .observe([(0, vmc, Liveness::Live)].into_iter())
                .is_empty()
        );
        let silent = watch.observe([(0, vmc, lost(0.6))].into_iter());
        assert_eq!(silent.len(), 1);
        assert!(
            matches!(&silent[0], Transition::Silent(t) if t.contains("went silent") && t.contains(vmc))
        );
        for s in [1.0, 5.0, 60.0] {
            assert!(
                watch.observe([(0, vmc, lost(s))].into_iter()).is_empty(),
                "once"
            );
        }
        let back = watch.observe([(0, vmc, Liveness::Live)].into_iter());
        assert!(matches!(&back[..], [Transition::Back(_)]));
        assert!(
            watch
                .observe([(0, vmc, Liveness::Live)].into_iter())
                .is_empty()
        );
    }
}
