//! Collision answers on hand-built cases, segment checks, planning determinism.

use migu_robots::Robot;
use migu_tamp::collision::GridPoints;
use migu_tamp::geometry::CLEARANCE;
use migu_tamp::motion::{RrtOptions, plan_motion, rrt_connect};
use migu_tamp::recheck::Rechecker;
use migu_tamp::scene::{Held, Movable, Obstacle, Pose, RobotSpec, Scene, Shape};
use migu_tamp::{Checker, TampError};
use nalgebra::{Isometry3, Point3};
use rand::SeedableRng;

fn empty_scene() -> Scene {
    Scene {
        domain: Default::default(),
        floor: None,
        robot: RobotSpec {
            name: "fetch".into(),
            base: Pose::default(),
            configuration: Default::default(),
        },
        obstacles: vec![],
        surfaces: vec![],
        objects: vec![],
        held: None,
        points: Default::default(),
        cameras: Default::default(),
        goal: vec![],
        stages: Vec::new(),
        feasible: true,
    }
}

/// A scene shipped in `domains/scenes`.
fn shipped_scene(name: &str) -> Scene {
    let path = format!(
        "{}/../domains/scenes/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    Scene::load(std::path::Path::new(&path)).unwrap()
}

fn boxed(name: &str, half: [f64; 3], at: Point3<f64>) -> Obstacle {
    Obstacle {
        name: name.into(),
        shape: Shape::Box {
            half_extents: half.into(),
        },
        pose: Pose {
            xyz: at.coords.into(),
            ..Pose::default()
        },
    }
}

/// An arm pose with the gripper out in front, and the gripper link's world pose there.
fn reach_pose(robot: &Robot) -> (Vec<f64>, Isometry3<f64>) {
    let q = vec![0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let mut c = Checker::new(robot, &empty_scene(), "arm_with_torso").unwrap();
    let pose = c
        .body_poses(&q)
        .into_iter()
        .find(|(n, _)| n == "gripper_link")
        .unwrap()
        .1;
    (q, pose)
}

#[test]
fn scene_errors_name_the_field() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../domains/scenes/table_box.json"
    ))
    .unwrap();
    assert!(Scene::from_json("s.json", &text).is_ok());
    let cases = [
        (
            text.replace("\"radius\": 0.03", "\"radius\": -0.03"),
            "obstacles[1].shape.radius: expected a length from 0.0001 to 1000 m",
        ),
        (
            text.replace("\"type\": \"box\"", "\"type\": \"cube\""),
            "obstacles[0].shape.type: unknown variant `cube`, expected one of `box`",
        ),
        (
            text.replace("\"name\": \"shelf_post\"", "\"name\": \"table\""),
            "obstacles[1].name: `table` is already the name of obstacles[0]",
        ),
        (
            text.replace("\"on\": \"table\"", "\"on\": \"desk\""),
            "surfaces[0].on: no obstacle is named `desk`",
        ),
        (
            text.replace(
                "\"half_extents\": [0.4, 0.6, 0.37]",
                "\"half_extents\": [0.4, 0.6]",
            ),
            "obstacles[0].shape: invalid length 2, expected an array of length 3",
        ),
        (
            text.replace(
                "\"xyz\": [0.85, 0.2, 0.85]",
                "\"xyz\": [0.85, 0.2, 0.85], \"colour\": 1",
            ),
            "objects[0].pose.colour: unknown field `colour`, expected one of `xyz`",
        ),
    ];
    for (bad, expected) in cases {
        let e = Scene::from_json("s.json", &bad).unwrap_err().to_string();
        assert!(
            e.starts_with("s.json: ") && e.contains(expected),
            "{e}\n  expected: {expected}"
        );
    }
    let e = Scene::from_json(
        "s.json",
        "{\"robot\": {\"name\": \"fetch\"}, \"held\": {\"object\": \"cup\", \"grasp\": {}}}",
    )
    .unwrap_err();
    assert!(
        matches!(e, TampError::Scene { ref path, .. } if path == "held.object"),
        "{e}"
    );
}

