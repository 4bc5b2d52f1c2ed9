//! Every input format the program reads, mutated 10,000 ways each: scene JSON, observation
//! JSON, TAMP-benchmark scene XML, URDF, robot configuration, MotionBenchMaker JSON and plan
//! JSON (and 2,000 ways the documents `migu view` reads: plans, run reports, motions). Each
//! mutated file is
//! either refused with an error that names the file (and the field or position), or accepted
//! and then used as the program would use it (planned, grounded, checked, replayed) without a
//! panic. A plan found for a mutated scene must pass the independent replay.

#[path = "support/mutation.rs"]
mod mutation;

use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{ScriptedAnswers, Settings, ground};
use migu_robots::config::RobotConfig;
use migu_robots::urdf::{UrdfOptions, parse_urdf};
use migu_robots::{Robot, poses_by_link};
use migu_tamp::manipulation::{
    PlanningOptions, SceneOutcome, WrittenPlan, check_written, plan_scene,
};
use migu_tamp::motion::{RrtOptions, rrt_connect};
use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverConfig;
use migu_tamp::{Checker, mbm};
use mutation::{JsonMutation, TextMutation, json_mutation, mutate_json, text_mutation};
use proptest::prelude::*;
use std::path::Path;
use std::sync::OnceLock;
use std::time::Duration;

const CASES: u32 = 10_000;

const SCENES: [&str; 3] = [
    include_str!("../domains/tabletop/scenes/01_pick_place.json"),
    include_str!("../domains/tabletop/scenes/04_stack.json"),
    include_str!("../domains/mobile/scenes/03_cup_near_left_table.json"),
];
const OBSERVATION: &str = include_str!("../domains/observations/near_here/observation.json");
const OBSERVATION_DIR: &str = "domains/observations/near_here";
const URDF: &str = include_str!("../robots/fetch/fetch.urdf");
const BENCHMARK_XML: &str = include_str!("../domains/tmp_benchmark/stack/stack_xml/stack2.xml");

/// A copy of the benchmark-format stacking problem whose XML each case overwrites: the
/// folder's name (which every error names) and the XML's path.
fn benchmark_copy() -> (&'static str, &'static Path) {
    static COPY: OnceLock<(tempfile::TempDir, String, std::path::PathBuf)> = OnceLock::new();
    let (_, name, xml) = COPY.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("domains/tmp_benchmark/stack");
        for f in ["stack.pddl", "stack_pb_2.pddl"] {
            std::fs::copy(root.join(f), dir.path().join(f)).unwrap();
        }
        for sub in ["stack_meshes", "stack_xml"] {
            std::fs::create_dir(dir.path().join(sub)).unwrap();
        }
        for f in ["table.obj", "tray.obj", "cube.obj"] {
            std::fs::copy(
                root.join("stack_meshes").join(f),
                dir.path().join("stack_meshes").join(f),
            )
            .unwrap();
        }
        let name = dir.path().display().to_string();
        let xml = dir.path().join("stack_xml/stack2.xml");
        (dir, name, xml)
    });
    (name.as_str(), xml.as_path())
}
const CONFIG: &str = include_str!("../robots/fetch/config.json");

/// The error names the file it is about.
fn refused(e: impl std::fmt::Display, file: &str) {
    let s = e.to_string();
    assert!(s.contains(file), "the error does not name `{file}`: {s}");
}

/// Mutations of one case: one or two structural, maybe one textual.
fn json_case() -> impl Strategy<Value = (JsonMutation, Option<JsonMutation>, Option<TextMutation>)>
{
    (
        json_mutation(),
        proptest::option::of(json_mutation()),
        proptest::option::weighted(0.25, text_mutation()),
    )
}

fn quick(seed: u64) -> SolverConfig {
    SolverConfig {
        seed,
        time_limit: Duration::from_millis(25),
        ..SolverConfig::default()
    }
}

/// A scene as `migu plan` uses it: every 8th accepted case planned briefly, the others
/// taken as far as the collision checker's start.
fn exercise_scene(text: &str, k: u64) {
    let scene = match Scene::from_json("s.json", text) {
        Ok(s) => s,
        Err(e) => return refused(e, "s.json"),
    };
    if k % 8 == 0 {
        match plan_scene(&scene, &quick(k), &PlanningOptions::default()) {
            Ok(SceneOutcome::ReplayFailed(why)) => panic!("a plan failed the replay: {why}"),
            Ok(_) => {}
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    } else if let Ok(robot) = Robot::named(&scene.robot.name)
        && let Ok(mut c) = Checker::new(&robot, &scene, "arm_with_torso")
    {
        let start = c.start();
        let _ = c.is_valid(&start);
    }
}

fn fetch_model() -> &'static migu_robots::model::RobotModel {
    static MODEL: OnceLock<migu_robots::model::RobotModel> = OnceLock::new();
    MODEL.get_or_init(|| parse_urdf("fetch.urdf", URDF, &UrdfOptions::default()).unwrap())
}

