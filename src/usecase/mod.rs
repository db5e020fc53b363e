//! What a user asks marsnav to do, as library calls: a training run as the command line asks for it
//! ([`TrainRequest`]) and into its folder ([`train_to_dir`],
//! [`resume_dir`]), several seeds of it ([`train_seeds`]), the evaluation of a saved policy
//! ([`eval_policy`]), the grid-to-physics [`transfer`] check, the paper's tables again ([`reproduce`]),
//! a recording of a policy's episodes (`record_policy`), and run folders read back ([`read_run`]). Each composes the layers below and writes
//! its results with [`output`](crate::output).

mod eval;
mod fields;
mod folder;
mod held_out;
#[cfg(feature = "rerun")]
mod record;
mod report;
mod reproduce;
mod request;
mod run;
mod seeds;
mod suite;
mod suites;
mod transfer;

pub use crate::world::env::{MAX_EPISODES, draw_goals};
pub use eval::{
    Agent, EvalSpec, EvalSummary, FieldEval, FieldSetSpec, FieldSetSummary, eval_fields, eval_policy, policy_terrain,
};
pub use fields::{FieldSet, SPEC_SEPARATOR, expand_specs, field_set, is_pool_file, read_pool_file};
pub use folder::{
    FolderKind, Found, MARKER, check as check_folder, check_report_dir, claim as claim_folder,
    inspect as inspect_folder,
};
pub use held_out::{TrainingFields, trained_on_note};
#[cfg(feature = "rerun")]
pub use record::{RecordSpec, record_planner, record_policy};
pub use report::read_run;
pub use reproduce::{PaperFigures, PaperTable, ReproduceSpec, Reproduction, Row, RowRuns, reproduce, tabulate};
pub use request::TrainRequest;
pub use run::{
    ResumePoint, RunSpec, check_run, default_out_dir, grid_env, make_env, read_terrain, resume_dir, resume_point, slug,
    train_to_dir, trained_on, write_terrain,
};
pub use seeds::{
    ObserverFactory, SeedRun, SeedsRun, aggregate_runs, aggregate_seeds, continue_run, resume_seeds, seed_specs,
    seeds_of, train_jobs, train_seeds,
};
pub use suite::{SuiteReport, SuiteRow, SuiteSpec, run_suite};
pub use suites::{SUITES, Suite, SuiteSet, suite};
#[cfg(feature = "rerun")]
pub use transfer::record_disagreements;
pub use transfer::{
    Goals, TransferEpisode, TransferReport, TransferSetReport, TransferSpec, transfer, transfer_fields,
    transfer_set_table, transfer_table, write_transfer, write_transfer_set,
};