#[test]
fn touching_and_one_millimetre_near_miss() {
    let robot = Robot::fetch().unwrap();
    let (q, g) = reach_pose(&robot);
    // The gripper link's box: centre (-0.085, 0, 0), half extents (0.065, 0.065, 0.05).
    for (gap, valid) in [(0.001, true), (-0.001, false)] {
        let centre = g * Point3::new(-0.085, 0.0, 0.05 + 0.02 + gap);
        let mut scene = empty_scene();
        scene
            .obstacles
            .push(boxed("block", [0.02, 0.02, 0.02], centre));
        let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
        assert_eq!(c.is_valid(&q), valid, "gap {gap}");
        let mut re = Rechecker::new(&robot, &scene, "arm_with_torso").unwrap();
        assert_eq!(
            re.check(&q).is_none(),
            valid,
            "the re-checker agrees at gap {gap}"
        );
        if valid {
            let d = c.min_distance(&q);
            assert!((d - 0.001).abs() < 2e-4, "clearance {d}");
        }
    }
}

/// A link the group cannot move (the base) inside an obstacle makes every configuration
/// invalid, with the contact named; the obstacle is the tenth world shape, so it sits in
/// the second block of the world cull.
#[test]
fn a_static_link_in_an_obstacle_invalidates_every_configuration() {
    let robot = Robot::fetch().unwrap();
    let (q, _) = reach_pose(&robot);
    let mut scene = empty_scene();
    for i in 0..9 {
        let far = Point3::new(5.0 + i as f64, 5.0, 0.5);
        scene
            .obstacles
            .push(boxed(&format!("far{i}"), [0.1; 3], far));
    }
    scene
        .obstacles
        .push(boxed("block", [0.05; 3], Point3::new(0.0, 0.0, 0.2)));
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    assert!(!c.is_valid(&q));
    let contact = c.contact(&q).expect("the base touches the block");
    assert_eq!(contact.other, "block");
    assert_eq!(contact.body, "base_link");
    scene.obstacles.pop();
    let mut free = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    assert!(free.is_valid(&q), "without the block the pose is free");
}

#[test]
fn held_object_moves_with_the_gripper() {
    let robot = Robot::fetch().unwrap();
    let (q, g) = reach_pose(&robot);
    let mut scene = empty_scene();
    // A wall 10 cm beyond the fingertips, and a 30 cm rod held along the tool x axis.
    scene.obstacles.push(boxed(
        "wall",
        [0.01, 0.5, 0.5],
        g * Point3::new(0.15, 0.0, 0.0),
    ));
    let rod = Shape::Box {
        half_extents: [0.15, 0.01, 0.01].into(),
    };
    scene
        .objects
        .push(Movable::new("rod", rod, Pose::default()));
    let mut free = scene.clone();
    free.objects.clear();
    assert!(
        Checker::new(&robot, &free, "arm_with_torso")
            .unwrap()
            .is_valid(&q),
        "without the rod the wall is out of reach"
    );
    scene.held = Some(Held {
        object: "rod".into(),
        grasp: Pose {
            xyz: [0.1, 0.0, 0.0],
            ..Pose::default()
        },
    });
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    let contact = c.contact(&q).expect("the rod reaches the wall");
    assert_eq!(
        (contact.body.as_str(), contact.other.as_str()),
        ("rod", "wall")
    );
    // Touching the gripper itself is allowed: a short rod inside the fingers is fine.
    let mut inside = scene.clone();
    inside.obstacles.clear();
    inside.held = Some(Held {
        object: "rod".into(),
        grasp: Pose {
            xyz: [0.0, 0.0, 0.0],
            ..Pose::default()
        },
    });
    assert!(
        Checker::new(&robot, &inside, "arm_with_torso")
            .unwrap()
            .is_valid(&q)
    );
}

