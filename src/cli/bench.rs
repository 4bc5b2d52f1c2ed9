//! `migu pddl bench DIR`: every problem of an IPC-style folder, each in its own process
//! under the same limits, each plan validated; a table per domain and optional JSON.

use super::CliError;
use super::contract::{self, NO_RESULT};
use super::output::{PageArgs, ReportArgs, emit, provenance};
use super::pddl::{domain_for, load_domain, load_problem};
use super::shards::{self, Children, Manifest, Provenance, ShardArgs};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use migu::view::report::{self as page, Curves, Row, RunPoint, Table};
use migu_pddl::Algorithm;
use migu_pddl::plan::parse_plan;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

/// Arguments of `migu pddl bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// A folder of domains: `domain.pddl` beside problems, or `pNN-domain.pddl` per problem.
    dir: PathBuf,
    /// Time limit per problem (s), positive and finite.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    /// Problems run at once (at least 1).
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = contract::jobs)]
    jobs: usize,
    /// Search algorithm.
    #[arg(long, default_value = "lama")]
    search: Algorithm,
    #[command(flatten)]
    report: ReportArgs,
    #[command(flatten)]
    page: PageArgs,
    #[command(flatten)]
    shards: ShardArgs,
}

#[derive(Debug, Clone, Serialize, serde::Deserialize)]
struct ProblemResult {
    domain: String,
    problem: String,
    status: String,
    solved: bool,
    valid: bool,
    time_s: f64,
    cost: Option<u64>,
    length: Option<usize>,
    expansions: Option<u64>,
    message: Option<String>,
}

#[derive(Debug, Serialize)]
struct DomainSummary {
    problems: usize,
    solved: usize,
    invalid: usize,
    median_s: Option<f64>,
    median_cost: Option<f64>,
    median_expansions: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    search: serde_json::Value,
    time_limit_s: f64,
    domains: BTreeMap<String, DomainSummary>,
    problems: Vec<ProblemResult>,
}

/// Problem files and their domains under `dir`, sorted.
fn collect(dir: &Path) -> Result<Vec<(String, PathBuf, PathBuf)>, CliError> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| CliError::read(&d, e))?;
        let mut files = Vec::new();
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "pddl") {
                files.push(p);
            }
        }
        files.sort();
        for p in files {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if name.contains("domain") {
                continue;
            }
            if let Some(domain) = domain_for(&p) {
                let rel = d.strip_prefix(dir).unwrap_or(&d).display().to_string();
                let label = if rel.is_empty() {
                    d.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                } else {
                    rel
                };
                out.push((label, domain, p));
            }
        }
    }
    out.sort();
    Ok(out)
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

fn run_one(
    exe: &Path,
    args: &BenchArgs,
    label: &str,
    domain: &Path,
    problem: &Path,
    tmp: &Path,
) -> ProblemResult {
    let stem = problem
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let plan_path = tmp.join(format!("{}-{stem}.plan", label.replace('/', "_")));
    let stats_path = tmp.join(format!("{}-{stem}.json", label.replace('/', "_")));
    let mut res = ProblemResult {
        domain: label.to_string(),
        problem: problem
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        status: String::new(),
        solved: false,
        valid: false,
        time_s: 0.0,
        cost: None,
        length: None,
        expansions: None,
        message: None,
    };
    let search = search_name(args.search);
    let start = Instant::now();
    // The child's JSON report goes to a file: a pipe left unread while it runs could fill.
    let report = match std::fs::File::create(&stats_path) {
        Ok(f) => f,
        Err(e) => {
            res.status = "error".into();
            res.message = Some(format!("{}: {e}", stats_path.display()));
            return res;
        }
    };
    let child = Command::new(exe)
        .args(["pddl", "plan"])
        .arg(domain)
        .arg(problem)
        .args([
            "--search",
            search,
            "--time-limit",
            &args.time_limit.to_string(),
            "--out",
        ])
        .arg(&plan_path)
        .arg("--json")
        .stdout(Stdio::from(report))
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => {
            res.status = "error".into();
            res.message = Some(e.to_string());
            return res;
        }
    };
    // Grounding is not interruptible in-process: the wall clock kills it instead.
    let hard = Duration::from_secs_f64(args.time_limit + 5.0);
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if start.elapsed() > hard => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(_) => break None,
        }
    };
    res.time_s = start.elapsed().as_secs_f64();
    let stderr = child.stderr.take().map(|mut s| {
        let mut buf = String::new();
        let _ = std::io::Read::read_to_string(&mut s, &mut buf);
        buf
    });
    match status.and_then(|s| s.code()) {
        Some(0) => {
            res.solved = true;
            res.status = "solved".into();
        }
        Some(1) => {
            res.status = if stderr.as_deref().is_some_and(|s| s.contains("time limit")) {
                "time-limit".into()
            } else {
                "no-plan".into()
            }
        }
        None => res.status = "killed".into(),
        Some(c) => {
            res.status = format!("error (exit {c})");
            res.message = stderr.map(|s| s.lines().next().unwrap_or("").to_string());
        }
    }
    if let Ok(text) = std::fs::read_to_string(&stats_path) {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
            res.expansions = v["statistics"]["search"]["expansions"].as_u64();
        }
    }
    if res.solved {
        match validate_plan(domain, problem, &plan_path) {
            Ok((len, cost)) => {
                res.valid = true;
                res.length = Some(len);
                res.cost = Some(cost);
            }
            Err(why) => res.message = Some(format!("INVALID PLAN: {why}")),
        }
    }
    let _ = std::fs::remove_file(&plan_path);
    let _ = std::fs::remove_file(&stats_path);
    res
}

