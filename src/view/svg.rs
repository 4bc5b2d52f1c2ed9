//! The plots of a report as inline SVG (plotters' SVG backend; text as SVG text, no fonts
//! needed): time per group and run, success per group, and runs solved against time.

use plotters::coord::Shift;
use plotters::prelude::*;

/// Colours of the series, in order (colour-blind safe: Okabe and Ito).
const SERIES: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(213, 94, 0),
    RGBColor(120, 120, 120),
];
const FAILED: RGBColor = RGBColor(200, 30, 30);

/// The colour of series `k`.
pub fn series_color(k: usize) -> RGBColor {
    SERIES[k % SERIES.len()]
}

/// A plot's shortest time on a log axis (s): runs faster than this are drawn at it.
const FLOOR_S: f64 = 1e-4;

fn draw<F>(width: u32, height: u32, paint: F) -> String
where
    F: FnOnce(&DrawingArea<SVGBackend, Shift>) -> Option<()>,
{
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        // Drawing into a string fails only on a bug of ours; the plot is then left out.
        if root.fill(&WHITE).is_ok() && paint(&root).is_some() {
            let _ = root.present();
        }
    }
    out
}

/// The log-axis range holding `times` (with a margin), and never empty.
fn time_range(times: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = times.fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
        (lo.min(t.max(FLOOR_S)), hi.max(t.max(FLOOR_S)))
    });
    if !lo.is_finite() {
        return FLOOR_S..1.0;
    }
    (lo / 2.0)..(hi * 2.0).max(lo * 10.0)
}

/// One point of a scatter: group index, series index, seconds, solved.
pub type TimePoint = (usize, usize, f64, bool);

/// Time per group and run: a column per group (numbered from 1), a dot per solved run in
/// its series' colour, a red cross per unsolved one; seconds on a log axis.
pub fn time_per_group(groups: usize, points: &[TimePoint], x_label: &str) -> String {
    let width = (120 + 22 * groups as u32).clamp(480, 1060);
    draw(width, 320, |root| {
        let range = time_range(points.iter().map(|p| p.2));
        let mut chart = ChartBuilder::on(root)
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(56)
            .build_cartesian_2d(0.5f64..groups as f64 + 0.5, range.log_scale())
            .ok()?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("seconds")
            .x_labels(groups.min(40))
            .x_label_formatter(&|x| format!("{}", x.round() as i64))
            .disable_x_mesh()
            .draw()
            .ok()?;
        // Runs of one group spread a little sideways by series, so they do not hide each other.
        let series = points.iter().map(|p| p.1).max().map_or(1, |m| m + 1);
        let at = |p: &TimePoint| {
            let dx = if series > 1 {
                (p.1 as f64 / (series - 1) as f64 - 0.5) * 0.4
            } else {
                0.0
            };
            (p.0 as f64 + 1.0 + dx, p.2.max(FLOOR_S))
        };
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.3)
                    .map(|p| Circle::new(at(p), 3, series_color(p.1).mix(0.75).filled())),
            )
            .ok()?;
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| !p.3)
                    .map(|p| Cross::new(at(p), 4, FAILED.stroke_width(2))),
            )
            .ok()?;
        Some(())
    })
}

/// Success per group: a horizontal bar per group and series, the fraction of its runs that
/// ended as they should.
pub fn success_per_group(labels: &[String], series: &[String], fractions: &[Vec<f64>]) -> String {
    let rows = labels.len().max(1);
    let per = series.len().max(1);
    let height = (60 + rows * (8 + 10 * per)) as u32;
    draw(560, height.clamp(160, 2400), |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(210)
            .build_cartesian_2d(0f64..1f64, 0f64..rows as f64)
            .ok()?;
        chart
            .configure_mesh()
            .x_desc("fraction of runs right")
            .y_labels(0)
            .disable_y_mesh()
            .draw()
            .ok()?;
        // Each group's name beside its bars, right-aligned in the label area.
        let style = TextStyle::from(("sans-serif", 11).into_font()).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Right,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        for (g, label) in labels.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(0.0, rows as f64 - g as f64 - 0.5));
            root.draw(&Text::new(shorten(label, 32), (x - 6, y), style.clone()))
                .ok()?;
        }
        let bar = 0.8 / per as f64;
        for (g, row) in fractions.iter().enumerate() {
            let top = rows as f64 - g as f64 - 0.1;
            for (s, f) in row.iter().enumerate() {
                let y1 = top - s as f64 * bar;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(0.0, y1 - bar), (f.clamp(0.0, 1.0), y1)],
                        series_color(s).filled(),
                    )))
                    .ok()?;
            }
        }
        Some(())
    })
}

/// Runs solved against time: per series, how many of its `totals` runs had ended solved
/// by each time (a step curve on a log time axis).
pub fn solved_against_time(
    series: &[String],
    solved_times: &[Vec<f64>],
    totals: &[usize],
) -> String {
    draw(560, 320, |root| {
        let range = time_range(solved_times.iter().flatten().copied());
        let most = totals.iter().copied().max().unwrap_or(1).max(1);
        let mut chart = ChartBuilder::on(root)
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(48)
            .build_cartesian_2d(range.clone().log_scale(), 0f64..most as f64 * 1.05)
            .ok()?;
        chart
            .configure_mesh()
            .x_desc("seconds")
            .y_desc("runs solved")
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .ok()?;
        for (k, (name, times)) in series.iter().zip(solved_times).enumerate() {
            let mut ts: Vec<f64> = times.iter().map(|t| t.max(FLOOR_S)).collect();
            ts.sort_by(f64::total_cmp);
            let mut steps = vec![(range.start, 0.0)];
            for (n, t) in ts.iter().enumerate() {
                steps.push((*t, n as f64));
                steps.push((*t, n as f64 + 1.0));
            }
            steps.push((range.end, ts.len() as f64));
            let color = series_color(k);
            chart
                .draw_series(LineSeries::new(steps, color.stroke_width(2)))
                .ok()?
                .label(format!(
                    "{name} ({}/{})",
                    ts.len(),
                    totals.get(k).unwrap_or(&0)
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .draw()
            .ok()?;
        Some(())
    })
}

/// A label cut to `n` characters with an ellipsis.
fn shorten(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let head: String = s.chars().take(n - 1).collect();
        format!("{head}…")
    }
}
