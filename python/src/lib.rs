//! `marsnav._native`: the marsnav worlds, trainer and policies for Python.
//!
//! The Python package (`python/marsnav/`) wraps these cores in Gymnasium environments; every error of
//! the library reaches Python as a `ValueError` carrying the library's message.
//!
//! - [`world::WorldCore`]: the grid world or the physics world behind the grid's contract (discrete
//!   moves), the observation split into its goal-free part and the two goals, as goal-conditioned
//!   learners take it.
//! - [`continuous::ContinuousCore`]: the continuous-control world (speed and turn rate).
//! - [`vector::VectorCore`]: many grid worlds stepped in one call, the GIL released.
//! - [`policy::PolicyCore`]: a saved policy, acting greedily, its weights as arrays.
//! - [`run`]: training into a run folder and tabulating run folders, as the command line does.

pub mod continuous;
pub mod policy;
mod replay;
pub mod run;
pub mod vector;
pub mod world;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A library error as Python's `ValueError`, with the library's message.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<world::WorldCore>()?;
    m.add_class::<continuous::ContinuousCore>()?;
    m.add_class::<vector::VectorCore>()?;
    m.add_class::<policy::PolicyCore>()?;
    m.add_function(wrap_pyfunction!(world::sparse_rewards, m)?)?;
    m.add_function(wrap_pyfunction!(world::eval_goals, m)?)?;
    m.add_function(wrap_pyfunction!(continuous::continuous_rewards, m)?)?;
    m.add_function(wrap_pyfunction!(run::train, m)?)?;
    m.add_function(wrap_pyfunction!(run::continue_training, m)?)?;
    m.add_function(wrap_pyfunction!(run::resume, m)?)?;
    m.add_function(wrap_pyfunction!(run::tabulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::bundled_terrains, m)?)?;
    Ok(())
}
