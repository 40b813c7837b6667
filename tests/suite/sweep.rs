//! `stsc sweep`: the chair-height table for both models.

use assert_cmd::Command;
use stsc::robot::Robot;
use stsc::stability::Verdict;
use stsc::sweep::{TableFormat, heights, render, sweep};

fn table(model: Robot) -> (Vec<stsc::sweep::SweepRow>, String) {
    let template = stsc::CompileRequest::new(model, 0.11);
    let rows = sweep(&template, &heights(8.0, 14.0, 0.25).unwrap(), &|| {});
    let md = render(&rows, TableFormat::Markdown);
    (rows, md)
}

#[test]
fn nao_v5_stands_across_the_papers_range_and_beyond() {
    let (rows, md) = table(Robot::nao_v5());
    insta::assert_snapshot!("sweep_nao_v5", md);
    for row in &rows {
        let cm = row.chair_height_m * 100.0;
        let verdict = row.result().expect("8-14 cm is reachable").verdict;
        if (9.5 - 1e-9..=11.5 + 1e-9).contains(&cm) {
            assert_eq!(verdict, Verdict::Stands, "{cm} cm must stand");
        }
    }
    let standing: Vec<f64> = rows
        .iter()
        .filter(|r| r.result().unwrap().verdict == Verdict::Stands)
        .map(|r| r.chair_height_m * 100.0)
        .collect();
    assert!(standing.len() >= 20, "stands at {standing:?}");
}

#[test]
fn paper_model_is_reported_honestly() {
    let (_, md) = table(Robot::paper());
    insta::assert_snapshot!("sweep_paper", md);
}

#[test]
fn docs_show_the_tables_stsc_computes() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sweep.md")).unwrap();
    for model in [Robot::nao_v5(), Robot::paper()] {
        let name = model.name.clone();
        let (_, md) = table(model);
        assert!(
            doc.contains(&md),
            "docs/sweep.md does not show the current `{name}` table; regenerate it with `stsc sweep`"
        );
    }
    // The box chair's table.
    let mut template = stsc::CompileRequest::new(Robot::nao_v5(), 0.11);
    template.chair.style = stsc::chair::ChairStyle::Box;
    let rows = sweep(&template, &heights(8.0, 14.0, 0.5).unwrap(), &|| {});
    let md = render(&rows, TableFormat::Markdown);
    assert!(
        doc.contains(&md),
        "docs/sweep.md does not show the current box-chair table; regenerate it with `stsc sweep`"
    );
    // High seats, stool and box: NAO perches on the edge.
    for style in [stsc::chair::ChairStyle::Stool, stsc::chair::ChairStyle::Box] {
        let mut template = stsc::CompileRequest::new(Robot::nao_v5(), 0.11);
        template.chair.style = style;
        let rows = sweep(&template, &heights(14.0, 20.0, 0.5).unwrap(), &|| {});
        let md = render(&rows, TableFormat::Markdown);
        assert!(doc.contains(&md), "docs/sweep.md does not show the current high-seat table ({style:?})");
        for row in &rows {
            let r = row.result().expect("14-20 cm is reachable");
            assert_eq!(r.verdict, Verdict::Stands, "{style:?} {} cm: {}", row.chair_height_m * 100.0, r.reason);
        }
    }
    // The map (chair height x ankle-to-edge distance), feet left in place.
    let mut template = stsc::CompileRequest::new(Robot::nao_v5(), 0.11);
    template.planner.tuck_feet = false;
    let distances = stsc::sweep::distances(-2.0, 12.0, 2.0).unwrap();
    let points = stsc::sweep::grid(&heights(8.0, 14.0, 1.0).unwrap(), Some(&distances));
    let rows = stsc::sweep::sweep_with(&template, &points, None, None, &|| {});
    let md = stsc::sweep::render_map(&rows, TableFormat::Markdown);
    assert!(doc.contains(&md), "docs/sweep.md does not show the current map; regenerate it with `stsc sweep`:\n{md}");
    // The README quotes rows of the default table.
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let (_, md) = table(Robot::nao_v5());
    let quoted: Vec<&str> = readme
        .lines()
        .filter(|l| l.starts_with("| ") && (l.ends_with(" stands |") || l.ends_with(" infeasible |")))
        .collect();
    assert!(quoted.len() >= 5, "the README quotes sweep rows");
    for row in quoted {
        assert!(md.lines().any(|l| l == row), "README row not in the current sweep: {row}");
    }
}

#[test]
fn cli_sweep_writes_csv_without_a_progress_bar_off_a_terminal() {
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["sweep", "--chair", "10..11", "--step", "0.5", "--format", "csv"])
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 4, "{stdout}");
    assert!(stdout.lines().nth(1).unwrap().starts_with("10.00,"));
    assert!(out.get_output().stderr.is_empty(), "no progress bar when stderr is not a terminal");
    Command::cargo_bin("stsc").unwrap().args(["sweep", "--chair", "11..10"]).assert().code(2);
    Command::cargo_bin("stsc").unwrap().args(["sweep", "--chair", "ten"]).assert().code(2);
}

