//! Compile -> write (each format) -> read gives the same timeline: times
//! exactly on the frame grid, values and handles within the format's
//! printed precision, for several chair heights and both motions.

use stsc::emit::{EmitOptions, OutputFormat, Written, python::PythonOptions, write_timeline, xar::XarOptions};
use stsc::read::{self, ReadMotion};
use stsc::robot::Robot;
use stsc::stages::phase_plan::Motion;
use stsc::timeline::{Curve, Timeline};
use stsc::{CompileRequest, compile};

fn compiled(chair_cm: f64, motion: Motion) -> Timeline {
    let mut request = CompileRequest::new(Robot::nao_v5(), chair_cm / 100.0);
    request.motion = motion;
    compile(&request).unwrap().timeline
}

fn options() -> EmitOptions {
    EmitOptions {
        python: PythonOptions::default(),
        xar: XarOptions { box_name: "Stand up".into(), ..XarOptions::default() },
        name: "stand".into(),
        webots_step_s: 0.04,
    }
}

/// Six significant digits, after single-precision rounding of the value.
fn close(got: f64, want: f64, what: &str) {
    let tol = 6e-6 * want.abs() + 1e-9;
    assert!((got - want).abs() <= tol, "{what}: read {got}, wrote {want}");
}

fn same_frames(read: &Curve, wrote: &Curve, fps: f64) {
    assert_eq!(read.keys.len(), wrote.keys.len(), "{}: key count", wrote.joint);
    for (r, w) in read.keys.iter().zip(&wrote.keys) {
        let (fr, fw) = (r.time_s * fps, w.time_s * fps);
        assert!(
            (fr - fr.round()).abs() < 1e-6 && fr.round() == fw.round(),
            "{}: key at frame {fw} came back at {fr}",
            wrote.joint
        );
    }
}

fn compare(read: &ReadMotion, wrote: &Timeline, handles: bool) {
    let back = &read.items[0].timeline;
    assert_eq!(back.curves.len(), wrote.curves.len());
    for w in &wrote.curves {
        let r = back.curve(&w.joint).unwrap_or_else(|| panic!("{} missing", w.joint));
        same_frames(r, w, f64::from(wrote.fps));
        for (k, (rk, wk)) in r.keys.iter().zip(&w.keys).enumerate() {
            close(rk.value, wk.value, &format!("{} key {k} value", w.joint));
            if handles {
                for (a, b, side) in [(rk.left, wk.left, "left"), (rk.right, wk.right, "right")] {
                    close(a.dt_s, b.dt_s, &format!("{} key {k} {side} dt", w.joint));
                    close(a.dv, b.dv, &format!("{} key {k} {side} dv", w.joint));
                }
            }
        }
    }
}

fn bytes(w: Written) -> Vec<u8> {
    match w {
        Written::File(b) => b,
        Written::Folder(_) => panic!("a file was expected"),
    }
}

