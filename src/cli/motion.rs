//! `migu motion plan` and `migu bench mbm`: single queries on scene files, and the
//! MotionBenchMaker benchmark.

use super::CliError;
use super::contract::{self, NO_RESULT};
use super::output::{PageArgs, ReportArgs, emit, provenance};
use super::shards::{self, Children, Manifest, Provenance, ShardArgs};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use migu::view::report::{Curves, Report, Row, RunPoint, Table};
use migu_robots::Robot;
use migu_tamp::motion::{PlanFailure, RrtOptions, plan_with, rrt_connect};
use migu_tamp::recheck::Rechecker;
use migu_tamp::{Checker, Scene, mbm};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Arguments of `migu motion plan`.
#[derive(Debug, Args)]
pub struct MotionPlanArgs {
    /// The scene file (the robot's start is its configuration there).
    scene: PathBuf,
    /// The planning group.
    #[arg(long)]
    group: String,
    /// Goal as JSON: an object of joint name to value (group joints left out keep the start).
    #[arg(long)]
    goal: String,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Time limit (s), positive and finite.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    #[command(flatten)]
    report: ReportArgs,
    /// Also write the motion as a page that replays it in 3D (one offline HTML file).
    #[arg(long, value_name = "HTML")]
    view: Option<PathBuf>,
}

/// Runs `migu motion plan`.
pub fn motion_plan(a: &MotionPlanArgs) -> Result<ExitCode, CliError> {
    let scene = Scene::load(&a.scene)?;
    let robot = Robot::named(&scene.robot.name)?;
    let mut checker = Checker::new(&robot, &scene, &a.group)?;
    let goal_map: BTreeMap<String, f64> = serde_json::from_str(&a.goal).map_err(|e| {
        CliError::invalid(
            "--goal",
            format!("expected an object of joint names to numbers: {e}"),
        )
    })?;
    let start = checker.start();
    let mut goal = start.clone();
    for (name, v) in &goal_map {
        let k = checker
            .group()
            .variables
            .iter()
            .position(|x| &x.name == name)
            .ok_or_else(|| {
                CliError::invalid(
                    "--goal",
                    format!("joint `{name}` is not in group `{}`", checker.group().name),
                )
            })?;
        let limits = &checker.group().variables[k].limits;
        if !(limits.lower..=limits.upper).contains(v) {
            return Err(CliError::invalid(
                "--goal",
                format!(
                    "`{name}` = {v:?} is outside its limits [{}, {}]",
                    limits.lower, limits.upper
                ),
            ));
        }
        goal[k] = *v;
    }
    let opts = RrtOptions {
        seed: a.seed,
        time_limit: Some(Duration::from_secs_f64(a.time_limit)),
        ..RrtOptions::default()
    };
    match plan_with(&mut checker, &robot, &scene, &start, &[goal], &opts) {
        Ok(m) => {
            let report = serde_json::json!({
                "scene": a.scene.display().to_string(),
                "group": checker.group().name, "path": m.path, "trajectory": m.trajectory,
                "duration_s": m.trajectory.duration(), "statistics": m.stats,
            });
            if let Some(html) = &a.view {
                super::view::write_page_of(&report, &scene, &a.scene.display().to_string(), html)?;
            }
            a.report.report(&report, || {
                format!(
                    "{}: path of {} waypoints for `{}`, {:.2} s long, planned in {:.1} ms; re-check passed\n",
                    a.scene.display(),
                    m.path.len(),
                    checker.group().name,
                    m.trajectory.duration(),
                    m.stats.plan_seconds * 1e3
                )
            })?;
            Ok(ExitCode::SUCCESS)
        }
        Err(f) => {
            eprintln!("{}: no motion: {f}", a.scene.display());
            Ok(ExitCode::from(NO_RESULT))
        }
    }
}

