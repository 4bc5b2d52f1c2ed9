//! Forward kinematics of all links, one group's tip, and IK on reachable targets.

use criterion::{Criterion, criterion_group, criterion_main};
use migu_robots::{Chain, IkOptions, IkSolver, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::fetch().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let configs: Vec<Vec<f64>> = (0..256)
        .map(|_| {
            robot
                .model
                .joints
                .iter()
                .map(|j| {
                    if j.is_variable() {
                        rng.random_range(j.limits.lower..=j.limits.upper)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let mut poses = Vec::new();
    let mut i = 0;
    c.bench_function("fetch fk, all 26 links", |b| {
        b.iter(|| {
            i = (i + 1) % configs.len();
            robot
                .model
                .forward_kinematics(black_box(&configs[i]), &mut poses);
            black_box(&poses);
        })
    });
    for group in ["arm", "arm_with_torso"] {
        let g = robot.group(group).unwrap();
        let chain = Chain::new(&robot, g, true, &robot.reference);
        let qs: Vec<Vec<f64>> = (0..256).map(|_| g.sample(&mut rng)).collect();
        c.bench_function(&format!("fetch fk, {group} tip"), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(chain.forward(black_box(&qs[i])))
            })
        });
        let targets: Vec<_> = qs.iter().map(|q| chain.forward(q)).collect();
        let mut solver = IkSolver::new(&chain, g);
        c.bench_function(&format!("fetch ik, {group}, reachable targets"), |b| {
            b.iter(|| {
                i = (i + 1) % targets.len();
                black_box(
                    solver
                        .solve(
                            &targets[i],
                            None,
                            &IkOptions {
                                seed: i as u64,
                                ..IkOptions::default()
                            },
                        )
                        .is_ok(),
                )
            })
        });
    }
}

fn load_map(c: &mut Criterion) {
    c.bench_function("load the shipped inverse-reachability map", |b| {
        b.iter(|| black_box(migu_robots::shipped_irm("fetch").unwrap()))
    });
}

criterion_group!(benches, bench, load_map);
criterion_main!(benches);
