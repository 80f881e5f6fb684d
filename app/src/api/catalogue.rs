//! The gift catalogue: what viewers can throw (items) and the named presets the streamer set
//! up (triggers). Physics-free: an item is a shape kind with mass, size and bounciness that
//! the runtime turns into a body.

use std::sync::{Arc, RwLock};

use pliant_avatar::HumanoidBone;
use serde::{Deserialize, Serialize};

use super::gift_shape::GiftShape;
use super::icons;

/// The catalogue as the app and the API servers share it; the UI may add items while the
/// servers read it.
pub type SharedCatalogue = Arc<RwLock<GiftCatalogue>>;

/// Why an item could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CatalogueError {
    /// The picture file could not be read.
    #[error("cannot read picture {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The picture could not be decoded or encoded.
    #[error("bad picture: {0}")]
    Image(image::ImageError),
    /// A parameter is out of its range.
    #[error("invalid item: {0}")]
    Invalid(String),
}

/// Where thrown items come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrowFrom {
    /// Dropped from above the target.
    #[default]
    Above,
    /// Thrown from the screen's left edge.
    Left,
    /// Thrown from the screen's right edge.
    Right,
    /// Thrown from in front (from the camera).
    Front,
    /// One of the above, picked per item by the runtime.
    Random,
}

/// One throwable item.
#[derive(Clone, Debug, PartialEq)]
pub struct GiftItem {
    /// Stable id used in URLs and commands (`box`, `ball`, `weight-10t`, or a slug of a user
    /// item's name).
    pub id: String,
    /// A stable GUID derived from `id`, for T.I.T.S. clients.
    pub guid: String,
    /// Display name.
    pub name: String,
    /// Mass in kilograms.
    pub mass_kg: f32,
    /// Characteristic size (edge or diameter) in metres.
    pub size_m: f32,
    /// Restitution, 0 (dead) to 1 (perfectly elastic).
    pub bounciness: f32,
    /// Body shape kind.
    pub shape: GiftShape,
    /// Whether the app ships it (built-ins cannot be removed).
    pub builtin: bool,
    /// Seconds before this item may be thrown again; `0` = no own cooldown.
    pub cooldown_s: f32,
    /// Its picture: a 256×256 PNG.
    pub png: Arc<[u8]>,
}

/// What a user item is made from; the app persists these and rebuilds items at start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UserItemSpec {
    /// Display name (its id is a slug of it).
    pub name: String,
    /// The PNG (or JPEG) shown on the item.
    pub picture: std::path::PathBuf,
    /// Mass in kilograms.
    pub mass_kg: f32,
    /// Width in metres.
    pub size_m: f32,
    /// Restitution, 0 to 1.
    pub bounciness: f32,
}

/// A named gift preset the streamer set up ("Hydrate", "Barrage"), fired by
/// `TITSTriggerActivateRequest`, `POST /api/trigger` or the app.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GiftTrigger {
    /// A stable GUID derived from its name.
    pub id: String,
    /// Display name.
    pub name: String,
    /// Item ids; each throw picks one at random (repeat an id to weight it).
    pub items: Vec<String>,
    /// How many items it throws.
    pub count: u32,
    /// Seconds between its throws.
    pub interval_s: f32,
    /// The bone its items fly at.
    pub target: HumanoidBone,
    /// Where its items come from.
    pub from: ThrowFrom,
    /// Seconds before it may fire again; `0` = only the global trigger cooldown.
    pub cooldown_s: f32,
}

impl GiftTrigger {
    /// A trigger with a GUID derived from `name`.
    pub fn new(name: &str, items: &[&str], count: u32, interval_s: f32, from: ThrowFrom) -> Self {
        GiftTrigger {
            id: stable_guid("trigger", name),
            name: name.to_owned(),
            items: items.iter().map(|s| (*s).to_owned()).collect(),
            count,
            interval_s,
            target: HumanoidBone::Head,
            from,
            cooldown_s: 0.0,
        }
    }
}