/// Arguments of `migu bench mbm`.
#[derive(Debug, Args)]
pub struct MbmArgs {
    /// A MotionBenchMaker problem file (such as fetch_problems.json).
    file: PathBuf,
    /// Only this set.
    #[arg(long)]
    set: Option<String>,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Time limit per problem (s), positive and finite; a problem counts as solved within it.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    /// While the trees grow, check every N-th point of an edge's grid (and its end); the
    /// rest of a found path's points after. 1 checks every point at once.
    #[arg(long, default_value_t = RrtOptions::default().search_stride,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    search_stride: usize,
    #[command(flatten)]
    report: ReportArgs,
    #[command(flatten)]
    page: PageArgs,
    #[command(flatten)]
    shards: ShardArgs,
}

#[derive(Debug, Clone, Serialize, serde::Deserialize)]
struct ProblemRow {
    set: String,
    index: usize,
    valid: bool,
    solved: bool,
    time_ms: f64,
    length: f64,
    recheck_failed: bool,
    /// The checker's work: configurations, sphere tests, exact queries, inscribed contacts.
    work: [u64; 4],
}

#[derive(Debug, Serialize)]
struct SetRow {
    problems: usize,
    valid: usize,
    solved: usize,
    recheck_failures: usize,
    median_ms: Option<f64>,
    p95_ms: Option<f64>,
    median_path_length: Option<f64>,
}

fn quantile(v: &mut [f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[((v.len() - 1) as f64 * q).round() as usize])
}

