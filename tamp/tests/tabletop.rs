//! The fixed tabletop scenes: plans that pass the independent replay (symbolic and
//! geometric, goal included), determinism under a seed, and a clear "no plan".

use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;

mod support;

use support::config;

fn scene(name: &str) -> Scene {
    support::scene("tabletop", name)
}

fn solved(name: &str, seed: u64) -> migu_tamp::manipulation::ScenePlan {
    match plan_scene(&scene(name), &config(seed), &PlanningOptions::default()).unwrap() {
        SceneOutcome::Plan(p) => p,
        SceneOutcome::NoPlan(f) => panic!("{name}: no plan: {}", f.reason),
        SceneOutcome::ReplayFailed(why) => panic!("{name}: replay failed: {why}"),
    }
}

/// The objects a plan picks, in order.
fn picked(p: &migu_tamp::manipulation::ScenePlan) -> Vec<&str> {
    p.steps
        .iter()
        .filter(|s| s.action == "pick")
        .map(|s| s.args[0].as_str())
        .collect()
}

#[test]
fn the_solved_scenes_give_replayed_plans() {
    for (name, min_steps) in [
        ("01_pick_place", 4),
        ("02_blocked", 6),
        ("03_near", 4),
        ("04_stack", 12),
        ("05_sort", 16),
        ("06_clutter", 8),
        ("07_blocksworld", 16),
        ("08_packed", 20),
    ] {
        let p = solved(name, 0);
        assert!(
            p.steps.len() >= min_steps,
            "{name}: {} steps",
            p.steps.len()
        );
        // Every motion carries a timed trajectory.
        for s in p.steps.iter().filter(|s| s.action.starts_with("move")) {
            let t = s.args.last().unwrap();
            let v = serde_json::to_value(&s.values[t]).unwrap();
            assert!(
                v["timed"]["points"]
                    .as_array()
                    .is_some_and(|a| a.len() >= 2),
                "{name}"
            );
        }
    }
}

#[test]
fn blocked_retrieval_moves_the_blocker_before_taking_the_bottle() {
    let p = solved("02_blocked", 0);
    let picks = picked(&p);
    assert_eq!(picks.first(), Some(&"blocker"), "{picks:?}");
    assert_eq!(picks.last(), Some(&"bottle"), "{picks:?}");
}

#[test]
fn a_spot_between_two_objects_is_reached_by_moving_one_of_them_first() {
    // Nearly wherever in the spot the can goes, it or the arm touches a neighbour: the plans
    // to find move one first, and resampling the spot over and over must give way to them.
    for seed in 0..3 {
        let p = solved("35_spot_between_cans", seed);
        let picks = picked(&p);
        assert!(picks.len() >= 2, "seed {seed}: {picks:?}");
        assert!(
            ["can_0", "can_2"].contains(&picks[0]) && picks.last() == Some(&"can_1"),
            "seed {seed}: {picks:?}"
        );
    }
}

