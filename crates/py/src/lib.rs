//! The compiled half of the Python package `modnav` (`modnav._modnav`): [`Env`] wraps
//! `modnav_eval::env::Env` — habitat-lab's episode loop — and hands observations to Python as
//! numpy arrays named and shaped as habitat-lab's ObjectNav sensors (the arrays take over the
//! buffers modnav rendered into where the layout allows: depth and semantic without a copy, RGB
//! with one flattening copy). `python/modnav/__init__.py` adds `Benchmark` and the config.

mod action;
mod env;

use pyo3::prelude::*;

/// The compiled module.
#[pymodule]
fn _modnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::Env>()?;
    m.add("PROTOCOL", modnav_eval::agents::exec::PROTOCOL)?;
    Ok(())
}
