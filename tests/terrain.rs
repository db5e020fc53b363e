//! Terrain files: the bundled maps, and the error a malformed file gets.

use marsnav::Error;
use marsnav::world::env::Task;
use marsnav::world::terrain::{Terrain, parse_ascii};
use marsnav::world::{Cell, Grid};

fn syntax_error(text: &str) -> (usize, usize, String) {
    match parse_ascii(text, "maps/bad.txt") {
        Err(Error::TerrainSyntax { path, line, column, message }) => {
            assert_eq!(path, "maps/bad.txt");
            (line, column, message)
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
}

#[test]
fn bundled_maps_match_the_shared_reference_maps() {
    for (name, w, h) in [("paper-10x10", 10, 10), ("paper-20x20", 20, 20), ("paper-20x30", 30, 20)] {
        let t = Terrain::bundled(name).unwrap();
        assert_eq!((t.grid.width(), t.grid.height()), (w, h), "{name}");
        assert_eq!(t.start, Cell::new(0, 0), "{name}: S is in the south-west corner");
        let frac = t.grid.obstacle_fraction();
        assert!((0.15..0.35).contains(&frac), "{name}: obstacle fraction {frac}");
        let shared = format!("{}/../shared/maps/grid-{}x{}.txt", env!("CARGO_MANIFEST_DIR"), h, w);
        if let Ok(text) = std::fs::read_to_string(&shared) {
            assert_eq!(parse_ascii(&text, &shared).unwrap().grid, t.grid, "{name} differs from {shared}");
        }
        let task = Task::new(t.clone()).unwrap();
        assert!(task.unreachable.is_empty(), "{name}: the reference maps have no unreachable cells");
        assert!(task.goals.iter().all(|&g| task.shortest_path(g).unwrap() <= task.step_limit));
        assert_eq!(task.step_limit, (w + h) as u32);
    }
}

#[test]
fn rows_read_north_first_and_round_trip() {
    let t = parse_ascii("; a comment\n#..\n.S.\n\n\n", "t.txt").unwrap();
    assert_eq!((t.grid.width(), t.grid.height()), (3, 2));
    assert_eq!(t.start, Cell::new(1, 0));
    assert!(t.grid.is_blocked(Cell::new(0, 1)), "the first row is the north row");
    let again = parse_ascii(&t.to_ascii(), "again").unwrap();
    assert_eq!((again.grid, again.start), (t.grid, t.start));
    assert!(parse_ascii("S.\r\n..\r\n", "crlf").is_ok());
}

#[test]
fn ragged_row_names_line_and_column() {
    let (line, column, message) = syntax_error("; map\n....\n.S.\n....\n");
    assert_eq!((line, column), (3, 4));
    assert!(message.contains("ragged row") && message.contains("expected 4"), "{message}");
}

#[test]
fn unknown_character_names_line_and_column() {
    let (line, column, message) = syntax_error("S..\n.x.\n");
    assert_eq!((line, column), (2, 2));
    assert!(message.contains("'x'") && message.contains("'.'") && message.contains("'#'"), "{message}");
}

#[test]
fn missing_and_second_start() {
    let (_, _, message) = syntax_error("...\n.#.\n");
    assert!(message.contains("no start"), "{message}");
    let (line, column, message) = syntax_error("S..\n..S\n");
    assert_eq!((line, column), (2, 3));
    assert!(message.contains("second start") && message.contains("line 1, column 1"), "{message}");
}

#[test]
fn empty_file() {
    for text in ["", "; only a comment\n", "\n\n"] {
        let (line, _, message) = syntax_error(text);
        assert_eq!(line, 1);
        assert!(message.contains("empty terrain"), "{message}");
    }
}

#[test]
fn start_on_an_obstacle_or_off_the_map() {
    let grid = Grid::new(2, 2, vec![true, false, false, false]);
    let err = Terrain::new("t", grid.clone(), Cell::new(0, 0)).unwrap_err().to_string();
    assert!(err.contains("start (0, 0) is on an obstacle"), "{err}");
    let err = Terrain::new("t", grid, Cell::new(5, 0)).unwrap_err().to_string();
    assert!(err.contains("outside the map"), "{err}");
}

#[test]
fn unreachable_cells_are_reported_and_not_goals() {
    // The north-east cell is walled off.
    let t = parse_ascii("..#.\n...#\nS...\n", "walled").unwrap();
    let task = Task::new(t).unwrap();
    assert_eq!(task.unreachable, vec![Cell::new(3, 2)]);
    assert!(!task.goals.contains(&Cell::new(3, 2)));
    assert!(!task.goals.contains(&Cell::new(0, 0)), "the start is not a goal");
    assert_eq!(task.goals.len(), 8);
    let boxed = parse_ascii("S#\n#.\n", "boxed").unwrap();
    assert!(Task::new(boxed).unwrap_err().to_string().contains("goal set is empty"));
}

#[test]
fn files_and_names_resolve() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mine.txt");
    std::fs::write(&path, "S.\n..\n").unwrap();
    assert_eq!(Terrain::resolve(path.to_str().unwrap(), &Default::default()).unwrap().name, "mine");
    assert_eq!(Terrain::resolve("paper-20x30", &Default::default()).unwrap().grid.width(), 30);
    let err = Terrain::resolve("nowhere.txt", &Default::default()).unwrap_err().to_string();
    assert!(err.contains("nowhere.txt") && err.contains("paper-10x10"), "{err}");
    std::fs::write(&path, "S.\n.?\n").unwrap();
    let err = Terrain::from_file(&path, &Default::default()).unwrap_err().to_string();
    assert!(err.starts_with(&format!("{}:2:2:", path.display())), "{err}");
}
