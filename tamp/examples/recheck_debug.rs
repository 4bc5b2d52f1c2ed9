//! Prints why the re-checker refuses planned paths on a MotionBenchMaker set.
use migu_robots::Robot;
use migu_tamp::motion::{RrtOptions, rrt_connect};
use migu_tamp::recheck::Rechecker;
use migu_tamp::{Checker, mbm};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("FILE SET");
    let set = args.next().expect("SET");
    let file = mbm::load(std::path::Path::new(&path)).unwrap();
    let robot = Robot::named(&file.robot).unwrap();
    for p in file.problems.iter().filter(|p| p.set == set).take(15) {
        let mut c = Checker::new(&robot, &p.scene, "arm_with_torso").unwrap();
        let o = RrtOptions::default();
        if let Ok((path, _, direct)) = rrt_connect(&mut c, &p.start, &p.goals, &o) {
            let mut re = Rechecker::new(&robot, &p.scene, "arm_with_torso").unwrap();
            let why = re.check_path(&path, 0.01);
            // Does the planner's checker agree at the reported configurations?
            let at_fine = re.check_path(&path, 0.05);
            println!(
                "{} {} direct={direct} waypoints={} recheck={:?} coarse={:?}",
                p.set,
                p.index,
                path.len(),
                why,
                at_fine.is_some()
            );
        }
    }
}
