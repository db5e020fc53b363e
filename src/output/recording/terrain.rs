//! The terrain as static entities: boundary, rocks, craters, sand, blocked cells and the start.

use re_sdk::{RecordingStream, RecordingStreamError};
use re_sdk_types::archetypes::{Boxes2D, LineStrips2D, Points2D, Transform3D};
use re_sdk_types::components::Color;

use crate::error::Error;
use crate::world::Cell;
use crate::world::terrain::{CraterObstacle, Terrain};

/// A closed polygon as a line strip.
pub(super) fn closed(points: &[[f32; 2]]) -> Vec<[f32; 2]> {
    let mut v = points.to_vec();
    if let Some(&first) = points.first() {
        v.push(first);
    }
    v
}

fn circle(centre: [f32; 2], r: f32) -> Vec<[f32; 2]> {
    (0..=48)
        .map(|k| k as f32 * std::f32::consts::TAU / 48.0)
        .map(|a| [centre[0] + r * a.cos(), centre[1] + r * a.sin()])
        .collect()
}

/// Logs `terrain` as static entities under `world/terrain`; `hazard_height` separates obstacle rocks.
pub fn log_terrain(rec: &RecordingStream, terrain: &Terrain, hazard_height: f32) -> Result<(), Error> {
    let e = |e: RecordingStreamError| Error::Report { path: "recording".into(), reason: e.to_string() };
    let field = terrain.field();
    let [sx, sy] = field.size;
    rec.log_static("world", &Transform3D::from_scale([1.0, -1.0, 1.0])).map_err(e)?;
    rec.log_static(
        "world/terrain/boundary",
        &LineStrips2D::new([closed(&[[0.0, 0.0], [sx, 0.0], [sx, sy], [0.0, sy]])])
            .with_colors([Color::from_rgb(120, 120, 120)])
            .with_radii([0.08]),
    )
    .map_err(e)?;
    let (high, low): (Vec<_>, Vec<_>) = field.rocks.iter().partition(|r| r.height >= hazard_height);
    for (path, rocks, color) in [
        ("world/terrain/rocks/obstacle", high, Color::from_rgb(70, 45, 35)),
        ("world/terrain/rocks/low", low, Color::from_rgb(175, 140, 115)),
    ] {
        if !rocks.is_empty() {
            let strips: Vec<Vec<[f32; 2]>> = rocks.iter().map(|r| closed(&r.vertices)).collect();
            rec.log_static(path, &LineStrips2D::new(strips).with_colors([color]).with_radii([0.1])).map_err(e)?;
        }
    }
    if !field.craters.is_empty() {
        let mut strips = Vec::new();
        for c in &field.craters {
            strips.push(circle(c.centre, c.radius));
            if c.obstacle == CraterObstacle::Rim {
                strips.push(circle(c.centre, c.radius - c.rim_width));
            }
        }
        rec.log_static(
            "world/terrain/craters",
            &LineStrips2D::new(strips).with_colors([Color::from_rgb(120, 75, 50)]).with_radii([0.1]),
        )
        .map_err(e)?;
    }
    if !field.sand.is_empty() {
        let strips: Vec<Vec<[f32; 2]>> = field.sand.iter().map(|s| closed(&s.vertices)).collect();
        let labels: Vec<String> = field.sand.iter().map(|s| format!("sand, slip {:.2}", s.slip)).collect();
        rec.log_static(
            "world/terrain/sand",
            &LineStrips2D::new(strips)
                .with_colors([Color::from_rgb(225, 190, 90)])
                .with_radii([0.1])
                .with_labels(labels),
        )
        .map_err(e)?;
    }
    let g = &terrain.grid;
    let s = terrain.cell_size;
    let blocked: Vec<Cell> = (0..g.len()).map(|i| g.cell(i)).filter(|&c| g.is_blocked(c)).collect();
    if !blocked.is_empty() {
        let mins: Vec<[f32; 2]> = blocked.iter().map(|c| [c.x as f32 * s, c.y as f32 * s]).collect();
        rec.log_static(
            "world/terrain/blocked",
            &Boxes2D::from_mins_and_sizes(mins, vec![[s, s]; blocked.len()])
                .with_colors([Color::from_unmultiplied_rgba(60, 60, 140, 160)])
                .with_radii([0.05]),
        )
        .map_err(e)?;
    }
    rec.log_static(
        "world/terrain/start",
        &Points2D::new([field.start.position])
            .with_colors([Color::from_rgb(30, 90, 220)])
            .with_radii([0.6])
            .with_labels(["start"]),
    )
    .map_err(e)?;
    Ok(())
}
