//! The `migu robots` commands: machine-readable output other tools can check.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn migu(args: &[&str], stdin: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

fn json(o: &Output) -> serde_json::Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn info_lists_links_joints_and_groups() {
    let v = json(&migu(&["robots", "info", "fetch", "--json"], ""));
    assert_eq!(v["name"], "fetch");
    assert_eq!(v["links"].as_array().unwrap().len(), 26);
    assert_eq!(v["groups"]["arm"]["joints"].as_array().unwrap().len(), 7);
    assert_eq!(
        v["groups"]["arm_with_torso"]["joints"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    assert_eq!(
        v["groups"]["whole_body"]["joints"]
            .as_array()
            .unwrap()
            .len(),
        11
    );
    let torso = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "torso_lift_joint")
        .unwrap();
    assert_eq!(torso["limits"]["upper"], 0.38615);
    let roll = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "upperarm_roll_joint")
        .unwrap();
    assert!(
        (roll["limits"]["upper"].as_f64().unwrap() - std::f64::consts::PI).abs() < 1e-12,
        "continuous joints bounded to ±π"
    );
}

#[test]
fn info_reads_a_urdf_path() {
    let v = json(&migu(
        &["robots", "info", "robots/fetch/fetch.urdf", "--json"],
        "",
    ));
    assert_eq!(v["joints"].as_array().unwrap().len(), 25);
    assert_eq!(
        v["groups"]["arm"]["tip"], "gripper_link",
        "config.json beside the URDF is used"
    );
}

#[test]
fn fk_maps_every_link_and_defaults_to_zero() {
    let v = json(&migu(
        &["robots", "fk", "fetch"],
        r#"[{}, {"torso_lift_joint": 0.3}]"#,
    ));
    let a = &v[0]["torso_lift_link"];
    let b = &v[1]["torso_lift_link"];
    assert!((b[2].as_f64().unwrap() - a[2].as_f64().unwrap() - 0.3).abs() < 1e-12);
    assert_eq!(v[0].as_object().unwrap().len(), 26);
}

#[test]
fn ik_solves_reachable_targets_and_explains_unreachable_ones() {
    let fk = json(&migu(
        &["robots", "fk", "fetch"],
        r#"[{"shoulder_pan_joint": 0.4, "elbow_flex_joint": 1.0, "wrist_flex_joint": 0.5}]"#,
    ));
    let p = &fk[0]["gripper_link"];
    let target = format!(
        r#"[{{"position": [{}, {}, {}], "quaternion": [{}, {}, {}, {}]}}, {{"position": [5, 0, 1], "quaternion": [0, 0, 0, 1]}}]"#,
        p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    );
    let v = json(&migu(
        &[
            "robots",
            "ik",
            "fetch",
            "--group",
            "arm",
            "--solutions",
            "2",
            "--seed",
            "4",
        ],
        &target,
    ));
    let sols = v[0]["solutions"].as_array().unwrap();
    assert!(
        !sols.is_empty()
            && sols[0]
                .as_object()
                .unwrap()
                .contains_key("elbow_flex_joint")
    );
    assert!(v[1]["solutions"].is_null());
    assert!(v[1]["reason"].as_str().unwrap().contains("out of reach"));
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let o = migu(&["robots", "fk", "fetch"], r#"[{"elbow": 1.0}]"#);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown joint `elbow`"));
    let o = migu(
        &["robots", "ik", "fetch", "--group", "arm"],
        "[{\"position\": [1, 2]}]",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("stdin:1:"));
    let o = migu(&["robots", "info", "baxter"], "");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("unknown robot `baxter` (expected one of: fetch)")
    );
    let o = migu(&["robots", "ik", "fetch", "--group", "legs"], "[]");
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown group `legs`"));
}

#[test]
fn acm_command_writes_a_deterministic_file() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.json");
    let b = dir.path().join("b.json");
    for p in [&a, &b] {
        let o = migu(
            &[
                "robots",
                "acm",
                "fetch",
                "--samples",
                "500",
                "--seed",
                "3",
                "--out",
                p.to_str().unwrap(),
            ],
            "",
        );
        assert_eq!(o.status.code(), Some(0));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn ik_stays_close_to_a_seed_configuration() {
    let seed = r#"{"shoulder_pan_joint": 0.5, "shoulder_lift_joint": 0.1, "upperarm_roll_joint": 0.2, "elbow_flex_joint": 1.1, "forearm_roll_joint": 0.0, "wrist_flex_joint": 0.6, "wrist_roll_joint": 0.0}"#;
    let fk = json(&migu(&["robots", "fk", "fetch"], &format!("[{seed}]")));
    let p = &fk[0]["gripper_link"];
    let target = format!(
        r#"[{{"position": [{}, {}, {}], "quaternion": [{}, {}, {}, {}], "seed": {seed}}}]"#,
        p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    );
    let v = json(&migu(&["robots", "ik", "fetch", "--group", "arm"], &target));
    let sol = &v[0]["solutions"][0];
    let expected: serde_json::Value = serde_json::from_str(seed).unwrap();
    for (k, x) in expected.as_object().unwrap() {
        assert!(
            (sol[k].as_f64().unwrap() - x.as_f64().unwrap()).abs() < 0.05,
            "{k}: the seed itself solves the target"
        );
    }
}

#[test]
fn stdin_garbage_for_the_filters_is_bad_input_naming_stdin() {
    for cmd in [
        &["robots", "fk", "fetch"][..],
        &["robots", "ik", "fetch", "--group", "arm"],
    ] {
        let o = migu(cmd, "[{\"x\": nope");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {err}");
        assert!(err.contains("stdin:1:"), "{cmd:?}: {err}");
    }
}
