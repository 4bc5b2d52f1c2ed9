//! The sphere model, allowed-collision pairs and inverse-reachability map of the shipped Fetch.

use migu_robots::config::{AllowedCollisions, AllowedReason};
use migu_robots::irm::InverseReachability;
use migu_robots::model::Shape;
use migu_robots::spheres::{inscribed, signed_distance, sphere_model};
use migu_robots::{Chain, IkOptions, IkSolver, Robot, shipped_irm};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Points on the surface of a primitive, in its own frame.
fn surface_points(shape: &Shape, rng: &mut ChaCha8Rng, n: usize) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    while out.len() < n {
        // Project random points in the bounding box onto the surface along the gradient.
        let p = Point3::new(
            rng.random_range(-0.4..0.4),
            rng.random_range(-0.4..0.4),
            rng.random_range(-0.4..0.4),
        );
        let mut q = p;
        for _ in 0..60 {
            let d = signed_distance(shape, &q);
            let h = 1e-6;
            let g = Vector3::new(
                signed_distance(shape, &(q + Vector3::x() * h)) - d,
                signed_distance(shape, &(q + Vector3::y() * h)) - d,
                signed_distance(shape, &(q + Vector3::z() * h)) - d,
            ) / h;
            if g.norm() < 1e-9 {
                break;
            }
            q -= g.normalize() * d;
        }
        if signed_distance(shape, &q).abs() < 1e-7 {
            out.push(q);
        }
    }
    out
}

#[test]
fn sphere_model_covers_every_primitive_surface() {
    let robot = Robot::fetch().unwrap();
    let spheres = sphere_model(&robot.model);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut checked = 0;
    for (link, ls) in robot.model.links.iter().zip(&spheres) {
        for c in &link.collisions {
            for p in surface_points(&c.shape, &mut rng, 400) {
                let w = c.origin * p;
                let inside = ls.iter().any(|s| (w - s.center).norm() <= s.radius + 1e-9);
                assert!(inside, "{}: surface point {w:?} not covered", link.name);
                checked += 1;
            }
        }
    }
    assert!(checked > 5000);
    let total: usize = spheres.iter().map(Vec::len).sum();
    assert!(total < 1000, "{total} spheres is too many for fast checks");
}

#[test]
fn inscribed_spheres_stay_inside_their_primitive() {
    let robot = Robot::fetch().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut spheres = 0;
    for link in &robot.model.links {
        for c in &link.collisions {
            let local = c.origin.inverse();
            for s in inscribed(c) {
                spheres += 1;
                // Points on the sphere's surface are inside the shape or on its surface.
                for _ in 0..200 {
                    let d = nalgebra::Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0f64),
                    );
                    if d.norm() < 1e-3 {
                        continue;
                    }
                    let p = local * (s.center + d.normalize() * s.radius);
                    let sd = signed_distance(&c.shape, &p);
                    assert!(sd <= 1e-9, "{}: {p:?} is {sd} m outside", link.name);
                }
            }
        }
    }
    // Every arm link is a capsule, sphere or box: each gets some.
    assert!(spheres > 20, "{spheres}");
}

#[test]
fn shipped_allowed_collisions_are_regenerable() {
    let robot = Robot::fetch().unwrap();
    let shipped: AllowedCollisions =
        serde_json::from_str(include_str!("../fetch/allowed_collisions.json")).unwrap();
    let again = migu_robots::acm::generate(&robot.model, shipped.samples, shipped.seed);
    assert_eq!(
        shipped, again,
        "robots/fetch/allowed_collisions.json is what `migu robots acm` produces"
    );
    let has = |a: &str, b: &str, r| {
        shipped
            .pairs
            .iter()
            .any(|p| p.a == a && p.b == b && p.reason == r)
    };
    assert!(has(
        "gripper_link",
        "l_gripper_finger_link",
        AllowedReason::Adjacent
    ));
    assert!(
        has("base_link", "torso_fixed_link", AllowedReason::Always)
            || has("base_link", "torso_fixed_link", AllowedReason::Adjacent)
    );
    // The gripper can reach the base, so that pair must stay checked.
    assert!(
        !shipped
            .pairs
            .iter()
            .any(|p| p.a == "base_link" && p.b == "gripper_link")
    );
}

#[test]
fn inverse_reachability_round_trips_and_refuses_bad_files() {
    let robot = Robot::fetch().unwrap();
    let g = robot.group("arm_with_torso").unwrap();
    let map = InverseReachability::build(&robot, g, 20_000, 3, Default::default());
    let dir = std::env::temp_dir().join(format!("migu-irm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("map.bin");
    map.write(&path).unwrap();
    assert_eq!(InverseReachability::read(&path).unwrap(), map);
    assert_eq!(
        map,
        InverseReachability::build(&robot, g, 20_000, 3, Default::default()),
        "deterministic"
    );
    let bytes = std::fs::read(&path).unwrap();
    let e = InverseReachability::from_bytes("t.bin", &bytes[..bytes.len() - 3])
        .unwrap_err()
        .to_string();
    assert!(e.contains("truncated"), "{e}");
    let e = InverseReachability::from_bytes("t.bin", b"NOTAMAP!rest")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad magic"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn first_base_pose_from_the_shipped_map_admits_ik() {
    let robot = Robot::fetch().unwrap();
    let map = shipped_irm("fetch").unwrap();
    let g = robot.group("arm_with_torso").unwrap();
    let chain = Chain::new(&robot, g, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, g);
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let n = 200;
    let mut ok = 0;
    for i in 0..n {
        let q: Vec<f64> = g.sample(&mut rng);
        let base = Isometry3::from_parts(
            Translation3::new(1.0, -0.5, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
        );
        let target = base * chain.forward(&q);
        let Some(p) = map.base_poses(&target, 1).first().copied() else {
            continue;
        };
        let b = Isometry3::from_parts(
            Translation3::new(p.x, p.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.yaw),
        );
        ok += usize::from(
            solver
                .solve(
                    &(b.inverse() * target),
                    None,
                    &IkOptions {
                        seed: i,
                        max_attempts: 50,
                        ..IkOptions::default()
                    },
                )
                .is_ok(),
        );
    }
    assert!(ok * 100 >= n as usize * 80, "{ok} of {n}");
}
