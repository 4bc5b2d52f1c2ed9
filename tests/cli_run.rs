//! `migu run` end to end on the shipped tasks: the question asked when no answer is
//! available, the person's answer, and a replayed plan whose final state is the true goal;
//! observations that do not fit the scene refused with the field and why.

use migu::e2e::truth::Task;
use migu_tamp::manipulation::FinalState;
use migu_tamp::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(task: &Path, scene: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .arg("run")
        .arg(scene)
        .arg(task.join("observation.json"))
        .args(["--json", "--time-limit", "20"])
        .args(extra)
        .env_remove("MIGU_LLM_URL")
        .output()
        .unwrap()
}

/// Runs `migu ARGS` and checks that it succeeded.
fn migu_ok(args: &[&std::ffi::OsStr]) {
    let out = Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .env_remove("MIGU_LLM_URL")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The answer the person meaning `truth` gives to the pending question of `report`.
fn truthful(task: &Task, report: &serde_json::Value) -> &'static str {
    let q = &report["grounding"]["pending"];
    let k = report["grounding"]["references"].as_array().unwrap().len() - 1;
    let obs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(task.dir.join("observation.json")).unwrap())
            .unwrap();
    let meant = obs["vlm"]["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == task.truth.references[k].as_str())
        .unwrap();
    let attr = q["attribute"].as_str().unwrap();
    if meant["attributes"][attr] == q["value"] {
        "yes"
    } else {
        "no"
    }
}

/// Runs a task the way a person at a terminal would: ask, answer truthfully, plan; checks
/// the plan's final state against the true goal.
fn solve(name: &str) -> (usize, serde_json::Value) {
    let task = Task::load(&root().join("domains/e2e").join(name)).unwrap();
    let scene = Scene::load(&task.scene).unwrap();
    let mut answers: Vec<&str> = Vec::new();
    loop {
        let mut args = Vec::new();
        for a in &answers {
            args.extend(["--answer", *a]);
        }
        let out = run(&task.dir, &task.scene, &args);
        let report: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&out.stderr)));
        match out.status.code() {
            Some(3) => {
                assert_eq!(report["status"], "question");
                let q = report["grounding"]["pending"]["question"].as_str().unwrap();
                assert!(String::from_utf8_lossy(&out.stderr).contains(q));
                assert!(answers.len() < 2, "one question per reference at most");
                answers.push(truthful(&task, &report));
            }
            Some(0) => {
                assert_eq!(report["status"], "planned");
                assert_eq!(report["questions"].as_array().unwrap().len(), answers.len());
                let last: FinalState =
                    serde_json::from_value(report["plan"]["final_state"].clone()).unwrap();
                for literal in &task.truth.goal {
                    assert!(
                        last.satisfies(&scene, &task.truth.points, literal).unwrap(),
                        "{name}: {literal} does not hold after the plan: {last:?}"
                    );
                }
                return (answers.len(), report);
            }
            other => panic!(
                "{name}: exit {other:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            ),
        }
    }
}

