//! Suites past one machine, as Downward Lab runs experiments: every run has an id; `--shard M/N`
//! keeps the runs whose id hashes to shard M (SHA-256, so adding a run moves no other);
//! `--results DIR` runs each in its own child process under CPU-time, wall-clock and memory
//! limits (`setrlimit`, and a kill at the deadline) and keeps one JSON file per run, written
//! whole or not at all, with its provenance; a rerun skips the runs that have one; a merge
//! takes the folders of every shard and refuses duplicates, missing runs and mixed provenance.

use super::CliError;
use super::output::write_atomic;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};
use wait_timeout::ChildExt;

/// The manifest each results folder holds: the experiment and every run id of it.
pub const MANIFEST: &str = "manifest.json";

/// `--list`, `--shard`, `--results` and the limits of a run's process.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ShardArgs {
    /// Print the run ids (those of the shard, with `--shard`) and exit.
    #[arg(long)]
    pub list: bool,
    /// Run shard M of N (1-based): the runs whose id's SHA-256 falls to it, so adding a run
    /// moves no other.
    #[arg(long, value_name = "M/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Run each run in its own process under limits and keep its result here as one JSON
    /// file; a rerun skips runs that have one. Merge folders with `migu suite merge`.
    #[arg(long, value_name = "DIR")]
    pub results: Option<PathBuf>,
    /// With `--results`: the memory (address space) a run's process may take (MiB).
    #[arg(long, value_name = "MIB", default_value_t = 8192,
          value_parser = clap::builder::RangedU64ValueParser::<u64>::new().range(16..))]
    pub memory_limit: u64,
    /// With `--results`: the CPU time a run's process may take (s; by default 1.5 times the
    /// time limit and 30 s more).
    #[arg(long, value_name = "SECONDS", value_parser = super::contract::seconds)]
    pub cpu_limit: Option<f64>,
    /// With `--results`: the wall-clock time a run's process may take before it is killed
    /// (s; by default twice the time limit and 60 s more).
    #[arg(long, value_name = "SECONDS", value_parser = super::contract::seconds)]
    pub wall_limit: Option<f64>,
    /// Runs one run in this process and prints its result as JSON (how `--results` starts
    /// each child).
    #[arg(long, hide = true, value_name = "ID")]
    pub run_id: Option<String>,
}

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1..=count.
    pub index: u64,
    /// At least 1.
    pub count: u64,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("expected M/N with 1 <= M <= N, such as 3/8, found `{s}`");
    let (m, n) = s.split_once('/').ok_or_else(bad)?;
    let (index, count): (u64, u64) = (
        m.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if index == 0 || count == 0 || index > count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

impl ShardArgs {
    /// The indices of the runs of `ids` this shard makes; `None` with `--list`, once the
    /// shard's ids are printed.
    pub fn select(&self, ids: &[String]) -> Option<Vec<usize>> {
        let selected: Vec<usize> = (0..ids.len())
            .filter(|&k| self.shard.is_none_or(|sh| sh.holds(&ids[k])))
            .collect();
        if self.list {
            let text: String = selected.iter().map(|&k| format!("{}\n", ids[k])).collect();
            super::output::emit(&text);
            return None;
        }
        Some(selected)
    }

    /// The limits of a run's process, for runs of `time_limit` seconds.
    pub fn limits(&self, time_limit: f64) -> Limits {
        Limits {
            cpu_s: self
                .cpu_limit
                .unwrap_or(time_limit * 1.5 + 30.0)
                .ceil()
                .max(1.0) as u64,
            wall_s: self.wall_limit.unwrap_or(time_limit * 2.0 + 60.0),
            memory_mib: self.memory_limit,
        }
    }
}

impl Shard {
    /// Whether run `id` falls to this shard.
    pub fn holds(&self, id: &str) -> bool {
        let d = Sha256::digest(id.as_bytes());
        let h = u64::from_be_bytes(d[..8].try_into().expect("8 bytes"));
        h % self.count == self.index - 1
    }
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// What makes runs comparable: the program, its revision, and the experiment's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `migu 0.1.0`.
    pub program: String,
    /// The git revision built from (`+changes`: with uncommitted changes).
    pub revision: String,
    /// The command and its settings.
    pub settings: serde_json::Value,
    /// SHA-256 of `settings` as JSON.
    pub settings_hash: String,
}

impl Provenance {
    /// The provenance of runs made with `settings` by this program.
    pub fn new(settings: serde_json::Value) -> Provenance {
        Provenance {
            program: format!("migu {}", env!("CARGO_PKG_VERSION")),
            revision: env!("MIGU_GIT_REVISION").to_string(),
            settings_hash: sha256_hex(settings.to_string().as_bytes()),
            settings,
        }
    }
}

/// The limits a run's process ran under.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// CPU time (s).
    pub cpu_s: u64,
    /// Wall clock (s).
    pub wall_s: f64,
    /// Address space (MiB).
    pub memory_mib: u64,
}

