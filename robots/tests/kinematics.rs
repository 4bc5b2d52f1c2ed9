//! Forward kinematics against the official model, Jacobians against finite differences,
//! inverse kinematics round trips.

use migu_robots::{Chain, IkOptions, IkSolver, Robot, fk_configurations, poses_by_link};
use nalgebra::{Isometry3, Matrix6xX, Quaternion, UnitQuaternion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// Link poses computed from the official Fetch URDF with this crate's loader
/// (`examples/fk_fixture.rs`), for the configurations of `fk_configurations()`.
const FIXTURE: &str = include_str!("data/fetch_fk_fixture.json");

#[test]
fn fetch_forward_kinematics_matches_the_official_model() {
    let fixture: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
    let robot = Robot::fetch().unwrap();
    let configs = fk_configurations();
    let poses = fixture["poses"].as_array().unwrap();
    assert_eq!(poses.len(), configs.len());
    for (config, expected) in configs.iter().zip(poses) {
        let ours = poses_by_link(&robot.model, config).unwrap();
        let expected = expected.as_object().unwrap();
        assert_eq!(ours.len(), expected.len(), "same links");
        for (link, e) in expected {
            let e: Vec<f64> = e
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let o = ours
                .get(link)
                .unwrap_or_else(|| panic!("link {link} missing"));
            for k in 0..3 {
                assert!(
                    (o[k] - e[k]).abs() <= 1e-9,
                    "{link}: position {o:?} vs {e:?}"
                );
            }
            let qo = UnitQuaternion::from_quaternion(Quaternion::new(o[6], o[3], o[4], o[5]));
            let qe = UnitQuaternion::from_quaternion(Quaternion::new(e[6], e[3], e[4], e[5]));
            assert!(
                qo.angle_to(&qe) <= 1e-9,
                "{link}: rotation differs by {}",
                qo.angle_to(&qe)
            );
        }
    }
}

fn random_group_config(robot: &Robot, group: &str, rng: &mut ChaCha8Rng) -> Vec<f64> {
    robot.group(group).unwrap().sample(rng)
}

#[test]
fn jacobian_matches_finite_differences() {
    let robot = Robot::fetch().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for group in ["arm", "arm_with_torso", "whole_body"] {
        let g = robot.group(group).unwrap();
        let chain = Chain::new(&robot, g, true, &robot.reference);
        for _ in 0..20 {
            let q = random_group_config(&robot, group, &mut rng);
            let mut jac = Matrix6xX::zeros(chain.dof);
            let tip = chain.jacobian(&q, &mut jac);
            let h = 1e-6;
            for c in 0..chain.dof {
                let mut qp = q.clone();
                qp[c] += h;
                let tp = chain.forward(&qp);
                let dp = (tp.translation.vector - tip.translation.vector) / h;
                let dr = (tp.rotation * tip.rotation.inverse()).scaled_axis() / h;
                for k in 0..3 {
                    assert!((jac[(k, c)] - dp[k]).abs() < 1e-5, "{group} col {c} linear");
                    assert!(
                        (jac[(k + 3, c)] - dr[k]).abs() < 1e-5,
                        "{group} col {c} angular"
                    );
                }
            }
        }
    }
}

#[test]
fn chain_tip_agrees_with_full_forward_kinematics() {
    let robot = Robot::fetch().unwrap();
    let g = robot.group("arm_with_torso").unwrap();
    let chain = Chain::new(&robot, g, false, &robot.reference);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..50 {
        let q = random_group_config(&robot, "arm_with_torso", &mut rng);
        let mut values = BTreeMap::new();
        for (v, x) in g.variables.iter().zip(&q) {
            values.insert(v.name.clone(), *x);
        }
        let all = poses_by_link(&robot.model, &values).unwrap();
        let tip = chain.forward(&q);
        let p = all["gripper_link"];
        assert!((tip.translation.vector - nalgebra::Vector3::new(p[0], p[1], p[2])).norm() < 1e-12);
    }
}

fn ik_round_trip(group: &str, n: usize) -> usize {
    let robot = Robot::fetch().unwrap();
    let g = robot.group(group).unwrap();
    let chain = Chain::new(&robot, g, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, g);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let opts = IkOptions::default();
    let mut solved = 0;
    for i in 0..n {
        let q = random_group_config(&robot, group, &mut rng);
        let target: Isometry3<f64> = chain.forward(&q);
        if let Ok(sols) = solver.solve(
            &target,
            None,
            &IkOptions {
                seed: i as u64,
                ..opts
            },
        ) {
            let s = &sols[0];
            let reached = chain.forward(&s.q);
            assert!(
                (reached.translation.vector - target.translation.vector).norm()
                    <= opts.position_tolerance + 1e-12
            );
            assert!(reached.rotation.angle_to(&target.rotation) <= opts.rotation_tolerance + 1e-12);
            for (v, x) in g.variables.iter().zip(&s.q) {
                assert!(
                    *x >= v.limits.lower - 1e-12 && *x <= v.limits.upper + 1e-12,
                    "{} out of limits",
                    v.name
                );
            }
            solved += 1;
        }
    }
    solved
}

#[test]
fn ik_reaches_targets_made_by_forward_kinematics() {
    assert!(
        ik_round_trip("arm_with_torso", 300) >= 297,
        "at least 99% on a small sample"
    );
    assert!(ik_round_trip("arm", 100) >= 97);
}

#[test]
fn whole_body_ik_moves_the_base() {
    let robot = Robot::fetch().unwrap();
    let g = robot.group("whole_body").unwrap();
    let chain = Chain::new(&robot, g, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, g);
    // A target two metres in front of the robot: only a base move reaches it.
    let target = Isometry3::translation(2.5, 0.3, 0.8);
    let seed = vec![0.0; chain.dof];
    let sols = solver
        .solve(&target, Some(&seed), &IkOptions::default())
        .unwrap();
    let q = &sols[0].q;
    assert!(q[0] > 1.0, "base x moved: {q:?}");
    assert!((chain.forward(q).translation.vector - target.translation.vector).norm() <= 1e-3);
}

#[test]
fn ik_returns_distinct_solutions_and_is_deterministic() {
    let robot = Robot::fetch().unwrap();
    let g = robot.group("arm").unwrap();
    let chain = Chain::new(&robot, g, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, g);
    let target = chain.forward(&[0.3, 0.2, 0.5, 1.0, -0.4, 0.8, 0.1]);
    let opts = IkOptions {
        solutions: 4,
        seed: 5,
        ..IkOptions::default()
    };
    let a = solver.solve(&target, None, &opts).unwrap();
    assert!(a.len() >= 2, "a redundant arm has several solutions");
    for i in 0..a.len() {
        for j in 0..i {
            assert!(
                a[i].q
                    .iter()
                    .zip(&a[j].q)
                    .any(|(x, y)| (x - y).abs() > opts.distinct)
            );
        }
    }
    assert_eq!(a, solver.solve(&target, None, &opts).unwrap());
}

#[test]
fn unreachable_target_fails_with_a_reason() {
    let robot = Robot::fetch().unwrap();
    let g = robot.group("arm").unwrap();
    let chain = Chain::new(&robot, g, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, g);
    let far = Isometry3::translation(3.0, 0.0, 1.0);
    let err = solver
        .solve(
            &far,
            None,
            &IkOptions {
                max_attempts: 5,
                ..IkOptions::default()
            },
        )
        .unwrap_err();
    assert!(err.reason.contains("out of reach"), "{}", err.reason);
}
