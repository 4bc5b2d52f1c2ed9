//! Solves a 2D `continuous_tamp` problem file and prints the plan and statistics.
//! `cargo run --release -p migu-tamp --example world2d_solve -- domains/continuous_tamp/tight.json [seed] [adaptive|incremental]`
use migu_tamp::solver::solve;
use migu_tamp::world2d::World2d;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map_or("domains/continuous_tamp/tight.json", |s| s.as_str());
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let algorithm = args.get(3).and_then(|s| s.parse().ok()).unwrap_or_default();
    let text = std::fs::read_to_string(path).expect("readable problem");
    let world = World2d::from_json(path, &text).expect("valid problem");
    let task = world.task().expect("domain parses");
    let config = World2d::config(seed, algorithm);
    let t = std::time::Instant::now();
    match solve(&task, &world.registry(), &config)
        .expect("consistent task")
        .into_result()
    {
        Ok(plan) => {
            for s in &plan.steps {
                println!("({} {})", s.action, s.args.join(" "));
            }
            println!(
                "{:.4} s, replay: {:?}",
                t.elapsed().as_secs_f64(),
                world.replay(&plan)
            );
            println!("{:?}", plan.statistics);
            println!("{:?}", plan.values);
        }
        Err(f) => println!("no plan: {}", f.reason),
    }
}
