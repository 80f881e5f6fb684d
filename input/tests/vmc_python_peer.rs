//! The VMC receiver against a real external sender: python-osc sending
//! VirtualMotionCapture-style traffic over loopback, with 1000 garbage datagrams mixed in.

use std::io::BufReader;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use glam::Vec3;
use pliant_avatar::{HumanoidBone, mannequin};
use pliant_input::recording::frames::{FrameFileHeader, FrameRecorder, read_frames};
use pliant_input::recording::packets::{read_packet_log, replay_into_state};
use pliant_input::vmc::{VmcReceiver, VmcReceiverConfig, VmcState};
use pliant_input::{Liveness, TrackingSource};
use pliant_testkit::{python, python_has, require};

const FRAMES: usize = 30;
const GARBAGE: usize = 1000;

fn peer_script() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/peers/vmc_sender.py")
}

fn assert_near(actual: Vec3, expected: Vec3, what: &str) {
    assert!(
        (actual - expected).length() < 1e-5,
        "{what}: {actual} vs {expected}"
    );
}

#[test]
fn python_osc_performer_is_decoded_in_our_world() {
    let test = "python_osc_performer_is_decoded_in_our_world";
    if !require(
        python_has("pythonosc"),
        test,
        "python3 with python-osc (a venv with python-osc; PLIANT_PYTHON names its python)",
    ) {
        return;
    }
    let receiver = VmcReceiver::start(VmcReceiverConfig {
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..VmcReceiverConfig::default()
    })
    .expect("binds loopback");
    let log = std::env::temp_dir().join(format!("pliant-input-peer-{}.vmclog", std::process::id()));
    receiver.start_recording(&log).expect("recording starts");

    let output = Command::new(python())
        .arg(peer_script())
        .args(["--port", &receiver.local_addr().port().to_string()])
        .args([
            "--frames",
            &FRAMES.to_string(),
            "--garbage",
            &GARBAGE.to_string(),
        ])
        .output()
        .expect("python3 runs");
    assert!(
        output.status.success(),
        "peer failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("peer prints JSON");
    let datagrams = summary["datagrams"].as_u64().expect("datagram count");
    assert_eq!(summary["garbage"].as_u64(), Some(GARBAGE as u64));

    let deadline = Instant::now() + Duration::from_secs(5);
    while receiver.counters().packets < datagrams && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    let counters = receiver.counters();
    assert_eq!(counters.packets, datagrams, "every datagram arrived");
    assert_eq!(
        counters.malformed, GARBAGE as u64,
        "each garbage datagram counted once"
    );
    // No frame lost: every bone message and every frame's T arrived and was applied.
    assert_eq!(counters.bone_messages, (55 * FRAMES) as u64);
    assert_eq!(counters.time_messages, FRAMES as u64);
    assert!(
        counters.ignored >= FRAMES as u64,
        "Setting/Color ignored, not malformed"
    );
    assert_eq!(receiver.with_state(VmcState::bones_seen), 55);
    assert_eq!(
        receiver.with_state(|s| s.status().and_then(|s| s.calibration_state)),
        Some(3)
    );

    let frame = receiver.frame().expect("a frame");
    // Handedness: the performer's left controller at Unity (−0.45, 1.2, 0.3) is our avatar's
    // left hand, on the mannequin's left-hand side (+X), still in front (+Z).
    let mannequin_left_hand = mannequin::skeleton()
        .rest_position(HumanoidBone::LeftHand)
        .expect("hand");
    let left = frame.left_hand.expect("left hand").translation;
    assert_near(left, Vec3::new(0.45, 1.2, 0.3), "left hand");
    assert_eq!(left.x.signum(), mannequin_left_hand.x.signum());
    assert_near(
        frame.right_hand.expect("right hand").translation,
        Vec3::new(-0.45, 1.1, 0.3),
        "right hand",
    );
    assert_near(
        frame.head.expect("head").translation,
        Vec3::new(0.0, 1.5, 0.05),
        "head (scaled, not /Local)",
    );
    assert_eq!(frame.trackers.len(), 1);
    assert_eq!(frame.trackers[0].serial, "LHR-TRK00001");
    // Analog values from /VMC/Ext/Con active=2.
    assert_eq!(frame.left.trigger, Some(0.75));
    assert_eq!(frame.right.trigger, Some(0.25));
    assert_eq!(frame.left.grip, Some(0.5));
    assert_eq!(frame.buttons.get("right:ClickMenu"), Some(&true));
    assert_eq!(frame.blendshapes.get("Joy"), Some(&0.8));
    assert_eq!(
        pliant_input::StiffnessMapping::default().k_stiff(&frame),
        3.0,
        "1 + 8·0.25 (right)"
    );
    // The body: the last frame's hips (Unity x = 0.29 → ours −0.29), and the left arm that
    // Unity turned forward points forward for us too.
    let body = frame.body.as_ref().expect("body");
    assert_near(
        body.hips_position,
        Vec3::new(-0.01 * (FRAMES - 1) as f32, 0.9, 0.0),
        "hips",
    );
    let skeleton = mannequin::skeleton();
    let world = skeleton.world_transforms(body);
    let arm = world[HumanoidBone::LeftLowerArm.index()].translation
        - world[HumanoidBone::LeftUpperArm.index()].translation;
    assert!(
        arm.normalize_or_zero().dot(Vec3::Z) > 0.999,
        "left arm points forward: {arm}"
    );

    // Liveness: silent for > 0.5 s → lost, last frame held.
    let clock = receiver.clock();
    std::thread::sleep(Duration::from_millis(600));
    let mut receiver = receiver;
    assert!(matches!(
        receiver.liveness(clock.now()),
        Liveness::Lost { .. }
    ));
    assert_eq!(
        receiver.frame_at(clock.now()).as_ref(),
        Some(&frame),
        "holds the last pose"
    );

    // The raw packet log replays through the same decode path to the same state.
    assert_eq!(receiver.stop_recording().expect("stops"), datagrams);
    let (header, packets) =
        read_packet_log(BufReader::new(std::fs::File::open(&log).expect("log"))).expect("reads");
    let _ = std::fs::remove_file(&log);
    assert_eq!(header.port, Some(receiver.local_addr().port()));
    let mut replayed = VmcState::new();
    replay_into_state(&mut replayed, &packets, 0.0);
    assert_eq!(replayed.counters(), receiver.counters());
    let mut replayed_frame = replayed.frame().expect("frame");
    replayed_frame.timestamp = frame.timestamp;
    assert_eq!(replayed_frame, frame);

    // And the live frame survives our own frame recording bit for bit.
    let mut recorder =
        FrameRecorder::new(Vec::new(), &FrameFileHeader::new(receiver.describe())).expect("header");
    recorder.record(&frame).expect("record");
    let (bytes, _) = recorder.finish().expect("finish");
    let (_, back) = read_frames(bytes.as_slice()).expect("read");
    assert_eq!(back, [frame]);
}
