//! The contract every subcommand keeps: one exit-code scheme, and one parser and default for
//! each shared flag (`--time-limit`, `--seed`, `--jobs`).

// Success is 0 (`ExitCode::SUCCESS`).

/// No result: no plan, the time limit reached, or a result that failed its re-check; for a
/// suite or benchmark, a run that ended unlike its input declares.
pub const NO_RESULT: u8 = 1;
/// Bad input: a file or argument that cannot be used (the message names the file, with its
/// line and column or the JSON path of the field).
pub const BAD_INPUT: u8 = 2;
/// A clarification question needs an answer that neither `--answer` nor a terminal gave.
pub const QUESTION_UNANSWERED: u8 = 3;
/// An output could not be written (or made); nothing half-written is left behind.
pub const OUTPUT_FAILED: u8 = 4;

/// The exit-code table, as `--help` prints it.
pub const EXIT_CODES: &str = "\
Exit codes (every subcommand):
  0  success
  1  no result: no plan, time limit reached, or a result that failed its re-check
     (suites and benchmarks: a run that ended unlike its input declares)
  2  bad input: a file or argument that cannot be used (file:line:col or the JSON path)
  3  a clarification question needs an answer (--answer, or a terminal)
  4  an output could not be written

Shared flags: --out PATH writes the main result (a folder for generators); --json prints
JSON on stdout instead of the human summary; --time-limit SECONDS is positive and finite
(default 60 per planning run); --seed defaults to 0; --jobs is at least 1 (default 1).
";

/// The time limit of one planning run when `--time-limit` is not given (s).
pub const DEFAULT_TIME_LIMIT: f64 = 60.0;

/// The longest time limit accepted (s): a year, far beyond any run, and well inside what a
/// clock can add without overflowing.
const MAX_TIME_LIMIT: f64 = 365.0 * 24.0 * 3600.0;

/// Parses `--time-limit`: seconds, positive and finite (at most a year).
pub fn seconds(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("expected seconds (a positive number), got `{s}`"))?;
    if !x.is_finite() {
        return Err(format!(
            "expected a finite number of seconds, got `{s}` (at most {MAX_TIME_LIMIT})"
        ));
    }
    if x <= 0.0 {
        return Err(format!("expected a positive number of seconds, got `{s}`"));
    }
    if x > MAX_TIME_LIMIT {
        return Err(format!(
            "expected at most {MAX_TIME_LIMIT} s (a year), got `{s}`"
        ));
    }
    Ok(x)
}

/// Parses a positive, finite real (a noise level, a rate).
pub fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a positive, finite number, got `{s}`")),
    }
}

/// Parses `--jobs`: a count of at least 1.
pub fn jobs(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("expected a count of at least 1, got `{s}`")),
    }
}

/// The most runs, tasks or targets a count may ask for: each is held in memory.
const MAX_COUNT: usize = 1_000_000;
/// The most configurations a map may be built from (streamed, not held).
const MAX_SAMPLES: usize = 1_000_000_000;

fn bounded(s: &str, max: usize) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        _ => Err(format!("expected a count from 1 to {max}, got `{s}`")),
    }
}

/// Parses a count of runs, tasks or targets (`--count`, `--seeds`, `--targets`).
pub fn count(s: &str) -> Result<usize, String> {
    bounded(s, MAX_COUNT)
}

/// Parses a number of sampled configurations (`--samples`).
pub fn samples(s: &str) -> Result<usize, String> {
    bounded(s, MAX_SAMPLES)
}

/// Adds the exit-code table to the help of the program and of every subcommand.
pub fn with_exit_codes(cmd: clap::Command) -> clap::Command {
    cmd.after_help(EXIT_CODES).mut_subcommands(with_exit_codes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_are_positive_and_finite() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        for bad in ["inf", "-inf", "NaN", "1e400", "0", "-1", "", "ten", "1e12"] {
            let e = seconds(bad).unwrap_err();
            assert!(e.contains(&format!("`{bad}`")), "{bad}: {e}");
        }
    }

    #[test]
    fn jobs_are_at_least_one() {
        assert_eq!(jobs("2"), Ok(2));
        for bad in ["0", "-1", "two", ""] {
            assert!(jobs(bad).is_err(), "{bad}");
        }
    }
}
