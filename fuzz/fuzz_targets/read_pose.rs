//! Arbitrary text into the pose-file parsers (TOML and JSON).
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use stsc::robot::Robot;

fuzz_target!(|data: &[u8]| {
    static ROBOT: OnceLock<Robot> = OnceLock::new();
    let robot = ROBOT.get_or_init(Robot::nao_v5);
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = stsc::pose::parse_toml(text, "fuzz.toml", robot);
        let _ = stsc::pose::parse_json(text, "fuzz.json", robot);
    }
});
