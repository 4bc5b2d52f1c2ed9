//! The mobile domain: room-scale scenes planned with the base as a planning variable, plans
//! that pass the independent replay, base paths a differential drive executes, infeasibility
//! proved, the generator, and typed stream inputs.

use migu_tamp::manipulation::{
    BasePoses, BaseSampler, DomainSpec, PlanningOptions, SceneOutcome, ScenePlan, Value,
    plan_scene, registry,
};
use migu_tamp::mobile::{ShelfPickOptions, shelf_pick};
use migu_tamp::scene::{DomainName, Scene};
use migu_tamp::stream::{Call, Implementation, Object, StreamError};

mod support;

use support::config;

fn scene(name: &str) -> Scene {
    support::scene("mobile", name)
}

fn solved(s: &Scene, seed: u64, sampler: BaseSampler) -> ScenePlan {
    let options = PlanningOptions {
        base_sampler: sampler,
        ..Default::default()
    };
    match plan_scene(s, &config(seed), &options).unwrap() {
        SceneOutcome::Plan(p) => p,
        SceneOutcome::NoPlan(f) => panic!("no plan: {}", f.reason),
        SceneOutcome::ReplayFailed(why) => panic!("replay failed: {why}"),
    }
}

fn base_paths(p: &ScenePlan) -> Vec<Vec<Vec<f64>>> {
    p.steps
        .iter()
        .flat_map(|s| s.values.values())
        .filter_map(|v| match v {
            Value::Traj { group, path, .. } if group == "base" => Some(path.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn a_bottle_moves_between_tables_with_a_base_move_for_the_pick_and_one_for_the_place() {
    let s = scene("02_table_to_table");
    assert_eq!(s.domain, DomainName::Mobile);
    let p = solved(&s, 0, BaseSampler::Irm);
    assert_eq!(p.domain, "mobile");
    let actions: Vec<&str> = p.steps.iter().map(|s| s.action.as_str()).collect();
    assert_eq!(actions, ["move_base", "pick", "move_base_holding", "place"]);
    // Every base path turns in place or drives along its heading: a differential drive
    // follows it exactly.
    let paths = base_paths(&p);
    assert_eq!(paths.len(), 2);
    for path in paths {
        for w in path.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let moved = (b[0] - a[0]).hypot(b[1] - a[1]);
            if moved > 1e-9 {
                assert!(
                    (b[2] - a[2]).abs() < 1e-9,
                    "turns while driving: {a:?} -> {b:?}"
                );
                let along = (b[1] - a[1]).atan2(b[0] - a[0]) - a[2];
                let off = along.sin().abs();
                assert!(off < 1e-6, "drives sideways: {a:?} -> {b:?}");
            }
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_mobile_plan() {
    let s = scene("07_through_the_doorway");
    let a = serde_json::to_string(&solved(&s, 3, BaseSampler::Irm).steps).unwrap();
    let b = serde_json::to_string(&solved(&s, 3, BaseSampler::Irm).steps).unwrap();
    assert_eq!(a, b);
}

#[test]
fn a_toy_under_a_table_is_reached_with_the_torso_low() {
    let p = solved(&scene("04_toy_under_table"), 0, BaseSampler::Irm);
    let pick = p.steps.iter().find(|s| s.action == "pick").unwrap();
    let torso_at_grasp = pick
        .values
        .values()
        .find_map(|v| match v {
            Value::Traj { path, base, .. } if base.is_some() => Some(path.last().unwrap()[0]),
            _ => None,
        })
        .unwrap();
    // The arm reaches below a top 0.9 m high only with the torso near its lowest.
    assert!(torso_at_grasp < 0.2, "torso at {torso_at_grasp}");
}

#[test]
fn the_naive_annulus_sampler_also_plans() {
    solved(&scene("02_table_to_table"), 0, BaseSampler::Annulus);
}

#[test]
fn objects_no_base_pose_reaches_are_proved_unreachable_not_timed_out() {
    for name in ["10_infeasible_walled_in", "11_infeasible_out_of_reach"] {
        let s = scene(name);
        assert!(!s.feasible);
        match plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap() {
            SceneOutcome::NoPlan(f) => {
                assert!(
                    f.reason.contains("no symbolic plan"),
                    "{name}: {}",
                    f.reason
                );
                assert!(
                    f.reason.contains("base-pose-for-grasp"),
                    "{name}: {}",
                    f.reason
                );
            }
            other => panic!("{name}: expected no plan, got {other:?}"),
        }
    }
}

#[test]
fn base_poses_from_the_map_are_ranked_and_each_reaches_the_grasp() {
    let s = scene("02_table_to_table");
    let robot = migu_robots::Robot::named("fetch").unwrap();
    let bottle = &s.objects[0];
    let (g, _) = migu_tamp::manipulation::grasps(&bottle.shape)
        .into_iter()
        .find(|(_, kind)| *kind == "side")
        .unwrap();
    let (ranked, stats) = BasePoses::new(&robot, &s).unwrap().rank(
        BaseSampler::Irm,
        &bottle.name,
        &bottle.pose.isometry(),
        &g,
        0,
    );
    assert!(!ranked.is_empty(), "{stats:?}");
    assert_eq!(stats.usable, ranked.len());
    for w in ranked.windows(2) {
        assert!(w[0].manipulability >= w[1].manipulability);
    }
    // Each base pose is near the bottle: within the arm's reach.
    for c in &ranked {
        let [x, y, _] = c.base;
        let d = (x - bottle.pose.xyz[0]).hypot(y - bottle.pose.xyz[1]);
        assert!((0.2..1.3).contains(&d), "base {d} m from the bottle");
    }
}

#[test]
fn a_stream_given_a_value_of_the_wrong_kind_is_an_error() {
    let s = scene("02_table_to_table");
    let robot = migu_robots::Robot::named("fetch").unwrap();
    let reg = registry(&robot, &s, DomainSpec::of(&s), BaseSampler::Irm).unwrap();
    let Some(Implementation::Stream { make, .. }) = reg.get("base-pose-for-grasp") else {
        panic!("base-pose-for-grasp is registered");
    };
    let inputs = vec![
        Object::Symbol("bottle".to_string()),
        Object::Value(Value::Conf { q: vec![0.0; 8] }),
        Object::Symbol("g".to_string()),
    ];
    let made = make(&Call {
        stream: "base-pose-for-grasp",
        inputs: &inputs,
        fluents: &[],
        seed: 0,
    });
    match made {
        Err(StreamError::InputKind {
            index, expected, ..
        }) => {
            assert_eq!(index, 1);
            assert_eq!(expected, "a pose");
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("a configuration was taken for a pose"),
    }
}

#[test]
fn shelf_pick_instances_are_reproducible_valid_rooms() {
    let o = ShelfPickOptions::default();
    let a = shelf_pick(1, 7, &o).unwrap();
    assert_eq!(a, shelf_pick(1, 7, &o).unwrap());
    assert_ne!(a, shelf_pick(2, 7, &o).unwrap());
    let text = serde_json::to_string(&a).unwrap();
    let back = Scene::from_json("generated", &text).unwrap();
    assert_eq!(back.domain, DomainName::Mobile);
    let (lo, hi) = back.floor();
    assert!(hi[0] - lo[0] >= 5.0 && hi[1] - lo[1] >= 5.0);
    assert!(back.objects.iter().any(|o| o.name == "target"));
    assert_eq!(back.goal, ["(holding target)"]);
    solved(&back, 0, BaseSampler::Irm);
}