/// One run's result file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run id.
    pub id: String,
    /// The experiment.
    pub provenance: Provenance,
    /// The machine it ran on.
    pub host: String,
    /// Start and end, seconds since the Unix epoch.
    pub started: f64,
    /// End.
    pub finished: f64,
    /// Wall-clock seconds of its process.
    pub wall_s: f64,
    /// The limits it ran under.
    pub limits: Limits,
    /// `exited`, `cpu-limit`, `wall-limit` or `crashed: ...`.
    pub ended: String,
    /// The command's result of the run (for a process that did not exit, the result the
    /// command gives a run that ended so).
    pub result: serde_json::Value,
}

/// The experiment a results folder belongs to, and all its run ids in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The experiment.
    pub provenance: Provenance,
    /// Every run id of it, every shard's.
    pub ids: Vec<String>,
}

/// The file of run `id` in a results folder: the id with anything but letters, digits,
/// `-`, `_` and `.` written `+XX` (its byte in hex), so no two ids share a file.
pub fn record_file(dir: &Path, id: &str) -> PathBuf {
    let mut name = String::new();
    for b in id.bytes() {
        match b {
            b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'-' | b'_' | b'.' => name.push(b as char),
            other => name.push_str(&format!("+{other:02X}")),
        }
    }
    dir.join(format!("{name}.json"))
}

fn now() -> f64 {
    SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn output_error(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::read(path, e))?;
    serde_json::from_str(&text).map_err(|e| {
        CliError::invalid(
            path.display(),
            format!("line {}, column {}: {e}", e.line(), e.column()),
        )
    })
}

/// Writes the folder's manifest, or checks the one there is of the same experiment.
pub fn claim(dir: &Path, manifest: &Manifest) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    let path = dir.join(MANIFEST);
    if path.exists() {
        let there: Manifest = read_json(&path)?;
        if there != *manifest {
            return Err(CliError::invalid(
                path.display(),
                format!(
                    "the folder holds runs of another experiment ({} at {}, settings {}); use another folder",
                    there.provenance.program, there.provenance.revision, there.provenance.settings
                ),
            ));
        }
        return Ok(());
    }
    write_atomic(&path, super::output::to_json(manifest)?.as_bytes())
}

/// How a child started for one run is made and what a run that did not exit yields.
pub struct Children<'a> {
    /// The program.
    pub exe: PathBuf,
    /// The child's arguments for a run id (they end with `--run-id ID`).
    pub args: &'a (dyn Fn(&str) -> Vec<OsString> + Sync),
    /// The result of a run whose process ended without one, and why.
    pub failed: &'a (dyn Fn(&str, &str) -> serde_json::Value + Sync),
    /// The limits.
    pub limits: Limits,
}

