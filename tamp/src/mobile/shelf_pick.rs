//! Randomised instances of the shelf-across-the-room task: a room with walls, a bookcase
//! against a wall with boards at random heights, the target and clutter on its boards,
//! clutter on the floor, a table, and the robot somewhere free in its carry configuration.
//! The goal is to hold the target (the pick of the visibility-aware mobile grasping
//! benchmark, in a known scene).

use super::CARRY;
use crate::collision::Checker;
use crate::scene::{DomainName, Movable, Obstacle, Pose, RobotSpec, Scene, Shape, Surface};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// What varies between instances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShelfPickOptions {
    /// Room side lengths are drawn from this range (m).
    pub room: (f64, f64),
    /// Boxes on the floor.
    pub floor_clutter: usize,
    /// Objects on the boards besides the target, at most.
    pub shelf_clutter: usize,
}

impl Default for ShelfPickOptions {
    fn default() -> Self {
        ShelfPickOptions {
            room: (5.0, 8.0),
            floor_clutter: 3,
            shelf_clutter: 3,
        }
    }
}

fn boxed(name: &str, at: [f64; 3], half: [f64; 3], yaw: f64) -> Obstacle {
    Obstacle {
        name: name.into(),
        shape: Shape::Box {
            half_extents: Vector3::from(half),
        },
        pose: Pose {
            xyz: at,
            rpy: (yaw != 0.0).then_some([0.0, 0.0, yaw]),
            quaternion: None,
        },
    }
}

fn cylinder(name: &str, at: [f64; 3], radius: f64, length: f64, category: &str) -> Movable {
    Movable {
        attributes: [("category".to_string(), category.into())].into(),
        ..Movable::new(
            name,
            Shape::Cylinder { radius, length },
            Pose {
                xyz: at,
                ..Default::default()
            },
        )
    }
}

