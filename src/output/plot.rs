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
    let evals: Vec<(u64, Band)> = evals.iter().map(|(e, s)| (*e, Band::of([s.success_rate]))).collect();
    plot(path, title, &super::aggregate_windows(&[windows]), &evals, " (training)")
}

/// Plots the curve of several seeds: the mean of every rate with a shaded min–max band, the greedy
/// evaluations' success (mean over seeds, with a bar from the lowest to the highest seed), above the
/// mean steps per window with its band.
pub fn plot_bands(path: &Path, title: &str, bands: &[WindowBand], evals: &[(u64, Band)]) -> Result<(), Error> {
    plot(path, title, bands, evals, ": mean, min–max over seeds")
}

/// The drawing area every plot draws on: an RGB buffer in memory.
type Canvas<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws a picture of `size` pixels with `draw` into memory, then writes it to `path` as PNG, whole or
/// not at all ([`crate::durable::write`]): a plot that fails leaves whatever was at `path` as it was.
fn render(path: &Path, size: (u32, u32), draw: impl FnOnce(&Canvas) -> Result<(), Error>) -> Result<(), Error> {
    register_font();
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        draw(&root)?;
        root.present().map_err(|e| Error::Report { path: path.into(), reason: e.to_string() })?;
    }
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, size.0, size.1);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let fail = |e: png::EncodingError| Error::Report { path: path.into(), reason: e.to_string() };
        let mut writer = encoder.write_header().map_err(fail)?;
        writer.write_image_data(&rgb).map_err(fail)?;
        writer.finish().map_err(fail)?;
    }
    crate::durable::write(path, &png)
}

/// One entry of a legend panel: its label and how its series is drawn.
enum Mark {
    Line(RGBColor),
    Dashed(RGBColor),
    Dot(RGBColor),
}

/// A legend in a panel of its own beside the chart, so that it never covers the data.
fn legend_panel(area: &Canvas, entries: &[(String, Mark)], fail: impl Fn(String) -> Error) -> Result<(), Error> {
    let (w, _) = area.dim_in_pixel();
    let h = 14 + 26 * entries.len() as i32;
    let frame = Rectangle::new([(6, 40), (w as i32 - 8, 40 + h)], BLACK.stroke_width(1));
    area.draw(&frame).map_err(|e| fail(e.to_string()))?;
    for (k, (label, mark)) in entries.iter().enumerate() {
        let y = 54 + 26 * k as i32;
        let drawn = match *mark {
            Mark::Line(c) => area.draw(&PathElement::new(vec![(16, y + 8), (40, y + 8)], c.stroke_width(3))),
            Mark::Dashed(c) => area
                .draw(&PathElement::new(vec![(16, y + 8), (24, y + 8)], c.stroke_width(3)))
                .and_then(|_| area.draw(&PathElement::new(vec![(30, y + 8), (40, y + 8)], c.stroke_width(3)))),
            Mark::Dot(c) => area.draw(&Circle::new((28, y + 8), 5, c.filled())),
        };
        drawn.map_err(|e| fail(e.to_string()))?;
        area.draw(&Text::new(label.clone(), (48, y), ("sans-serif", 15))).map_err(|e| fail(e.to_string()))?;
    }
    Ok(())
}

/// Width of the panel that holds a chart's legend, right of the chart.
const LEGEND_W: u32 = 300;

