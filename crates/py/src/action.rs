//! Actions as habitat-lab's agents give them.

use modnav_sim::Action;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// habitat-lab's action forms: an id, a name, or `{"action": id or name}`.
pub fn action(a: &Bound<'_, PyAny>) -> PyResult<Action> {
    if let Ok(d) = a.cast::<PyDict>() {
        let inner =
            d.get_item("action")?.ok_or_else(|| PyValueError::new_err("an action dict needs an `action` key"))?;
        return action(&inner);
    }
    if let Ok(s) = a.cast::<PyString>() {
        let s: String = s.extract()?;
        return Action::from_name(&s.to_ascii_lowercase()).ok_or_else(|| PyValueError::new_err(format!("unknown action `{s}` (habitat-lab's names: stop, move_forward, turn_left, turn_right, look_up, look_down)")));
    }
    let id: i64 = a.extract().map_err(|_| PyValueError::new_err("an action is an id, a name or {\"action\": …}"))?;
    u64::try_from(id)
        .ok()
        .and_then(Action::from_id)
        .ok_or_else(|| PyValueError::new_err(format!("unknown action id {id} (0–5)")))
}
