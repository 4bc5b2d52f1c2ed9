//! `migu robots ...`: robot models, summarised or as machine-readable JSON for other tools
//! to check. `fk` and `ik` are filters: JSON on stdin, JSON on stdout.

use super::CliError;
use super::output::{ReportArgs, emit_json};
use clap::{Args, Subcommand};
use migu_robots::{
    Chain, IkOptions, IkSolver, MissingMesh, Robot, UrdfOptions, pose_array, poses_by_link,
};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::PathBuf;
use std::process::ExitCode;

/// The `robots` subcommands.
#[derive(Debug, Subcommand)]
pub enum RobotsCommand {
    /// Links, joints, groups and limits.
    Info(ReportedRobot),
    /// Reads a JSON array of joint-name maps on stdin; writes every link's pose for each.
    Fk(RobotArg),
    /// Reads a JSON array of {"position", "quaternion"} targets on stdin; writes solutions.
    Ik(IkArgs),
    /// IK success rate and time over random reachable targets.
    BenchIk(BenchIkArgs),
    /// Generates the allowed-collision pairs by sampling configurations.
    Acm(AcmArgs),
    /// The sphere model generated from the collision primitives.
    Spheres(ReportedRobot),
    /// Builds the inverse-reachability map of the arm with torso.
    Irm(IrmArgs),
    /// How often the first base pose the map proposes admits an IK solution.
    BenchIrm(BenchIrmArgs),
}

/// A robot and how to report on it.
#[derive(Debug, Args)]
pub struct ReportedRobot {
    #[command(flatten)]
    robot: RobotArg,
    #[command(flatten)]
    report: ReportArgs,
}

/// Arguments of `migu robots acm`.
#[derive(Debug, Args)]
pub struct AcmArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// Where to write the allowed-collision pairs (JSON).
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    /// Configurations to sample.
    #[arg(long, default_value_t = 10_000, value_parser = super::contract::samples)]
    samples: usize,
    /// Seed of the sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Arguments of `migu robots irm`.
#[derive(Debug, Args)]
pub struct IrmArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// Where to write the map.
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    /// Configurations to sample.
    #[arg(long, default_value_t = 5_000_000, value_parser = super::contract::samples)]
    samples: usize,
    /// Seed of the sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The group sampled.
    #[arg(long, default_value = "arm_with_torso")]
    group: String,
}

/// Arguments of `migu robots bench-irm`.
#[derive(Debug, Args)]
pub struct BenchIrmArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// The map (default: the one shipped for the robot).
    #[arg(long)]
    map: Option<PathBuf>,
    /// Random reachable targets to try.
    #[arg(long, default_value_t = 1000, value_parser = super::contract::count)]
    targets: usize,
    /// Seed for the targets.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    report: ReportArgs,
}

/// Which robot.
#[derive(Debug, Args)]
pub struct RobotArg {
    /// A robot shipped with migu (`fetch`) or a path to a URDF file.
    robot: String,
    /// Directory that `package://` paths resolve against.
    #[arg(long)]
    package_dir: Option<PathBuf>,
    /// The robot's configuration (groups, tool frame); default: `config.json` beside the URDF.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Arguments of `migu robots ik`.
#[derive(Debug, Args)]
pub struct IkArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// The planning group.
    #[arg(long)]
    group: String,
    /// Solve for this link instead of the tool frame.
    #[arg(long)]
    link: Option<String>,
    /// Seed of the random restarts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Distinct solutions wanted per target.
    #[arg(long, default_value_t = 1, value_parser = super::contract::count)]
    solutions: usize,
}

/// Arguments of `migu robots bench-ik`.
#[derive(Debug, Args)]
pub struct BenchIkArgs {
    #[command(flatten)]
    robot: RobotArg,
    /// The planning group.
    #[arg(long, default_value = "arm")]
    group: String,
    /// Number of targets, each the forward kinematics of a random configuration.
    #[arg(long, default_value_t = 10_000, value_parser = super::contract::count)]
    targets: usize,
    /// Seed for the configurations.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    report: ReportArgs,
}