impl Children<'_> {
    /// Runs `id` in a child process under the limits and writes its record into `dir`.
    pub fn run(&self, dir: &Path, id: &str, provenance: &Provenance) -> Result<(), CliError> {
        let out_path = dir.join(format!(
            ".{}.out{}",
            record_file(dir, id)
                .file_stem()
                .map_or(String::new(), |s| s.to_string_lossy().into_owned()),
            std::process::id()
        ));
        let out = std::fs::File::create(&out_path).map_err(|e| output_error(&out_path, e))?;
        let mut cmd = Command::new(&self.exe);
        cmd.args((self.args)(id))
            .stdin(Stdio::null())
            .stdout(Stdio::from(out))
            .stderr(Stdio::piped());
        let (cpu, memory) = (self.limits.cpu_s, self.limits.memory_mib * 1024 * 1024);
        // SAFETY: only async-signal-safe setrlimit calls run between fork and exec.
        unsafe {
            use std::os::unix::process::CommandExt;
            cmd.pre_exec(move || {
                rlimit::setrlimit(rlimit::Resource::CPU, cpu, cpu + 5)?;
                rlimit::setrlimit(rlimit::Resource::AS, memory, memory)?;
                Ok(())
            });
        }
        let started = now();
        let clock = Instant::now();
        let mut child = match cmd.spawn() {
            Ok(c) => c,
            Err(e) => {
                let _ = std::fs::remove_file(&out_path);
                let ended = format!("crashed: the process did not start: {e}");
                return self.record(dir, id, provenance, started, 0.0, ended, None);
            }
        };
        let mut stderr = child.stderr.take();
        let drain = std::thread::spawn(move || {
            let mut text = String::new();
            if let Some(s) = stderr.as_mut() {
                let _ = std::io::Read::read_to_string(s, &mut text);
            }
            text
        });
        let waited = child
            .wait_timeout(Duration::from_secs_f64(self.limits.wall_s))
            .map_err(|e| CliError::read(&self.exe, e))?;
        let status = match waited {
            Some(s) => Some(s),
            None => {
                let _ = child.kill();
                let _ = child.wait();
                None
            }
        };
        let wall_s = clock.elapsed().as_secs_f64();
        let err_text = drain.join().unwrap_or_default();
        let text = std::fs::read_to_string(&out_path).unwrap_or_default();
        let _ = std::fs::remove_file(&out_path);
        let (ended, result) = match status {
            None => ("wall-limit".to_string(), None),
            Some(s) if s.success() => match serde_json::from_str::<serde_json::Value>(&text) {
                Ok(v) => ("exited".to_string(), Some(v)),
                Err(e) => (format!("crashed: unreadable result ({e})"), None),
            },
            Some(s) => {
                use std::os::unix::process::ExitStatusExt;
                let last = err_text.lines().last().unwrap_or("").to_string();
                let ended = match s.signal() {
                    // SIGXCPU at the soft CPU limit; SIGKILL at the hard one.
                    Some(24) => "cpu-limit".to_string(),
                    Some(9) => "cpu-limit (killed)".to_string(),
                    _ if err_text.contains("memory allocation") => "memory-limit".to_string(),
                    _ => format!("crashed: {s}: {last}"),
                };
                (ended, None)
            }
        };
        self.record(dir, id, provenance, started, wall_s, ended, result)
    }

    /// Writes the record of run `id`.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        dir: &Path,
        id: &str,
        provenance: &Provenance,
        started: f64,
        wall_s: f64,
        ended: String,
        result: Option<serde_json::Value>,
    ) -> Result<(), CliError> {
        let result = match result {
            Some(v) => v,
            None => (self.failed)(id, &ended),
        };
        let record = RunRecord {
            id: id.to_string(),
            provenance: provenance.clone(),
            host: gethostname::gethostname().to_string_lossy().into_owned(),
            started,
            finished: now(),
            wall_s,
            limits: self.limits,
            ended,
            result,
        };
        write_atomic(
            &record_file(dir, id),
            super::output::to_json(&record)?.as_bytes(),
        )
    }
}

/// Whether `dir` holds a readable record of run `id` (a rerun skips it).
pub fn has_record(dir: &Path, id: &str) -> bool {
    read_json::<RunRecord>(&record_file(dir, id)).is_ok_and(|r| r.id == id)
}

/// The records of the folders of one experiment, in the manifest's order: refused when the
/// folders' manifests differ (mixed provenance), a run has two records, a record is of another
/// experiment, or (`complete`) a run of the manifest has none.
pub fn load(dirs: &[PathBuf], complete: bool) -> Result<(Manifest, Vec<RunRecord>), CliError> {
    let mut manifest: Option<(PathBuf, Manifest)> = None;
    let mut records: std::collections::BTreeMap<String, (PathBuf, RunRecord)> =
        std::collections::BTreeMap::new();
    for dir in dirs {
        let path = dir.join(MANIFEST);
        let m: Manifest = read_json(&path)?;
        match &manifest {
            Some((first, m0)) if *m0 != m => {
                return Err(CliError::invalid(
                    path.display(),
                    format!(
                        "mixed provenance: another experiment than {} ({} at {}, settings {} against {})",
                        first.display(),
                        m.provenance.program,
                        m.provenance.revision,
                        m.provenance.settings,
                        m0.provenance.settings
                    ),
                ));
            }
            Some(_) => {}
            None => manifest = Some((path.clone(), m)),
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|e| CliError::read(dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|e| e == "json")
                    && p.file_name()
                        .is_some_and(|n| n != MANIFEST && !n.to_string_lossy().starts_with('.'))
            })
            .collect();
        files.sort();
        let m0 = &manifest.as_ref().expect("set above").1;
        for f in files {
            let r: RunRecord = read_json(&f)?;
            if r.provenance != m0.provenance {
                return Err(CliError::invalid(
                    f.display(),
                    format!(
                        "mixed provenance: the run was made by {} at {} with settings {}",
                        r.provenance.program, r.provenance.revision, r.provenance.settings
                    ),
                ));
            }
            if !m0.ids.contains(&r.id) {
                return Err(CliError::invalid(
                    f.display(),
                    format!("`{}` is not a run of the experiment", r.id),
                ));
            }
            if let Some((other, _)) = records.get(&r.id) {
                return Err(CliError::invalid(
                    f.display(),
                    format!("duplicate: run `{}` also has {}", r.id, other.display()),
                ));
            }
            records.insert(r.id.clone(), (f, r));
        }
    }
    let Some((_, manifest)) = manifest else {
        return Err(CliError::invalid("merge", "no results folders given"));
    };
    if complete {
        let missing: Vec<&String> = manifest
            .ids
            .iter()
            .filter(|id| !records.contains_key(*id))
            .collect();
        if !missing.is_empty() {
            let shown: Vec<&str> = missing.iter().take(5).map(|s| s.as_str()).collect();
            return Err(CliError::invalid(
                dirs[0].display(),
                format!(
                    "{} of {} runs have no result (a shard not run or not given?): {}{}",
                    missing.len(),
                    manifest.ids.len(),
                    shown.join(", "),
                    if missing.len() > 5 { ", ..." } else { "" }
                ),
            ));
        }
    }
    let ordered = manifest
        .ids
        .iter()
        .filter_map(|id| records.remove(id).map(|(_, r)| r))
        .collect();
    Ok((manifest, ordered))
}

