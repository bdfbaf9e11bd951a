//! `proxemic._proxemic`: the native half of the Python package `proxemic`.
//!
//! Worlds (`world`), simulations stepped from Python with Python controllers (`sim`),
//! recorded runs (`run`) and their pictures drawn afterwards (`replay`), the Gymnasium
//! environment's Rust core (`env`) and its human-mode window (`show`), and benchmark suites
//! with Python controllers (`bench`). The pure
//! Python half (`python/proxemic/`) wraps these in Python habits: result objects, numpy
//! structured traces, the Gymnasium classes. `docs/python.md` documents the API.

mod bench;
mod env;
mod render;
mod replay;
mod run;
mod show;
mod sim;
mod vec_env;
mod world;

use pyo3::prelude::*;

/// The shipped worlds, embedded at build time.
mod shipped {
    include!(concat!(env!("OUT_DIR"), "/worlds.rs"));
}

/// The module `proxemic._proxemic`.
#[pymodule]
fn _proxemic(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("WorldError", m.py().get_type::<world::WorldError>())?;
    m.add_class::<world::PyWorld>()?;
    m.add_function(wrap_pyfunction!(world::load_world, m)?)?;
    m.add_function(wrap_pyfunction!(world::shipped_world, m)?)?;
    m.add_function(wrap_pyfunction!(world::worlds, m)?)?;
    m.add_function(wrap_pyfunction!(world::_world_from_pickle, m)?)?;
    m.add_class::<sim::PySim>()?;
    m.add_class::<sim::PyObservation>()?;
    m.add_class::<sim::PyRobotState>()?;
    m.add_class::<sim::PyTarget>()?;
    m.add_function(wrap_pyfunction!(run::run_world, m)?)?;
    m.add_function(wrap_pyfunction!(run::control_tick_cost_s, m)?)?;
    m.add_function(wrap_pyfunction!(replay::replay_snapshot, m)?)?;
    m.add_function(wrap_pyfunction!(replay::replay_animation, m)?)?;
    m.add_function(wrap_pyfunction!(bench::run_suite, m)?)?;
    m.add_class::<env::PyFollowCore>()?;
    m.add_class::<vec_env::PyFollowVecCore>()?;
    m.add_class::<show::PyHumanWindow>()?;
    m.add_function(wrap_pyfunction!(show::display_problem, m)?)?;
    Ok(())
}
