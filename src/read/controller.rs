//! The runtime controller a script stsc wrote carries
//! (`CONTROLLER = json.loads(r"""...""")`, templates/python/controller.py.j2),
//! read back so that `stsc simulate` of the script runs what the script runs.
//!
//! The JSON is parsed, never executed; a script without one plays open
//! loop. A box library's plans carry one each (`controller =
//! json.loads(...)` before each `PLANS.append`).

use crate::controller::Controller;
use crate::error::{Error, Location};

/// What opens the controller's JSON in a script.
const OPENING: &str = "CONTROLLER = json.loads(r\"\"\"";
/// What closes it.
const CLOSING: &str = "\"\"\")";
/// Largest controller JSON read, bytes.
const MAX_BYTES: usize = 1 << 20;

/// The controller in the script `text` (from `origin`, for errors): `None`
/// when it has none, an error (with the line and column) when its JSON is
/// not a controller.
pub fn from_python(text: &str, origin: &str) -> Option<Result<Controller, Error>> {
    let start = text.find(OPENING)? + OPENING.len();
    let Some(length) = text[start..].find(CLOSING) else {
        return Some(Err(Error::Invalid {
            location: Some(Location::from_offset(origin, text, start)),
            message: "the runtime controller's JSON has no closing `\"\"\")`".into(),
        }));
    };
    if length > MAX_BYTES {
        return Some(Err(Error::Invalid {
            location: Some(Location::from_offset(origin, text, start)),
            message: format!("the runtime controller's JSON is {length} bytes; at most {MAX_BYTES} are read"),
        }));
    }
    let json = &text[start..start + length];
    Some(serde_json::from_str(json).map_err(|e| {
        // serde_json counts lines and columns within the JSON; the JSON is
        // one line, so its column is an offset into it.
        let offset = start + e.column().saturating_sub(1).min(length);
        Error::Invalid {
            location: Some(Location::from_offset(origin, text, offset)),
            message: format!(
                "the runtime controller's JSON is not one stsc writes: {}",
                crate::error::one_line(&e.to_string())
            ),
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_without_a_controller_has_none() {
        assert!(from_python("names = list()\n", "x.py").is_none());
    }

    #[test]
    fn a_broken_controller_is_an_error_with_its_place() {
        let text = "import json\nCONTROLLER = json.loads(r\"\"\"{\"cycle_s\": 0.02}\"\"\")\n";
        let err = from_python(text, "x.py").unwrap().unwrap_err().to_string();
        assert!(err.starts_with("x.py:2:"), "{err}");
        assert!(err.contains("not one stsc writes"), "{err}");
        let open = "CONTROLLER = json.loads(r\"\"\"{\n";
        assert!(from_python(open, "x.py").unwrap().unwrap_err().to_string().contains("no closing"));
    }
}
