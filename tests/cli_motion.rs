//! `migu motion plan` on the shipped scene: a trajectory, or a clear reason.

use std::process::Command;

fn migu(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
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
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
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
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("no goal configuration is valid: torso_lift_link touches wrist_roll_link")
    );
}
