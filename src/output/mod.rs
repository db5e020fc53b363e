//! Results as files and pictures: `summary.json` and the tables people read, the per-window `curve.csv`
//! and `eval.csv`, the multi-seed bands, the plots, and the recordings for the Rerun viewer. These are
//! the formats; the [use cases](crate::usecase) decide what goes where.

mod claim;
mod curve;
mod file;
mod plot;
#[cfg(feature = "rerun")]
pub mod recording;
mod runs;
mod seeds;
mod summary;

pub use claim::{FileKind, claim_file};
pub use curve::{curve_csv, eval_csv, parse_curve_csv, parse_eval_csv};
pub use file::{write_json, write_text};
pub use plot::{Series, plot_bands, plot_comparison, plot_curve, plot_field, plot_transfer};
pub use runs::{RunRow, runs_markdown, runs_table};
pub use seeds::{Band, SeedsSummary, WindowBand, aggregate_windows, band_csv, seeds_table};
pub use summary::{
    BestEval, FieldMet, Summary, TrainFigures, TrainedOn, agreement_figures, detour_figures, eval_figures, eval_table,
    machine, run_header, summary_table, teacher_moves_note,
};
