//! How many MotionBenchMaker problems have a collision-free start and goal under our model.
//!
//!     cargo run --release -p migu-tamp --example mbm_validity -- ../shared/reference/mbm/fetch_problems.json

use migu_robots::Robot;
use migu_tamp::{Checker, mbm};

fn main() {
    let path = std::env::args().nth(1).expect("usage: mbm_validity FILE");
    let file = mbm::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    let robot = Robot::named(&file.robot).expect("robot");
    let (mut marked, mut ours) = (0, 0);
    let mut reasons = std::collections::BTreeMap::new();
    for p in &file.problems {
        if !p.valid {
            continue;
        }
        marked += 1;
        let mut c = Checker::new(&robot, &p.scene, "arm_with_torso").expect("checker");
        let start = c.contact(&p.start);
        let goal = p.goals.iter().find_map(|g| c.contact(g));
        match start.or(goal) {
            None => ours += 1,
            Some(k) => {
                *reasons
                    .entry(format!(
                        "{} x {}",
                        k.body,
                        k.other.split('#').next().unwrap_or("")
                    ))
                    .or_insert(0) += 1
            }
        }
    }
    println!("{ours} of {marked} marked valid have a free start and goal under our model");
    for (k, n) in reasons {
        println!("  {n:4}  {k}");
    }
}