/// The list of items and triggers.
#[derive(Clone, Debug, Default)]
pub struct GiftCatalogue {
    items: Vec<Arc<GiftItem>>,
    triggers: Vec<Arc<GiftTrigger>>,
}

impl GiftCatalogue {
    /// An empty catalogue.
    pub fn empty() -> Self {
        GiftCatalogue::default()
    }

    /// The built-in items (box, ball, "10 t" weight, plushie) with their generated icons,
    /// and three example triggers.
    pub fn builtin() -> Result<Self, CatalogueError> {
        let mut catalogue = GiftCatalogue::empty();
        let builtins = [
            ("box", "Box", 1.0, 0.25, 0.2, GiftShape::Box, [196, 140, 80]),
            (
                "ball",
                "Ball",
                0.45,
                0.22,
                0.75,
                GiftShape::Ball,
                [220, 60, 60],
            ),
            (
                "weight-10t",
                "10 t weight",
                10_000.0,
                0.5,
                0.0,
                GiftShape::Weight,
                [70, 72, 84],
            ),
            (
                "plushie",
                "Plushie",
                0.3,
                0.3,
                0.1,
                GiftShape::Plushie,
                [236, 170, 200],
            ),
        ];
        for (id, name, mass_kg, size_m, bounciness, shape, colour) in builtins {
            let png = icons::builtin_icon_png(shape, colour).map_err(CatalogueError::Image)?;
            catalogue.items.push(Arc::new(GiftItem {
                id: id.to_owned(),
                guid: stable_guid("item", id),
                name: name.to_owned(),
                mass_kg,
                size_m,
                bounciness,
                shape,
                builtin: true,
                cooldown_s: 0.0,
                png: png.into(),
            }));
        }
        catalogue.add_trigger(GiftTrigger::new(
            "Drop box",
            &["box"],
            1,
            0.05,
            ThrowFrom::Above,
        ));
        catalogue.add_trigger(GiftTrigger::new(
            "Barrage",
            &["box", "ball", "plushie"],
            20,
            0.05,
            ThrowFrom::Random,
        ));
        catalogue.add_trigger(GiftTrigger::new(
            "10 t weight",
            &["weight-10t"],
            1,
            0.05,
            ThrowFrom::Above,
        ));
        Ok(catalogue)
    }

    /// Wraps the catalogue for sharing with the API servers.
    pub fn into_shared(self) -> SharedCatalogue {
        Arc::new(RwLock::new(self))
    }

    /// All items, in display order.
    pub fn items(&self) -> &[Arc<GiftItem>] {
        &self.items
    }

    /// All triggers, in display order.
    pub fn triggers(&self) -> &[Arc<GiftTrigger>] {
        &self.triggers
    }

    /// Finds an item by id, GUID or name (the last two case-insensitively).
    pub fn find_item(&self, key: &str) -> Option<&Arc<GiftItem>> {
        let key = key.trim();
        self.items.iter().find(|i| i.id == key).or_else(|| {
            self.items
                .iter()
                .find(|i| i.guid.eq_ignore_ascii_case(key) || i.name.eq_ignore_ascii_case(key))
        })
    }

    /// Finds a trigger by GUID or name (case-insensitively).
    pub fn find_trigger(&self, key: &str) -> Option<&Arc<GiftTrigger>> {
        let key = key.trim();
        self.triggers
            .iter()
            .find(|t| t.id.eq_ignore_ascii_case(key) || t.name.eq_ignore_ascii_case(key))
    }

    /// Adds (or replaces, by GUID) a trigger.
    pub fn add_trigger(&mut self, trigger: GiftTrigger) -> Arc<GiftTrigger> {
        let trigger = Arc::new(trigger);
        match self.triggers.iter_mut().find(|t| t.id == trigger.id) {
            Some(slot) => *slot = Arc::clone(&trigger),
            None => self.triggers.push(Arc::clone(&trigger)),
        }
        trigger
    }

