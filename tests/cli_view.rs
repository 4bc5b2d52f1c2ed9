//! `migu view`, `--view` and `--report`: the pages' structure and embedded data. What a
//! browser makes of them is `tests/browser.rs`.

use migu_robots::{Robot, poses_by_link};
use migu_tamp::scene::Scene;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::path::Path;
use std::process::{Command, Output};

fn migu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("MIGU_LLM_URL")
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The data a viewer page embeds.
fn page_data(page: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"migu-data\">";
    let start = page.find(open).expect("the page embeds its data") + open.len();
    let end = start + page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..end]).expect("the embedded data is JSON")
}

fn iso(v: &[Value]) -> Isometry3<f64> {
    let f: Vec<f64> = v.iter().map(|x| x.as_f64().unwrap()).collect();
    Isometry3::from_parts(
        Translation3::new(f[0], f[1], f[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(f[6], f[3], f[4], f[5])),
    )
}

fn close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() < tol
        && a.rotation.angle_to(&b.rotation) < 4.0 * tol
}

/// The pose of body `name` at sample `k`.
fn pose_of(data: &Value, name: &str, k: usize) -> Isometry3<f64> {
    let bodies = data["bodies"].as_array().unwrap();
    let b = bodies.iter().position(|b| b["name"] == name).unwrap();
    let moving: Vec<u64> = data["moving"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    match moving.iter().position(|m| *m == b as u64) {
        Some(i) => iso(&data["poses"][k].as_array().unwrap()[7 * i..7 * i + 7]),
        None => iso(bodies[b]["pose"].as_array().unwrap()),
    }
}

/// A page loads nothing: no external scripts, styles or images, a policy that forbids them,
/// and data that cannot close its script element.
fn self_contained(page: &str) {
    for tag in ["src=", "<link", "<iframe", "@import", "url("] {
        assert!(!page.contains(tag), "the page holds `{tag}`");
    }
    assert!(page.contains("default-src 'none'"));
    assert_eq!(
        page.matches("</script>").count(),
        3,
        "data, three.js and the viewer only"
    );
}

#[test]
fn a_plan_page_holds_the_scene_and_the_poses_of_migus_kinematics() {
    let dir = tempfile::tempdir().unwrap();
    let (plan, html) = (dir.path().join("plan.json"), dir.path().join("plan.html"));
    ok(&migu(&["plan", "--out", p(&plan), "--view", p(&html)]));
    let page = std::fs::read_to_string(&html).unwrap();
    self_contained(&page);
    let data = page_data(&page);
    assert_eq!(data["format"], "migu-view/1");
    assert_eq!(data["replay_passed"], true);
    let roles = |r: &str| {
        data["bodies"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|b| b["role"] == r)
            .count()
    };
    assert!(roles("robot") >= 10 && roles("obstacle") >= 1 && roles("surface") >= 2);
    assert_eq!(roles("object"), 1);
    let moving = data["moving"].as_array().unwrap().len();
    let times: Vec<f64> = data["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    for row in data["poses"].as_array().unwrap() {
        assert_eq!(row.as_array().unwrap().len(), 7 * moving);
    }
    let plan_v: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let actions = data["actions"].as_array().unwrap();
    assert_eq!(actions.len(), plan_v["steps"].as_array().unwrap().len());
    assert_eq!(
        actions.last().unwrap()["end"].as_f64().unwrap(),
        *times.last().unwrap()
    );

    // At the start, every link where forward kinematics of the scene's configuration puts it.
    let scene = Scene::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/domains/tabletop/scenes/01_pick_place.json"
    )))
    .unwrap();
    let robot = Robot::named("fetch").unwrap();
    let mut config = scene.robot.configuration.clone();
    for (k, j) in robot.model.joints.iter().enumerate() {
        config.entry(j.name.clone()).or_insert(robot.reference[k]);
    }
    let links = poses_by_link(&robot.model, &config).unwrap();
    let base = scene.robot.base.isometry();
    for b in data["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["role"] == "robot")
    {
        let name = b["name"].as_str().unwrap();
        let l = links[name];
        let want = base * iso(&l.map(Value::from));
        assert!(
            close(&pose_of(&data, name, 0), &want, 3e-4),
            "`{name}` at the start"
        );
    }
    // The bottle rides in the hand from the pick to the place, and ends where the plan says.
    let pick = actions.iter().find(|a| a["action"] == "pick").unwrap();
    let place = actions.iter().find(|a| a["action"] == "place").unwrap();
    let carried: Vec<usize> = (0..times.len())
        .filter(|&k| {
            times[k] > pick["end"].as_f64().unwrap() && times[k] < place["start"].as_f64().unwrap()
        })
        .collect();
    assert!(carried.len() > 3);
    let grip = |k: usize| pose_of(&data, "gripper_link", k).inverse() * pose_of(&data, "bottle", k);
    assert!(
        carried
            .iter()
            .all(|&k| close(&grip(k), &grip(carried[0]), 1e-3))
    );
    assert!(!close(
        &pose_of(&data, "bottle", carried[0]),
        &pose_of(&data, "bottle", 0),
        1e-3
    ));
    let step = plan_v["steps"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["action"] == "place")
        .unwrap();
    let placed: migu_tamp::scene::Pose =
        serde_json::from_value(step["values"][step["args"][1].as_str().unwrap()]["pose"].clone())
            .unwrap();
    assert!(close(
        &pose_of(&data, "bottle", times.len() - 1),
        &placed.isometry(),
        3e-4
    ));

    // `migu view` of the written plan finds the demo scene by the name the plan gives it.
    let again = dir.path().join("again.html");
    ok(&migu(&["view", p(&plan), "--out", p(&again)]));
    assert_eq!(
        page_data(&std::fs::read_to_string(&again).unwrap())["poses"],
        data["poses"]
    );
}