#[test]
fn sweep_simulate_adds_the_physics_verdict() {
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["sweep", "--chair", "8..11", "--step", "3", "--chair-style", "box", "--chair-tolerance", "0"])
        .args(["--simulate", "--format", "csv"])
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert!(lines[0].ends_with(",verdict,simulated"), "{}", lines[0]);
    assert_eq!(lines.len(), 3);
    // A box chair exactly 8 cm high: the feet cannot go under the seat, the
    // plan is infeasible, and its runtime controller sits NAO back down
    // (played open loop it falls back); 11 cm: both stand.
    assert!(
        lines[1].starts_with("8.00,") && lines[1].ends_with(",infeasible (seated-zmp-outside),still-seated"),
        "{}",
        lines[1]
    );
    assert!(lines[2].starts_with("11.00,") && lines[2].ends_with(",stands,stood"), "{}", lines[2]);
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["sweep", "--chair", "8..8", "--chair-style", "box", "--chair-tolerance", "0"])
        .args(["--simulate", "--open-loop", "--format", "csv"])
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(stdout.lines().nth(1).unwrap().ends_with(",infeasible (seated-zmp-outside),fell"), "{stdout}");
}

/// The map: `--ankle-from-edge FROM..TO` is a second axis; every cell is
/// compiled with the feet at its distance and left where they are placed.
#[test]
fn the_map_has_a_row_per_height_and_a_column_per_distance() {
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["sweep", "--chair", "10..11", "--step", "1", "--ankle-from-edge", "-2..6", "--ankle-step", "4"])
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "| chair (cm) \\ ankle from edge (cm) | -2.0 | 2.0 | 6.0 |", "{stdout}");
    assert_eq!(lines.len(), 4, "{stdout}");
    assert!(lines[2].starts_with("| 10.00 | ") && lines[3].starts_with("| 11.00 | "), "{stdout}");
    // The same cells as single compiles: under the seat edge is out of
    // reach (refused), and 6 cm out on an 11 cm stool is the kinematic
    // check's verdict there.
    let cell = |h: &str, d: &str| {
        let mut template = stsc::CompileRequest::new(Robot::nao_v5(), 0.11);
        template.planner.tuck_feet = false;
        template.planner.seated_ankle_from_edge_m = Some(d.parse::<f64>().unwrap() / 100.0);
        let rows = sweep(&template, &[h.parse::<f64>().unwrap() / 100.0], &|| {});
        match rows[0].result() {
            Ok(r) => r.verdict.name().to_string(),
            Err(_) => "refused".to_string(),
        }
    };
    for (line, h) in [(lines[2], "10"), (lines[3], "11")] {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(&cells[1..], [cell(h, "-2"), cell(h, "2"), cell(h, "6")], "{line}");
    }
    assert_eq!(cell("11", "-2"), "refused");

    // JSON: a row per cell with both coordinates, heights outer.
    let out = Command::cargo_bin("stsc")
        .unwrap()
        .args(["sweep", "--chair", "10..11", "--step", "1", "--ankle-from-edge", "2..6", "--ankle-step", "4"])
        .args(["--format", "json"])
        .assert()
        .success();
    let rows: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let coords: Vec<(f64, f64)> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["chair_height_m"].as_f64().unwrap(), r["ankle_from_edge_m"].as_f64().unwrap()))
        .collect();
    assert_eq!(coords, [(0.10, 0.02), (0.10, 0.06), (0.11, 0.02), (0.11, 0.06)]);
    assert!(rows.as_array().unwrap().iter().all(|r| r["chair_style"] == "stool" && r["motion"] == "stand"));
}

#[test]
fn map_options_are_checked() {
    let run = |args: &[&str]| {
        let out = Command::cargo_bin("stsc").unwrap().args(args).assert().code(2);
        String::from_utf8(out.get_output().stderr.clone()).unwrap()
    };
    let err = run(&["sweep", "--chair", "10..11", "--ankle-step", "2"]);
    assert!(err.contains("`--ankle-step` needs `--ankle-from-edge FROM..TO`"), "{err}");
    let err = run(&["sweep", "--chair", "10..11", "--ankle-from-edge", "6..2"]);
    assert!(err.contains("`--ankle-from-edge` takes a range of centimetres like `-4..10` (increasing)"), "{err}");
    let err = run(&["sweep", "--chair", "10..11", "--ankle-from-edge", "0..4", "--ankle-step", "0"]);
    assert!(err.contains("positive `--ankle-step`"), "{err}");
    let err = run(&["compile", "--chair", "11", "--ankle-from-edge", "2..6", "-o", "-"]);
    assert!(err.contains("ranges are for `stsc sweep`"), "{err}");
    let err = run(&["compile", "--chair", "11", "--ankle-from-edge", "far", "-o", "-"]);
    assert!(err.contains("`--ankle-from-edge` takes centimetres from -30 to 30"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}
