//! `pliant eval scenes` in-process on the default avatar (paper §4.2): every scene with the
//! scripted partner, the numbers the physics should give, and the CSV / PNG / JSON files.
//! Every run of every scene must keep the two avatars within 1 cm of each other.

use pliant_eval::EvalAvatar;
use pliant_eval::scenes::{self, Pictures, Role, SceneId, ScenesReport};

/// The limit on interpenetration between the avatars, m.
const MAX_PENETRATION_M: f64 = 0.01;

/// The scenes each test below plays; together they are every scene of the library.
const CONTACT: [SceneId; 4] = [
    SceneId::HighFive,
    SceneId::SlapWeak,
    SceneId::SlapStrong,
    SceneId::Punch,
];
const JOINED: [SceneId; 2] = [SceneId::Handshake, SceneId::Pull];
const PUSHING: [SceneId; 2] = [SceneId::BrushAway, SceneId::Hug];
const FALLING: [SceneId; 1] = [SceneId::FallingObjects];

/// Runs `ids` on the built-in avatar (both roles), with contact sheets into a temporary
/// folder, checks every file and that no run lets the avatars interpenetrate more than
/// [`MAX_PENETRATION_M`], and returns the report.
fn run_scenes(ids: &[SceneId], name: &str) -> ScenesReport {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    // PLIANT_SCENES_OUT keeps the files there for a look; by default a temporary folder.
    let keep = std::env::var_os("PLIANT_SCENES_OUT").map(std::path::PathBuf::from);
    let dir = keep.clone().map_or_else(
        || std::env::temp_dir().join(format!("pliant-eval-scenes-{name}-{}", std::process::id())),
        |d| d.join(name),
    );
    let mut options =
        scenes::ScenesOptions::new(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
    options.scenes = ids.to_vec();
    options.models = Some([&avatar, &avatar]);
    options.frame_size = (240, 180);
    options.out_dir = Some(dir.clone());
    let report = scenes::run(&options).expect("scenes run");
    eprintln!("{report}");

    for run in &report.runs {
        let csv = dir.join(format!("scene_{}.csv", run.label));
        let text = std::fs::read_to_string(&csv).expect("csv exists");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        assert_eq!(header[..2], ["time_s", "penetration_m"]);
        assert_eq!(header.len(), 3 + run.probes.len());
        let mut rows = 0;
        for line in lines {
            let cells: Vec<f64> = line
                .split(',')
                .map(|c| c.parse::<f64>().expect("numeric cell"))
                .collect();
            assert_eq!(cells.len(), header.len());
            rows += 1;
        }
        assert!(rows > 200, "{}: {rows} rows", run.label);
        let png = dir.join(format!("scene_{}.png", run.label));
        match &report.pictures {
            Pictures::Written => {
                let image = image::open(&png).expect("contact sheet decodes");
                assert!(image.width() >= 3 * 240 && image.height() >= 2 * 180);
            }
            Pictures::Skipped(why) => {
                eprintln!("pictures skipped: {why}");
                assert!(!png.exists());
            }
            Pictures::NotRequested => panic!("models and a folder were given"),
        }
        assert_eq!(run.sim_resets, 0, "{}: the simulation blew up", run.label);
        assert!(
            run.max_penetration_m <= MAX_PENETRATION_M,
            "{}: avatars interpenetrate {:.4} m at {:.2} s ({:?})",
            run.label,
            run.max_penetration_m,
            run.max_penetration_at_s,
            run.max_penetration_bones
        );
    }
    let played: usize = ids.iter().map(|id| id.subject_k_stiffs().len()).sum();
    assert_eq!(report.runs.len(), played, "one run per scene variant");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("scenes.json")).expect("json"))
            .expect("json parses");
    assert_eq!(
        json["runs"].as_array().map(Vec::len),
        Some(report.runs.len())
    );
    if keep.is_none() {
        std::fs::remove_dir_all(dir).expect("clean up");
    }
    report
}

fn peak(report: &ScenesReport, label: &str, probe: &str) -> f64 {
    report
        .run(label)
        .and_then(|r| r.probe(probe))
        .unwrap_or_else(|| panic!("{label} has {probe}"))
        .peak_disp_m
}

#[test]
fn contact_scenes_move_both_avatars_and_braced_ones_less() {
    let report = run_scenes(&CONTACT, "contact");
    // High five: both hands are pushed back on contact.
    for probe in ["subject_right_hand", "partner_left_hand"] {
        let d = peak(&report, "high-five", probe);
        assert!(d > 0.01, "high five {probe} moved {d:.4} m");
    }
    // Slap: the head gives, less when braced.
    let weak_relaxed = peak(&report, "slap-weak-k1", "subject_head");
    let weak_braced = peak(&report, "slap-weak-k9", "subject_head");
    assert!(
        weak_braced < weak_relaxed,
        "weak slap: k_stiff 9 head {weak_braced:.4} m vs k_stiff 1 {weak_relaxed:.4} m"
    );
    let relaxed = peak(&report, "slap-strong-k1", "subject_head");
    let braced = peak(&report, "slap-strong-k9", "subject_head");
    assert!(
        relaxed > 0.02,
        "strong slap moved the relaxed head {relaxed:.4} m"
    );
    assert!(
        braced < relaxed,
        "k_stiff 9 head {braced:.4} m vs k_stiff 1 {relaxed:.4} m"
    );
    // Punch: the chest gives.
    let chest = peak(&report, "punch", "subject_chest");
    assert!(chest > 0.01, "punch moved the chest {chest:.4} m");
}