/// Rates per window (with their bands, and the evaluations as points with their spread over seeds)
/// above the mean steps per window; the legend in a panel of its own.
fn plot(path: &Path, title: &str, bands: &[WindowBand], evals: &[(u64, Band)], label: &str) -> Result<(), Error> {
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    render(path, (1100 + LEGEND_W, 800), |root| {
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let (charts, side) = root.split_horizontally(1100);
        let (top, bottom) = charts.split_vertically(520);
        let x_max = bands.last().map_or(1, |b| b.episode).max(evals.last().map_or(1, |e| e.0)).max(1) as f64;
        let mut rates = axes(&top, title, x_max, 100.0, "% of episodes per window").map_err(fail)?;
        let mut entries = Vec::new();
        let series: [(&str, RGBColor, BandOf); 3] = [
            ("success", RGBColor(30, 140, 60), |b| b.success),
            ("collision", RGBColor(200, 40, 40), |b| b.collision),
            ("timeout", RGBColor(230, 150, 20), |b| b.timeout),
        ];
        for (name, color, get) in series {
            rates
                .draw_series(std::iter::once(band_polygon(bands, 100.0, get, color)))
                .map_err(|e| fail(e.to_string()))?;
            let line = bands.iter().map(|b| (b.episode as f64, 100.0 * get(b).mean));
            rates.draw_series(LineSeries::new(line, color.stroke_width(2))).map_err(|e| fail(e.to_string()))?;
            entries.push((format!("{name}{label}"), Mark::Line(color)));
        }
        if !bands.is_empty() && bands.iter().all(|b| !b.subgoal.mean.is_nan()) {
            // The hierarchies' share of level 1's subgoals reached, dashed: a rate of subgoals, not of episodes.
            let purple = RGBColor(140, 60, 170);
            let points = bands.iter().map(|b| (b.episode as f64, 100.0 * b.subgoal.mean));
            rates
                .draw_series(DashedLineSeries::new(points, 6, 4, purple.stroke_width(2)))
                .map_err(|e| fail(e.to_string()))?;
            entries.push((format!("subgoals reached{label}"), Mark::Dashed(purple)));
        }
        if !evals.is_empty() {
            let blue = RGBColor(40, 80, 200);
            let bars = evals.iter().filter(|(_, b)| b.max > b.min).map(|(e, b)| {
                PathElement::new(vec![(*e as f64, 100.0 * b.min), (*e as f64, 100.0 * b.max)], blue.stroke_width(2))
            });
            rates.draw_series(bars).map_err(|e| fail(e.to_string()))?;
            let dots = evals.iter().map(|(e, b)| Circle::new((*e as f64, 100.0 * b.mean), 4, blue.filled()));
            rates.draw_series(dots).map_err(|e| fail(e.to_string()))?;
            let spread = if evals.iter().any(|(_, b)| b.max > b.min) { ", min–max over seeds" } else { "" };
            entries.push((format!("greedy eval success{spread}"), Mark::Dot(blue)));
        }
        legend_panel(&side, &entries, fail)?;
        steps_panel(&bottom, x_max, &[(bands, BLACK)]).map_err(fail)
    })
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
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    render(path, (1100 + LEGEND_W, 800), |root| {
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        let (charts, side) = root.split_horizontally(1100);
        let (top, bottom) = charts.split_vertically(520);
        let x_max = series.iter().filter_map(|s| s.bands.last()).map(|b| b.episode).max().unwrap_or(1).max(1) as f64;
        let palette = [
            RGBColor(30, 110, 200),
            RGBColor(220, 110, 20),
            RGBColor(40, 150, 60),
            RGBColor(180, 40, 140),
            RGBColor(110, 110, 110),
        ];
        let mut rates = axes(&top, title, x_max, 100.0, "success % per window").map_err(fail)?;
        let mut entries = Vec::new();
        for (s, &color) in series.iter().zip(palette.iter().cycle()) {
            rates
                .draw_series(std::iter::once(band_polygon(s.bands, 100.0, |b| b.success, color)))
                .map_err(|e| fail(e.to_string()))?;
            let line = s.bands.iter().map(|b| (b.episode as f64, 100.0 * b.success.mean));
            rates.draw_series(LineSeries::new(line, color.stroke_width(2))).map_err(|e| fail(e.to_string()))?;
            entries.push((format!("{} (mean, min–max over seeds)", s.name), Mark::Line(color)));
        }
        legend_panel(&side, &entries, fail)?;
        let curves: Vec<_> = series.iter().zip(palette.iter().cycle()).map(|(s, &c)| (s.bands, c)).collect();
        steps_panel(&bottom, x_max, &curves).map_err(fail)
    })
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
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let g = &terrain.grid;
    let (w, h) = (g.width() as i32, g.height() as i32);
    let px = (900 / w.max(h)).clamp(8, 60);
    let legend_h = 150;
    let size = ((w * px + 40) as u32, (h * px + 70 + legend_h) as u32);
    render(path, size, |root| {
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
        Ok(())
    })
}

/// Firm ground and the tint of blocked cells in [`plot_field`].
const GROUND: RGBColor = RGBColor(214, 160, 120);
const BLOCKED: RGBColor = RGBColor(40, 50, 120);

/// A picture of a terrain in metres: firm ground, sand patches (shaded by slip), crater interiors and rims,
/// the blocked cells of the grid, rocks (dark when they are obstacles, light when the rover drives over
/// them) and the start.
pub fn plot_field(path: &Path, title: &str, terrain: &Terrain, hazard_height: f32) -> Result<(), Error> {
    let fail = |e: String| Error::Report { path: path.into(), reason: e };
    let field = terrain.field();
    let [sx, sy] = field.size;
    let scale = (1000.0 / sx.max(sy)).min(30.0);
    let (w, h) = ((sx * scale).ceil() as i32, (sy * scale).ceil() as i32);
    let legend_h = 40;
    render(path, ((w + 40) as u32, (h + 60 + legend_h) as u32), |root| {
        root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
        root.draw(&Text::new(title.to_string(), (20, 10), ("sans-serif", 22))).map_err(|e| fail(e.to_string()))?;
        let px = |p: [f32; 2]| (20 + (p[0] * scale) as i32, 45 + h - (p[1] * scale) as i32);
        let poly =
            |v: &[[f32; 2]], c: RGBAColor| Polygon::new(v.iter().map(|&p| px(p)).collect::<Vec<_>>(), c.filled());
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
        scale_bar(root, (20, 45 + h), scale, sx, fail)
    })
}

