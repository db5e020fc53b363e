//! `curve.png`: the training curve (success, collision and timeout per window, greedy-evaluation success)
//! above the mean steps per window, as the paper plots them.

use std::path::Path;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::seeds::{Band, WindowBand};
use crate::error::Error;
use crate::train::{EvalStats, WindowStats};
use crate::world::Cell;
use crate::world::env::Outcome::{self, Success};
use crate::world::terrain::{CraterObstacle, Terrain};

/// The font of every plot, shipped with marsnav so that plotting needs no system fonts.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The bundled font is valid; a failure would only leave text unrendered.
            let _ = plotters::style::register_font("sans-serif", style, FONT);
        }
    });
}

/// A chart over training episodes on `area`: x from 0 to `x_max`, y from 0 to `y_max`, labelled axes.
fn axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x_max: f64,
    y_max: f64,
    y_desc: &str,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let mut builder = ChartBuilder::on(area);
    builder.margin(12).margin_right(30).x_label_area_size(40).y_label_area_size(60);
    if !caption.is_empty() {
        builder.caption(caption, ("sans-serif", 26));
    }
    let mut chart = builder.build_cartesian_2d(0.0..x_max, 0.0..y_max).map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("training episodes")
        .y_desc(y_desc)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// Draws the chart's legend at `position`.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

