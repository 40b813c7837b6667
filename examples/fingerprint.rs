//! Prints every number of the check's reports (samples included) and of
//! the readers' results on a fixed set of inputs, exactly (`{:?}` of an
//! `f64` is its shortest round-trip form), one line per case. A change meant
//! to make the check or the readers faster without changing any result is
//! verified by diffing this output against `main`'s:
//!
//! ```sh
//! cargo run --release --example fingerprint > new.txt   # on the branch
//! cargo run --release --example fingerprint > old.txt   # on main (same file)
//! cmp old.txt new.txt
//! ```
//!
//! With `STSC_CORPUS=/path/to/corpus` it also reads and checks every file
//! of the corpus.

use stsc::chair::{Backrest, Chair, ChairStyle};
use stsc::robot::Robot;
use stsc::stability::{CheckOptions, ZmpModel, check};
use stsc::stages::phase_plan::Motion;
use stsc::timeline::Timeline;
use stsc::{CompileRequest, compile};

#[path = "../benches/common/mod.rs"]
mod common;

fn variants(height: Option<f64>) -> Vec<(&'static str, CheckOptions)> {
    let base = CheckOptions { chair_height_m: height, ..CheckOptions::default() };
    let with_back = Chair {
        backrest: Some(Backrest { height_above_seat_m: 0.2, thickness_m: 0.02 }),
        ..Chair::new(ChairStyle::Stool, 0.0)
    };
    vec![
        ("default", base.clone()),
        ("box", CheckOptions { chair: Chair::new(ChairStyle::Box, 0.0), ..base.clone() }),
        ("backrest", CheckOptions { chair: with_back, ..base.clone() }),
        ("point-mass", CheckOptions { zmp_model: ZmpModel::PointMass, ..base.clone() }),
        ("kinematic", CheckOptions { dynamics: false, ..base.clone() }),
        ("stiffness", CheckOptions { stiffness: 0.3, ..base.clone() }),
        ("step-5ms", CheckOptions { step_s: 0.005, ..base.clone() }),
        ("step-20ms", CheckOptions { step_s: 0.02, ..base.clone() }),
        ("step-7ms", CheckOptions { step_s: 0.007, ..base.clone() }),
    ]
}

fn print_checks(robot: &Robot, name: &str, timeline: &Timeline, height: Option<f64>) {
    for (variant, options) in variants(height) {
        let report = check(robot, timeline, &options);
        println!("{name} {variant}: {report:?}");
    }
}

fn main() {
    let nao = Robot::nao_v5();
    let v6 = Robot::nao_v6();
    for (legs, symmetric) in [("symmetric", true), ("independent", false)] {
        let timeline = common::ten_second_timeline(&nao, symmetric);
        print_checks(&nao, &format!("bench-{legs} 11cm"), &timeline, Some(0.11));
        print_checks(&nao, &format!("bench-{legs} inferred"), &timeline, None);
    }
    for (motion, style, height) in [
        (Motion::Stand, ChairStyle::Stool, 0.08),
        (Motion::Stand, ChairStyle::Stool, 0.11),
        (Motion::Stand, ChairStyle::Stool, 0.14),
        (Motion::Stand, ChairStyle::Box, 0.11),
        (Motion::Sit, ChairStyle::Stool, 0.11),
        (Motion::Sit, ChairStyle::Box, 0.12),
    ] {
        let mut request = CompileRequest::new(nao.clone(), height);
        request.motion = motion;
        request.chair = Chair::new(style, height);
        let name = format!("compile {motion:?} {} {height}", style.name());
        match compile(&request) {
            Ok(compiled) => {
                println!("{name}: {:?} {:?} {:?}", compiled.check, compiled.search, compiled.timeline);
                print_checks(&nao, &name, &compiled.timeline, Some(height));
                print_checks(&nao, &format!("{name} inferred"), &compiled.timeline, None);
                print_checks(&v6, &format!("{name} on V6"), &compiled.timeline, Some(height));
            }
            Err(e) => println!("{name}: error {e}"),
        }
    }
    let xar = common::big_xar(1 << 20);
    println!("xar-1MB: {:?}", stsc::read::xar::read(&xar, "bench.xar"));
    if let Some(corpus) = std::env::var_os("STSC_CORPUS") {
        let mut files = Vec::new();
        let mut dirs = vec![std::path::PathBuf::from(corpus)];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).expect("corpus folder").flatten() {
                let path = entry.path();
                if path.is_dir() { dirs.push(path) } else { files.push(path) }
            }
        }
        files.sort();
        for path in files {
            let read = stsc::read::read_file(&path);
            println!("{}: {read:?}", path.display());
            for item in read.iter().flat_map(|r| &r.items) {
                print_checks(&nao, &format!("{} {:?}", path.display(), item.name), &item.timeline, None);
            }
        }
    }
}