#[test]
fn blocksworld_clears_a_block_before_picking_it() {
    // `d` starts on `b`, and `b` must go onto `a`: `d` has to come off first.
    let p = solved("07_blocksworld", 0);
    let first = |o: &str| {
        p.steps
            .iter()
            .position(|s| s.action == "pick" && s.args[0] == o)
            .unwrap_or_else(|| panic!("{o} is never picked"))
    };
    assert!(first("d") < first("b"));
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    for name in ["01_pick_place", "03_near"] {
        let a = serde_json::to_string(&solved(name, 7).steps).unwrap();
        let b = serde_json::to_string(&solved(name, 7).steps).unwrap();
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn the_infeasible_scene_ends_with_no_plan_and_its_reason() {
    let s = scene("09_infeasible");
    assert!(!s.feasible);
    match plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap() {
        SceneOutcome::NoPlan(f) => {
            assert!(
                f.reason.contains("`crate` does not fit on `coaster`"),
                "{}",
                f.reason
            );
        }
        other => panic!("expected no plan, got {other:?}"),
    }
}

/// The reason a scene has no plan, which it must have.
fn no_plan(name: &str) -> String {
    let s = scene(name);
    assert!(!s.feasible, "{name} is declared feasible");
    match plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap() {
        SceneOutcome::NoPlan(f) => f.reason,
        other => panic!("{name}: expected no plan, got {other:?}"),
    }
}

#[test]
fn infeasible_scenes_are_proved_with_the_object_and_the_reason() {
    for (name, words) in [
        (
            "26_infeasible_out_of_reach",
            &["`mug` is out of reach", "from the robot model"][..],
        ),
        (
            "27_infeasible_region_covered",
            &["`bottle` has no room on `left`"],
        ),
        (
            "28_infeasible_too_wide_to_grasp",
            &["`tray` cannot be grasped"],
        ),
        (
            "29_infeasible_surface_out_of_reach",
            &["`far_top` is out of reach for `can`"],
        ),
        ("30_infeasible_not_stackable", &["no symbolic plan exists"]),
        (
            "31_infeasible_two_in_one_hand",
            &["no symbolic plan exists"],
        ),
    ] {
        let why = no_plan(name);
        for w in words {
            assert!(why.contains(w), "{name}: {why}");
        }
    }
}

#[test]
fn flat_objects_side_and_low_tables_and_shelves_are_planned() {
    for name in [
        "10_side_table_turned",
        "14_coffee_table",
        "13_counter",
        "16_shelf_of_boxes",
        "17_book_flat",
        "18_phone_flat",
        "21_unstack_and_rebuild",
    ] {
        let p = solved(name, 0);
        assert!(!p.steps.is_empty(), "{name}");
    }
}

#[test]
fn a_block_under_a_low_hood_is_picked_by_the_short_way_in() {
    // The hood leaves no room for the usual pre-grasp 11 cm over the block, nor for any other
    // grasp of a 6 cm cube; only the short way in reaches it.
    let p = solved("36_block_under_a_low_hood", 0);
    assert_eq!(picked(&p), ["block"]);
}

#[test]
fn a_start_in_collision_is_refused_naming_the_pair_and_the_depth() {
    let mut s = scene("01_pick_place");
    for (joint, v) in [
        ("shoulder_pan_joint", 0.0),
        ("shoulder_lift_joint", 0.3),
        ("elbow_flex_joint", 0.0),
        ("wrist_flex_joint", 0.0),
    ] {
        s.robot.configuration.insert(joint.into(), v);
    }
    let e = plan_scene(&s, &config(0), &PlanningOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the start is in collision") && e.contains("`table`"),
        "{e}"
    );
    assert!(e.contains(" mm"), "{e}");
    let mut s = scene("01_pick_place");
    s.objects[0].pose.xyz[2] = 0.7;
    let e = plan_scene(&s, &config(0), &PlanningOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("`bottle` and `table` overlap by"), "{e}");
}

#[test]
fn a_goal_on_an_unknown_object_is_refused() {
    let mut s = scene("01_pick_place");
    s.goal = vec!["(on teapot left)".into()];
    let e = plan_scene(&s, &config(0), &PlanningOptions::default()).unwrap_err();
    assert!(e.to_string().contains("teapot"), "{e}");
}

#[test]
fn approaches_move_the_tool_on_a_straight_line() {
    use migu_robots::{Chain, Robot};
    use migu_tamp::manipulation::{Value, split_approach};
    let sc = scene("04_stack");
    let p = solved("04_stack", 0);
    let robot = Robot::named("fetch").unwrap();
    let group = robot.group("arm_with_torso").unwrap().clone();
    let mut template = robot.reference.clone();
    for (n, v) in &sc.robot.configuration {
        template[robot.model.joint(n).unwrap()] = *v;
    }
    let chain = Chain::new(&robot, &group, true, &template);
    let mut approaches = 0;
    for s in p
        .steps
        .iter()
        .filter(|s| s.action == "pick" || s.action == "place")
    {
        let Value::Traj {
            path,
            approach: true,
            approach_segments,
            ..
        } = &s.values[s.args.last().unwrap()]
        else {
            panic!("{}: not an approach", s.action);
        };
        let (_, approach) = split_approach(path, *approach_segments).unwrap();
        assert!(approach.len() > 2, "an 8 cm approach in 1 cm steps");
        let (a, b) = (
            chain.forward(&approach[0]),
            chain.forward(approach.last().unwrap()),
        );
        let line = b.translation.vector - a.translation.vector;
        for w in approach.windows(2) {
            for k in 0..=10 {
                let t = k as f64 / 10.0;
                let q: Vec<f64> = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(x, y)| x + t * (y - x))
                    .collect();
                let tool = chain.forward(&q);
                let d = tool.translation.vector - a.translation.vector;
                let off = (d - line * (d.dot(&line) / line.norm_squared())).norm();
                assert!(off < 2e-3, "{}: the tool is {off} m off the line", s.action);
                let turn = tool.rotation.angle_to(&a.rotation);
                assert!(turn < 0.02, "{}: the tool turns {turn} rad", s.action);
            }
        }
        approaches += 1;
    }
    assert!(approaches >= 6);
}

#[test]
fn an_object_the_arm_has_no_solution_for_is_found_before_planning() {
    use migu_tamp::manipulation::{arm_reach, ungraspable_from_base};
    use nalgebra::{Isometry3, Point3};
    let robot = migu_robots::Robot::named("fetch").unwrap();
    let spec = migu_tamp::tabletop::DOMAIN;
    let mut s = scene("01_pick_place");
    assert!(ungraspable_from_base(&robot, &s, spec).is_empty());
    // On the floor behind the robot, close enough for the reach bound to allow it.
    s.obstacles.clear();
    s.surfaces.clear();
    s.objects[0].pose.xyz = [-0.45, 0.0, 0.1];
    let reach = arm_reach(&robot, robot.group(spec.arm_group).unwrap()).unwrap();
    assert!(reach.beyond(&Isometry3::identity(), &Point3::new(-0.45, 0.0, 0.1)) < 0.0);
    assert_eq!(ungraspable_from_base(&robot, &s, spec), vec!["bottle"]);
}