fn validate_plan(domain: &Path, problem: &Path, plan: &Path) -> Result<(usize, u64), String> {
    let d = load_domain(domain).map_err(|e| e.to_string())?;
    let p = load_problem(problem).map_err(|e| e.to_string())?;
    let text = std::fs::read_to_string(plan).map_err(|e| e.to_string())?;
    let steps = parse_plan(&plan.display().to_string(), &text).map_err(|e| e.to_string())?;
    match migu_pddl::validate::validate(&d, &p, &steps).map_err(|e| e.to_string())? {
        Ok(v) => Ok((v.steps, v.cost.round() as u64)),
        Err(why) => Err(why.to_string()),
    }
}

/// Runs the benchmark.
pub fn run_bench(args: &BenchArgs) -> Result<ExitCode, CliError> {
    let problems = collect(&args.dir)?;
    if problems.is_empty() {
        return Err(CliError::invalid(
            args.dir.display(),
            "no problems found (expected domain.pddl beside problem files)",
        ));
    }
    let id_of = |(label, _, p): &(String, PathBuf, PathBuf)| {
        format!(
            "{label}/{}",
            p.file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned())
        )
    };
    let ids: Vec<String> = problems.iter().map(id_of).collect();
    let Some(selected) = args.shards.select(&ids) else {
        return Ok(ExitCode::SUCCESS);
    };
    let exe = std::env::current_exe().map_err(|e| CliError::read(Path::new("migu"), e))?;
    let tmp = std::env::temp_dir().join(format!("migu-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| CliError::Output {
        path: tmp.display().to_string(),
        message: e.to_string(),
    })?;
    let one = |k: usize| {
        let (label, d, p) = &problems[k];
        run_one(&exe, args, label, d, p, &tmp)
    };
    if let Some(id) = &args.shards.run_id {
        let k = shards::run_index(&ids, id, "a problem of this benchmark")?;
        let r = one(k);
        let _ = std::fs::remove_dir_all(&tmp);
        emit(&format!("{}\n", serde_json::to_string(&r)?));
        return Ok(ExitCode::SUCCESS);
    }
    let bar = ProgressBar::new(selected.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs)
        .build()?;
    let results: Vec<ProblemResult> = match &args.shards.results {
        None => pool.install(|| {
            selected
                .par_iter()
                .map(|&k| {
                    let r = one(k);
                    bar.set_message(ids[k].clone());
                    bar.inc(1);
                    r
                })
                .collect()
        }),
        Some(dir) => {
            let search = search_name(args.search);
            let provenance = Provenance::new(serde_json::json!({
                "command": PDDL_BENCH,
                "dir": args.dir.display().to_string(),
                "search": search,
                "time_limit": args.time_limit,
            }));
            let manifest = Manifest {
                provenance,
                ids: ids.clone(),
            };
            let child = |id: &str| -> Vec<OsString> {
                let mut v: Vec<OsString> = vec![
                    "pddl".into(),
                    "bench".into(),
                    args.dir.clone().into_os_string(),
                ];
                for (flag, value) in [
                    ("--search", search.to_string()),
                    ("--time-limit", args.time_limit.to_string()),
                    ("--run-id", id.to_string()),
                ] {
                    v.push(flag.into());
                    v.push(value.into());
                }
                v
            };
            let failed = |id: &str, ended: &str| {
                let k = ids.iter().position(|x| x == id).unwrap_or(0);
                let (label, _, p) = &problems[k];
                serde_json::to_value(ProblemResult {
                    domain: label.clone(),
                    problem: p
                        .file_name()
                        .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
                    status: ended.to_string(),
                    solved: false,
                    valid: false,
                    time_s: args.time_limit,
                    cost: None,
                    length: None,
                    expansions: None,
                    message: Some(format!("the run's process ended: {ended}")),
                })
                .unwrap_or_default()
            };
            let children = Children {
                exe: exe.clone(),
                args: &child,
                failed: &failed,
                limits: args.shards.limits(args.time_limit),
            };
            let wanted: Vec<&str> = selected.iter().map(|&k| ids[k].as_str()).collect();
            let records = shards::run_missing(dir, &manifest, &wanted, &children, &pool, &bar)?;
            shards::results_of(records.iter(), dir)?
        }
    };
    bar.finish_and_clear();
    let _ = std::fs::remove_dir_all(&tmp);
    finish(
        results,
        &args.report,
        &args.page,
        format!("migu pddl bench {}", args.dir.display()),
        provenance(&format!(
            "search {:?} · time limit {} s per problem · {} jobs",
            args.search, args.time_limit, args.jobs
        )),
        serde_json::to_value(args.search)?,
        args.time_limit,
    )
}

