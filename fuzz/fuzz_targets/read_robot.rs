//! Arbitrary text into the robot-description loader; a description that
//! loads can be planned with.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(robot) = stsc::robot::Robot::from_toml(text, "fuzz.toml") {
            let _ = stsc::compile(&stsc::CompileRequest::new(robot, 0.11));
        }
    }
});
