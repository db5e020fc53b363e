//! The ASCII grid format: one map row a line, north row first; `.` a free cell, `#` an obstacle, `S` the
//! start (exactly one, a free cell); lines starting with `;` are comments; trailing blank lines are
//! ignored. Every row must have the same length.

use super::map::Terrain;
use crate::error::Error;
use crate::world::{Cell, Grid};

/// Parses `text`; `source` names the file in errors (`FILE:LINE:COLUMN: what was expected`).
pub fn parse_ascii(text: &str, source: &str) -> Result<Terrain, Error> {
    let err = |line: usize, column: usize, message: String| Error::TerrainSyntax {
        path: source.to_string(),
        line,
        column,
        message,
    };
    // (1-based line number, row text) of the map rows, north first.
    let mut rows: Vec<(usize, &str)> = Vec::new();
    let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    let last_content = lines.iter().rposition(|l| !l.trim().is_empty()).map_or(0, |i| i + 1);
    for (i, line) in lines[..last_content].iter().enumerate() {
        if line.starts_with(';') {
            continue;
        }
        rows.push((i + 1, line));
    }
    let Some(&(first_line, first)) = rows.first() else {
        return Err(err(1, 1, "empty terrain: expected rows of '.', '#' and one 'S'".into()));
    };
    let width = first.chars().count();
    if width == 0 {
        return Err(err(first_line, 1, "empty row: expected '.', '#' or 'S'".into()));
    }
    if width > u16::MAX as usize || rows.len() > u16::MAX as usize {
        return Err(err(first_line, 1, format!("map too large: at most {} cells a side", u16::MAX)));
    }
    let height = rows.len();
    let mut blocked = vec![false; width * height];
    let mut start: Option<(Cell, usize, usize)> = None;
    for (r, &(line_no, row)) in rows.iter().enumerate() {
        let len = row.chars().count();
        if len != width {
            let column = len.min(width) + 1;
            return Err(err(
                line_no,
                column,
                format!("ragged row: {len} cells, expected {width} like line {first_line}"),
            ));
        }
        let y = (height - 1 - r) as u16;
        for (x, ch) in row.chars().enumerate() {
            let cell = Cell::new(x as u16, y);
            match ch {
                '.' => {}
                '#' => blocked[y as usize * width + x] = true,
                'S' => {
                    if let Some((_, l, c)) = start {
                        return Err(err(
                            line_no,
                            x + 1,
                            format!("second start 'S': the first is at line {l}, column {c}"),
                        ));
                    }
                    start = Some((cell, line_no, x + 1));
                }
                other => {
                    return Err(err(
                        line_no,
                        x + 1,
                        format!("unknown character {other:?}: expected '.' (free), '#' (obstacle) or 'S' (start)"),
                    ));
                }
            }
        }
    }
    let Some((start, _, _)) = start else {
        return Err(err(first_line, 1, "no start: expected one 'S' in the map".into()));
    };
    let name =
        std::path::Path::new(source).file_stem().map_or(source.to_string(), |s| s.to_string_lossy().into_owned());
    Terrain::new(name, Grid::new(width as u16, height as u16, blocked), start)
}

/// Writes `t` in the ASCII grid format.
pub fn write_ascii(t: &Terrain) -> String {
    let g = &t.grid;
    let mut out = String::with_capacity((g.width() as usize + 1) * g.height() as usize + 64);
    out.push_str(&format!("; {} ({}x{} cells of {} m)\n", t.name, g.width(), g.height(), t.cell_size));
    for y in (0..g.height()).rev() {
        for x in 0..g.width() {
            let c = Cell::new(x, y);
            out.push(if c == t.start {
                'S'
            } else if g.is_blocked(c) {
                '#'
            } else {
                '.'
            });
        }
        out.push('\n');
    }
    out
}

impl Terrain {
    /// The terrain in the ASCII grid format (north row first), as [`parse_ascii`] reads it.
    pub fn to_ascii(&self) -> String {
        write_ascii(self)
    }
}
