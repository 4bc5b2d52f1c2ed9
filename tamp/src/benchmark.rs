//! The platform-independent TAMP benchmark of Lagriffoul, Dantam, Garrett, Akbari,
//! Srivastava and Kavraki (RA-L 2018), read as published: a scene XML (object poses as 3×4
//! matrices, OBJ meshes, grasp templates, stable-placement regions), a PDDL domain and a
//! PDDL problem. [`load`] turns them into a [`Scene`] for the tabletop or mobile domain and
//! keeps the benchmark's own PDDL model, against which [`BenchmarkProblem::check_plan`]
//! re-checks a plan's symbolic steps.
//!
//! The mapping, where the benchmark's PDDL leaves geometry implicit:
//! - each PDDL object is the scene object of [`names`]; fixed objects are obstacles (boxes
//!   for the parts of their mesh that are boxes, else the mesh), and a fixed object with a
//!   stable-placement region (`sssp`) that the PDDL names is a surface whose region holds
//!   the placed object's origin; a movable object's `sssp` is where objects stacked on it
//!   stand;
//! - the resting predicates `(on x y)` and `(on-surface x s)` are the domain's `(on x y)`,
//!   `(holding x)` is `(holding x)`; `(arm-empty)` and `(clear x)` follow from the geometry;
//! - an object may rest on `y` when some action that makes it rest on `y` has its static
//!   preconditions on the two (Hanoi's `smaller`) true in the problem's `:init`, and `y`
//!   takes objects (a surface, or an object with a stacking point);
//! - the robot is Fetch, its base on the floor (the lowest point of the fixed geometry)
//!   under the benchmark's base pose (or [`LoadOptions::base`]), with its heading; the
//!   mobile domain when the base may move, something the plan must reach lies beyond the
//!   arm's reach, or the arm has no solution for any grasp of an object where it stands;
//! - the hand-empty states of a classical plan of the benchmark's PDDL from the geometric
//!   start are the scene's stages, planned one after the other; with the base fixed, the
//!   plan keeps each stack as low as the arm can finish on its surface
//!   ([`stack_capacities`](crate::manipulation::stack_capacities)).

mod build;
mod meshes;
mod names;
mod stages;
mod symbolic;
mod xml;

pub use names::match_names;
pub use symbolic::{PlanCheck, RestingVocabulary};
pub use xml::{XmlObject, XmlProblem, parse as parse_xml};

use crate::scene::Scene;
use migu_pddl::ast::{Domain, Problem};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What can be wrong with a benchmark problem.
#[derive(Debug, Error)]
pub enum BenchmarkError {
    /// The scene XML is malformed or holds an impossible value.
    #[error("{file}:{line}:{column}: {message}")]
    Xml {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What was expected.
        message: String,
    },
    /// A mesh could not be read.
    #[error("{file}: {message}")]
    Mesh {
        /// The mesh file.
        file: String,
        /// Why.
        message: String,
    },
    /// A file was not found or could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// Why.
        message: String,
    },
    /// The PDDL domain or problem.
    #[error(transparent)]
    Pddl(#[from] migu_pddl::PddlError),
    /// The PDDL objects and the scene's cannot be matched.
    #[error("{0}")]
    Names(String),
    /// Something the benchmark allows that the planner does not take, with the reason.
    #[error("{0}")]
    Unsupported(String),
}

/// The files of one benchmark problem.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BenchmarkFiles {
    /// The scene XML.
    pub xml: PathBuf,
    /// The PDDL domain.
    pub domain: PathBuf,
    /// The PDDL problem.
    pub problem: PathBuf,
    /// Folders searched for the meshes, in order.
    pub mesh_dirs: Vec<PathBuf>,
}

/// The PDDL files (`.pddl`) in a folder, with whether each is a domain.
fn pddl_files(dir: &Path) -> Vec<(PathBuf, bool)> {
    let mut out: Vec<(PathBuf, bool)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "pddl"))
        .map(|p| {
            let text = std::fs::read_to_string(&p)
                .unwrap_or_default()
                .to_lowercase();
            let domain = text.contains("(domain") && !text.contains("(problem");
            (p, domain)
        })
        .collect();
    out.sort();
    out
}

/// The trailing tag of a file stem that tells instances apart: `hanoi3` → `3`,
/// `blocksworldC` → `c`, `hanoi_pb_3` → `3`, `clutter` → ``.
fn instance_tag(stem: &str) -> String {
    let s = stem.to_lowercase();
    let s = s.rsplit(['_', '-']).next().unwrap_or(&s).to_string();
    let digits: String = s.chars().rev().take_while(char::is_ascii_digit).collect();
    if !digits.is_empty() {
        return digits.chars().rev().collect();
    }
    // A capital letter after a lower-case word: `blocksworldC`.
    let original = stem.rsplit(['_', '-']).next().unwrap_or(stem);
    match original.chars().last() {
        Some(c) if c.is_ascii_uppercase() || original.len() == 1 => {
            c.to_ascii_lowercase().to_string()
        }
        _ => String::new(),
    }
}

