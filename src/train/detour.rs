//! Evaluation episodes by the way round: how many moves the shortest path takes beyond the straight way
//! (the Manhattan distance from the start to the goal, what it would be with no obstacle).
//!
//! Success pooled over a field set mixes goals that lie in the open with goals behind a crater rim or a
//! dead end. The bands split them by the way round's length beside the local window (9×9 cells by
//! default): none; one the window can hold (an obstacle up to about 8 cells across); and one longer than
//! the window shows, where a policy that reads only its window has to remember or plan. A 4-connected
//! detour is always even, so the bands leave no gap.

use serde::{Deserialize, Serialize};

use super::eval::{EpisodeResult, EvalStats};

/// A band of detours: episodes whose shortest path is `min..=max` moves longer than the straight way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DetourBand {
    /// Its name in tables and JSON.
    pub name: &'static str,
    /// Fewest extra moves.
    pub min: u32,
    /// Most extra moves (`u32::MAX`: no bound).
    pub max: u32,
}

impl DetourBand {
    /// Whether `episode`'s way round falls in this band. An episode without its straight way (0: a goal
    /// is never the start, so 0 is a result written before the way was recorded) falls in none, rather
    /// than counting its whole path as a way round.
    pub fn holds(&self, episode: &EpisodeResult) -> bool {
        episode.straight > 0 && (self.min..=self.max).contains(&episode.detour())
    }
}

/// The bands, every recorded detour in exactly one.
pub const DETOUR_BANDS: [DetourBand; 3] = [
    DetourBand { name: "none", min: 0, max: 0 },
    DetourBand { name: "2-8", min: 1, max: 8 },
    DetourBand { name: "10+", min: 9, max: u32::MAX },
];

/// The figures of the episodes of one band.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetourStats {
    /// The band's name ([`DetourBand::name`]).
    pub band: String,
    /// Its episodes' figures.
    #[serde(flatten)]
    pub stats: EvalStats,
}

/// `episodes`' figures per band of [`DETOUR_BANDS`], the empty bands left out.
pub fn by_detour(episodes: &[EpisodeResult]) -> Vec<DetourStats> {
    DETOUR_BANDS
        .iter()
        .filter_map(|band| {
            let of: Vec<EpisodeResult> = episodes.iter().filter(|e| band.holds(e)).copied().collect();
            (!of.is_empty()).then(|| DetourStats { band: band.name.to_string(), stats: EvalStats::of(&of) })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;
    use crate::world::env::Outcome;

    fn episode(straight: u32, shortest: u32, outcome: Outcome) -> EpisodeResult {
        EpisodeResult {
            goal: Cell::new(0, 0),
            outcome,
            steps: shortest,
            shortest,
            straight,
            subgoals: Default::default(),
        }
    }

    #[test]
    fn every_detour_falls_in_exactly_one_band() {
        for detour in 0..40 {
            let e = episode(10, 10 + detour, Outcome::Success);
            assert_eq!(DETOUR_BANDS.iter().filter(|b| b.holds(&e)).count(), 1, "detour {detour}");
        }
        assert!(DETOUR_BANDS[0].holds(&episode(7, 7, Outcome::Success)));
        assert!(DETOUR_BANDS[1].holds(&episode(7, 15, Outcome::Success)));
        assert!(DETOUR_BANDS[2].holds(&episode(7, 17, Outcome::Success)));
    }

    #[test]
    fn a_result_without_its_straight_way_falls_in_no_band() {
        let old = episode(0, 14, Outcome::Success);
        assert!(DETOUR_BANDS.iter().all(|b| !b.holds(&old)));
        let bands = by_detour(&[old, episode(14, 14, Outcome::Success)]);
        assert_eq!(bands.iter().map(|b| (b.band.as_str(), b.stats.goals)).collect::<Vec<_>>(), [("none", 1)]);
    }

    #[test]
    fn an_evaluation_records_the_straight_way_from_the_start() {
        // On the paper's 20×30 map the goal (10, 0) lies behind a wall five cells high beside the start
        // (0, 0): 10 moves straight, 18 round.
        let terrain = crate::world::terrain::Terrain::bundled("paper-20x30").unwrap();
        let mut env = crate::world::env::GridEnv::new(terrain, 0).unwrap();
        let mut astar = crate::agent::planner::Planner::Astar.policy();
        let goals = [Cell::new(10, 0), Cell::new(3, 0)];
        let report = super::super::eval::evaluate(&mut env, astar.as_mut(), Some(&goals)).unwrap();
        let ways: Vec<(u32, u32, u32)> = report.episodes.iter().map(|e| (e.straight, e.shortest, e.detour())).collect();
        assert_eq!(ways, [(10, 18, 8), (3, 3, 0)]);
        let bands = by_detour(&report.episodes);
        assert_eq!(
            bands.iter().map(|b| (b.band.as_str(), b.stats.goals)).collect::<Vec<_>>(),
            [("none", 1), ("2-8", 1)]
        );
    }

    #[test]
    fn bands_split_the_figures_and_leave_out_the_empty_ones() {
        let episodes = [
            episode(5, 5, Outcome::Success),
            episode(5, 5, Outcome::Timeout),
            episode(4, 20, Outcome::Timeout),
            episode(4, 30, Outcome::Success),
        ];
        let bands = by_detour(&episodes);
        let names: Vec<&str> = bands.iter().map(|b| b.band.as_str()).collect();
        assert_eq!(names, ["none", "10+"]);
        assert_eq!((bands[0].stats.goals, bands[0].stats.success_rate), (2, 0.5));
        assert_eq!((bands[1].stats.goals, bands[1].stats.success_rate, bands[1].stats.timeout_rate), (2, 0.5, 0.5));
        let json = serde_json::to_value(&bands[1]).unwrap();
        assert_eq!(json["band"], "10+");
        assert_eq!(json["goals"], 2, "the figures sit beside the band's name: {json}");
    }
}