/// The lower panel: mean steps per episode of each curve, with its min–max band.
fn steps_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    x_max: f64,
    curves: &[(&[WindowBand], RGBColor)],
) -> Result<(), String> {
    let y_max = curves.iter().flat_map(|(b, _)| b.iter()).map(|b| b.mean_steps.max).fold(1.0, f64::max) * 1.1;
    let mut steps = axes(area, "", x_max, y_max, "mean steps per episode")?;
    for &(bands, color) in curves {
        steps
            .draw_series(std::iter::once(band_polygon(bands, 1.0, |b| b.mean_steps, color)))
            .map_err(|e| e.to_string())?;
        steps
            .draw_series(LineSeries::new(
                bands.iter().map(|b| (b.episode as f64, b.mean_steps.mean)),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Reads one figure's band of a window over seeds.
type BandOf = fn(&WindowBand) -> Band;

/// Plots `windows` (and the greedy evaluations `evals`) into a PNG at `path`, titled `title`.
pub fn plot_curve(path: &Path, title: &str, windows: &[WindowStats], evals: &[(u64, EvalStats)]) -> Result<(), Error> {
    // One run is a band of one seed: its min and max are its mean, and the shading vanishes.
    plot(path, title, &super::aggregate_windows(&[windows]), evals, " (training)")
}

/// Plots the curve of several seeds: the mean of every rate with a shaded min–max band, above the mean
/// steps per window with its band.
pub fn plot_bands(path: &Path, title: &str, bands: &[WindowBand]) -> Result<(), Error> {
    plot(path, title, bands, &[], ": mean, min–max over seeds")
}

/// Fails with the system's reason when `path` cannot be written (a missing folder, a file where a folder
/// should be), which the image encoder would report only in its own debug text.
fn writable(path: &Path) -> Result<(), Error> {
    std::fs::File::create(path).map(|_| ()).map_err(|e| crate::error::io_error(path, e))
}

/// Rates per window (with their bands, and the evaluations as points) above the mean steps per window.
fn plot(path: &Path, title: &str, bands: &[WindowBand], evals: &[(u64, EvalStats)], label: &str) -> Result<(), Error> {
    register_font();
    writable(path)?;
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (top, bottom) = root.split_vertically(520);
    let x_max = bands.last().map_or(1, |b| b.episode).max(1) as f64;

    let mut rates = axes(&top, title, x_max, 100.0, "% of episodes per window").map_err(fail)?;
    let series: [(&str, RGBColor, BandOf); 3] = [
        ("success", RGBColor(30, 140, 60), |b| b.success),
        ("collision", RGBColor(200, 40, 40), |b| b.collision),
        ("timeout", RGBColor(230, 150, 20), |b| b.timeout),
    ];
    for (name, color, get) in series {
        rates.draw_series(std::iter::once(band_polygon(bands, 100.0, get, color))).map_err(|e| fail(e.to_string()))?;
        rates
            .draw_series(LineSeries::new(
                bands.iter().map(|b| (b.episode as f64, 100.0 * get(b).mean)),
                color.stroke_width(2),
            ))
            .map_err(|e| fail(e.to_string()))?
            .label(format!("{name}{label}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    if !bands.is_empty() && bands.iter().all(|b| !b.subgoal.mean.is_nan()) {
        // The hierarchies' share of level 1's subgoals reached, dashed: a rate of subgoals, not of episodes.
        let purple = RGBColor(140, 60, 170);
        let points = bands.iter().map(|b| (b.episode as f64, 100.0 * b.subgoal.mean));
        rates
            .draw_series(DashedLineSeries::new(points, 6, 4, purple.stroke_width(2)))
            .map_err(|e| fail(e.to_string()))?
            .label(format!("subgoals reached{label}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], purple.stroke_width(2)));
    }
    if !evals.is_empty() {
        let blue = RGBColor(40, 80, 200);
        rates
            .draw_series(evals.iter().map(|(e, s)| Circle::new((*e as f64, 100.0 * s.success_rate), 4, blue.filled())))
            .map_err(|e| fail(e.to_string()))?
            .label("success (greedy eval, all goals)")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
    }
    legend(&mut rates, SeriesLabelPosition::MiddleRight).map_err(fail)?;
    steps_panel(&bottom, x_max, &[(bands, BLACK)]).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))
}

/// The shaded area between the min and max of one figure, scaled by `scale`.
fn band_polygon(
    bands: &[WindowBand],
    scale: f64,
    get: fn(&WindowBand) -> Band,
    color: RGBColor,
) -> Polygon<(f64, f64)> {
    let upper = bands.iter().map(|b| (b.episode as f64, scale * get(b).max));
    let lower = bands.iter().rev().map(|b| (b.episode as f64, scale * get(b).min));
    Polygon::new(upper.chain(lower).collect::<Vec<_>>(), color.mix(0.2).filled())
}

/// One algorithm's curve over seeds, for [`plot_comparison`].
pub struct Series<'a> {
    /// The algorithm's name.
    pub name: &'a str,
    /// Its windows over seeds.
    pub bands: &'a [WindowBand],
}

/// Several algorithms' training curves on one map, as the paper's comparison figures: the mean success
/// per window with a shaded min–max band over seeds, above the mean steps per episode.
pub fn plot_comparison(path: &Path, title: &str, series: &[Series]) -> Result<(), Error> {
    register_font();
    writable(path)?;
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (top, bottom) = root.split_vertically(520);
    let x_max = series.iter().filter_map(|s| s.bands.last()).map(|b| b.episode).max().unwrap_or(1).max(1) as f64;
    let palette = [
        RGBColor(30, 110, 200),
        RGBColor(220, 110, 20),
        RGBColor(40, 150, 60),
        RGBColor(180, 40, 140),
        RGBColor(110, 110, 110),
    ];
    let mut rates = axes(&top, title, x_max, 100.0, "success % per window").map_err(fail)?;
    for (s, &color) in series.iter().zip(palette.iter().cycle()) {
        rates
            .draw_series(std::iter::once(band_polygon(s.bands, 100.0, |b| b.success, color)))
            .map_err(|e| fail(e.to_string()))?;
        rates
            .draw_series(LineSeries::new(
                s.bands.iter().map(|b| (b.episode as f64, 100.0 * b.success.mean)),
                color.stroke_width(2),
            ))
            .map_err(|e| fail(e.to_string()))?
            .label(format!("{} (mean, min–max over seeds)", s.name))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    legend(&mut rates, SeriesLabelPosition::LowerRight).map_err(fail)?;
    let curves: Vec<_> = series.iter().zip(palette.iter().cycle()).map(|(s, &c)| (s.bands, c)).collect();
    steps_panel(&bottom, x_max, &curves).map_err(fail)?;
    root.present().map_err(|e| fail(e.to_string()))
}

/// The transfer check's map: every goal cell coloured by what the two worlds did there (both succeed,
/// only physics fails, only the grid fails, both fail), obstacles dark, the start marked. `episodes`
/// holds each goal with how it ended on the grid and in physics.
pub fn plot_transfer(
    path: &Path,
    title: &str,
    terrain: &Terrain,
    episodes: &[(Cell, Outcome, Outcome)],
) -> Result<(), Error> {
    register_font();
    writable(path)?;
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let g = &terrain.grid;
    let (w, h) = (g.width() as i32, g.height() as i32);
    let px = (900 / w.max(h)).clamp(8, 60);
    let legend_h = 150;
    let size = ((w * px + 40) as u32, (h * px + 70 + legend_h) as u32);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    root.draw(&Text::new(title.to_string(), (20, 12), ("sans-serif", 22))).map_err(|e| fail(e.to_string()))?;
    let both = RGBColor(60, 160, 80);
    let physics_only = RGBColor(210, 50, 40);
    let grid_only = RGBColor(40, 110, 210);
    let neither = RGBColor(150, 150, 150);
    let cell_rect = |x: i32, y: i32, color: RGBColor| {
        let (x0, y0) = (20 + x * px, 50 + (h - 1 - y) * px);
        Rectangle::new([(x0, y0), (x0 + px - 1, y0 + px - 1)], color.filled())
    };
    for i in 0..g.len() {
        let c = g.cell(i);
        let color = if g.is_blocked(c) { RGBColor(60, 45, 40) } else { RGBColor(235, 225, 210) };
        root.draw(&cell_rect(c.x as i32, c.y as i32, color)).map_err(|e| fail(e.to_string()))?;
    }
    for &(goal, grid, physics) in episodes {
        let color = match (grid == Success, physics == Success) {
            (true, true) => both,
            (true, false) => physics_only,
            (false, true) => grid_only,
            (false, false) => neither,
        };
        root.draw(&cell_rect(goal.x as i32, goal.y as i32, color)).map_err(|e| fail(e.to_string()))?;
    }
    let s = terrain.start;
    let (sx, sy) = (20 + s.x as i32 * px + px / 2, 50 + (h - 1 - s.y as i32) * px + px / 2);
    root.draw(&Circle::new((sx, sy), (px / 3).max(3), BLACK.filled())).map_err(|e| fail(e.to_string()))?;
    let count =
        |a: bool, b: bool| episodes.iter().filter(|(_, g, p)| (*g == Success) == a && (*p == Success) == b).count();
    let rows = [
        (both, format!("both worlds succeed ({})", count(true, true))),
        (physics_only, format!("grid succeeds, physics fails ({})", count(true, false))),
        (grid_only, format!("physics succeeds, grid fails ({})", count(false, true))),
        (neither, format!("both fail ({})", count(false, false))),
    ];
    let y0 = 60 + h * px;
    for (k, (color, label)) in rows.iter().enumerate() {
        let y = y0 + 10 + 32 * k as i32;
        root.draw(&Rectangle::new([(20, y), (42, y + 22)], color.filled())).map_err(|e| fail(e.to_string()))?;
        root.draw(&Text::new(label.clone(), (52, y + 2), ("sans-serif", 18))).map_err(|e| fail(e.to_string()))?;
    }
    root.present().map_err(|e| fail(e.to_string()))
}

/// Firm ground and the tint of blocked cells in [`plot_field`].
const GROUND: RGBColor = RGBColor(214, 160, 120);
const BLOCKED: RGBColor = RGBColor(40, 50, 120);

/// A picture of a terrain in metres: firm ground, sand patches (shaded by slip), crater interiors and rims,
/// the blocked cells of the grid, rocks (dark when they are obstacles, light when the rover drives over
/// them) and the start.
pub fn plot_field(path: &Path, title: &str, terrain: &Terrain, hazard_height: f32) -> Result<(), Error> {
    register_font();
    writable(path)?;
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let field = terrain.field();
    let [sx, sy] = field.size;
    let scale = (1000.0 / sx.max(sy)).min(30.0);
    let (w, h) = ((sx * scale).ceil() as i32, (sy * scale).ceil() as i32);
    let legend_h = 40;
    let root = BitMapBackend::new(path, ((w + 40) as u32, (h + 60 + legend_h) as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    root.draw(&Text::new(title.to_string(), (20, 10), ("sans-serif", 22))).map_err(|e| fail(e.to_string()))?;
    let px = |p: [f32; 2]| (20 + (p[0] * scale) as i32, 45 + h - (p[1] * scale) as i32);
    let poly = |v: &[[f32; 2]], c: RGBAColor| Polygon::new(v.iter().map(|&p| px(p)).collect::<Vec<_>>(), c.filled());
    root.draw(&Rectangle::new([px([0.0, sy]), px([sx, 0.0])], GROUND.filled())).map_err(|e| fail(e.to_string()))?;
    for s in &field.sand {
        let shade = RGBColor(240, 215, 150).mix(0.5 + 0.5 * s.slip as f64);
        root.draw(&poly(&s.vertices, shade)).map_err(|e| fail(e.to_string()))?;
    }
    let g = &terrain.grid;
    let cs = terrain.cell_size;
    for i in 0..g.len() {
        let c = g.cell(i);
        if g.is_blocked(c) {
            let (x0, y0) = (c.x as f32 * cs, c.y as f32 * cs);
            let rect = Rectangle::new([px([x0, y0 + cs]), px([x0 + cs, y0])], BLOCKED.mix(0.3).filled());
            root.draw(&rect).map_err(|e| fail(e.to_string()))?;
        }
    }
    for c in &field.craters {
        let centre = px(c.centre);
        let r = (c.radius * scale).max(1.0) as i32;
        let dark = RGBColor(110, 70, 50);
        match c.obstacle {
            CraterObstacle::Interior => root.draw(&Circle::new(centre, r, dark.mix(0.8).filled())),
            CraterObstacle::Rim => {
                let width = (c.rim_width * scale).max(1.0) as u32;
                root.draw(&Circle::new(centre, r - width as i32 / 2, dark.stroke_width(width)))
            }
        }
        .map_err(|e| fail(e.to_string()))?;
    }
    for rock in &field.rocks {
        let color = if rock.height >= hazard_height { RGBColor(45, 30, 25) } else { RGBColor(160, 120, 95) };
        root.draw(&poly(&rock.vertices, color.to_rgba())).map_err(|e| fail(e.to_string()))?;
    }
    let start = px(field.start.position);
    root.draw(&Circle::new(start, 6, RGBColor(30, 90, 220).filled())).map_err(|e| fail(e.to_string()))?;
    let items: [(RGBColor, &str); 5] = [
        (RGBColor(45, 30, 25), "rock (obstacle)"),
        (RGBColor(160, 120, 95), "rock (driven over)"),
        (RGBColor(110, 70, 50), "crater"),
        (RGBColor(240, 215, 150), "sand"),
        (RGBColor(30, 90, 220), "start"),
    ];
    let y = 55 + h;
    let mut x = 20;
    for (color, label) in items {
        root.draw(&Rectangle::new([(x, y), (x + 18, y + 18)], color.filled())).map_err(|e| fail(e.to_string()))?;
        root.draw(&Text::new(label, (x + 24, y), ("sans-serif", 16))).map_err(|e| fail(e.to_string()))?;
        x += 40 + 9 * label.len() as i32;
    }
    root.draw(&Rectangle::new([(x, y), (x + 18, y + 18)], GROUND.filled())).map_err(|e| fail(e.to_string()))?;
    root.draw(&Rectangle::new([(x, y), (x + 18, y + 18)], BLOCKED.mix(0.3).filled()))
        .map_err(|e| fail(e.to_string()))?;
    root.draw(&Text::new("blocked cell", (x + 24, y), ("sans-serif", 16))).map_err(|e| fail(e.to_string()))?;
    root.present().map_err(|e| fail(e.to_string()))
}