/// Runs a `robots` subcommand.
pub fn run(cmd: RobotsCommand) -> Result<ExitCode, CliError> {
    match cmd {
        RobotsCommand::Info(r) => info(&load(&r.robot)?, &r.report),
        RobotsCommand::Fk(r) => fk(&load(&r)?),
        RobotsCommand::Ik(a) => ik(&load(&a.robot)?, &a),
        RobotsCommand::BenchIk(a) => bench_ik(&load(&a.robot)?, &a),
        RobotsCommand::Acm(a) => acm(&load(&a.robot)?, &a),
        RobotsCommand::Spheres(r) => spheres(&load(&r.robot)?, &r.report),
        RobotsCommand::Irm(a) => irm(&load(&a.robot)?, &a),
        RobotsCommand::BenchIrm(a) => {
            super::robots_irm::bench_irm(&load(&a.robot)?, a.map.as_deref(), a.targets, a.seed)?
                .report(&a.report)
        }
    }
}

/// Loads a shipped robot by name, or a URDF path (missing meshes are warnings).
pub fn load(r: &RobotArg) -> Result<Robot, CliError> {
    let path = PathBuf::from(&r.robot);
    if !path.is_file() {
        if migu_robots::robot::SHIPPED.contains(&r.robot.as_str())
            || !(r.robot.contains('/') || r.robot.ends_with(".urdf"))
        {
            let shipped = Robot::named(&r.robot)?;
            if r.package_dir.is_some() {
                eprintln!(
                    "warning: --package-dir resolves a URDF file's meshes; the shipped `{}` has none",
                    r.robot
                );
            }
            // A shipped model with another configuration: its groups, tool frame, pairs.
            return match &r.config {
                Some(c) => Ok(Robot::with_config_file(shipped.model, c)?),
                None => Ok(shipped),
            };
        }
        return Err(CliError::read(
            &path,
            if path.is_dir() {
                "a folder, not a URDF file"
            } else {
                "no such URDF file (and not a robot shipped with migu)"
            },
        ));
    }
    let options = UrdfOptions {
        package_dir: r.package_dir.clone(),
        base_dir: None,
        missing_mesh: MissingMesh::Warn,
    };
    let config = r
        .config
        .clone()
        .or_else(|| Some(path.with_file_name("config.json")).filter(|p| p.is_file()));
    let robot = Robot::from_files(&path, config.as_deref(), &options)?;
    for w in &robot.model.warnings {
        eprintln!("warning: {w}");
    }
    Ok(robot)
}

fn read_stdin_json<T: for<'de> Deserialize<'de>>(what: &str) -> Result<T, CliError> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| CliError::read(std::path::Path::new("stdin"), e))?;
    serde_json::from_str(&text).map_err(|e| {
        CliError::invalid(
            format_args!("stdin:{}:{}", e.line(), e.column()),
            format!("expected {what}: {e}"),
        )
    })
}

fn print_json(v: &serde_json::Value) -> Result<ExitCode, CliError> {
    emit_json(v)?;
    Ok(ExitCode::SUCCESS)
}

fn info(robot: &Robot, report: &ReportArgs) -> Result<ExitCode, CliError> {
    let m = &robot.model;
    let links: Vec<_> = m
        .links
        .iter()
        .map(|l| serde_json::json!({ "name": l.name, "parent_joint": l.parent_joint.map(|j| &m.joints[j].name), "collision_shapes": l.collisions.len() }))
        .collect();
    let joints: Vec<_> = m
        .joints
        .iter()
        .map(|j| {
            serde_json::json!({
                "name": j.name, "type": j.kind, "parent": m.links[j.parent].name, "child": m.links[j.child].name,
                "axis": [j.axis.x, j.axis.y, j.axis.z], "origin": pose_array(&j.origin), "limits": j.limits,
                "mimic": j.mimic.map(|mm| serde_json::json!({"joint": m.joints[mm.joint].name, "multiplier": mm.multiplier, "offset": mm.offset})),
            })
        })
        .collect();
    let groups: BTreeMap<_, _> = robot
        .groups
        .values()
        .map(|g| {
            let vars: Vec<_> = g
                .variables
                .iter()
                .map(|v| serde_json::json!({"name": v.name, "limits": v.limits}))
                .collect();
            (
                g.name.clone(),
                serde_json::json!({ "joints": vars, "tip": m.links[g.tip].name }),
            )
        })
        .collect();
    let summary = || {
        let mut out = format!(
            "{}: {} links, {} joints, root `{}`, tool frame on `{}`, {} allowed collision pairs\n",
            m.name,
            m.links.len(),
            m.joints.len(),
            m.links[m.root].name,
            m.links[robot.tool.0].name,
            robot.allowed.len()
        );
        for g in robot.groups.values() {
            let joints: Vec<&str> = g.variables.iter().map(|v| v.name.as_str()).collect();
            out += &format!(
                "  group {}: {} (tip `{}`)\n",
                g.name,
                joints.join(", "),
                m.links[g.tip].name
            );
        }
        out
    };
    report.report(
        &serde_json::json!({
            "name": m.name, "root": m.links[m.root].name, "links": links, "joints": joints, "groups": groups,
            "tool_frame": { "link": m.links[robot.tool.0].name, "offset": pose_array(&robot.tool.1) },
            "allowed_collision_pairs": robot.allowed.len(), "warnings": m.warnings,
        }),
        summary,
    )?;
    Ok(ExitCode::SUCCESS)
}