#[test]
fn joined_hands_drag_and_the_braced_avatar_wins_the_pull() {
    let report = run_scenes(&JOINED, "joined");
    for label in ["handshake", "pull"] {
        let run = report.run(label).expect("run");
        assert!(
            run.events
                .iter()
                .any(|e| e.outcome.starts_with("spring attached")),
            "{label}: {:?}",
            run.events
        );
    }
    // The shaking partner drags the subject's held hand along.
    let dragged = peak(&report, "handshake", "subject_right_hand");
    assert!(
        dragged > 0.02,
        "handshake dragged the subject's hand {dragged:.4} m"
    );
    let pull = report.run("pull").expect("pull");
    let braced = peak(&report, "pull", "subject_right_hand");
    let relaxed = peak(&report, "pull", "partner_right_hand");
    assert_eq!(
        pull.winner,
        Some(Role::Subject),
        "braced hand {braced:.4} m vs relaxed {relaxed:.4} m"
    );
    assert!(
        relaxed > 2.0 * braced,
        "braced {braced:.4} m vs relaxed {relaxed:.4} m"
    );
}

#[test]
fn heavy_objects_move_the_body_more_and_k_stiff_9_endures() {
    let report = run_scenes(&FALLING, "falling");
    let ball = peak(&report, "falling-objects", "head_ball_1kg_k1");
    let cube = peak(&report, "falling-objects", "head_cube_3kg_k1");
    let weight = peak(&report, "falling-objects", "head_weight_10kg_k1");
    let braced = peak(&report, "falling-objects", "head_weight_10kg_k9");
    // The heavy weight against the light ones; the 1 kg ball and the 3 kg cube land
    // differently (a ball rolls off the crown, a cube sits), so they are not ordered.
    assert!(
        weight > cube && weight > ball,
        "10 kg {weight:.4} m, 3 kg {cube:.4} m, 1 kg {ball:.4} m"
    );
    assert!(
        braced < weight,
        "k_stiff 9 {braced:.4} m vs k_stiff 1 {weight:.4} m"
    );
}

#[test]
fn the_stiffer_avatar_brushes_away_and_the_braced_one_refuses_the_hug() {
    let report = run_scenes(&PUSHING, "pushing");
    // Brushing away: the stroking partner's k_stiff mirrors the subject's; the stiffer of
    // the two moves the other (its hand or forearm moves less from its input).
    let braced = report.run("brush-away-k9").expect("brush-away-k9");
    assert_eq!((braced.subject_k_stiff, braced.partner_k_stiff), (9.0, 1.0));
    assert_eq!(braced.winner, Some(Role::Subject), "{:?}", braced.probes);
    let relaxed = report.run("brush-away-k1").expect("brush-away-k1");
    assert_eq!(relaxed.winner, Some(Role::Partner), "{:?}", relaxed.probes);
    // The brush pushes the relaxed partner's hand well off the arm it strokes.
    let brushed = peak(&report, "brush-away-k9", "partner_right_hand");
    assert!(brushed > 0.05, "brushed-away hand moved {brushed:.4} m");
    // Refusing a hug: the braced subject pushes the relaxed partner back by the chest and
    // stays put itself; the pushed partner's feet slide.
    let hug = report.run("hug").expect("hug");
    assert_eq!(hug.winner, Some(Role::Subject), "{:?}", hug.probes);
    let pushed = peak(&report, "hug", "partner_chest");
    let held = peak(&report, "hug", "subject_chest");
    assert!(
        pushed > 0.02 && pushed > 3.0 * held,
        "partner chest {pushed:.4} m, subject chest {held:.4} m"
    );
    for foot in ["partner_left_foot", "partner_right_foot"] {
        let slide = peak(&report, "hug", foot);
        assert!(slide.is_finite() && slide < 0.2, "{foot} slid {slide:.4} m");
    }
}

#[test]
fn the_tests_above_play_every_scene_including_brush_away_and_hug() {
    let played: Vec<SceneId> = [&CONTACT[..], &JOINED, &PUSHING, &FALLING].concat();
    for id in SceneId::ALL {
        assert!(played.contains(&id), "{} is not played", id.name());
    }
    assert_eq!(played.len(), SceneId::ALL.len());
    for name in ["brush-away", "hug"] {
        assert!(
            SceneId::parse(name).is_some_and(|id| SceneId::ALL.contains(&id)),
            "{name} is a scene"
        );
    }
}