/// Runs `migu bench mbm`.
pub fn bench_mbm(a: &MbmArgs) -> Result<ExitCode, CliError> {
    let file = mbm::load(&a.file)?;
    let robot = Robot::named(&file.robot)?;
    let problems: Vec<&mbm::MbmProblem> = file
        .problems
        .iter()
        .filter(|p| a.set.as_ref().is_none_or(|s| &p.set == s))
        .collect();
    if problems.is_empty() {
        return Err(CliError::invalid(
            a.file.display(),
            format!(
                "no problems{}",
                a.set
                    .as_ref()
                    .map_or(String::new(), |s| format!(" in set `{s}`"))
            ),
        ));
    }
    let ids: Vec<String> = problems
        .iter()
        .map(|p| format!("{}/{}", p.set, p.index))
        .collect();
    let Some(selected) = a.shards.select(&ids) else {
        return Ok(ExitCode::SUCCESS);
    };
    let bar = ProgressBar::new(selected.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if let Some(id) = &a.shards.run_id {
        let k = shards::run_index(&ids, id, "a problem of this file")?;
        let row = solve(a, &robot, problems[k], &bar)?;
        emit(&format!("{}\n", serde_json::to_string(&row)?));
        return Ok(ExitCode::SUCCESS);
    }
    let rows: Vec<ProblemRow> = match &a.shards.results {
        None => {
            let mut rows = Vec::new();
            for &k in &selected {
                bar.set_message(ids[k].clone());
                rows.push(solve(a, &robot, problems[k], &bar)?);
                bar.inc(1);
            }
            rows
        }
        Some(dir) => {
            let manifest = Manifest {
                provenance: Provenance::new(serde_json::json!({
                    "command": BENCH_MBM,
                    "file": a.file.display().to_string(),
                    "set": a.set,
                    "seed": a.seed,
                    "time_limit": a.time_limit,
                    "search_stride": a.search_stride,
                })),
                ids: ids.clone(),
            };
            let child = |id: &str| -> Vec<std::ffi::OsString> {
                let mut v: Vec<std::ffi::OsString> = vec![
                    "bench".into(),
                    "mbm".into(),
                    a.file.clone().into_os_string(),
                ];
                let mut pairs = vec![
                    ("--seed", a.seed.to_string()),
                    ("--time-limit", a.time_limit.to_string()),
                    ("--search-stride", a.search_stride.to_string()),
                    ("--run-id", id.to_string()),
                ];
                if let Some(set) = &a.set {
                    pairs.push(("--set", set.clone()));
                }
                for (flag, value) in pairs {
                    v.push(flag.into());
                    v.push(value.into());
                }
                v
            };
            let failed = |id: &str, ended: &str| {
                let (set, index) = id.rsplit_once('/').unwrap_or((id, "0"));
                serde_json::json!({
                    "set": set, "index": index.parse::<usize>().unwrap_or(0), "valid": true,
                    "solved": false, "time_ms": a.time_limit * 1e3, "length": 0.0,
                    "recheck_failed": false, "work": [0, 0, 0, 0], "ended": ended,
                })
            };
            let exe = std::env::current_exe()
                .map_err(|e| CliError::read(std::path::Path::new("migu"), e))?;
            let children = Children {
                exe,
                args: &child,
                failed: &failed,
                limits: a.shards.limits(a.time_limit),
            };
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
            let wanted: Vec<&str> = selected.iter().map(|&k| ids[k].as_str()).collect();
            let records = shards::run_missing(dir, &manifest, &wanted, &children, &pool, &bar)?;
            shards::results_of(records.iter(), dir)?
        }
    };
    bar.finish_and_clear();
    finish_mbm(
        rows,
        &a.report,
        &a.page,
        format!("migu bench mbm {}", a.file.display()),
        provenance(&format!(
            "seed {} · time limit {} s per problem · search stride {}",
            a.seed, a.time_limit, a.search_stride
        )),
        a.time_limit,
    )
}

/// The settings' name of the MotionBenchMaker benchmark in a results manifest.
pub const BENCH_MBM: &str = "bench-mbm";

/// Solves one MotionBenchMaker problem (when it is valid under the model) and re-checks the
/// path.
fn solve(
    a: &MbmArgs,
    robot: &Robot,
    p: &mbm::MbmProblem,
    bar: &ProgressBar,
) -> Result<ProblemRow, CliError> {
    let opts = RrtOptions {
        seed: a.seed,
        time_limit: Some(Duration::from_secs_f64(a.time_limit)),
        search_stride: a.search_stride,
        ..RrtOptions::default()
    };
    let group = "arm_with_torso";
    let mut checker = Checker::new(robot, &p.scene, group)?;
    let valid =
        p.valid && checker.is_valid(&p.start) && p.goals.iter().any(|g| checker.is_valid(g));
    let mut row = ProblemRow {
        set: p.set.clone(),
        index: p.index,
        valid,
        solved: false,
        time_ms: 0.0,
        length: 0.0,
        recheck_failed: false,
        work: [0; 4],
    };
    if valid {
        let t0 = std::time::Instant::now();
        let result = rrt_connect(&mut checker, &p.start, &p.goals, &opts);
        row.time_ms = t0.elapsed().as_secs_f64() * 1e3;
        if let Ok((path, _, _)) = result {
            let path = migu_tamp::motion::shortcut(&mut checker, path, &opts);
            let mut re = Rechecker::new(robot, &p.scene, group)?;
            if let Some(why) = re.check_path(&path, opts.recheck_resolution) {
                bar.suspend(|| {
                    eprintln!(
                        "warning: {} {}: the path failed the re-check: {why}",
                        p.set, p.index
                    )
                });
                row.recheck_failed = true;
            }
            row.solved = row.time_ms <= a.time_limit * 1e3 && !row.recheck_failed;
            row.length = path
                .windows(2)
                .map(|w| {
                    w[0].iter()
                        .zip(&w[1])
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                        .sqrt()
                })
                .sum();
        } else if let Err(PlanFailure::InvalidStart(_) | PlanFailure::InvalidGoal(_)) = result {
            row.valid = false;
        }
    }
    let st = &checker.stats;
    row.work = [
        st.configurations,
        st.sphere_tests,
        st.exact_tests,
        st.inner_contacts,
    ];
    Ok(row)
}

/// `migu suite merge` of a MotionBenchMaker benchmark's results folders.
pub fn merged(
    dirs: &[PathBuf],
    manifest: &Manifest,
    records: &[shards::RunRecord],
    report: &ReportArgs,
    page: &PageArgs,
) -> Result<ExitCode, CliError> {
    let rows = shards::results_of(records.iter(), &dirs[0])?;
    let settings = &manifest.provenance.settings;
    finish_mbm(
        rows,
        report,
        page,
        format!("migu bench mbm {}", settings["file"].as_str().unwrap_or("")),
        shards::merged_line(dirs.len(), manifest),
        settings["time_limit"].as_f64().unwrap_or(f64::NAN),
    )
}

/// Tabulates the problems by set: the table (or JSON) and the report page; exit 1 when a
/// problem valid under the model is unsolved.
fn finish_mbm(
    rows: Vec<ProblemRow>,
    report: &ReportArgs,
    page: &PageArgs,
    title: String,
    meta: String,
    time_limit: f64,
) -> Result<ExitCode, CliError> {
    let mut stats = [0u64; 4];
    for r in &rows {
        for (s, w) in stats.iter_mut().zip(r.work) {
            *s += w;
        }
    }
    let mut sets: BTreeMap<String, SetRow> = BTreeMap::new();
    let names: Vec<String> = rows
        .iter()
        .map(|r| r.set.clone())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut table = format!(
        "{:<18} {:>8} {:>6} {:>7} {:>9} {:>9} {:>9} {:>8}\n",
        "set", "problems", "valid", "solved", "median ms", "p95 ms", "med len", "recheck"
    );
    let mut page_rows = Vec::new();
    for name in names.iter().chain(std::iter::once(&"ALL".to_string())) {
        let rs: Vec<&ProblemRow> = rows
            .iter()
            .filter(|r| name == "ALL" || &r.set == name)
            .collect();
        let mut times: Vec<f64> = rs.iter().filter(|r| r.solved).map(|r| r.time_ms).collect();
        let mut lengths: Vec<f64> = rs.iter().filter(|r| r.solved).map(|r| r.length).collect();
        let row = SetRow {
            problems: rs.len(),
            valid: rs.iter().filter(|r| r.valid).count(),
            solved: rs.iter().filter(|r| r.solved).count(),
            recheck_failures: rs.iter().filter(|r| r.recheck_failed).count(),
            median_ms: quantile(&mut times, 0.5),
            p95_ms: quantile(&mut times, 0.95),
            median_path_length: quantile(&mut lengths, 0.5),
        };
        let f = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.3}"));
        table += &format!(
            "{:<18} {:>8} {:>6} {:>7} {:>9} {:>9} {:>9} {:>8}\n",
            name,
            row.problems,
            row.valid,
            row.solved,
            f(row.median_ms),
            f(row.p95_ms),
            f(row.median_path_length),
            row.recheck_failures
        );
        page_rows.push(Row {
            cells: vec![
                name.clone(),
                row.problems.to_string(),
                row.valid.to_string(),
                row.solved.to_string(),
                f(row.median_ms),
                f(row.p95_ms),
                f(row.median_path_length),
                row.recheck_failures.to_string(),
            ],
            link: None,
            failed: row.solved < row.valid || row.recheck_failures > 0,
        });
        if name != "ALL" {
            sets.insert(name.clone(), row);
        }
    }
    table += &format!(
        "work: {} configurations checked, {} sphere tests, {} exact queries, {} contacts proved by inscribed spheres\n",
        stats[0], stats[1], stats[2], stats[3]
    );
    let unsolved = rows.iter().filter(|r| r.valid && !r.solved).count();
    page.write(|| Report {
        title,
        meta,
        group_name: "set".into(),
        // Problems invalid under the model are not expected to be solved: left out.
        runs: rows
            .iter()
            .filter(|r| r.valid)
            .map(|r| RunPoint {
                group: r.set.clone(),
                series: "migu".into(),
                seconds: r.time_ms / 1e3,
                right: r.solved,
            })
            .collect(),
        curves: Curves::ByGroup,
        tables: vec![Table {
            caption: "Problem sets".into(),
            header: [
                "set",
                "problems",
                "valid",
                "solved",
                "median ms",
                "p95 ms",
                "median length",
                "re-check failures",
            ]
            .map(String::from)
            .to_vec(),
            rows: page_rows,
        }],
    })?;
    let json = serde_json::json!({ "sets": sets, "problems": rows });
    report.report(&json, || table)?;
    // Every problem valid under the model should be solved within the limit.
    Ok(match unsolved {
        0 => ExitCode::SUCCESS,
        n => {
            eprintln!("{n} valid problems unsolved within {time_limit} s");
            ExitCode::from(NO_RESULT)
        }
    })
}