#[test]
fn folded_arm_self_collision_is_found_and_agreed() {
    let robot = Robot::fetch().unwrap();
    let scene = empty_scene();
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    let mut re = Rechecker::new(&robot, &scene, "arm_with_torso").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let g = c.group().clone();
    let (mut found, mut lenient, mut stricter) = (0, 0, 0);
    // Contacts with links the arm group cannot move (checked as world shapes) and with
    // links it moves (checked as pairs).
    let fixed = [
        "base_link",
        "torso_fixed_link",
        "r_wheel_link",
        "l_wheel_link",
    ];
    let (mut with_fixed, mut with_moving) = (0, 0);
    for _ in 0..3000 {
        let q: Vec<f64> = g.sample(&mut rng);
        let mine = c.contact(&q);
        let theirs = re.check(&q);
        match (&mine, &theirs) {
            (None, Some(_)) => lenient += 1,
            (Some(_), None) => stricter += 1,
            _ => {}
        }
        if let Some(k) = mine {
            assert!(
                robot.model.link(&k.other).is_ok(),
                "an empty scene has only self-collisions: {k:?}"
            );
            found += 1;
            if fixed.contains(&k.other.as_str()) {
                with_fixed += 1;
            } else {
                with_moving += 1;
            }
        }
    }
    assert!(
        found > 100,
        "random configurations of the arm often fold into the robot ({found})"
    );
    assert!(
        with_fixed > 20 && with_moving > 20,
        "contacts with fixed links {with_fixed}, with moving ones {with_moving}"
    );
    // The planner's checker never passes what the independent re-checker refuses; it may
    // refuse what is apart by less than its clearance (0.1 mm), which a random sample
    // seldom is.
    assert_eq!(
        lenient, 0,
        "the checker passed configurations the re-checker refuses"
    );
    assert!(
        stricter <= 3,
        "{stricter} of 3000 refused by the checker alone: more than its clearance explains"
    );
    // The default pose, fingers touching the gripper body (adjacent, allowed), is valid.
    assert!(c.is_valid(&c.start()));
}

/// A shoulder-pan swing from -0.6 to 0.6 with the gripper out in front, and a scene with a
/// 2 mm sheet in the plane y = 0 that the gripper sweeps through.
fn swing_through_a_sheet(robot: &Robot) -> (Vec<f64>, Vec<f64>, Scene) {
    let (q, g) = reach_pose(robot);
    let (mut a, mut b) = (q.clone(), q);
    (a[1], b[1]) = (-0.6, 0.6);
    let mut scene = empty_scene();
    scene.obstacles.push(boxed(
        "sheet",
        [0.2, 0.001, 0.2],
        Point3::new(g.translation.x, 0.0, g.translation.z),
    ));
    (a, b, scene)
}

#[test]
fn segment_check_finds_a_thin_obstacle() {
    let robot = Robot::fetch().unwrap();
    let (a, b, scene) = swing_through_a_sheet(&robot);
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    assert!(
        c.is_valid(&a) && c.is_valid(&b),
        "both ends are clear of the 2 mm sheet"
    );
    assert!(!c.segment_valid(&a, &b, 0.01), "the sweep crosses it");
}

/// Trees grown on a grid too coarse to see a 2 mm sheet still return a path that is free
/// at the fine resolution: the path is checked again before it is returned, and edges
/// through the sheet are cut. Without that second check the coarse grid's path crosses it.
#[test]
fn lazy_search_cuts_edges_the_fine_check_refuses() {
    let robot = Robot::fetch().unwrap();
    let (a, b, scene) = swing_through_a_sheet(&robot);
    let mut re = Rechecker::new(&robot, &scene, "arm_with_torso").unwrap();
    let coarse = RrtOptions {
        resolution: 0.4,
        search_stride: 1,
        seed: 1,
        ..RrtOptions::default()
    };
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    let (path, _, _) = rrt_connect(&mut c, &a, std::slice::from_ref(&b), &coarse).unwrap();
    assert!(
        re.check_path(&path, 0.01).is_some(),
        "at 0.4 alone the sheet is missed"
    );
    let lazy = RrtOptions {
        resolution: 0.01,
        search_stride: 40,
        ..coarse
    };
    let (path, _, direct) = rrt_connect(&mut c, &a, std::slice::from_ref(&b), &lazy).unwrap();
    assert!(!direct);
    assert_eq!((path.first(), path.last()), (Some(&a), Some(&b)));
    assert!(re.check_path(&path, 0.01).is_none(), "{path:?}");
    for w in path.windows(2) {
        assert!(c.segment_valid(&w[0], &w[1], 0.01));
    }
}

