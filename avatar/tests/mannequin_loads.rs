//! The default avatar goes through the same loader as any user file and comes out as a
//! complete VRM 1.0 avatar whose skeleton is exactly `mannequin::skeleton()`.

use glam::Vec3;
use pliant_avatar::mannequin::{self, DEFAULT_VRM};
use pliant_avatar::spring_bone::{ColliderShape, SpringTail};
use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone};

fn load() -> Avatar {
    Avatar::from_slice(DEFAULT_VRM).expect("the default avatar loads")
}

#[test]
fn default_avatar_loads_as_a_skinned_vrm1() {
    let avatar = load();
    assert_eq!(avatar.format, AvatarFormat::Vrm1);
    assert!(
        avatar.humanoid.len() >= 20,
        "{} bones",
        avatar.humanoid.len()
    );
    assert_eq!(avatar.skins.len(), 1);
    assert_eq!(
        avatar.skins[0].joints.len(),
        26,
        "22 humanoid + 4 ponytail joints"
    );
    assert!(avatar.mesh_instances.iter().all(|m| m.skin == Some(0)));
    assert!(avatar.warnings.is_empty(), "{:?}", avatar.warnings);
    assert_eq!(avatar.meta.name, "pliant mannequin");
    assert_eq!(avatar.meta.authors, ["pliant project"]);
    let vertices: usize = avatar
        .meshes
        .iter()
        .flat_map(|m| &m.primitives)
        .map(|p| p.positions.len())
        .sum();
    assert!(vertices > 3000);
}

#[test]
fn default_avatar_has_mtoon_materials_and_expressions() {
    let avatar = load();
    assert!(!avatar.materials.is_empty());
    assert!(avatar.materials.iter().all(|m| m.mtoon.is_some()));
    for name in ["blink", "blinkLeft", "blinkRight", "aa", "happy"] {
        let expression = avatar
            .expression(name)
            .unwrap_or_else(|| panic!("no {name}"));
        assert!(expression.is_preset);
        let bind = expression.morph_binds.first().expect("a morph bind");
        let mesh = &avatar.meshes[bind.mesh];
        assert_eq!(mesh.morph_target_names[bind.morph_index], name);
        assert_eq!(bind.weight, 1.0);
    }
}

#[test]
fn loaded_rest_skeleton_equals_the_mannequin_table() {
    let avatar = load();
    let expected = mannequin::skeleton();
    for bone in expected.bones() {
        let loaded = avatar.skeleton.rest_position(bone).expect("bone present");
        let want = expected.rest_position(bone).expect("bone present");
        assert!(
            (loaded - want).length() < 1e-5,
            "{bone}: {loaded} vs {want}"
        );
        assert_eq!(
            avatar.skeleton.parent(bone),
            expected.parent(bone),
            "{bone}"
        );
    }
    assert_eq!(avatar.skeleton.bones().count(), expected.bones().count());
    let rest = avatar.rest_node_world_matrices();
    let head = avatar.humanoid.node(HumanoidBone::Head).expect("head");
    assert!(
        (rest[head].w_axis.truncate() - Vec3::new(0.0, 1.45, 0.0)).length() < 1e-5,
        "head node at its rest position"
    );
}

#[test]
fn ponytail_spring_chain_and_colliders_load() {
    let avatar = load();
    assert_eq!(avatar.spring_chains.len(), 1);
    let chain = &avatar.spring_chains[0];
    assert_eq!(chain.joints.len(), 3, "4 nodes = 3 segments");
    for pair in chain.joints.windows(2) {
        assert_eq!(pair[0].tail, SpringTail::Node(pair[1].node));
    }
    assert_eq!(chain.collider_groups.len(), 2);
    let head = avatar.humanoid.node(HumanoidBone::Head).expect("head");
    assert!(avatar.spring_colliders.iter().any(|c| c.node == head
        && matches!(c.shape, ColliderShape::Sphere { radius, .. } if radius > 0.05)));
    assert!(
        avatar
            .spring_colliders
            .iter()
            .any(|c| matches!(c.shape, ColliderShape::Capsule { .. }))
    );
}
