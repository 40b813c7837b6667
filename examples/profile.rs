//! Runs one of the benchmarked hot paths a fixed number of times, for
//! instruction counts that do not depend on the machine's load:
//!
//! ```sh
//! cargo build --release --example profile
//! valgrind --tool=callgrind --toggle-collect='stsc::stability::check' \
//!     target/release/examples/profile check 10
//! ```
//!
//! `check` and `check-feet` are `benches/pipeline.rs`'s
//! `check/10s-26-joints` and `check/10s-26-joints-feet-moving`, `xar` its
//! `read/xar-5MB` (collect `stsc::read::xar::read`).

use std::hint::black_box;

use stsc::robot::Robot;
use stsc::stability::{CheckOptions, check};

#[path = "../benches/common/mod.rs"]
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("check", String::as_str);
    let runs: usize = match args.get(2).map(|n| n.parse()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("profile: expected a number of runs after `{what}`, got `{}`", args[2]);
            std::process::exit(2);
        }
    };
    let nao = Robot::nao_v5();
    match what {
        "check" | "check-feet" => {
            let options = CheckOptions { chair_height_m: Some(0.11), ..CheckOptions::default() };
            let timeline = common::ten_second_timeline(&nao, what == "check");
            for _ in 0..runs {
                black_box(check(&nao, black_box(&timeline), &options));
            }
        }
        "xar" => {
            let xar = common::big_xar(5 << 20);
            for _ in 0..runs {
                black_box(stsc::read::xar::read(black_box(&xar), "bench.xar").unwrap());
            }
        }
        other => {
            eprintln!("profile: unknown case `{other}`; expected check, check-feet or xar");
            std::process::exit(2);
        }
    }
}