#[test]
fn a_run_page_draws_the_grounding_and_escapes_what_the_person_said() {
    let dir = tempfile::tempdir().unwrap();
    let (report, html) = (dir.path().join("run.json"), dir.path().join("run.html"));
    ok(&migu(&[
        "run",
        "domains/e2e/scenes/tabletop_bottles.json",
        "domains/e2e/tabletop_bottles/r1/observation.json",
        "--answer",
        "yes",
        "--out",
        p(&report),
        "--view",
        p(&html),
    ]));
    let data = page_data(&std::fs::read_to_string(&html).unwrap());
    let g = &data["grounding"];
    assert_eq!(g["instruction"], "grab that bottle");
    let r = &g["references"][0];
    assert!(r["fingertip"].is_array() && r["direction"].is_array());
    let beliefs: Vec<f64> = r["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["belief"].as_f64().unwrap())
        .collect();
    assert!(beliefs.len() >= 3 && beliefs.iter().sum::<f64>() <= 1.0 + 1e-9);
    assert!(
        r["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c["index"] == r["chosen"])
    );
    assert_eq!(g["questions"][0]["answer"], true);
    assert!(g["goal"][0].as_str().unwrap().starts_with("(holding"));
    assert_eq!(data["replay_passed"], true);

    // What a person said cannot close the page's script element.
    let mut run: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    run["grounding"]["instruction"] = "grab </script><script>alert(1)</script> that".into();
    let edited = dir.path().join("edited.json");
    std::fs::write(&edited, run.to_string()).unwrap();
    let page2 = dir.path().join("edited.html");
    ok(&migu(&["view", p(&edited), "--out", p(&page2)]));
    let text = std::fs::read_to_string(&page2).unwrap();
    self_contained(&text);
    assert_eq!(
        page_data(&text)["grounding"]["instruction"],
        "grab </script><script>alert(1)</script> that"
    );
}

#[test]
fn a_motion_page_plays_the_trajectory_to_its_goal() {
    let dir = tempfile::tempdir().unwrap();
    let (out, html) = (dir.path().join("m.json"), dir.path().join("m.html"));
    ok(&migu(&[
        "motion",
        "plan",
        "domains/scenes/table_box.json",
        "--group",
        "arm_with_torso",
        "--goal",
        r#"{"torso_lift_joint": 0.3, "shoulder_pan_joint": 0.2, "shoulder_lift_joint": 0.3, "elbow_flex_joint": 1.2, "wrist_flex_joint": 1.2, "upperarm_roll_joint": 0.0}"#,
        "--out",
        p(&out),
        "--view",
        p(&html),
    ]));
    let data = page_data(&std::fs::read_to_string(&html).unwrap());
    let m: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let last = data["times"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    assert!((last - m["duration_s"].as_f64().unwrap()).abs() < 1e-9);
    assert!(data["replay_passed"].is_null());
    let k = data["times"].as_array().unwrap().len() - 1;
    assert!(!close(
        &pose_of(&data, "gripper_link", 0),
        &pose_of(&data, "gripper_link", k),
        1e-2
    ));
}

#[test]
fn documents_that_cannot_be_viewed_are_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("page.html");
    let write = |name: &str, text: &str| {
        let f = dir.path().join(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    let cases: Vec<(std::path::PathBuf, &str)> = vec![
        (write("garbage.json", "{ not json"), "line 1, column 3"),
        (write("other.json", r#"{"hello": 1}"#), "expected a plan"),
        (
            write(
                "names_nowhere.json",
                r#"{"scene": "nowhere.json", "steps": []}"#,
            ),
            "give it with --scene",
        ),
        (
            write(
                "bad_steps.json",
                r#"{"scene": "<demo>", "steps": [{"action": 3}]}"#,
            ),
            "steps[0]",
        ),
        (
            write(
                "bad_ray.json",
                r#"{"scene": "<demo>", "grounding": {"instruction": "x", "references": [{"reference": {"phrase": "that"}, "direction": [0, 0, 9]}]}}"#,
            ),
            "direction",
        ),
    ];
    for (file, expected) in cases {
        let o = migu(&["view", p(&file), "--out", p(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
        assert!(
            err.contains(file.file_name().unwrap().to_str().unwrap()) && err.contains(expected),
            "{err}"
        );
        assert!(!out.exists(), "nothing written for a refused document");
    }
    // A tabletop plan on a mobile scene.
    let plan = dir.path().join("plan.json");
    ok(&migu(&["plan", "--out", p(&plan)]));
    let o = migu(&[
        "view",
        p(&plan),
        "--scene",
        "domains/mobile/scenes/02_table_to_table.json",
        "--out",
        p(&out),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("domain"));
    // An output that cannot be written: exit 4, nothing left behind.
    let o = migu(&["view", p(&plan), "--out", "/nonexistent-folder/page.html"]);
    assert_eq!(o.status.code(), Some(4));
}

#[test]
fn a_plan_the_replay_rejects_is_shown_with_the_reason_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    ok(&migu(&["plan", "--out", p(&plan)]));
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    // The place's pose moved 30 cm: the gripper no longer reaches it.
    for s in v["steps"].as_array_mut().unwrap() {
        if s["action"] == "place" {
            let pose = s["args"][1].as_str().unwrap().to_string();
            let x = &mut s["values"][&pose]["pose"]["xyz"][0];
            *x = (x.as_f64().unwrap() + 0.3).into();
        }
    }
    let edited = dir.path().join("edited.json");
    std::fs::write(&edited, v.to_string()).unwrap();
    let html = dir.path().join("edited.html");
    let o = migu(&["view", p(&edited), "--out", p(&html)]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let data = page_data(&std::fs::read_to_string(&html).unwrap());
    assert_eq!(data["replay_passed"], false);
    assert!(
        data["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("REJECTED"))
    );
}

/// The plots of a report page: one SVG per plot, each with marks in it.
fn plots(page: &str) -> usize {
    page.split("<svg")
        .skip(1)
        .filter(|s| s.contains("<rect") || s.contains("<circle") || s.contains("<polyline"))
        .count()
}

#[test]
fn a_suite_report_plots_the_runs_and_links_each_scene_to_its_plans_view() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for s in ["01_pick_place", "09_infeasible"] {
        let from = format!(
            "{}/domains/tabletop/scenes/{s}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::copy(from, scenes.join(format!("{s}.json"))).unwrap();
    }
    let (plans, report) = (dir.path().join("plans"), dir.path().join("report.html"));
    ok(&migu(&[
        "suite",
        p(&scenes),
        "--seeds",
        "2",
        "--plans",
        p(&plans),
        "--report",
        p(&report),
    ]));
    let page = std::fs::read_to_string(&report).unwrap();
    self_contained_report(&page);
    assert_eq!(plots(&page), 3);
    assert!(
        page.contains("<a href=\"plans/01_pick_place-adaptive-s0.html\">01_pick_place.json</a>")
    );
    assert!(
        !page.contains("09_infeasible-adaptive-s0.html"),
        "no plan, no link"
    );
    assert!(plans.join("01_pick_place-adaptive-s1.json").exists());
    let view = std::fs::read_to_string(plans.join("01_pick_place-adaptive-s0.html")).unwrap();
    assert_eq!(page_data(&view)["replay_passed"], true);
    // A written plan is what `migu plan --out` writes: `migu check` takes it.
    ok(&migu(&[
        "check",
        p(&scenes.join("01_pick_place.json")),
        p(&plans.join("01_pick_place-adaptive-s1.json")),
    ]));
}

fn self_contained_report(page: &str) {
    for tag in ["<script", "src=", "<link", "url("] {
        assert!(!page.contains(tag), "the report holds `{tag}`");
    }
}

#[test]
fn benchmark_reports_plot_their_runs() {
    let dir = tempfile::tempdir().unwrap();
    let pddl = dir.path().join("pddl.html");
    ok(&migu(&[
        "pddl",
        "bench",
        "domains/classical/stacks",
        "--time-limit",
        "20",
        "--report",
        p(&pddl),
    ]));
    let page = std::fs::read_to_string(&pddl).unwrap();
    self_contained_report(&page);
    assert_eq!(plots(&page), 3);
    assert!(page.contains("<td>stacks</td>"));
    let e2e = dir.path().join("e2e.html");
    ok(&migu(&[
        "bench",
        "e2e",
        "domains/e2e/tabletop_bottles",
        "--report",
        p(&e2e),
    ]));
    let page = std::fs::read_to_string(&e2e).unwrap();
    assert_eq!(plots(&page), 3);
    for variant in [
        "semantic_only",
        "geometry_only",
        "without_clarification",
        "with_clarification",
    ] {
        assert!(page.contains(&format!("<td>{variant}</td>")), "{variant}");
    }
}

#[test]
fn the_embedded_three_bundle_is_the_one_its_build_script_recorded() {
    let bundle = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/viewer/dist/three.min.js"
    ))
    .unwrap();
    let recorded = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/viewer/dist/three.min.js.sha256"
    ))
    .unwrap();
    let digest: String = Sha256::digest(&bundle)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(
        digest,
        recorded.trim(),
        "viewer/dist/three.min.js changed without viewer/build.sh"
    );
    assert_eq!(migu::view::THREE_BUNDLE.as_bytes(), bundle.as_slice());
    let text = String::from_utf8(bundle).unwrap();
    assert!(text.starts_with("/*! three.js 0.187.0"));
    assert!(text.contains("The MIT License") && text.contains("three.js authors"));
    assert!(
        !text.contains("</script") && !text.contains("<!--"),
        "the bundle can stand inline"
    );
}