#[test]
fn every_writer_round_trips_compiled_motions() {
    for (chair, motion) in [(9.5, Motion::Stand), (11.0, Motion::Stand), (13.0, Motion::Sit)] {
        let tl = compiled(chair, motion);
        let o = options();
        // Python, Bezier: everything.
        let py = String::from_utf8(bytes(write_timeline(&tl, OutputFormat::Python, &o).unwrap())).unwrap();
        compare(&read::python::read(&py, "t.py").unwrap(), &tl, true);
        // Python, simplified: times and values (ALMotion interpolates).
        let simple = String::from_utf8(bytes(write_timeline(&tl, OutputFormat::PySimplified, &o).unwrap())).unwrap();
        compare(&read::python::read(&simple, "s.py").unwrap(), &tl, false);
        // .xar: explicit bezier tangents in frames and degrees.
        let xar = String::from_utf8(bytes(write_timeline(&tl, OutputFormat::Xar, &o).unwrap())).unwrap();
        let back = read::xar::read(&xar, "t.xar").unwrap();
        compare(&back, &tl, true);
        assert_eq!(back.items[0].timeline.start_frame, 1, "Choregraphe 2.x Timeline boxes start at frame 1");
        // Project folder, on disk.
        let dir = tempfile::tempdir().unwrap();
        let Written::Folder(files) = write_timeline(&tl, OutputFormat::Project, &o).unwrap() else {
            panic!("a folder")
        };
        stsc::io::write_folder_atomic(&dir.path().join("stand"), &files, false).unwrap();
        compare(&read::read_file(&dir.path().join("stand")).unwrap(), &tl, true);
        compare(&read::read_file(&dir.path().join("stand/stand.pml")).unwrap(), &tl, true);
        // Box library.
        let cbl = bytes(write_timeline(&tl, OutputFormat::Cbl, &o).unwrap());
        let back = read::archive::read_cbl(&cbl, "t.cbl").unwrap();
        assert_eq!(back.items[0].name.as_deref(), Some("Stand up"));
        compare(&back, &tl, true);
        // Webots: linear samples every 40 ms that follow the Bezier curves.
        let motion_text =
            String::from_utf8(bytes(write_timeline(&tl, OutputFormat::WebotsMotion, &o).unwrap())).unwrap();
        let back = read::webots::read(&motion_text, "t.motion").unwrap();
        for w in &tl.curves {
            let r = back.items[0].timeline.curve(&w.joint).unwrap();
            for k in &r.keys {
                close(k.value, w.evaluate(k.time_s), &format!("{} at {} s", w.joint, k.time_s));
            }
            let last = r.keys.last().unwrap().time_s;
            assert!((last - tl.duration_s()).abs() < 0.04 + 1e-9, "{}: samples reach the end", w.joint);
        }
    }
}

/// `--choregraphe 2.8`: the ald.softbankrobotics.com namespace on `.xar`
/// and project roots, read back to the same timeline as the default's; a
/// `.cbl`'s `box.xar` has no namespace in any version, so its bytes stay.
#[test]
fn choregraphe_2_8_files_round_trip_like_the_default() {
    use stsc::emit::xar::Choregraphe;
    use stsc::read::xar::{NAMESPACE_ALDEBARAN, NAMESPACE_SOFTBANK};
    let tl = compiled(11.0, Motion::Stand);
    let default = options();
    let mut v28 = options();
    v28.xar.choregraphe = Choregraphe::V2_8;
    let text = |o: &EmitOptions| String::from_utf8(bytes(write_timeline(&tl, OutputFormat::Xar, o).unwrap())).unwrap();
    let (old, new) = (text(&default), text(&v28));
    let root = |t: &str| t.lines().nth(1).unwrap().to_string();
    assert_eq!(root(&old), format!("<ChoregrapheProject xmlns=\"{NAMESPACE_ALDEBARAN}\" xar_version=\"3\">"));
    assert_eq!(root(&new), format!("<ChoregrapheProject xmlns=\"{NAMESPACE_SOFTBANK}\" xar_version=\"3\">"));
    assert_eq!(old.replacen(NAMESPACE_ALDEBARAN, NAMESPACE_SOFTBANK, 1), new, "only the namespace differs");
    let (a, b) = (read::xar::read(&old, "old.xar").unwrap(), read::xar::read(&new, "new.xar").unwrap());
    compare(&b, &tl, true);
    assert_eq!(a.items, b.items);
    assert!(b.generation.as_deref().is_some_and(|g| g.contains("ald.softbankrobotics.com")), "{:?}", b.generation);
    // A project folder, on disk.
    let dir = tempfile::tempdir().unwrap();
    let Written::Folder(files) = write_timeline(&tl, OutputFormat::Project, &v28).unwrap() else { panic!("a folder") };
    stsc::io::write_folder_atomic(&dir.path().join("stand"), &files, false).unwrap();
    compare(&read::read_file(&dir.path().join("stand")).unwrap(), &tl, true);
    let behavior = std::fs::read_to_string(dir.path().join("stand/behavior_1/behavior.xar")).unwrap();
    assert_eq!(behavior, new);
    // The box library is the same in both.
    assert_eq!(
        bytes(write_timeline(&tl, OutputFormat::Cbl, &default).unwrap()),
        bytes(write_timeline(&tl, OutputFormat::Cbl, &v28).unwrap())
    );
}
