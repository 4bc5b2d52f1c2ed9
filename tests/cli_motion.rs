//! `migu motion plan` on the shipped scene: a trajectory, or a clear reason.

use std::process::Command;

fn migu(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// The JSON a successful run wrote to `out` (the run's stderr shown if it failed).
fn succeeded_with_json(o: &std::process::Output, out: &std::path::Path) -> serde_json::Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

const SCENE: &str = "domains/scenes/table_box.json";
const GOAL: &str = r#"{"torso_lift_joint": 0.3, "shoulder_pan_joint": 0.2, "shoulder_lift_joint": 0.3, "elbow_flex_joint": 1.2, "wrist_flex_joint": 1.2, "upperarm_roll_joint": 0.0}"#;

#[test]
fn plans_a_timed_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.json");
    let o = migu(&[
        "motion",
        "plan",
        SCENE,
        "--group",
        "arm_with_torso",
        "--goal",
        GOAL,
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v = succeeded_with_json(&o, &out);
    assert_eq!(v["trajectory"]["joints"].as_array().unwrap().len(), 8);
    assert!(v["duration_s"].as_f64().unwrap() > 0.0);
    let last = v["path"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_array()
        .unwrap()
        .clone();
    assert!(
        (last[1].as_f64().unwrap() - 0.2).abs() < 1e-12,
        "ends at the goal"
    );
}

#[test]
fn explains_failures() {
    let o = migu(&[
        "motion",
        "plan",
        SCENE,
        "--group",
        "arm_with_torso",
        "--goal",
        r#"{"elbow": 1.0}"#,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("joint `elbow` is not in group `arm_with_torso`")
    );
    let o = migu(&[
        "motion",
        "plan",
        SCENE,
        "--group",
        "arm_with_torso",
        "--goal",
        r#"{"shoulder_pan_joint": 0.2, "elbow_flex_joint": 1.2}"#,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains(
        "no goal configuration is valid: l_gripper_finger_link touches torso_fixed_link"
    ));
}

/// A two-problem MotionBenchMaker file: a swing of the arm past a box, and a problem whose
/// goal is inside the box (flagged valid by the file, refused by our model).
fn mbm_file(start_len: usize) -> String {
    let start: Vec<f64> = [0.1, 1.32, 1.4, -0.2, 1.72, 0.0, 1.66, 0.0][..start_len].to_vec();
    let problem = |goal: [f64; 8]| {
        serde_json::json!({
            "box": [{"name": "shelf", "half_extents": [0.2, 0.2, 0.02],
                     "position": [0.75, 0.0, 0.45], "orientation_quat_xyzw": [0.0, 0.0, 0.0, 1.0]}],
            "start": start, "goals": [goal], "valid": true
        })
    };
    serde_json::json!({
        "robot": "fetch",
        "joints": ["torso_lift_joint", "shoulder_pan_joint", "shoulder_lift_joint",
                   "upperarm_roll_joint", "elbow_flex_joint", "forearm_roll_joint",
                   "wrist_flex_joint", "wrist_roll_joint"],
        "problems": {"tiny": [
            problem([0.2, -0.6, 0.3, 0.0, 1.2, 0.0, 1.2, 0.0]),
            problem([0.1, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]),
        ]}
    })
    .to_string()
}

#[test]
fn benchmarks_a_motionbenchmaker_file() {
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("p.json"), dir.path().join("r.json"));
    std::fs::write(&file, mbm_file(8)).unwrap();
    let o = migu(&[
        "bench",
        "mbm",
        file.to_str().unwrap(),
        "--search-stride",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let v = succeeded_with_json(&o, &out);
    let tiny = &v["sets"]["tiny"];
    assert_eq!(tiny["problems"], 2);
    assert_eq!(
        tiny["valid"], 1,
        "the goal inside the shelf is refused: {v}"
    );
    assert_eq!(tiny["solved"], 1);
    assert_eq!(tiny["recheck_failures"], 0);
    let rows = v["problems"].as_array().unwrap();
    assert_eq!(
        (rows[0]["valid"].as_bool(), rows[0]["solved"].as_bool()),
        (Some(true), Some(true))
    );
    assert_eq!(rows[1]["valid"].as_bool(), Some(false));
    // A stride of 0 is refused by name.
    let o = migu(&[
        "bench",
        "mbm",
        file.to_str().unwrap(),
        "--search-stride",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--search-stride"));
    // A start with too few values is refused with the problem it is in.
    std::fs::write(&file, mbm_file(7)).unwrap();
    let o = migu(&["bench", "mbm", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("problems.tiny[0]") && err.contains("one per joint"),
        "{err}"
    );
}
