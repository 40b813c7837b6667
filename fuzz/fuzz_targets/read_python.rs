//! Arbitrary text into the python reader: an error or a timeline, never a
//! panic, a hang or unbounded memory.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(motion) = stsc::read::python::read(text, "fuzz") {
            // Whatever was read can be summarised and evaluated.
            for item in &motion.items {
                for curve in &item.timeline.curves {
                    let _ = curve.evaluate(0.5);
                }
            }
        }
    }
});
