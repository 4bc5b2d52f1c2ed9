//! Solves a tabletop or mobile scene and prints the plan, statistics and the replay's verdict.
//! `cargo run --release -p migu-tamp --example tabletop_solve -- domains/tabletop/scenes/01_pick_place.json [seed] [adaptive|incremental]`
use migu_robots::Robot;
use migu_tamp::Checker;
use migu_tamp::manipulation::{self, BaseSampler, DomainSpec};
use migu_tamp::scene::Scene;
use migu_tamp::solver::{SolverConfig, solve};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map_or("domains/tabletop/scenes/01_pick_place.json", |s| s.as_str());
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let algorithm = args.get(3).and_then(|s| s.parse().ok()).unwrap_or_default();
    let scene = Scene::load(std::path::Path::new(path)).expect("valid scene");
    let robot = Robot::named(&scene.robot.name).expect("known robot");
    let spec = DomainSpec::of(&scene);
    let start = Checker::new(&robot, &scene, spec.arm_group)
        .expect("checker")
        .start();
    let task = manipulation::task(&scene, spec, &start).expect("task");
    let registry = manipulation::registry(&robot, &scene, spec, BaseSampler::Irm).expect("streams");
    let attempts_per_search = std::env::var("K")
        .ok()
        .and_then(|k| k.parse().ok())
        .unwrap_or(SolverConfig::default().attempts_per_search);
    let config = SolverConfig {
        seed,
        algorithm,
        attempts_per_search,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    match solve(&task, &registry, &config)
        .expect("consistent task")
        .into_result()
    {
        Ok(plan) => {
            for s in &plan.steps {
                println!("({} {})", s.action, s.args.join(" "));
            }
            println!("{:.3} s", t.elapsed().as_secs_f64());
            println!(
                "replay: {:?}",
                manipulation::replay(&robot, &scene, spec, &start, &plan)
            );
            println!("{:?}", plan.statistics);
        }
        Err(f) => println!("no plan ({:.3} s): {}", t.elapsed().as_secs_f64(), f.reason),
    }
}
