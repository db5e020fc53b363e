//! The `marsnav` command line: argument parsing, progress display and printing over the library calls
//! of [`marsnav::usecase`] and [`marsnav::output`]. Nothing here decides anything the library could.

#[macro_use]
mod print;
mod app;
mod args;
mod commands;
mod progress;
mod settings;
mod train;

pub use app::main;