#[test]
fn planning_is_deterministic_and_rechecked() {
    let robot = Robot::fetch().unwrap();
    let scene = shipped_scene("table_box");
    let start = Checker::new(&robot, &scene, "arm_with_torso")
        .unwrap()
        .start();
    let goal = vec![0.3, 0.2, 0.3, 0.0, 1.2, 0.0, 1.2, 0.0];
    let opts = RrtOptions {
        seed: 7,
        ..RrtOptions::default()
    };
    let a = plan_motion(
        &robot,
        &scene,
        "arm_with_torso",
        &start,
        std::slice::from_ref(&goal),
        &opts,
    )
    .unwrap();
    let b = plan_motion(
        &robot,
        &scene,
        "arm_with_torso",
        &start,
        std::slice::from_ref(&goal),
        &opts,
    )
    .unwrap();
    assert_eq!(a.path, b.path);
    assert_eq!(a.path.first(), Some(&start));
    assert_eq!(a.path.last(), Some(&goal));
    let mut re = Rechecker::new(&robot, &scene, "arm_with_torso").unwrap();
    assert!(re.check_path(&a.path, 0.01).is_none());
    // The trajectory respects every velocity limit and moves forward in time.
    let g = robot.group("arm_with_torso").unwrap();
    for w in a.trajectory.points.windows(2) {
        assert!(w[1].time > w[0].time);
    }
    for p in &a.trajectory.points {
        for (v, lim) in p.velocities.iter().zip(&g.variables) {
            assert!(v.abs() <= lim.limits.velocity + 1e-9, "{} at {v}", lim.name);
        }
    }
}

#[test]
fn the_base_planner_drives_around_a_divider_with_the_arm_tucked() {
    let robot = Robot::fetch().unwrap();
    let scene = shipped_scene("room_base");
    let start = Checker::new(&robot, &scene, "base").unwrap().start();
    assert_eq!(
        start,
        vec![-1.5, -1.2, 0.0],
        "the start is the scene's base pose"
    );
    // Behind the divider (x = 0, y up to 0.75): the straight line is blocked.
    let goal = vec![0.7, -0.8, 0.0];
    let mut c = Checker::new(&robot, &scene, "base").unwrap();
    assert!(c.is_valid(&goal));
    assert!(!c.segment_valid(&start, &goal, 0.01));
    let opts = RrtOptions {
        seed: 3,
        ..RrtOptions::default()
    };
    let plan = || {
        plan_motion(
            &robot,
            &scene,
            "base",
            &start,
            std::slice::from_ref(&goal),
            &opts,
        )
        .unwrap()
    };
    let a = plan();
    assert_eq!(a.path, plan().path);
    assert_eq!(a.path.last(), Some(&goal));
    assert!(
        a.path.iter().any(|q| q[1] > 0.75),
        "goes round the divider's end"
    );
    let mut re = Rechecker::new(&robot, &scene, "base").unwrap();
    assert!(re.check_path(&a.path, 0.01).is_none());
}