#[test]
fn an_ambiguous_pick_asks_then_plans_the_pointed_bottle() {
    let (asked, report) = solve("tabletop_bottles/r1");
    assert_eq!(asked, 1, "the bottles are ambiguous: one question");
    assert_eq!(report["goal"]["literals"][0], "(holding bottle_blue)");
    assert!(report["timing"]["grounding_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn put_this_there_grounds_two_references_and_keeps_the_region() {
    let (_, report) = solve("tabletop_this_there/r2");
    let refs = report["grounding"]["references"].as_array().unwrap();
    assert_eq!(refs.len(), 2);
    assert_eq!(refs[0]["reference"]["role"], "object");
    assert_eq!(refs[1]["reference"]["role"], "destination");
    let r_g = &report["goal"]["points"]["r_g"];
    assert_eq!(r_g["on"], "right");
    let radius = r_g["radius"].as_f64().unwrap();
    assert!((0.05..=0.15).contains(&radius), "{radius}");
}

#[test]
fn a_mobile_task_plans_base_motions_to_the_named_cup() {
    let (_, report) = solve("mobile_cup_to_left_table/r1");
    let actions: Vec<&str> = report["plan"]["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    assert!(actions.contains(&"move_base"), "{actions:?}");
}

fn edited(name: &str, edit: impl Fn(&mut serde_json::Value)) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let src = root().join("domains/e2e").join(name);
    for f in std::fs::read_dir(&src).unwrap() {
        let p = f.unwrap().path();
        std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
    }
    let path = dir.path().join("observation.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&path, v.to_string()).unwrap();
    (
        dir,
        root()
            .join("domains/e2e/scenes")
            .join(format!("{}.json", name.split('/').next().unwrap())),
    )
}

#[test]
fn an_observation_that_does_not_fit_the_scene_is_refused_with_its_field() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 5] = [
        (
            "a candidate without an id",
            |v| {
                v["vlm"]["candidates"][0]
                    .as_object_mut()
                    .unwrap()
                    .remove("id");
            },
            "vlm.candidates[0].id",
        ),
        (
            "an id the scene does not have",
            |v| v["vlm"]["candidates"][1]["id"] = "ghost".into(),
            "`ghost` is not an object, surface or obstacle of the scene",
        ),
        (
            "a scene camera the scene does not have",
            |v| {
                let cam = v["camera"].as_object_mut().unwrap();
                cam.remove("xyz");
                cam.remove("quaternion");
                cam.insert("scene_camera".into(), "head".into());
            },
            "the scene has no camera `head`",
        ),
        (
            "a camera with no pose in the scene",
            |v| {
                let cam = v["camera"].as_object_mut().unwrap();
                cam.remove("xyz");
                cam.remove("quaternion");
            },
            "the camera has no pose in the scene's world frame",
        ),
        (
            "a pose and a scene camera both",
            |v| v["camera"]["scene_camera"] = "head".into(),
            "not both",
        ),
    ];
    for (what, edit, expected) in cases {
        let (dir, scene) = edited("tabletop_bottles/r1", edit);
        let out = run(dir.path(), &scene, &["--answer", "yes"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(expected), "{what}: {err}");
    }
}

#[test]
fn a_goal_the_domain_cannot_express_is_refused_not_planned() {
    // The person asks for the cup to go on the plate, which carries nothing.
    let (dir, scene) = edited("tabletop_cup_next_to_plate/r1", |v| {
        v["instruction"] = "put that cup on this plate".into();
    });
    let out = run(dir.path(), &scene, &["--answer", "yes", "--answer", "yes"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(report["status"], "refused", "{report}");
    assert!(report["plan"].is_null());
    assert!(
        report["reason"]
            .as_str()
            .unwrap()
            .contains("cannot carry objects"),
        "{report}"
    );
}

#[test]
fn what_the_robot_cannot_move_is_never_the_object_moved() {
    // The tray is wider than the gripper opens: asked for by name, the run is refused...
    let (dir, scene) = edited("tabletop_bottle_on_tray/r1", |v| {
        v["instruction"] = "take that tray".into();
    });
    let out = run(dir.path(), &scene, &["--answer", "yes"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(report["status"], "refused", "{report}");
    assert!(
        report["reason"]
            .as_str()
            .unwrap()
            .contains("cannot move the tray"),
        "{report}"
    );
    // ...and without a noun it is not a candidate at all.
    let (dir, scene) = edited("tabletop_bottle_on_tray/r1", |v| {
        v["instruction"] = "take that".into();
    });
    let out = run(dir.path(), &scene, &["--answer", "yes", "--answer", "yes"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let candidates = report["grounding"]["references"][0]["candidates"]
        .as_array()
        .unwrap();
    assert!(!candidates.is_empty(), "{report}");
    assert!(candidates.iter().all(|c| c["id"] != "tray"), "{report}");
}

#[test]
fn what_the_instruction_says_of_the_object_holds_of_it() {
    // "Red" names one bottle, whichever the hand points nearer; "cup" names the one cup while
    // the hand points among the bottles: no question, that object.
    for (instruction, goal) in [
        ("grab that red bottle", "(holding bottle_red)"),
        ("grab that cup", "(holding cup)"),
    ] {
        let (dir, scene) = edited("tabletop_bottles/r1", |v| {
            v["instruction"] = instruction.into();
        });
        let out = run(dir.path(), &scene, &[]);
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(out.status.code(), Some(0), "{report}");
        assert!(
            report["questions"].as_array().unwrap().is_empty(),
            "{report}"
        );
        assert_eq!(report["goal"]["literals"][0], goal);
    }
}

#[test]
fn what_cannot_carry_things_is_never_where_they_are_put() {
    // The VLM all but names the can as the place of "there"; nothing stands on a can, so
    // the destination is a region of the table.
    let (dir, scene) = edited("tabletop_this_there/r1", |v| {
        for c in v["vlm"]["candidates"].as_array_mut().unwrap() {
            c["confidences"] = match (c["id"].as_str().unwrap(), c["kind"].as_str().unwrap()) {
                ("can", _) => serde_json::json!([0.05, 0.99]),
                (_, "region") => serde_json::json!([0.05, 0.02]),
                _ => serde_json::json!([0.9, 0.05]),
            };
        }
    });
    let out = run(dir.path(), &scene, &["--answer", "no", "--answer", "no"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(out.status.code(), Some(0), "{report}");
    let destination = &report["grounding"]["references"][1];
    let ids: Vec<&str> = destination["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert!(!ids.contains(&"can"), "{ids:?}");
    assert!(
        report["goal"]["literals"][0]
            .as_str()
            .unwrap()
            .ends_with("r_g)"),
        "{report}"
    );
}

#[test]
fn one_hold_for_two_pointed_references_points_for_both() {
    // "Put this here" with the hand held once (two targets along one line of sight): the
    // destination is read along the same line, not left to the VLM's prior alone.
    let (dir, scene) = edited("tabletop_this_there/r1", |v| {
        let frames = v["hands"].as_array_mut().unwrap();
        let first_hold_end = frames
            .iter()
            .position(|f| f.get("depth").is_some())
            .and_then(|start| (start..frames.len()).find(|&i| frames[i].get("depth").is_none()))
            .unwrap();
        frames.truncate(first_hold_end);
    });
    let out = run(dir.path(), &scene, &["--answer", "no", "--answer", "no"]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let refs = report["grounding"]["references"].as_array().unwrap();
    assert_eq!(refs.len(), 2, "{report}");
    assert!(refs[1]["direction"].is_array(), "{report}");
    assert_eq!(refs[0]["direction"], refs[1]["direction"], "{report}");
}

#[test]
fn bench_e2e_writes_the_four_variant_table() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("e2e.json");
    let tasks = root().join("domains/e2e/tabletop_bottles");
    migu_ok(&[
        "bench".as_ref(),
        "e2e".as_ref(),
        tasks.as_os_str(),
        "--out".as_ref(),
        json.as_os_str(),
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["tasks"], 3);
    for variant in [
        "semantic_only",
        "geometry_only",
        "without_clarification",
        "with_clarification",
    ] {
        let s = v["variants"][variant]["success"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&s), "{variant}: {s}");
    }
    // The bottles are ambiguous: the truthful answer makes every repeat right.
    assert_eq!(v["variants"]["with_clarification"]["success"], 1.0, "{v}");
    assert!(
        v["variants"]["with_clarification"]["asked"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert_eq!(v["runs"].as_array().unwrap().len(), 12);
    // The truth says what the task tests: the table by kind has it.
    assert_eq!(
        v["by_kind"]["semantic"]["with_clarification"]["success"], 1.0,
        "{v}"
    );
}

#[test]
fn generate_e2e_is_reproducible_and_its_tasks_run() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [&a, &b] {
        let args = ["generate", "e2e", "--count", "2", "--seed", "5", "--out"];
        let mut args: Vec<&std::ffi::OsStr> = args.iter().map(|s| s.as_ref()).collect();
        args.push(d.path().as_os_str());
        migu_ok(&args);
    }
    for task in ["task_0000", "task_0001"] {
        for f in [
            "scene.json",
            "observation.json",
            "truth.json",
            "depth.png",
            "hold_0.png",
        ] {
            let x = std::fs::read(a.path().join(task).join(f)).unwrap();
            let y = std::fs::read(b.path().join(task).join(f)).unwrap();
            assert!(x == y, "{task}/{f} differs between two runs of one seed");
        }
        let t = Task::load(&a.path().join(task)).unwrap();
        assert!(Scene::load(&t.scene).is_ok());
    }
}

#[test]
fn an_observation_may_name_a_camera_of_the_scene() {
    // The camera's pose moves from the observation into the scene, under a name.
    let original: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("domains/e2e/tabletop_bottles/r1/observation.json"))
            .unwrap(),
    )
    .unwrap();
    let pose = serde_json::json!({
        "xyz": original["camera"]["xyz"],
        "quaternion": original["camera"]["quaternion"],
    });
    let (dir, scene) = edited("tabletop_bottles/r1", |v| {
        let cam = v["camera"].as_object_mut().unwrap();
        cam.remove("xyz");
        cam.remove("quaternion");
        cam.insert("scene_camera".into(), "tripod".into());
    });
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&scene).unwrap()).unwrap();
    s["cameras"] = serde_json::json!({ "tripod": pose });
    let named = dir.path().join("scene.json");
    std::fs::write(&named, s.to_string()).unwrap();
    let out = run(dir.path(), &named, &["--answer", "yes"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["goal"]["literals"][0], "(holding bottle_blue)");
}

#[test]
fn on_a_terminal_the_question_is_asked_and_the_answer_read() {
    // `script` (util-linux) gives the program a pseudo-terminal; the person types `y`.
    let Ok(script) = which("script") else {
        eprintln!("skipped: no `script` to make a terminal with");
        return;
    };
    let task = root().join("domains/e2e/tabletop_bottles/r1");
    let command = format!(
        "{} run {} {} --time-limit 20",
        env!("CARGO_BIN_EXE_migu"),
        root()
            .join("domains/e2e/scenes/tabletop_bottles.json")
            .display(),
        task.join("observation.json").display()
    );
    let mut child = Command::new(script)
        .args(["-qec", &command, "/dev/null"])
        .env_remove("MIGU_LLM_URL")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    child.stdin.take().unwrap().write_all(b"y\n").unwrap();
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("Do you mean the blue one? [y/n]"), "{text}");
    assert!(
        text.contains("planned goal: (holding bottle_blue)"),
        "{text}"
    );
}

/// The path of a program on `PATH`.
fn which(name: &str) -> Result<PathBuf, ()> {
    std::env::var_os("PATH")
        .iter()
        .flat_map(std::env::split_paths)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
        .ok_or(())
}
