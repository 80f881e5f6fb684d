//! `pliant probe bvh` on the shared CMU walk (subject 131, trial 01): the report's shape, the
//! detected and an explicit unit scale, and the JSON keys.

use pliant_eval::probe;
use pliant_testkit::shared_file;

const FILE: &str = "mocap/cmu_131_01_start_walk_stop.bvh";

#[test]
fn probe_reports_the_cmu_walk() {
    let Some(path) = shared_file("probe_reports_the_cmu_walk", FILE) else {
        return;
    };
    let report = probe::bvh(&path, None).expect("probe");
    assert_eq!((report.frames, report.joints), (994, 31));
    assert!((report.fps - 120.0).abs() < 0.01);
    assert!(report.mapped_bones.len() >= 17, "{:?}", report.mapped_bones);
    assert!(report.unmapped.iter().any(|n| n == "LHipJoint"));
    assert!((1.2..1.9).contains(&report.height_m), "{}", report.height_m);
    let explicit = probe::bvh(&path, Some(0.1)).expect("probe");
    assert!((explicit.height_m / report.height_m - 0.1 / 0.056_444).abs() < 0.01);
    let json = serde_json::to_value(&report).expect("json");
    for key in [
        "frames",
        "fps",
        "joints",
        "mapped_bones",
        "unmapped",
        "height_m",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
}