/// A robot as every command uses it: groups resolved, forward kinematics of its reference.
fn exercise_robot(robot: &Robot) {
    let q: std::collections::BTreeMap<String, f64> = robot
        .model
        .joints
        .iter()
        .zip(&robot.reference)
        .map(|(j, v)| (j.name.clone(), *v))
        .collect();
    let _ = poses_by_link(&robot.model, &q);
    for g in robot.groups.values() {
        let chain = migu_robots::Chain::new(robot, g, true, &robot.reference);
        let mid: Vec<f64> = g
            .variables
            .iter()
            .map(|v| {
                let (lo, hi) = (v.limits.lower, v.limits.upper);
                if lo.is_finite() && hi.is_finite() {
                    0.5 * (lo + hi)
                } else {
                    0.0
                }
            })
            .collect();
        let _ = chain.forward(&mid);
    }
}

fn mbm_seed() -> String {
    let robot = Robot::fetch().unwrap();
    let joints: Vec<&str> = robot
        .group("arm_with_torso")
        .unwrap()
        .variables
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    serde_json::json!({
        "robot": "fetch",
        "joints": joints,
        "problems": {"tiny": [{
            "index": 1, "valid": true,
            "start": [0.2, 1.32, 1.4, -0.2, 1.72, 0.0, 1.66, 0.0],
            "goals": [[0.2, 0.5, 0.2, -0.2, 1.2, 0.0, 1.0, 0.0]],
            "boxes": [{"name": "table", "position": [1.0, 0.0, 0.35],
                       "half_extents": [0.3, 0.5, 0.35], "orientation_quat_xyzw": [0, 0, 0, 1]}],
            "cylinders": [{"name": "can", "position": [0.8, 0.2, 0.8], "radius": 0.03,
                           "length": 0.12, "orientation_quat_xyzw": [0, 0, 0, 1]}],
            "spheres": [{"name": "ball", "position": [0.8, -0.2, 0.8], "radius": 0.04}]
        }]}
    })
    .to_string()
}

