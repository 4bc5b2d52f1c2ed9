//! A suite or benchmark run as one page (`--report` of `suite`, `bench mbm`, `pddl bench`
//! and `bench e2e`): its tables, and plots as inline SVG of time per group and run, success
//! per group, and runs solved against time.

use super::html::{escape, report_page};
use super::svg;

/// One run as the plots see it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPoint {
    /// The group it belongs to: a scene, a problem set, a domain, a task.
    pub group: String,
    /// Its series: an algorithm, a variant (one series for most reports).
    pub series: String,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Whether it ended as its input declares (solved, or proved infeasible).
    pub right: bool,
}

/// A row of a table: its cells, a link for the first cell, and whether it is a failure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    /// The cells, as text.
    pub cells: Vec<String>,
    /// Where the first cell links to (a plan's view), relative to the report.
    pub link: Option<String>,
    /// Drawn as a failure.
    pub failed: bool,
}

/// A table of the report.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Its heading.
    pub caption: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Row>,
}

/// What the solved-against-time curves are drawn per.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curves {
    /// One curve per series (algorithm, variant).
    BySeries,
    /// One curve per group (MotionBenchMaker's problem sets).
    ByGroup,
}

/// A report page.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The title.
    pub title: String,
    /// One line of provenance: command settings, program version.
    pub meta: String,
    /// What a group is called ("scene", "set", "domain", "task").
    pub group_name: String,
    /// Every run.
    pub runs: Vec<RunPoint>,
    /// How the solved-against-time curves are split.
    pub curves: Curves,
    /// The tables, after the plots.
    pub tables: Vec<Table>,
}

/// Distinct values in order of first appearance.
fn distinct<'a>(items: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in items {
        if !out.iter().any(|o| o == s) {
            out.push(s.to_string());
        }
    }
    out
}

fn figure(title: &str, svg: &str) -> String {
    format!(
        "<figure class=\"plot\"><h2>{}</h2>\n{svg}</figure>\n",
        escape(title)
    )
}

fn legend(series: &[String]) -> String {
    if series.len() < 2 {
        return String::new();
    }
    let items: Vec<String> = series
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let c = svg::series_color(k);
            format!(
                "<span><span class=\"swatch\" style=\"background:rgb({},{},{})\"></span>{}</span>",
                c.0,
                c.1,
                c.2,
                escape(s)
            )
        })
        .collect();
    format!("<p class=\"meta\">{}</p>\n", items.join(" &nbsp; "))
}

fn table_html(t: &Table) -> String {
    let mut out = format!("<h2>{}</h2>\n<table>\n<thead><tr>", escape(&t.caption));
    for h in &t.header {
        out += &format!("<th>{}</th>", escape(h));
    }
    out += "</tr></thead>\n<tbody>\n";
    for r in &t.rows {
        out += "<tr>";
        for (k, c) in r.cells.iter().enumerate() {
            let class = if r.failed { " class=\"fail\"" } else { "" };
            match (&r.link, k) {
                (Some(href), 0) => {
                    out += &format!(
                        "<td{class}><a href=\"{}\">{}</a></td>",
                        escape(href),
                        escape(c)
                    )
                }
                _ => out += &format!("<td{class}>{}</td>", escape(c)),
            }
        }
        out += "</tr>\n";
    }
    out + "</tbody>\n</table>\n"
}

impl Report {
    /// The page: the plots, then the tables.
    pub fn html(&self) -> String {
        let groups = distinct(self.runs.iter().map(|r| r.group.as_str()));
        let series = distinct(self.runs.iter().map(|r| r.series.as_str()));
        let index = |list: &[String], s: &str| list.iter().position(|x| x == s).unwrap_or(0);
        let points: Vec<svg::TimePoint> = self
            .runs
            .iter()
            .map(|r| {
                (
                    index(&groups, &r.group),
                    index(&series, &r.series),
                    r.seconds,
                    r.right,
                )
            })
            .collect();
        let fractions: Vec<Vec<f64>> = groups
            .iter()
            .map(|g| {
                series
                    .iter()
                    .map(|s| {
                        let mine: Vec<&RunPoint> = self
                            .runs
                            .iter()
                            .filter(|r| &r.group == g && &r.series == s)
                            .collect();
                        let right = mine.iter().filter(|r| r.right).count();
                        right as f64 / mine.len().max(1) as f64
                    })
                    .collect()
            })
            .collect();
        let by_group = self.curves == Curves::ByGroup;
        let names = if by_group { &groups } else { &series };
        let of = |r: &RunPoint| {
            if by_group {
                r.group.clone()
            } else {
                r.series.clone()
            }
        };
        let solved: Vec<Vec<f64>> = names
            .iter()
            .map(|n| {
                self.runs
                    .iter()
                    .filter(|r| &of(r) == n && r.right)
                    .map(|r| r.seconds)
                    .collect()
            })
            .collect();
        let totals: Vec<usize> = names
            .iter()
            .map(|n| self.runs.iter().filter(|r| &of(r) == n).count())
            .collect();
        let numbered: Vec<String> = groups
            .iter()
            .enumerate()
            .map(|(k, g)| format!("{} {}", k + 1, escape(g)))
            .collect();
        let mut body = legend(&series);
        body += "<div class=\"plots\">\n";
        body += &figure(
            &format!("Time per {} and run", self.group_name),
            &svg::time_per_group(
                groups.len(),
                &points,
                &format!("{} (numbered below)", self.group_name),
            ),
        );
        body += &figure(
            &format!("Success per {}", self.group_name),
            &svg::success_per_group(&groups, &series, &fractions),
        );
        body += &figure(
            "Runs solved against time",
            &svg::solved_against_time(names, &solved, &totals),
        );
        body += "</div>\n";
        body += &format!(
            "<p class=\"meta\">{}s: {}</p>\n",
            escape(&self.group_name),
            numbered.join(" · ")
        );
        for t in &self.tables {
            body += &table_html(t);
        }
        report_page(&self.title, &self.meta, &body)
    }
}
