//! Writing output files whole or not at all.

use super::CliError;
use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path` through a temporary file in the same folder and a rename,
/// so a reader never sees a half-written file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), CliError> {
    let err = |e: std::io::Error| CliError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| CliError::Output {
        path: path.display().to_string(),
        message: "not a file name".into(),
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// Writes text to stdout. A closed pipe (`migu ... | head`) ends output quietly instead of
/// panicking as `print!` would.
pub fn emit(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}

/// Serialises `value` as pretty JSON with a final newline.
pub fn to_json(value: &impl serde::Serialize) -> Result<String, CliError> {
    Ok(format!("{}\n", serde_json::to_string_pretty(value)?))
}

/// Writes `value` as pretty JSON to `path`, whole or not at all.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), CliError> {
    write_atomic(path, to_json(value)?.as_bytes())
}

/// Prints `value` as pretty JSON on stdout.
pub fn emit_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    emit(&to_json(value)?);
    Ok(())
}

/// `--out PATH` and `--json`, as every command with a JSON result takes them.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Write the result as JSON here (whole or not at all).
    #[arg(long, value_name = "PATH")]
    pub out: Option<std::path::PathBuf>,
    /// Print the result as JSON on stdout instead of the human summary.
    #[arg(long)]
    pub json: bool,
}

impl ReportArgs {
    /// Writes `value` to `--out` if given, then prints it as JSON with `--json` or else the
    /// summary `human` makes.
    pub fn report(
        &self,
        value: &impl serde::Serialize,
        human: impl FnOnce() -> String,
    ) -> Result<(), CliError> {
        if let Some(path) = &self.out {
            write_json(path, value)?;
        }
        if self.json {
            emit_json(value)
        } else {
            emit(&human());
            Ok(())
        }
    }
}

/// `--report PATH`: the run as one HTML page with its tables and plots.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PageArgs {
    /// Also write the run as one HTML page: tables, and plots as inline SVG.
    #[arg(long, value_name = "HTML")]
    pub report: Option<std::path::PathBuf>,
}

impl PageArgs {
    /// Writes the page `make` builds to `--report`, when given (whole or not at all).
    pub fn write(&self, make: impl FnOnce() -> migu::view::report::Report) -> Result<(), CliError> {
        match &self.report {
            Some(path) => write_atomic(path, make().html().as_bytes()),
            None => Ok(()),
        }
    }
}

/// The program and version, for the provenance line of a report.
pub fn provenance(settings: &str) -> String {
    format!("migu {} · {settings}", env!("CARGO_PKG_VERSION"))
}

/// A link from the page written at `from` (a file) to `target`: relative when both paths
/// are relative or both absolute (the page and its targets move together), else absolute.
pub fn relative_link(from: Option<&std::path::Path>, target: &std::path::Path) -> String {
    use std::path::Component;
    let base = from
        .and_then(|f| f.parent())
        .unwrap_or(std::path::Path::new(""));
    let plain = |p: &std::path::Path| {
        p.components().all(|c| {
            matches!(
                c,
                Component::Normal(_) | Component::CurDir | Component::RootDir
            )
        })
    };
    if !(plain(base) && plain(target)) || base.is_absolute() != target.is_absolute() {
        return std::path::absolute(target)
            .unwrap_or_else(|_| target.to_path_buf())
            .display()
            .to_string();
    }
    let parts = |p: &std::path::Path| -> Vec<String> {
        p.components()
            .filter(|c| matches!(c, Component::Normal(_)))
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect()
    };
    let (b, t) = (parts(base), parts(target));
    let common = b.iter().zip(&t).take_while(|(x, y)| x == y).count();
    let mut link: Vec<String> = vec!["..".into(); b.len() - common];
    link.extend(t[common..].iter().cloned());
    link.join("/")
}