/// A scale bar under the field's lower-left corner at `at` (pixels): a round length in metres about a
/// fifth of the field's width `width_m`, drawn at `scale` pixels per metre.
fn scale_bar(
    root: &Canvas,
    at: (i32, i32),
    scale: f32,
    width_m: f32,
    fail: impl Fn(String) -> Error,
) -> Result<(), Error> {
    let target = (width_m / 5.0).max(1.0);
    let step = 10f32.powf(target.log10().floor());
    let metres = [1.0, 2.0, 5.0, 10.0].iter().map(|k| k * step).filter(|&m| m <= target).fold(step, f32::max);
    let len = (metres * scale).round() as i32;
    let (x, y) = (at.0 + 4, at.1 - 14);
    let white = WHITE.mix(0.85).filled();
    root.draw(&Rectangle::new([(x - 4, y - 20), (x + len + 8, y + 8)], white)).map_err(|e| fail(e.to_string()))?;
    root.draw(&PathElement::new(vec![(x, y), (x + len, y)], BLACK.stroke_width(3))).map_err(|e| fail(e.to_string()))?;
    for tick in [x, x + len] {
        root.draw(&PathElement::new(vec![(tick, y - 5), (tick, y + 5)], BLACK.stroke_width(2)))
            .map_err(|e| fail(e.to_string()))?;
    }
    let label = format!("{metres:.0} m");
    root.draw(&Text::new(label, (x, y - 19), ("sans-serif", 14))).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The picture at `path`: width, height and RGB bytes.
    fn pixels(path: &Path) -> (u32, u32, Vec<u8>) {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    fn count(rgb: &[u8], [r, g, b]: [u8; 3], x: std::ops::Range<u32>, width: u32) -> usize {
        rgb.chunks(3).enumerate().filter(|(i, p)| x.contains(&(*i as u32 % width)) && p == &[r, g, b]).count()
    }

    #[test]
    fn the_curve_keeps_its_legend_beside_the_charts_and_marks_the_evaluations_over_seeds() {
        let d = tempfile::tempdir().unwrap();
        let w =
            |episode, s| WindowStats { subgoal_rate: f64::NAN, ..super::super::curve::test_window(episode, 100, s) };
        let curves = [vec![w(100, 0.2), w(200, 0.5)], vec![w(100, 0.4), w(200, 0.7)]];
        let bands = super::super::aggregate_windows(&[&curves[0], &curves[1]]);
        let evals = [(100, Band::of([0.3, 0.5])), (200, Band::of([0.6, 0.9]))];
        let path = d.path().join("curve.png");
        plot_bands(&path, "two seeds", &bands, &evals).unwrap();
        let (width, height, rgb) = pixels(&path);
        assert_eq!((width, height), (1100 + LEGEND_W, 800));
        let blue = [40, 80, 200];
        // The evaluations' dots and bars inside the charts, and their legend entry beside them.
        assert!(count(&rgb, blue, 0..1100, width) > 60, "evaluation marks in the chart");
        assert!(count(&rgb, blue, 1100..width, width) > 20, "and in the legend panel");
        // No line of the legend is drawn over the charts: the panel holds every entry's sample.
        let green = [30, 140, 60];
        assert!(count(&rgb, green, 1100..width, width) > 20);
        // One seed: the dots without a bar.
        let one = d.path().join("one.png");
        plot_curve(&one, "one seed", &curves[0], &[(100, EvalStats { success_rate: 0.5, ..Default::default() })])
            .unwrap();
        let (width, _, rgb) = pixels(&one);
        assert!(count(&rgb, blue, 0..1100, width) > 20);
    }

    #[test]
    fn a_field_picture_has_a_scale_bar_and_a_failed_plot_leaves_the_file_whole() {
        let d = tempfile::tempdir().unwrap();
        let terrain = Terrain::bundled("paper-10x10").unwrap();
        let path = d.path().join("field.png");
        plot_field(&path, "paper-10x10", &terrain, 0.35).unwrap();
        let (width, height, rgb) = pixels(&path);
        // 30 m wide at 30 px/m: a 5 m bar, 150 px of black in the row it is drawn on.
        let row = |y: u32| (0..width).filter(|&x| rgb[((y * width + x) * 3) as usize..][..3] == [0, 0, 0]).count();
        let longest = (0..height).map(row).max().unwrap_or(0);
        assert!((148..=156).contains(&longest), "a 150 px scale bar: {longest}");
        // A plot that cannot be drawn leaves what was at its path.
        std::fs::write(&path, "before").unwrap();
        let fail = render(&path, (10, 10), |_| Err(Error::Config("no".into())));
        assert!(fail.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "before");
    }
}
