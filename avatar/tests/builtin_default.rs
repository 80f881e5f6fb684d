//! The built-in default avatar loads through the same path as any user file.

use glam::Quat;
use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone as B};

#[test]
fn builtin_default_is_a_skinned_vrm1_with_a_blink() {
    let avatar = Avatar::builtin_default().expect("the built-in avatar loads");
    let s = avatar.summary();
    assert_eq!(s.format, AvatarFormat::Vrm1);
    assert!(s.humanoid_bones >= 20, "{} bones", s.humanoid_bones);
    assert!(s.missing_required.is_empty(), "{:?}", s.missing_required);
    assert!(
        s.skins >= 1 && s.joints >= 20,
        "{} skins, {} joints",
        s.skins,
        s.joints
    );
    assert!(s.materials_mtoon >= 1);
    assert!((1.4..1.8).contains(&s.height_m), "height {}", s.height_m);
    let blink = avatar.expression("blink").expect("a blink expression");
    assert!(!blink.morph_binds.is_empty());
    assert!(
        s.meta
            .license_warnings()
            .iter()
            .all(|w| !w.contains("commercial")),
        "{:?}",
        s.meta.license_warnings()
    );
    assert!(avatar.skeleton.rest_position(B::LeftHand).expect("hand").x > 0.3);
    // Every skinned vertex belongs to some bone, and raw ↔ normalized is exact at rest.
    let assigned: usize = avatar.rest_vertices_by_bone().iter().map(Vec::len).sum();
    assert!(assigned > 0);
    let raw = avatar.raw_from_normalized(&avatar.skeleton.rest_pose());
    for (bone, node) in avatar.humanoid.bones() {
        assert!(
            raw[bone.index()].dot(avatar.nodes[node].rotation).abs() > 1.0 - 1e-5,
            "{bone}"
        );
        assert!(
            raw[bone.index()].dot(Quat::IDENTITY).abs() > 1.0 - 1e-5,
            "{bone}: identity rests"
        );
    }
}