fn fk(robot: &Robot) -> Result<ExitCode, CliError> {
    let configs: Vec<BTreeMap<String, f64>> =
        read_stdin_json("a JSON array of objects mapping joint names to values")?;
    let mut out = Vec::with_capacity(configs.len());
    for (i, c) in configs.iter().enumerate() {
        out.push(
            poses_by_link(&robot.model, c)
                .map_err(|e| CliError::invalid(format_args!("stdin: [{i}]"), e))?,
        );
    }
    print_json(&serde_json::to_value(out)?)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Target {
    position: [f64; 3],
    quaternion: [f64; 4],
    /// Group joint positions to stay close to (the first attempt starts there).
    #[serde(default)]
    seed: Option<BTreeMap<String, f64>>,
}

fn ik(robot: &Robot, a: &IkArgs) -> Result<ExitCode, CliError> {
    // The arguments first: a bad --group or --link is said before stdin is read.
    let mut group = robot.group(&a.group)?.clone();
    let tool = match &a.link {
        Some(l) => {
            group.tip = robot.model.link(l)?;
            false
        }
        None => true,
    };
    let targets: Vec<Target> = read_stdin_json(
        r#"a JSON array of {"position": [x, y, z], "quaternion": [qx, qy, qz, qw]}"#,
    )?;
    let chain = Chain::new(robot, &group, tool, &robot.reference);
    let mut solver = IkSolver::new(&chain, &group);
    let opts = IkOptions {
        seed: a.seed,
        solutions: a.solutions.max(1),
        ..IkOptions::default()
    };
    let mut out = Vec::new();
    for (i, t) in targets.iter().enumerate() {
        let [qx, qy, qz, qw] = t.quaternion;
        let q = Quaternion::new(qw, qx, qy, qz);
        if q.norm().is_nan()
            || q.norm() <= 1e-9
            || t.position
                .iter()
                .chain(&t.quaternion)
                .any(|v| !v.is_finite())
        {
            return Err(CliError::invalid(
                format_args!("stdin: [{i}]"),
                "the position and quaternion must be finite, the quaternion non-zero",
            ));
        }
        let pose = Isometry3::from_parts(
            Translation3::new(t.position[0], t.position[1], t.position[2]),
            UnitQuaternion::from_quaternion(q),
        );
        let seed_q = match &t.seed {
            Some(m) => {
                if let Some(k) = m
                    .keys()
                    .find(|k| !group.variables.iter().any(|v| &v.name == *k))
                {
                    return Err(CliError::invalid(
                        format_args!("stdin: [{i}].seed"),
                        format!("joint `{k}` is not in group `{}`", group.name),
                    ));
                }
                Some(
                    group
                        .variables
                        .iter()
                        .map(|v| m.get(&v.name).copied().unwrap_or(0.0))
                        .collect::<Vec<f64>>(),
                )
            }
            None => None,
        };
        out.push(match solver.solve(&pose, seed_q.as_deref(), &opts) {
            Ok(sols) => {
                let maps: Vec<BTreeMap<&str, f64>> = sols
                    .iter()
                    .map(|s| {
                        group
                            .variables
                            .iter()
                            .map(|v| v.name.as_str())
                            .zip(s.q.iter().copied())
                            .collect()
                    })
                    .collect();
                serde_json::json!({ "solutions": maps })
            }
            Err(f) => serde_json::json!({ "solutions": null, "reason": f.reason }),
        });
    }
    print_json(&serde_json::Value::Array(out))
}

fn bench_ik(robot: &Robot, a: &BenchIkArgs) -> Result<ExitCode, CliError> {
    use rand::SeedableRng;
    let group = robot.group(&a.group)?;
    let chain = Chain::new(robot, group, true, &robot.reference);
    let mut solver = IkSolver::new(&chain, group);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let targets: Vec<Isometry3<f64>> = (0..a.targets)
        .map(|_| {
            let q: Vec<f64> = group.sample(&mut rng);
            chain.forward(&q)
        })
        .collect();
    let mut times = Vec::with_capacity(targets.len());
    let mut solved = 0usize;
    for (i, t) in targets.iter().enumerate() {
        let start = std::time::Instant::now();
        let ok = solver
            .solve(
                t,
                None,
                &IkOptions {
                    seed: i as u64,
                    ..IkOptions::default()
                },
            )
            .is_ok();
        times.push(start.elapsed().as_secs_f64() * 1e3);
        solved += usize::from(ok);
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    times.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        times
            .get(((times.len() as f64 * p) as usize).min(times.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0)
    };
    let rate = solved as f64 / a.targets as f64;
    a.report.report(
        &serde_json::json!({
            "robot": robot.model.name, "group": group.name, "targets": a.targets, "solved": solved,
            "success_rate": rate, "mean_ms": mean, "median_ms": pct(0.5), "p99_ms": pct(0.99),
            "tolerance": {"position_m": IkOptions::default().position_tolerance, "rotation_rad": IkOptions::default().rotation_tolerance},
        }),
        || {
            format!(
                "{} {}: {solved} of {} targets solved ({:.2}%); median {:.3} ms, mean {mean:.3} ms, p99 {:.3} ms\n",
                robot.model.name,
                group.name,
                a.targets,
                100.0 * rate,
                pct(0.5),
                pct(0.99)
            )
        },
    )?;
    Ok(ExitCode::SUCCESS)
}

fn acm(robot: &Robot, a: &AcmArgs) -> Result<ExitCode, CliError> {
    let samples = a.samples;
    let acm = migu_robots::acm::generate(&robot.model, samples, a.seed);
    super::output::write_json(&a.out, &acm)?;
    let count = |r| acm.pairs.iter().filter(|p| p.reason == r).count();
    use migu_robots::config::AllowedReason::*;
    eprintln!(
        "{} pairs allowed: {} adjacent, {} always, {} never ({samples} samples)",
        acm.pairs.len(),
        count(Adjacent),
        count(Always),
        count(Never)
    );
    Ok(ExitCode::SUCCESS)
}

fn spheres(robot: &Robot, report: &ReportArgs) -> Result<ExitCode, CliError> {
    let model = migu_robots::spheres::sphere_model(&robot.model);
    let by_link: BTreeMap<&str, _> = robot
        .model
        .links
        .iter()
        .zip(&model)
        .filter(|(_, s)| !s.is_empty())
        .map(|(l, s)| (l.name.as_str(), s))
        .collect();
    let total: usize = model.iter().map(Vec::len).sum();
    report.report(
        &serde_json::json!({ "spheres": total, "links": by_link }),
        || {
            let mut out = format!("{total} spheres on {} links\n", by_link.len());
            for (link, s) in &by_link {
                out += &format!("  {link:<28} {:>4}\n", s.len());
            }
            out
        },
    )?;
    Ok(ExitCode::SUCCESS)
}

fn irm(robot: &Robot, a: &IrmArgs) -> Result<ExitCode, CliError> {
    let group = robot.group(&a.group)?;
    let samples = a.samples;
    let start = std::time::Instant::now();
    let map = migu_robots::irm::InverseReachability::build(
        robot,
        group,
        samples,
        a.seed,
        Default::default(),
    );
    map.write(&a.out)?;
    let (keys, bins) = map.size();
    eprintln!(
        "{samples} samples, {keys} keys, {bins} bins, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}