/// The command results the records hold, as `T`; errors name the record's file.
pub fn results_of<'a, T: serde::de::DeserializeOwned>(
    records: impl Iterator<Item = &'a RunRecord>,
    dir: &Path,
) -> Result<Vec<T>, CliError> {
    records
        .map(|r| {
            serde_json::from_value::<T>(r.result.clone()).map_err(|e| {
                CliError::invalid(record_file(dir, &r.id).display(), format!("result: {e}"))
            })
        })
        .collect()
}

/// Runs, each in its own child, the `selected` runs without a record in `dir` (`jobs` at
/// once), then gives the records of all `selected` runs in their order.
pub fn run_missing(
    dir: &Path,
    manifest: &Manifest,
    selected: &[&str],
    children: &Children,
    jobs: &rayon::ThreadPool,
    bar: &indicatif::ProgressBar,
) -> Result<Vec<RunRecord>, CliError> {
    use rayon::prelude::*;
    claim(dir, manifest)?;
    let todo: Vec<&&str> = selected.iter().filter(|id| !has_record(dir, id)).collect();
    bar.set_length(todo.len() as u64);
    let done: Vec<Result<(), CliError>> = jobs.install(|| {
        todo.par_iter()
            .map(|id| {
                let r = children.run(dir, id, &manifest.provenance);
                bar.inc(1);
                r
            })
            .collect()
    });
    done.into_iter().collect::<Result<Vec<()>, CliError>>()?;
    let (_, records) = load(std::slice::from_ref(&dir.to_path_buf()), false)?;
    Ok(selected
        .iter()
        .filter_map(|id| records.iter().find(|r| r.id == *id).cloned())
        .collect())
}

/// The provenance line of a merged report: how many folders, the revision, the settings.
pub fn merged_line(folders: usize, manifest: &Manifest) -> String {
    super::output::provenance(&format!(
        "merged from {folders} folders · revision {} · settings {}",
        manifest.provenance.revision, manifest.provenance.settings
    ))
}

/// Flags that steer how runs are divided, kept and reported, not what a run does: left out
/// of a child's command line and of an experiment's settings (with whether each takes a
/// value).
const CONTROL_FLAGS: [(&str, bool); 11] = [
    ("--results", true),
    ("--shard", true),
    ("--jobs", true),
    ("--cpu-limit", true),
    ("--wall-limit", true),
    ("--memory-limit", true),
    ("--report", true),
    ("--out", true),
    ("--json", false),
    ("--list", false),
    ("--run-id", true),
];

/// This process's arguments without the program and the control flags: what a child making
/// one run repeats, and what makes two runs of the experiment comparable.
pub fn run_arguments() -> Vec<OsString> {
    let mut out = Vec::new();
    let mut args = std::env::args_os().skip(1);
    while let Some(a) = args.next() {
        let text = a.to_string_lossy();
        let flag = text.split('=').next().unwrap_or("");
        match CONTROL_FLAGS.iter().find(|(f, _)| *f == flag) {
            Some((_, true)) if !text.contains('=') => {
                args.next();
            }
            Some(_) => {}
            None => out.push(a),
        }
    }
    out
}

/// The index of run `id` (`--run-id`) among `ids`; `what` names a run in the message.
pub fn run_index(ids: &[String], id: &str, what: &str) -> Result<usize, CliError> {
    ids.iter()
        .position(|x| x == id)
        .ok_or_else(|| CliError::invalid("--run-id", format!("`{id}` is not {what} (see --list)")))
}
