//! Our VMC sender → our VMC receiver over loopback reproduces the pose.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use glam::{EulerRot, Quat, Vec3};
use pliant_avatar::mannequin;
use pliant_input::vmc::{VmcReceiver, VmcReceiverConfig, VmcSender};

#[test]
fn sender_to_receiver_round_trip_within_1e_5() {
    let receiver = VmcReceiver::start(VmcReceiverConfig {
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..VmcReceiverConfig::default()
    })
    .expect("binds");
    let skeleton = mannequin::skeleton();
    let sender = VmcSender::new(receiver.local_addr(), skeleton.clone()).expect("sender");
    let mut pose = skeleton.rest_pose();
    pose.hips_position = Vec3::new(0.12, 0.87, -0.31);
    for (i, bone) in skeleton.bones().enumerate() {
        let k = i as f32;
        pose.set_rotation(
            bone,
            Quat::from_euler(EulerRot::YXZ, 0.3 * k.sin(), 0.2 * k.cos(), -0.1 * k),
        );
    }
    let datagrams = sender.send_pose(&pose, 1.5).expect("sends");
    assert!(datagrams >= 2, "split under 1.4 KB");

    let deadline = Instant::now() + Duration::from_secs(5);
    while receiver.counters().packets < datagrams as u64 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(receiver.counters().malformed, 0);
    let body = receiver.frame().and_then(|f| f.body).expect("body");
    assert!((body.hips_position - pose.hips_position).length() < 1e-5);
    for bone in skeleton.bones() {
        let (got, want) = (body.rotation(bone), pose.rotation(bone));
        // q and −q are the same rotation.
        let error = (got - want).length().min((got + want).length());
        assert!(error < 1e-5, "{bone}: {got} vs {want}");
    }
    assert_eq!(receiver.with_state(|s| s.sender_time()), Some(1.5));
}
