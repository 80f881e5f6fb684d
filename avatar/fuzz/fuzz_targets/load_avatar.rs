//! Feeds arbitrary bytes to the avatar loader: it must return `Ok` or `Err`, never panic,
//! overflow or run out of memory.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(avatar) = pliant_avatar::Avatar::from_slice(data) {
        // Exercise the pose paths too: they index by node and joint.
        let rest = avatar.skeleton.rest_pose();
        let world = avatar.node_world_matrices(&rest);
        for skin in 0..avatar.skins.len() {
            let _ = avatar.joint_matrices(skin, &world);
        }
        let _ = avatar.rest_vertices_by_bone();
        let _ = avatar.summary().to_string();
    }
});