    /// Adds a user item whose picture is the PNG (or JPEG) file `spec.picture`.
    pub fn add_user_item(&mut self, spec: &UserItemSpec) -> Result<Arc<GiftItem>, CatalogueError> {
        let bytes = std::fs::read(&spec.picture).map_err(|source| CatalogueError::Read {
            path: spec.picture.display().to_string(),
            source,
        })?;
        self.add_user_item_from_bytes(
            &spec.name,
            &bytes,
            spec.mass_kg,
            spec.size_m,
            spec.bounciness,
        )
    }

    /// Adds a user item from an in-memory picture; its id is a slug of `name`, made unique.
    pub fn add_user_item_from_bytes(
        &mut self,
        name: &str,
        picture: &[u8],
        mass_kg: f32,
        size_m: f32,
        bounciness: f32,
    ) -> Result<Arc<GiftItem>, CatalogueError> {
        let name = name.trim();
        if name.is_empty() {
            return Err(CatalogueError::Invalid("the name is empty".into()));
        }
        if !(mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(CatalogueError::Invalid(format!(
                "mass {mass_kg} kg is not positive"
            )));
        }
        if !(size_m.is_finite() && size_m > 0.0 && size_m <= 10.0) {
            return Err(CatalogueError::Invalid(format!(
                "size {size_m} m is not in (0, 10]"
            )));
        }
        if !(0.0..=1.0).contains(&bounciness) {
            return Err(CatalogueError::Invalid(format!(
                "bounciness {bounciness} is not in [0, 1]"
            )));
        }
        let png = icons::fit_user_picture(picture).map_err(CatalogueError::Image)?;
        let id = self.unique_id(&slug(name));
        let item = Arc::new(GiftItem {
            guid: stable_guid("item", &id),
            id,
            name: name.to_owned(),
            mass_kg,
            size_m,
            bounciness,
            shape: GiftShape::PngBox,
            builtin: false,
            cooldown_s: 0.0,
            png: png.into(),
        });
        self.items.push(Arc::clone(&item));
        Ok(item)
    }

    /// Removes a user item by id; built-ins stay. Returns whether one was removed.
    pub fn remove_user_item(&mut self, id: &str) -> bool {
        let before = self.items.len();
        self.items.retain(|i| i.builtin || i.id != id);
        self.items.len() != before
    }

    fn unique_id(&self, base: &str) -> String {
        let taken = |id: &str| self.items.iter().any(|i| i.id == id);
        if !taken(base) {
            return base.to_owned();
        }
        (2..)
            .map(|n| format!("{base}-{n}"))
            .find(|id| !taken(id))
            .unwrap_or_else(|| base.to_owned())
    }
}

/// Lower-case ASCII letters and digits, runs of anything else become one `-`.
fn slug(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    let trimmed = out.trim_end_matches('-');
    if trimmed.is_empty() {
        "item".to_owned()
    } else {
        trimmed.to_owned()
    }
}