/// The settings' name of the benchmark in a results manifest.
pub const PDDL_BENCH: &str = "pddl-bench";

fn search_name(a: Algorithm) -> &'static str {
    match a {
        Algorithm::Lama => "lama",
        Algorithm::LazyFf => "lazy-ff",
        Algorithm::Astar => "astar",
    }
}

/// `migu suite merge` of a PDDL benchmark's results folders.
pub fn merged(
    dirs: &[PathBuf],
    manifest: &Manifest,
    records: &[shards::RunRecord],
    report: &ReportArgs,
    page: &PageArgs,
) -> Result<ExitCode, CliError> {
    let results = shards::results_of(records.iter(), &dirs[0])?;
    let settings = &manifest.provenance.settings;
    finish(
        results,
        report,
        page,
        format!("migu pddl bench {}", settings["dir"].as_str().unwrap_or("")),
        shards::merged_line(dirs.len(), manifest),
        settings["search"].clone(),
        settings["time_limit"].as_f64().unwrap_or(f64::NAN),
    )
}

/// Tabulates the problems' results by domain: the table (or JSON) and the report page;
/// exit 1 when a plan is invalid.
fn finish(
    results: Vec<ProblemResult>,
    report: &ReportArgs,
    page_args: &PageArgs,
    title: String,
    meta: String,
    search: serde_json::Value,
    time_limit: f64,
) -> Result<ExitCode, CliError> {
    let series = search.as_str().unwrap_or("search").to_string();
    let mut domains: BTreeMap<String, DomainSummary> = BTreeMap::new();
    for label in results
        .iter()
        .map(|r| r.domain.clone())
        .collect::<std::collections::BTreeSet<_>>()
    {
        let rs: Vec<&ProblemResult> = results.iter().filter(|r| r.domain == label).collect();
        let ok: Vec<&&ProblemResult> = rs.iter().filter(|r| r.valid).collect();
        domains.insert(
            label,
            DomainSummary {
                problems: rs.len(),
                solved: ok.len(),
                invalid: rs.iter().filter(|r| r.solved && !r.valid).count(),
                median_s: median(ok.iter().map(|r| r.time_s).collect()),
                median_cost: median(ok.iter().filter_map(|r| r.cost.map(|c| c as f64)).collect()),
                median_expansions: median(
                    ok.iter()
                        .filter_map(|r| r.expansions.map(|c| c as f64))
                        .collect(),
                ),
            },
        );
    }
    let mut table = String::new();
    table += &format!(
        "{:<28} {:>8} {:>8} {:>8} {:>10} {:>10} {:>12}",
        "domain", "problems", "solved", "invalid", "median s", "med cost", "med expand"
    );
    table.push('\n');
    let fmt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |x| format!("{x:.p$}"));
    for (name, s) in &domains {
        table += &format!(
            "{:<28} {:>8} {:>8} {:>8} {:>10} {:>10} {:>12}\n",
            name,
            s.problems,
            s.solved,
            s.invalid,
            fmt(s.median_s, 3),
            fmt(s.median_cost, 0),
            fmt(s.median_expansions, 0)
        );
    }
    let total: usize = domains.values().map(|s| s.problems).sum();
    let solved: usize = domains.values().map(|s| s.solved).sum();
    let invalid: usize = domains.values().map(|s| s.invalid).sum();
    table += &format!(
        "total: {solved} of {total} solved and valid ({:.1}%), {invalid} invalid plans\n",
        100.0 * solved as f64 / total as f64
    );
    for r in results.iter().filter(|r| r.message.is_some()) {
        eprintln!(
            "{}/{}: {}: {}",
            r.domain,
            r.problem,
            r.status,
            r.message.as_deref().unwrap_or("")
        );
    }
    page_args.write(|| page::Report {
        title,
        meta,
        group_name: "domain".into(),
        runs: results
            .iter()
            .map(|r| RunPoint {
                group: r.domain.clone(),
                series: series.clone(),
                seconds: r.time_s,
                right: r.valid,
            })
            .collect(),
        curves: Curves::BySeries,
        tables: vec![Table {
            caption: "Domains".into(),
            header: [
                "domain",
                "problems",
                "solved",
                "invalid",
                "median s",
                "median cost",
                "median expansions",
            ]
            .map(String::from)
            .to_vec(),
            rows: domains
                .iter()
                .map(|(name, s)| Row {
                    cells: vec![
                        name.clone(),
                        s.problems.to_string(),
                        s.solved.to_string(),
                        s.invalid.to_string(),
                        fmt(s.median_s, 3),
                        fmt(s.median_cost, 0),
                        fmt(s.median_expansions, 0),
                    ],
                    link: None,
                    failed: s.invalid > 0 || s.solved < s.problems,
                })
                .collect(),
        }],
    })?;
    let out = Report {
        search,
        time_limit_s: time_limit,
        domains,
        problems: results,
    };
    report.report(&out, || table)?;
    Ok(if invalid > 0 {
        ExitCode::from(NO_RESULT)
    } else {
        ExitCode::SUCCESS
    })
}
