//! `migu view`: a plan, a run or a motion as one self-contained HTML page; and `--view` of
//! `plan`, `run` and `motion plan`, which write the same page for what they just made.

use super::CliError;
use super::contract::NO_RESULT;
use super::output::write_atomic;
use super::plan::{BenchmarkArgs, demo_scene, is_benchmark, load_benchmark};
use clap::Args;
use migu::view::{self, ViewError, ViewSource};
use migu_tamp::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `migu view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A plan (`migu plan --out`), an end-to-end run report (`migu run --out`) or a motion
    /// (`migu motion plan --out`).
    file: PathBuf,
    /// The scene it was made in (by default the one the file names under `scene`, found as
    /// given or beside the file).
    #[arg(long, value_name = "SCENE")]
    scene: Option<PathBuf>,
    /// The page to write (one HTML file that needs no network).
    #[arg(long, value_name = "HTML")]
    out: PathBuf,
}

impl From<ViewError> for CliError {
    fn from(e: ViewError) -> Self {
        match e {
            ViewError::Tamp(t) => CliError::Tamp(t),
            ViewError::Robot(r) => CliError::Robot(r),
            ViewError::Serialize(s) => CliError::Serialize(s),
            ViewError::Document {
                file,
                path,
                message,
            } => CliError::invalid(file, format!("{path}: {message}")),
        }
    }
}

/// A scene file, a TAMP-benchmark problem (`.xml`) or the built-in demo (`<demo>`).
fn load_scene(path: &Path) -> Result<Scene, CliError> {
    if path.as_os_str() == "<demo>" {
        return demo_scene();
    }
    if is_benchmark(path) {
        return Ok(load_benchmark(path, &BenchmarkArgs::default(), true)?.scene);
    }
    Ok(Scene::load(path)?)
}

/// The scene a document names: as given, else beside the document.
fn named_scene(file: &Path, named: Option<&str>) -> Result<Scene, CliError> {
    let Some(name) = named else {
        return Err(CliError::invalid(
            file.display(),
            "names no scene (`scene`): give it with --scene",
        ));
    };
    let given = PathBuf::from(name);
    if name == "<demo>" || given.exists() {
        return load_scene(&given);
    }
    let beside = file.parent().map(|d| d.join(&given));
    match beside.filter(|p| p.exists()) {
        Some(p) => load_scene(&p),
        None => Err(CliError::invalid(
            file.display(),
            format!(
                "scene: `{name}` is not found (as given or beside the file): give it with --scene"
            ),
        )),
    }
}

/// Writes the page of `source` (made in `scene`) to `out`: whether its plan passed the
/// replay (`true` also when there is nothing to replay).
pub fn write_page(
    source: &ViewSource,
    scene: &Scene,
    file: &str,
    out: &Path,
) -> Result<bool, CliError> {
    let title = Path::new(file)
        .file_name()
        .map_or(file.to_string(), |n| n.to_string_lossy().into_owned());
    let data = view::build(source, scene, file, &title)?;
    write_atomic(out, view::page(&data)?.as_bytes())?;
    Ok(data.replay_passed != Some(false))
}

/// The page of a document just made (`--view` of `plan`, `run`, `motion plan`).
pub fn write_page_of(
    document: &serde_json::Value,
    scene: &Scene,
    file: &str,
    out: &Path,
) -> Result<(), CliError> {
    let source = view::read_document(file, &document.to_string())?;
    if !write_page(&source, scene, file, out)? {
        // What was just made passed the replay; the page's own check must agree.
        return Err(CliError::invalid(
            file,
            "the page's replay rejects the plan",
        ));
    }
    Ok(())
}

/// Runs `migu view`: exit 0 with the page written, 1 when its plan fails the replay (the
/// page is written, the reason in it and on stderr).
pub fn run(a: &ViewArgs) -> Result<ExitCode, CliError> {
    let text = std::fs::read_to_string(&a.file).map_err(|e| CliError::read(&a.file, e))?;
    let file = a.file.display().to_string();
    let source = view::read_document(&file, &text)?;
    let scene = match &a.scene {
        Some(p) => load_scene(p)?,
        None => named_scene(&a.file, source.scene.as_deref())?,
    };
    let passed = write_page(&source, &scene, &file, &a.out)?;
    if passed {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "{file}: the plan fails the independent replay against the scene; {} shows it with the reason",
            a.out.display()
        );
        Ok(ExitCode::from(NO_RESULT))
    }
}
