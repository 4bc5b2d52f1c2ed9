//! Every trajectory a plan hands to a controller, sampled at 1 kHz: no joint faster or
//! harder accelerated than its limit, and no configuration off the corridor that was
//! collision-checked (the waypoints' polyline, and where blends leave it, the blend's
//! samples the check read).

use migu_robots::Robot;
use migu_tamp::manipulation::{
    BaseSampler, PlanningOptions, REPLAY_RESOLUTION, SceneOutcome, Value, plan_scene,
    split_approach,
};
use migu_tamp::motion::{LIMIT_TOLERANCE, RrtOptions, Trajectory, limits, off_path, plan_motion};
use migu_tamp::scene::Scene;

mod support;

/// The controller's rate.
const RATE: f64 = 1000.0;

/// What sampling found: samples read, and how many were off the polyline (on a blend).
#[derive(Default)]
struct Sampled {
    samples: usize,
    on_blends: usize,
}

/// Samples `traj` (of `group`, through `waypoints`) at [`RATE`] and asserts the limits and
/// the corridor.
fn sample(robot: &Robot, group: &str, waypoints: &[Vec<f64>], traj: &Trajectory) -> Sampled {
    let g = robot.group(group).unwrap();
    let lim = limits(g, RrtOptions::default().acceleration_scale);
    let exits: Vec<Vec<f64>> = off_path(traj, waypoints, REPLAY_RESOLUTION)
        .into_iter()
        .flatten()
        .collect();
    let mut out = Sampled::default();
    let steps = (traj.duration() * RATE).ceil() as usize;
    for k in 0..=steps {
        let t = (k as f64 / RATE).min(traj.duration());
        let (q, v, a) = traj.state(t);
        for j in 0..q.len() {
            let name = &traj.joints[j];
            assert!(
                v[j].abs() <= lim.velocity[j] * (1.0 + LIMIT_TOLERANCE),
                "{name} at {t:.3} s: velocity {} over {}",
                v[j],
                lim.velocity[j]
            );
            assert!(
                a[j].abs() <= lim.acceleration[j] * (1.0 + LIMIT_TOLERANCE),
                "{name} at {t:.3} s: acceleration {} over {}",
                a[j],
                lim.acceleration[j]
            );
        }
        if distance_to_polyline(&q, waypoints) > 1e-9 {
            out.on_blends += 1;
            let near = exits.iter().any(|e| {
                e.iter()
                    .zip(&q)
                    .all(|(x, y)| (x - y).abs() <= REPLAY_RESOLUTION)
            });
            assert!(near, "{group} at {t:.3} s leaves the checked corridor");
        }
        out.samples += 1;
    }
    let (first, last) = (&traj.points[0], &traj.points[traj.points.len() - 1]);
    assert_eq!(first.positions, waypoints[0]);
    assert_eq!(&last.positions, waypoints.last().unwrap());
    out
}

fn distance_to_polyline(q: &[f64], path: &[Vec<f64>]) -> f64 {
    let point = |p: &[f64]| {
        p.iter()
            .zip(q)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    if path.len() == 1 {
        return point(&path[0]);
    }
    path.windows(2)
        .map(|w| {
            let d: Vec<f64> = w[0].iter().zip(&w[1]).map(|(a, b)| b - a).collect();
            let len2: f64 = d.iter().map(|x| x * x).sum();
            let along = if len2 > 0.0 {
                let dot: f64 = (0..q.len()).map(|j| d[j] * (q[j] - w[0][j])).sum();
                (dot / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let on: Vec<f64> = (0..q.len()).map(|j| w[0][j] + along * d[j]).collect();
            point(&on)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Samples every timed trajectory of a planned scene.
fn sample_plan(scene: &Scene, seed: u64) -> Sampled {
    let robot = Robot::named(&scene.robot.name).unwrap();
    let options = PlanningOptions {
        base_sampler: BaseSampler::Irm,
        ..Default::default()
    };
    let plan = match plan_scene(scene, &support::config(seed), &options).unwrap() {
        SceneOutcome::Plan(p) => p,
        other => panic!("no replayed plan: {other:?}"),
    };
    let mut total = Sampled::default();
    let mut trajectories = 0;
    for step in &plan.steps {
        for value in step.values.values() {
            let Value::Traj {
                group,
                path,
                approach,
                approach_segments,
                timed: Some(timed),
                ..
            } = value
            else {
                continue;
            };
            let waypoints = if *approach {
                split_approach(path, *approach_segments).unwrap().0
            } else {
                path.as_slice()
            };
            let s = sample(&robot, group, waypoints, timed);
            total.samples += s.samples;
            total.on_blends += s.on_blends;
            trajectories += 1;
        }
    }
    assert!(trajectories >= 2, "{trajectories} timed trajectories");
    total
}

#[test]
fn tabletop_plans_run_within_the_limits_inside_the_corridor() {
    let mut blended = 0;
    for name in ["01_pick_place", "04_stack", "06_clutter"] {
        let s = sample_plan(&support::scene("tabletop", name), 0);
        assert!(s.samples > 1000, "{name}: {} samples", s.samples);
        blended += s.on_blends;
    }
    // The corners are really cut somewhere: otherwise the corridor part tests nothing.
    assert!(blended > 0, "no sample on a blend");
}

#[test]
fn mobile_plans_run_within_the_limits_inside_the_corridor() {
    for name in ["01_shelf_across_room", "04_toy_under_table"] {
        let s = sample_plan(&support::scene("mobile", name), 0);
        assert!(s.samples > 1000, "{name}: {} samples", s.samples);
    }
}

#[test]
fn planned_motions_run_within_the_limits_inside_the_corridor() {
    let robot = Robot::fetch().unwrap();
    let path = format!(
        "{}/../domains/scenes/table_box.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let scene = Scene::load(std::path::Path::new(&path)).unwrap();
    let start = migu_tamp::Checker::new(&robot, &scene, "arm_with_torso")
        .unwrap()
        .start();
    let goal = vec![0.3, 0.2, 0.3, 0.0, 1.2, 0.0, 1.2, 0.0];
    for seed in 0..3 {
        let opts = RrtOptions {
            seed,
            ..RrtOptions::default()
        };
        let m = plan_motion(
            &robot,
            &scene,
            "arm_with_torso",
            &start,
            std::slice::from_ref(&goal),
            &opts,
        )
        .unwrap();
        sample(&robot, "arm_with_torso", &m.path, &m.trajectory);
    }
}
