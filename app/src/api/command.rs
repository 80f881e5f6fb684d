//! What the API asks the runtime to do: throw items, clear them, fire a trigger, change an
//! avatar, start or stop a scene preset.

use std::sync::Arc;

use pliant_avatar::HumanoidBone;

use super::catalogue::{GiftItem, GiftTrigger, ThrowFrom};
use super::control::AvatarControl;
use super::scene::SceneOrder;

/// One run of identical throws: `count` of `item`, the first after `delay_s`, then one
/// every `interval_s`, each aimed at `target` and coming `from` a side.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrowOrder {
    /// What to throw (the runtime reads mass, size, shape and picture from it).
    pub item: Arc<GiftItem>,
    /// How many; at least 1, already clamped to the configured maximum and the object cap.
    pub count: u32,
    /// Seconds between consecutive throws of this order.
    pub interval_s: f32,
    /// Seconds from now until the first throw (orders of one barrage are staggered).
    pub delay_s: f32,
    /// The bone the items fly at.
    pub target: HumanoidBone,
    /// Where they come from.
    pub from: ThrowFrom,
}

/// A request from the API to the runtime, delivered through a channel that the runtime
/// drains once per sim step with [`RuntimeEnd::try_next_command`](super::RuntimeEnd).
#[must_use = "a command does nothing until the runtime applies it"]
#[derive(Clone, Debug, PartialEq)]
pub enum ApiCommand {
    /// Throw one run of items (`POST /api/throw`, `/ws` throw, single-item T.I.T.S. throws).
    Throw(ThrowOrder),
    /// Throw several runs (a T.I.T.S. throw whose random picks differ between items).
    Barrage(Vec<ThrowOrder>),
    /// A trigger fired; its throws are already planned (items picked, counts clamped).
    ActivateTrigger {
        /// The trigger.
        trigger: Arc<GiftTrigger>,
        /// Its planned throws.
        throws: Vec<ThrowOrder>,
    },
    /// Remove every gift object and cancel queued throws.
    Clear,
    /// Change an avatar's k_stiff, controller or expression (`POST /api/avatars/{index}`).
    Avatar(AvatarControl),
    /// Start or stop a live scene preset (`POST /api/scene`).
    Scene(SceneOrder),
}

impl ApiCommand {
    /// The throws this command asks for (empty for [`ApiCommand::Clear`],
    /// [`ApiCommand::Avatar`] and [`ApiCommand::Scene`]).
    pub fn orders(&self) -> &[ThrowOrder] {
        match self {
            ApiCommand::Throw(order) => std::slice::from_ref(order),
            ApiCommand::Barrage(orders) | ApiCommand::ActivateTrigger { throws: orders, .. } => {
                orders
            }
            ApiCommand::Clear | ApiCommand::Avatar(_) | ApiCommand::Scene(_) => &[],
        }
    }

    /// The trigger that threw this command's gifts, if a trigger did (hits name it).
    pub fn trigger(&self) -> Option<&Arc<GiftTrigger>> {
        match self {
            ApiCommand::ActivateTrigger { trigger, .. } => Some(trigger),
            _ => None,
        }
    }

    /// How many objects this command will spawn.
    pub fn gift_count(&self) -> u64 {
        self.orders().iter().map(|o| u64::from(o.count)).sum()
    }
}

/// Groups consecutive equal picks into orders: picks `[a, a, b, a]` at interval `dt` become
/// `a×2 at 0`, `b×1 at 2·dt`, `a×1 at 3·dt`, so the barrage keeps its rhythm.
pub(crate) fn orders_from_picks(
    picks: &[Arc<GiftItem>],
    interval_s: f32,
    target: HumanoidBone,
    from: ThrowFrom,
) -> Vec<ThrowOrder> {
    let mut orders: Vec<ThrowOrder> = Vec::new();
    for (index, item) in picks.iter().enumerate() {
        match orders.last_mut() {
            Some(last) if Arc::ptr_eq(&last.item, item) => last.count += 1,
            _ => orders.push(ThrowOrder {
                item: Arc::clone(item),
                count: 1,
                interval_s,
                delay_s: index as f32 * interval_s,
                target,
                from,
            }),
        }
    }
    orders
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::catalogue::GiftCatalogue;

    #[test]
    fn picks_group_into_staggered_orders() {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        let a = Arc::clone(catalogue.find_item("box").expect("box"));
        let b = Arc::clone(catalogue.find_item("ball").expect("ball"));
        let picks = [a.clone(), a.clone(), b.clone(), a.clone()];
        let orders = orders_from_picks(&picks, 0.1, HumanoidBone::Head, ThrowFrom::Left);
        let summary: Vec<_> = orders
            .iter()
            .map(|o| (o.item.id.as_str(), o.count, o.delay_s))
            .collect();
        assert_eq!(summary.len(), 3);
        assert_eq!(summary[0], ("box", 2, 0.0));
        assert_eq!(summary[1].0, "ball");
        assert!((summary[1].2 - 0.2).abs() < 1e-6);
        assert!((summary[2].2 - 0.3).abs() < 1e-6);
        let command = ApiCommand::Barrage(orders);
        assert_eq!(command.gift_count(), 4);
        assert_eq!(ApiCommand::Clear.gift_count(), 0);
    }

    #[test]
    fn throw_from_parses_lower_case() {
        let from: ThrowFrom = serde_json::from_str("\"random\"").expect("parses");
        assert_eq!(from, ThrowFrom::Random);
        assert!(serde_json::from_str::<ThrowFrom>("\"sideways\"").is_err());
    }
}
