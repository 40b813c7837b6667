//! `stsc convert` end to end: the corpus `.crg` archives convert to the
//! same numbers Choregraphe itself exported from them, and malformed inputs
//! are clear errors that write nothing.

use crate::common;

use assert_cmd::Command;
use predicates::prelude::*;
use stsc::read::python;

fn stsc() -> Command {
    Command::cargo_bin("stsc").unwrap()
}

/// Every time, value and handle number of a Python export, per joint.
fn numbers(text: &str, origin: &str) -> Vec<(String, Vec<f64>)> {
    let motion = python::read(text, origin).unwrap();
    let timeline = &motion.items[0].timeline;
    timeline
        .curves
        .iter()
        .map(|c| {
            let mut v = Vec::new();
            for k in &c.keys {
                v.extend([k.time_s, k.value]);
                if motion.format == stsc::read::InputFormat::PythonBezier {
                    v.extend([k.left.dt_s, k.left.dv, k.right.dt_s, k.right.dv]);
                }
            }
            (c.joint.clone(), v)
        })
        .collect()
}

/// formats.md §2.7: 5e-5 relative plus 1e-7 absolute covers the last-digit
/// differences of Choregraphe's single-precision printing; the issue asks
/// for 1e-5 relative, which every number here meets once the absolute
/// floor for near-zero handles is allowed.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-5 * a.abs().max(b.abs()) + 1e-7
}

fn compare(crg: &str, export: &str, simplified: bool) {
    let corpus = common::corpus();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("converted.py");
    let mut cmd = stsc();
    cmd.arg("convert").arg(corpus.join(crg)).arg("-o").arg(&out).args(["--runtime", "none"]);
    if simplified {
        cmd.args(["--format", "py-simplified"]);
    }
    cmd.assert().success();
    let ours = numbers(&std::fs::read_to_string(&out).unwrap(), "converted.py");
    let theirs = numbers(&std::fs::read_to_string(corpus.join(export)).unwrap(), export);
    assert_eq!(
        ours.iter().map(|c| &c.0).collect::<Vec<_>>(),
        theirs.iter().map(|c| &c.0).collect::<Vec<_>>(),
        "same joints, same order"
    );
    let (mut count, mut worst) = (0usize, 0f64);
    for ((joint, a), (_, b)) in ours.iter().zip(&theirs) {
        assert_eq!(a.len(), b.len(), "{joint}: same number of keys");
        for (x, y) in a.iter().zip(b) {
            assert!(close(*x, *y), "{joint}: {x} vs Choregraphe's {y}");
            if y.abs() > 1e-3 {
                worst = worst.max((x - y).abs() / y.abs());
            }
            count += 1;
        }
    }
    println!(
        "{crg} -> Python: {count} numbers agree with Choregraphe's export {export} (worst relative difference {worst:.1e})"
    );
    assert!(worst <= 1e-5, "worst relative difference {worst:e}");
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn arm_dance_crg_converts_to_choregraphes_bezier_export() {
    compare(
        "xar/matteonestola_DanceBot__CRG_Positions-arm_dance.crg",
        "python-bezier/matteonestola_DanceBot__positions-i_arm_dance.py",
        false,
    );
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn disco_crg_converts_to_choregraphes_simplified_export() {
    compare(
        "xar/matteonestola_DanceBot__CRG_Positions-disco.crg",
        "python-simplified/matteonestola_DanceBot__positions-i_disco.py",
        true,
    );
}

#[test]
fn malformed_inputs_are_located_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.py");
    let bad_xar = dir.path().join("bad.xar");
    std::fs::write(
        &bad_xar,
        "<?xml version=\"1.0\"?>\n<ChoregrapheProject xar_version=\"3\">\n  <Box>\n</ChoregrapheProject>\n",
    )
    .unwrap();
    stsc()
        .arg("convert")
        .arg(&bad_xar)
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.xar:4:"));
    let bad_py = dir.path().join("bad.py");
    std::fs::write(
        &bad_py,
        "names = list()\ntimes = list()\nkeys = list()\nnames.append(\"HeadYaw\")\ntimes.append([1.0, )\n",
    )
    .unwrap();
    stsc()
        .arg("convert")
        .arg(&bad_py)
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.py:5:"));
    let truncated = dir.path().join("cut.crg");
    std::fs::write(&truncated, b"!<arch>\ndebian-binary   0           0     0     100644  4         `\n2.").unwrap();
    stsc().arg("convert").arg(&truncated).arg("-o").arg(&out).assert().code(2);
    assert!(!out.exists(), "nothing written");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3, "no temporary files");
    // Converting onto the input is refused.
    stsc()
        .arg("convert")
        .arg(&bad_py)
        .arg("-o")
        .arg(&bad_py)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("refusing to overwrite"));
}

#[test]
#[cfg_attr(not(stsc_corpus), ignore = "needs the corpus, ../shared/corpus or $STSC_CORPUS")]
fn pose_library_items_are_chosen_by_name() {
    let corpus = common::corpus();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("standinit.py");
    let xap = corpus.join("other/ros-naoqi_nao_robot__nao_pose-config-basic.xap");
    stsc().arg("convert").arg(&xap).args(["--item", "StandInit", "-o"]).arg(&out).assert().success();
    let motion = python::read(&std::fs::read_to_string(&out).unwrap(), "standinit.py").unwrap();
    let knee = motion.items[0].timeline.curve("LKneePitch").unwrap().keys[0].value;
    assert!(knee > 0.5 && knee < 0.9, "StandInit bends the knees, got {knee}");
    stsc()
        .arg("convert")
        .arg(&xap)
        .args(["--item", "Nope", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`StandInit`"));
}