impl BenchmarkFiles {
    /// The files of the problem whose scene is `xml`, laid out as the benchmark publishes
    /// them: the PDDL files beside the XML or one folder up, the problem the one whose
    /// instance tag (`hanoi_pb_3` for `hanoi3.xml`) matches, or the only problem there; the
    /// meshes beside the XML, in a `*_meshes` folder beside it or one folder up.
    pub fn discover(
        xml: &Path,
        domain: Option<&Path>,
        problem: Option<&Path>,
    ) -> Result<BenchmarkFiles, BenchmarkError> {
        let not_found = |what: &str, looked: &[PathBuf]| BenchmarkError::Io {
            path: xml.display().to_string(),
            message: format!(
                "no {what} found (looked in {}); give it with --{}",
                looked
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                if what.contains("domain") {
                    "domain"
                } else {
                    "problem"
                }
            ),
        };
        if !xml.is_file() {
            return Err(BenchmarkError::Io {
                path: xml.display().to_string(),
                message: "no such file".into(),
            });
        }
        // A bare file name's parent is empty: the current folder, whose parent is `..`.
        let folder = |p: &Path| match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let here = folder(xml);
        let up = if here == Path::new(".") {
            Some(PathBuf::from(".."))
        } else {
            here.parent().map(|_| folder(&here))
        };
        let dirs: Vec<PathBuf> = std::iter::once(here.clone()).chain(up.clone()).collect();
        let files: Vec<(PathBuf, bool)> = dirs.iter().flat_map(|d| pddl_files(d)).collect();
        let tag = instance_tag(&xml.file_stem().unwrap_or_default().to_string_lossy());
        let domain = match domain {
            Some(d) => d.to_path_buf(),
            None => files
                .iter()
                .find(|(_, is_domain)| *is_domain)
                .map(|(p, _)| p.clone())
                .ok_or_else(|| not_found("PDDL domain", &dirs))?,
        };
        let problem = match problem {
            Some(p) => p.to_path_buf(),
            None => {
                let problems: Vec<&PathBuf> = files
                    .iter()
                    .filter(|(_, is_domain)| !is_domain)
                    .map(|(p, _)| p)
                    .collect();
                let tagged: Vec<&&PathBuf> = problems
                    .iter()
                    .filter(|p| {
                        instance_tag(&p.file_stem().unwrap_or_default().to_string_lossy()) == tag
                    })
                    .collect();
                match (tagged.as_slice(), problems.as_slice()) {
                    ([one], _) => (**one).clone(),
                    (_, [only]) => (*only).clone(),
                    _ => return Err(not_found("PDDL problem of this instance", &dirs)),
                }
            }
        };
        let mut mesh_dirs = vec![here.clone()];
        for d in &dirs {
            let mut subs: Vec<PathBuf> = std::fs::read_dir(d)
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    p.is_dir()
                        && p.file_name()
                            .is_some_and(|n| n.to_string_lossy().ends_with("meshes"))
                })
                .collect();
            subs.sort();
            mesh_dirs.extend(subs);
        }
        Ok(BenchmarkFiles {
            xml: xml.to_path_buf(),
            domain,
            problem,
            mesh_dirs,
        })
    }
}

/// A benchmark problem as a scene, with the benchmark's own PDDL model.
#[derive(Debug, Clone)]
pub struct BenchmarkProblem {
    /// The instance's name (the XML's stem).
    pub name: String,
    /// The scene planned.
    pub scene: Scene,
    /// The benchmark's PDDL domain.
    pub domain: Domain,
    /// The benchmark's PDDL problem, its `:init` as published.
    pub problem: Problem,
    /// Its `:init` as the geometry gives it: the start the plan is checked from.
    pub init: Vec<String>,
    /// The scene object of each PDDL object.
    pub names: BTreeMap<String, String>,
    /// What was repaired or decided while reading, for the user.
    pub warnings: Vec<String>,
    /// How the robot was placed, in a sentence.
    pub placement: String,
    /// Why no plan exists, when that was proved while reading.
    pub infeasible: Option<String>,
    vocabulary: RestingVocabulary,
}

fn read(path: &Path) -> Result<String, BenchmarkError> {
    std::fs::read_to_string(path).map_err(|e| BenchmarkError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// How a benchmark problem is read beyond its files.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// PDDL objects' scene objects where the names do not match by themselves.
    pub names: BTreeMap<String, String>,
    /// Fetch's base `[x, y, heading (rad)]` instead of the benchmark's base pose: the
    /// published poses are the PR2's, whose two arms reach farther to the side than Fetch's
    /// one.
    pub base: Option<[f64; 3]>,
}

/// Reads a benchmark problem; `names` gives PDDL-to-XML object names the matching of
/// [`names`] would not find.
pub fn load(
    files: &BenchmarkFiles,
    options: &LoadOptions,
) -> Result<BenchmarkProblem, BenchmarkError> {
    let xml_file = files.xml.display().to_string();
    let xml = xml::parse(&xml_file, &read(&files.xml)?)?;
    let domain =
        migu_pddl::parse_domain(&files.domain.display().to_string(), &read(&files.domain)?)?;
    let mut problem =
        migu_pddl::parse_problem(&files.problem.display().to_string(), &read(&files.problem)?)?;
    let mut warnings: Vec<String> = domain.warnings.clone();
    warnings.extend(problem.warnings.iter().cloned());
    warnings.extend(migu_pddl::check::repair_problem(&domain, &mut problem));
    migu_pddl::check::check_domain(&domain)?;
    migu_pddl::check::check_problem(&domain, &problem)?;
    build::build(files, xml, domain, problem, options, warnings)
}