/// The demo's plan as `migu plan --out` writes it.
fn written_plan() -> &'static (Scene, String) {
    static PLAN: OnceLock<(Scene, String)> = OnceLock::new();
    PLAN.get_or_init(|| {
        let scene = Scene::from_json("s.json", SCENES[0]).unwrap();
        let cfg = SolverConfig {
            time_limit: Duration::from_secs(30),
            ..SolverConfig::default()
        };
        let Ok(SceneOutcome::Plan(p)) = plan_scene(&scene, &cfg, &PlanningOptions::default())
        else {
            panic!("the demo scene is planned");
        };
        let text = serde_json::json!({"domain": p.domain, "steps": p.steps}).to_string();
        (scene, text)
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        // A fixed seed: the same 10,000 cases on every run, as CI needs.
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_219),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_scenes_are_refused_or_planned(which in 0..SCENES.len(), (a, b, t) in json_case(), k in any::<u64>()) {
        exercise_scene(&mutate_json(SCENES[which], &a, b.as_ref(), t.as_ref()), k);
    }

    #[test]
    fn mutated_observations_are_refused_or_grounded((a, b, t) in json_case(), yes in any::<bool>()) {
        let text = mutate_json(OBSERVATION, &a, b.as_ref(), t.as_ref());
        match Observation::from_json("o.json", &text, Path::new(OBSERVATION_DIR)) {
            Ok(obs) => {
                let mut answers = ScriptedAnswers::new([yes, !yes]);
                if let Err(e) = ground(&obs, &Settings::default(), &mut answers) {
                    assert!(!e.to_string().is_empty());
                }
            }
            Err(e) => refused(e, "o.json"),
        }
    }

    #[test]
    fn mutated_benchmark_scenes_are_refused_or_read(t in text_mutation(), u in proptest::option::of(text_mutation()), k in any::<u64>()) {
        let (dir, xml) = benchmark_copy();
        let mut text = mutation::apply_text(BENCHMARK_XML, &t);
        if let Some(u) = &u {
            text = mutation::apply_text(&text, u);
        }
        std::fs::write(xml, &text).unwrap();
        let files = migu_tamp::benchmark::BenchmarkFiles::discover(xml, None, None).unwrap();
        match migu_tamp::benchmark::load(&files, &Default::default()) {
            Ok(b) => {
                b.scene.validate().unwrap();
                if k % 16 == 0 {
                    match plan_scene(&b.scene, &quick(k), &PlanningOptions::default()) {
                        Ok(SceneOutcome::ReplayFailed(why)) => panic!("a plan failed the replay: {why}"),
                        Ok(SceneOutcome::Plan(p)) => {
                            let check = b.check_plan(&p);
                            assert!(check.valid || check.reason.is_some());
                        }
                        Ok(_) => {}
                        Err(e) => assert!(!e.to_string().is_empty()),
                    }
                }
            }
            Err(e) => refused(e, dir),
        }
    }

    #[test]
    fn mutated_urdfs_are_refused_or_used(t in text_mutation(), u in proptest::option::of(text_mutation())) {
        let mut text = mutation::apply_text(URDF, &t);
        if let Some(u) = &u {
            text = mutation::apply_text(&text, u);
        }
        match parse_urdf("m.urdf", &text, &UrdfOptions::default()) {
            Ok(model) => {
                let cfg = RobotConfig::from_json("config.json", CONFIG).unwrap();
                match Robot::assemble(model, Some(cfg), None, "config.json") {
                    Ok(robot) => exercise_robot(&robot),
                    Err(e) => refused(e, "config.json"),
                }
            }
            Err(e) => refused(e, "m.urdf"),
        }
    }

    #[test]
    fn mutated_robot_configurations_are_refused_or_used((a, b, t) in json_case()) {
        let text = mutate_json(CONFIG, &a, b.as_ref(), t.as_ref());
        match RobotConfig::from_json("c.json", &text) {
            Ok(cfg) => match Robot::assemble(fetch_model().clone(), Some(cfg), None, "c.json") {
                Ok(robot) => exercise_robot(&robot),
                Err(e) => refused(e, "c.json"),
            },
            Err(e) => refused(e, "c.json"),
        }
    }

    #[test]
    fn mutated_motionbenchmaker_files_are_refused_or_planned((a, b, t) in json_case(), k in any::<u64>()) {
        let text = mutate_json(&mbm_seed(), &a, b.as_ref(), t.as_ref());
        match mbm::parse("m.json", &text) {
            Ok(file) => {
                let Ok(robot) = Robot::named(&file.robot) else { return Ok(()) };
                for p in &file.problems {
                    let Ok(mut c) = Checker::new(&robot, &p.scene, "arm_with_torso") else { continue };
                    if k % 8 == 0 {
                        let opts = RrtOptions {
                            seed: k,
                            time_limit: Some(Duration::from_millis(20)),
                            ..RrtOptions::default()
                        };
                        let _ = rrt_connect(&mut c, &p.start, &p.goals, &opts);
                    } else {
                        let _ = c.is_valid(&p.start);
                    }
                }
            }
            Err(e) => refused(e, "m.json"),
        }
    }

    #[test]
    fn mutated_plans_are_refused_or_replayed((a, b, t) in json_case()) {
        let (scene, seed) = written_plan();
        let text = mutate_json(seed, &a, b.as_ref(), t.as_ref());
        match WrittenPlan::from_json("p.json", &text) {
            Ok(plan) => match check_written(scene, &plan, "p.json") {
                Ok(_) => {}
                Err(e) => assert!(!e.to_string().is_empty()),
            },
            Err(e) => refused(e, "p.json"),
        }
    }
}

