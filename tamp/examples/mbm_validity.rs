//! How many MotionBenchMaker problems have a collision-free start and goal under our model;
//! with `--each`, one JSON line per refused configuration (set, index, which configuration,
//! the bodies in contact, the joint values) for checking against another model.
//!
//!     cargo run --release -p migu-tamp --example mbm_validity -- ../shared/reference/mbm/fetch_problems.json [--each]

use migu_robots::Robot;
use migu_tamp::{Checker, mbm};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: mbm_validity FILE [--each]");
    let each = args.next().as_deref() == Some("--each");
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
        let configurations = std::iter::once(("start".to_string(), &p.start)).chain(
            p.goals
                .iter()
                .enumerate()
                .map(|(k, g)| (format!("goal {k}"), g)),
        );
        let mut refused = false;
        for (which, q) in configurations {
            let Some(k) = c.contact(q) else { continue };
            let other = k.other.split('#').next().unwrap_or("").to_string();
            if each {
                let joints: std::collections::BTreeMap<_, _> =
                    file.joints.iter().zip(q.iter()).collect();
                let line = serde_json::json!({"set": p.set, "index": p.index, "which": which,
                    "body": k.body, "other": other, "joints": joints});
                println!("{line}");
            }
            if !refused {
                *reasons.entry(format!("{} x {other}", k.body)).or_insert(0) += 1;
            }
            refused = true;
            // A problem is refused when its start or any goal is: the first contact is
            // enough unless each is listed.
            if !each {
                break;
            }
        }
        ours += usize::from(!refused);
    }
    println!("{ours} of {marked} marked valid have a free start and goal under our model");
    for (k, n) in reasons {
        println!("  {n:4}  {k}");
    }
}