/// A GUID-formatted id that depends only on `kind` and `key`, so an item keeps its T.I.T.S.
/// ID across runs (bots store these). Two FNV-1a passes give 128 bits, stamped as an
/// RFC 9562 version-8 (custom) UUID.
pub fn stable_guid(kind: &str, key: &str) -> String {
    fn fnv1a(seed: u64, bytes: impl Iterator<Item = u8>) -> u64 {
        bytes.fold(seed, |hash, b| {
            (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }
    let text = || kind.bytes().chain([0u8]).chain(key.bytes());
    let hi = fnv1a(0xcbf2_9ce4_8422_2325, text());
    let lo = fnv1a(0x6c62_272e_07bb_0142, text().chain(*b"pliant"));
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&hi.to_be_bytes());
    bytes[8..].copy_from_slice(&lo.to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x80; // version 8
    bytes[8] = (bytes[8] & 0x3f) | 0x80; // RFC variant
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny_png() -> Vec<u8> {
        let image = image::RgbaImage::from_pixel(8, 8, image::Rgba([1, 2, 3, 255]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut bytes, image::ImageFormat::Png)
            .expect("encodes");
        bytes.into_inner()
    }

    #[test]
    fn builtins_have_stable_unique_guids() {
        let a = GiftCatalogue::builtin().expect("builtins");
        let b = GiftCatalogue::builtin().expect("builtins");
        let ids: Vec<_> = a.items().iter().map(|i| i.id.as_str()).collect();
        assert_eq!(ids, ["box", "ball", "weight-10t", "plushie"]);
        for (x, y) in a.items().iter().zip(b.items()) {
            assert_eq!(x.guid, y.guid);
        }
        let mut guids: Vec<_> = a.items().iter().map(|i| i.guid.clone()).collect();
        guids.extend(a.triggers().iter().map(|t| t.id.clone()));
        let count = guids.len();
        guids.sort();
        guids.dedup();
        assert_eq!(guids.len(), count, "GUIDs collide");
        for guid in &guids {
            assert_eq!(guid.len(), 36);
            assert_eq!(guid.matches('-').count(), 4);
            assert_eq!(&guid[14..15], "8", "version nibble in {guid}");
        }
    }

    #[test]
    fn finds_by_id_guid_and_name() {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        let ball = catalogue.find_item("ball").expect("by id");
        assert_eq!(
            catalogue
                .find_item(&ball.guid.to_uppercase())
                .map(|i| &i.id),
            Some(&ball.id)
        );
        assert_eq!(
            catalogue.find_item("10 T WEIGHT").map(|i| i.id.as_str()),
            Some("weight-10t")
        );
        assert!(catalogue.find_item("anvil").is_none());
        assert!(catalogue.find_trigger("barrage").is_some());
    }

    #[test]
    fn user_items_get_unique_slugs_and_validated_parameters() {
        let mut catalogue = GiftCatalogue::builtin().expect("builtins");
        let png = tiny_png();
        let a = catalogue
            .add_user_item_from_bytes("My Cat!", &png, 4.0, 0.4, 0.3)
            .expect("added");
        let b = catalogue
            .add_user_item_from_bytes("my cat", &png, 4.0, 0.4, 0.3)
            .expect("added");
        assert_eq!(a.id, "my-cat");
        assert_eq!(b.id, "my-cat-2");
        assert_ne!(a.guid, b.guid);
        assert_eq!(a.shape, GiftShape::PngBox);
        assert!(
            catalogue
                .add_user_item_from_bytes("x", &png, -1.0, 0.4, 0.3)
                .is_err()
        );
        assert!(
            catalogue
                .add_user_item_from_bytes("x", &png, 1.0, f32::NAN, 0.3)
                .is_err()
        );
        assert!(
            catalogue
                .add_user_item_from_bytes("x", &png, 1.0, 0.4, 2.0)
                .is_err()
        );
        assert!(
            catalogue
                .add_user_item_from_bytes("", &png, 1.0, 0.4, 0.3)
                .is_err()
        );
        assert!(
            catalogue
                .add_user_item_from_bytes("x", b"nope", 1.0, 0.4, 0.3)
                .is_err()
        );
        assert!(catalogue.remove_user_item("my-cat"));
        assert!(!catalogue.remove_user_item("box"), "built-ins stay");
    }

    #[test]
    fn missing_picture_file_is_a_read_error() {
        let mut catalogue = GiftCatalogue::empty();
        let spec = UserItemSpec {
            name: "ghost".into(),
            picture: "/nonexistent/ghost.png".into(),
            mass_kg: 1.0,
            size_m: 0.3,
            bounciness: 0.5,
        };
        assert!(matches!(
            catalogue.add_user_item(&spec),
            Err(CatalogueError::Read { .. })
        ));
    }
}