/// Instance `index` of the set made with `seed` (the same seed and index, the same scene).
pub fn shelf_pick(seed: u64, index: usize, options: &ShelfPickOptions) -> crate::Result<Scene> {
    let robot = migu_robots::Robot::named("fetch")?;
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ index as u64);
    let (w, d) = (
        rng.random_range(options.room.0..=options.room.1),
        rng.random_range(options.room.0..=options.room.1),
    );
    let (t, h) = (0.05, 1.0);
    let mut obstacles = vec![
        boxed(
            "wall_south",
            [0.0, -d / 2.0, h / 2.0],
            [w / 2.0, t, h / 2.0],
            0.0,
        ),
        boxed(
            "wall_north",
            [0.0, d / 2.0, h / 2.0],
            [w / 2.0, t, h / 2.0],
            0.0,
        ),
        boxed(
            "wall_west",
            [-w / 2.0, 0.0, h / 2.0],
            [t, d / 2.0, h / 2.0],
            0.0,
        ),
        boxed(
            "wall_east",
            [w / 2.0, 0.0, h / 2.0],
            [t, d / 2.0, h / 2.0],
            0.0,
        ),
    ];
    let mut surfaces = Vec::new();
    let mut objects = Vec::new();
    // The bookcase against a random wall, open towards the room.
    let wall = rng.random_range(0..4usize);
    let (depth, half_width) = (0.2, rng.random_range(0.35..0.55));
    let along = rng.random_range(-0.5..0.5);
    let (cx, cy, yaw) = match wall {
        0 => (
            w / 2.0 - t - depth,
            along * (d - 2.0 * half_width - 0.4),
            0.0,
        ),
        1 => (
            -(w / 2.0 - t - depth),
            along * (d - 2.0 * half_width - 0.4),
            PI,
        ),
        2 => (
            along * (w - 2.0 * half_width - 0.4),
            d / 2.0 - t - depth,
            PI / 2.0,
        ),
        _ => (
            along * (w - 2.0 * half_width - 0.4),
            -(d / 2.0 - t - depth),
            -PI / 2.0,
        ),
    };
    let (c, s) = (yaw.cos(), yaw.sin());
    let at = |lx: f64, ly: f64| (cx + c * lx - s * ly, cy + s * lx + c * ly);
    let height = rng.random_range(1.2..1.6);
    for (side, ly) in [("l", half_width), ("r", -half_width)] {
        let (x, y) = at(0.0, ly);
        obstacles.push(boxed(
            &format!("shelf_side_{side}"),
            [x, y, height / 2.0],
            [depth, 0.015, height / 2.0],
            yaw,
        ));
    }
    let (x, y) = at(depth - 0.01, 0.0);
    obstacles.push(boxed(
        "shelf_back",
        [x, y, height / 2.0],
        [0.01, half_width, height / 2.0],
        yaw,
    ));
    // Boards from 0.3 m up, bays 0.25-0.45 m high.
    let mut z = rng.random_range(0.3..0.5);
    let mut boards = Vec::new();
    while z < height - 0.2 {
        let name = format!("shelf_board{}", boards.len());
        obstacles.push(boxed(
            &name,
            [cx, cy, z - 0.01],
            [depth, half_width - 0.015, 0.01],
            yaw,
        ));
        surfaces.push(Surface {
            name: format!("{name}_top"),
            on: name.clone(),
            min: [-depth + 0.04, -half_width + 0.06],
            max: [depth - 0.04, half_width - 0.06],
            z: None,
            holds: Default::default(),
        });
        boards.push(z);
        z += rng.random_range(0.25..0.45);
    }
    // The target and the clutter on boards at reachable heights, apart along the board.
    let reachable: Vec<f64> = boards
        .iter()
        .copied()
        .filter(|&z| (0.35..=1.3).contains(&z))
        .collect();
    let target_board = reachable[rng.random_range(0..reachable.len())];
    let mut spots: Vec<(f64, f64)> = Vec::new();
    let place = |rng: &mut ChaCha8Rng, board: f64, spots: &mut Vec<(f64, f64)>| {
        for _ in 0..30 {
            let ly = rng.random_range(-half_width + 0.1..half_width - 0.1);
            let lx = rng.random_range(-depth + 0.07..depth - 0.07);
            if spots
                .iter()
                .all(|&(b, o)| b != board || (o - ly).abs() > 0.15)
            {
                spots.push((board, ly));
                return Some(at(lx, ly));
            }
        }
        None
    };
    let (r, l) = (rng.random_range(0.025..0.04), rng.random_range(0.1..0.2));
    let (x, y) = place(&mut rng, target_board, &mut spots).expect("an empty board has room");
    objects.push(cylinder(
        "target",
        [x, y, target_board + l / 2.0 + 0.001],
        r,
        l,
        "can",
    ));
    for k in 0..rng.random_range(0..=options.shelf_clutter) {
        let board = boards[rng.random_range(0..boards.len())];
        let (r, l) = (rng.random_range(0.025..0.045), rng.random_range(0.08..0.2));
        if board + l > height - 0.05 {
            continue;
        }
        if let Some((x, y)) = place(&mut rng, board, &mut spots) {
            objects.push(cylinder(
                &format!("clutter{k}"),
                [x, y, board + l / 2.0 + 0.001],
                r,
                l,
                "clutter",
            ));
        }
    }
    // A table on the opposite side of the room.
    let (tx, ty) = (-cx * 0.6, -cy * 0.6);
    obstacles.push(boxed("table", [tx, ty, 0.37], [0.4, 0.4, 0.37], 0.0));
    surfaces.push(Surface {
        name: "table_top".into(),
        on: "table".into(),
        min: [-0.35, -0.35],
        max: [0.35, 0.35],
        z: None,
        holds: Default::default(),
    });
    let mut scene = Scene {
        domain: DomainName::Mobile,
        floor: None,
        robot: RobotSpec {
            name: "fetch".into(),
            base: Pose::default(),
            configuration: CARRY.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        },
        obstacles,
        surfaces,
        objects,
        held: None,
        points: Default::default(),
        cameras: Default::default(),
        goal: vec!["(holding target)".into()],
        stages: Vec::new(),
        feasible: true,
    };
    // Floor clutter and the robot's start where they are free of everything placed.
    let free_floor = |rng: &mut ChaCha8Rng, margin: f64| {
        [
            rng.random_range(-w / 2.0 + margin..w / 2.0 - margin),
            rng.random_range(-d / 2.0 + margin..d / 2.0 - margin),
        ]
    };
    let front = at(-depth - 0.6, 0.0);
    for k in 0..options.floor_clutter {
        for _ in 0..50 {
            let [x, y] = free_floor(&mut rng, 0.4);
            let half = [
                rng.random_range(0.1..0.25),
                rng.random_range(0.1..0.25),
                rng.random_range(0.1..0.3),
            ];
            // Clear of the furniture, and of the floor in front of the bookcase where the
            // robot stands to reach into it (an instance should be solvable).
            let clear = (x - front.0).hypot(y - front.1) > 1.2
                && scene.obstacles.iter().all(|o| {
                    let [ox, oy, _] = o.pose.xyz;
                    o.name.starts_with("wall") || (ox - x).hypot(oy - y) > 0.9
                });
            if clear {
                scene.obstacles.push(boxed(
                    &format!("floor_box{k}"),
                    [x, y, half[2]],
                    half,
                    rng.random_range(-PI..PI),
                ));
                break;
            }
        }
    }
    for _ in 0..200 {
        let [x, y] = free_floor(&mut rng, 0.45);
        let yaw = rng.random_range(-PI..PI);
        scene.robot.base = Pose {
            xyz: [x, y, 0.0],
            rpy: Some([0.0, 0.0, yaw]),
            quaternion: None,
        };
        let far = (x - cx).hypot(y - cy) > 1.5;
        if far
            && Checker::new(&robot, &scene, "arm_with_torso")?
                .is_valid(&scene_start(&robot, &scene)?)
        {
            return Ok(scene);
        }
    }
    Err(crate::TampError::Query(format!(
        "shelf-pick instance {index} of seed {seed}: no free start for the robot"
    )))
}

fn scene_start(robot: &migu_robots::Robot, scene: &Scene) -> crate::Result<Vec<f64>> {
    Ok(Checker::new(robot, scene, "arm_with_torso")?.start())
}