/// The segment check (eight configurations at a time through the sphere pass, then the
/// exact pass) answers as checking every interpolated configuration alone does.
fn segments_agree_with_single_checks(scene: &Scene, group: &str, length: f64, seed: u64) {
    let robot = Robot::fetch().unwrap();
    let mut c = Checker::new(&robot, scene, group).unwrap();
    let g = c.group().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let valid: Vec<Vec<f64>> = (0..3000)
        .map(|_| g.sample(&mut rng))
        .filter(|q| c.is_valid(q))
        .take(400)
        .collect();
    assert!(valid.len() > 100, "too few valid samples: {}", valid.len());
    let (mut free, mut blocked) = (0, 0);
    for w in valid.windows(2) {
        // `length` along the way to the next sample: long enough to cross obstacles sometimes.
        let d = w[0]
            .iter()
            .zip(&w[1])
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        let t = (length / d).min(1.0);
        let b: Vec<f64> = w[0]
            .iter()
            .zip(&w[1])
            .map(|(x, y)| x + (y - x) * t)
            .collect();
        let span = w[0]
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let n = (span / 0.01).ceil().max(1.0) as usize;
        let one_by_one = (1..=n).all(|i| {
            let s = i as f64 / n as f64;
            let q: Vec<f64> = w[0].iter().zip(&b).map(|(x, y)| x + (y - x) * s).collect();
            c.is_valid(&q)
        });
        assert_eq!(
            c.segment_valid(&w[0], &b, 0.01),
            one_by_one,
            "{:?} to {b:?}",
            w[0]
        );
        // The grid in two passes: every third point, then the others.
        let (every, others) = (GridPoints::EveryNth(3), GridPoints::OthersThanEveryNth(3));
        let two_passes = c.segment_points_valid(&w[0], &b, 0.01, every)
            && c.segment_points_valid(&w[0], &b, 0.01, others);
        assert_eq!(two_passes, one_by_one);
        if one_by_one {
            free += 1;
        } else {
            blocked += 1;
        }
    }
    assert!(free > 10 && blocked > 10, "{free} free, {blocked} blocked");
}

#[test]
fn batched_segment_checks_agree_on_the_table_scene_with_a_held_object() {
    let mut scene = shipped_scene("table_box");
    scene.objects.push(Movable::new(
        "rod",
        Shape::Box {
            half_extents: [0.12, 0.015, 0.015].into(),
        },
        // On the floor behind the robot, clear of its base.
        Pose {
            xyz: [-1.0, 0.0, 0.015],
            ..Pose::default()
        },
    ));
    segments_agree_with_single_checks(&scene, "arm_with_torso", 0.6, 3);
    scene.held = Some(Held {
        object: "rod".into(),
        grasp: Pose {
            xyz: [0.05, 0.0, 0.0],
            rpy: Some([0.0, 0.3, 0.0]),
            ..Pose::default()
        },
    });
    segments_agree_with_single_checks(&scene, "arm_with_torso", 0.6, 4);
}

#[test]
fn batched_segment_checks_agree_for_the_whole_body_in_the_room() {
    let scene = shipped_scene("room_base");
    segments_agree_with_single_checks(&scene, "whole_body", 3.0, 5);
}

/// The checker (sphere pass, contacts proved by inscribed spheres, exact queries) and the
/// exact-only re-checker agree configuration by configuration.
#[test]
fn checker_and_exact_rechecker_agree_on_random_configurations() {
    let robot = Robot::fetch().unwrap();
    let scene = shipped_scene("table_box");
    let mut c = Checker::new(&robot, &scene, "arm_with_torso").unwrap();
    let mut re = Rechecker::new(&robot, &scene, "arm_with_torso").unwrap();
    let g = c.group().clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut free, mut blocked) = (0, 0);
    let mut within_clearance = 0;
    for _ in 0..3000 {
        let q = g.sample(&mut rng);
        let valid = c.is_valid(&q);
        let exact_free = re.check(&q).is_none();
        // Sound: what the checker accepts is free. Conservative only within the clearance:
        // what it refuses and the re-checker accepts is that close to the world.
        assert!(!valid || exact_free, "{q:?}: {:?}", re.check(&q));
        if !valid && exact_free {
            let contact = c
                .contact(&q)
                .expect("a refused configuration names its contact");
            if c.world().iter().any(|w| w.name == contact.other) {
                let d = c.min_distance(&q);
                assert!(
                    d < f64::from(CLEARANCE),
                    "{q:?}: refused {contact:?} at {d} m"
                );
            }
            within_clearance += 1;
        }
        if valid {
            free += 1;
        } else {
            blocked += 1;
        }
    }
    assert!(c.stats.inner_contacts > 100, "{:?}", c.stats);
    assert!(
        within_clearance < 10,
        "{within_clearance} refused within the clearance"
    );
    assert!(
        free > 300 && blocked > 300,
        "{free} free, {blocked} blocked"
    );
}
