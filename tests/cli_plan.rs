//! `migu plan` and `migu suite` from the command line.

use std::process::Command;

fn migu() -> Command {
    Command::new(env!("CARGO_BIN_EXE_migu"))
}

/// Runs `migu plan ARGS --out FILE`, checks it succeeded and returns the plan written.
fn plan_json(args: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.json");
    let run = migu()
        .arg("plan")
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
}

#[test]
fn plan_without_a_scene_solves_the_demo_and_writes_a_replayed_plan() {
    let plan = plan_json(&[]);
    assert_eq!(plan["replay"], "passed");
    let steps = plan["steps"].as_array().unwrap();
    assert!(steps.iter().any(|s| s["action"] == "pick"));
    assert!(steps.iter().any(|s| s["action"] == "place"));
}

#[test]
fn a_bad_scene_is_refused_with_its_field_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{"robot": {"name": "fetch", "base": {"xyz": [0, 0]}}}"#,
    )
    .unwrap();
    let run = migu().arg("plan").arg(&bad).output().unwrap();
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("robot.base.xyz"), "{err}");
}

#[test]
fn suite_counts_an_infeasible_scene_as_right_when_it_ends_without_a_plan() {
    let dir = tempfile::tempdir().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    for f in ["01_pick_place.json", "09_infeasible.json"] {
        std::fs::copy(
            format!("{root}/domains/tabletop/scenes/{f}"),
            dir.path().join(f),
        )
        .unwrap();
    }
    let json = dir.path().join("suite.json");
    let run = migu()
        .arg("suite")
        .arg(dir.path())
        .args(["--seeds", "2", "--out"])
        .arg(&json)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let scenes = v["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), 2);
    for s in scenes {
        assert_eq!(s["runs"], 2);
        assert_eq!(s["solved"], 2);
        assert_eq!(s["recheck_failures"], 0);
    }
}

#[test]
fn a_mobile_scene_is_planned_in_the_domain_it_names_with_its_base_trajectories() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/domains/mobile/scenes/07_through_the_doorway.json"
    );
    let plan = plan_json(&[scene, "--base-sampler", "irm"]);
    assert_eq!(plan["domain"], "mobile");
    assert_eq!(plan["replay"], "passed");
    let steps = plan["steps"].as_array().unwrap();
    let base_trajs = steps
        .iter()
        .flat_map(|s| s["values"].as_object().unwrap().values())
        .filter(|v| v["type"] == "traj" && v["group"] == "base")
        .count();
    assert_eq!(base_trajs, 2);
    // A wrong base sampler is refused at the command line.
    let bad = migu()
        .args(["plan", scene, "--base-sampler", "grid"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn generate_shelf_pick_writes_the_same_scenes_for_the_same_seed() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for d in [&a, &b] {
        let run = migu()
            .args([
                "generate",
                "shelf-pick",
                "--count",
                "3",
                "--seed",
                "5",
                "--out",
            ])
            .arg(d)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    for k in 0..3 {
        let name = format!("shelf_pick_{k:03}.json");
        let text = std::fs::read_to_string(a.join(&name)).unwrap();
        assert_eq!(text, std::fs::read_to_string(b.join(&name)).unwrap());
        let scene: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(scene["domain"], "mobile");
    }
}

#[test]
fn the_demo_prints_its_plan_one_action_a_line_and_json_on_request() {
    let o = migu().arg("plan").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("plan of 4 steps"), "{out}");
    assert!(out.contains("  1. (move_free q0 "), "{out}");
    assert!(out.contains("  4. (place bottle "), "{out}");
    assert!(out.trim_end().ends_with("replay passed"), "{out}");
    let o = migu().args(["plan", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "planned");
    assert_eq!(v["steps"].as_array().map(Vec::len), Some(4));
}