/// The documents `migu view` reads, as the program writes them: a plan, an end-to-end run
/// report and a motion; with the scene each was made in.
fn view_documents() -> &'static [(Scene, String); 3] {
    static DOCS: OnceLock<[(Scene, String); 3]> = OnceLock::new();
    DOCS.get_or_init(|| {
        let (scene, plan) = written_plan();
        let root = env!("CARGO_MANIFEST_DIR");
        let run_scene =
            Scene::load(&Path::new(root).join("domains/e2e/scenes/tabletop_bottles.json")).unwrap();
        let obs_path = Path::new(root).join("domains/e2e/tabletop_bottles/r1/observation.json");
        let mut obs = Observation::load(&obs_path).unwrap();
        migu::e2e::contract::bind(&mut obs, &run_scene, "o.json").unwrap();
        let mut answers = ScriptedAnswers::new([true]);
        let options = migu::e2e::run::RunOptions {
            solver: SolverConfig {
                time_limit: Duration::from_secs(30),
                ..SolverConfig::default()
            },
            ..Default::default()
        };
        let report = migu::e2e::run::run(&run_scene, &obs, &options, &mut answers).unwrap();
        assert!(
            report.plan.is_some(),
            "the run plans: {:?} {:?}",
            report.status,
            report.reason
        );
        let motion_scene = Scene::from_json("s.json", SCENES[0]).unwrap();
        let robot = Robot::named("fetch").unwrap();
        let group = robot.group("arm_with_torso").unwrap();
        let start = Checker::new(&robot, &motion_scene, "arm_with_torso")
            .unwrap()
            .start();
        let mut goal = start.clone();
        goal[1] += 0.3;
        let trajectory = migu_tamp::motion::time_parameterize(group, &[start, goal], 2.0);
        let motion = serde_json::json!({"group": "arm_with_torso", "trajectory": trajectory});
        [
            (scene.clone(), plan.clone()),
            (run_scene, serde_json::to_string(&report).unwrap()),
            (motion_scene, motion.to_string()),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        // Each accepted case lays a plan out in time and computes every body's pose at
        // 30 Hz: 2,000 cases keep the suite in CI's budget.
        cases: 2_000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_222),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_view_documents_are_refused_or_viewed(which in 0..3usize, (a, b, t) in json_case()) {
        let (scene, seed) = &view_documents()[which];
        let text = mutate_json(seed, &a, b.as_ref(), t.as_ref());
        match migu::view::read_document("d.json", &text) {
            Ok(source) => match migu::view::build(&source, scene, "d.json", "d") {
                Ok(data) => {
                    let page = migu::view::page(&data).unwrap();
                    assert_eq!(page.matches("</script>").count(), 3);
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            },
            Err(e) => refused(e, "d.json"),
        }
    }
}

#[test]
fn the_seed_files_are_accepted() {
    for s in SCENES {
        Scene::from_json("s.json", s).unwrap();
    }
    Observation::from_json("o.json", OBSERVATION, Path::new(OBSERVATION_DIR)).unwrap();
    RobotConfig::from_json("c.json", CONFIG).unwrap();
    mbm::parse("m.json", &mbm_seed()).unwrap();
    let (scene, text) = written_plan();
    let plan = WrittenPlan::from_json("p.json", text).unwrap();
    assert!(check_written(scene, &plan, "p.json").unwrap().is_ok());
}

#[test]
fn absurd_and_non_finite_numbers_are_refused_naming_the_field() {
    let mut scene: serde_json::Value = serde_json::from_str(SCENES[0]).unwrap();
    scene["objects"][0]["pose"]["xyz"][1] = serde_json::json!(1e300);
    let e = Scene::from_json("s.json", &scene.to_string())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("objects[0].pose.xyz") && e.contains("finite coordinate"),
        "{e}"
    );
    scene["objects"][0]["pose"]["xyz"][1] = serde_json::json!(0.1);
    scene["obstacles"][0]["shape"]["half_extents"][0] = serde_json::json!(-0.2);
    let e = Scene::from_json("s.json", &scene.to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacles[0].shape.half_extents"), "{e}");
    // JSON has no NaN or infinity: a number out of range is refused where it stands.
    let text = SCENES[0].replacen("0.65", "1e400", 1);
    let e = Scene::from_json("s.json", &text).unwrap_err().to_string();
    assert!(e.starts_with("s.json: ") && e.contains("line"), "{e}");
    let (_, plan) = written_plan();
    let mut doc: serde_json::Value = serde_json::from_str(plan).unwrap();
    let (name, value) = doc["steps"][0]["values"]
        .as_object()
        .and_then(|m| m.iter().find(|(_, v)| v["type"] == "conf"))
        .map(|(n, v)| (n.clone(), v.clone()))
        .expect("the first step has a configuration");
    let mut bad = value.clone();
    bad["q"][0] = serde_json::json!(1e300);
    doc["steps"][0]["values"][&name] = bad;
    let (scene, _) = written_plan();
    let plan = WrittenPlan::from_json("p.json", &doc.to_string()).unwrap();
    let e = check_written(scene, &plan, "p.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("steps[0].values.{name}.q")), "{e}");
}

#[test]
fn a_tampered_plan_fails_the_replay() {
    let (scene, text) = written_plan();
    let mut doc: serde_json::Value = serde_json::from_str(text).unwrap();
    // The placement moved into the table: the replay must refuse it.
    let steps = doc["steps"].as_array_mut().unwrap();
    let place = steps.iter_mut().find(|s| s["action"] == "place").unwrap();
    let pose_arg = place["args"][1].as_str().unwrap().to_string();
    place["values"][&pose_arg]["pose"]["xyz"][2] = serde_json::json!(0.5);
    let plan = WrittenPlan::from_json("p.json", &doc.to_string()).unwrap();
    let verdict = check_written(scene, &plan, "p.json").unwrap();
    assert!(verdict.is_err(), "a pose inside the table was accepted");
}
