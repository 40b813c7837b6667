//! Arbitrary bytes into the `.crg`/`.cbl` reader: ar, tar and gzip layers,
//! limits on members and sizes, paths that escape.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = stsc::read::archive::read_archive(data, "fuzz");
});
