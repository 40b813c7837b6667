//! The `--trace` CSV: one row per control period.
//!
//! Columns: `time_s` (timeline time, negative while settling); the CoM
//! (`com_x_m`, `com_y_m`, `com_z_m`, and `com_x_feet_m` relative to the
//! feet); the soles' CoP (`cop_x_m`, `cop_y_m`, `cop_x_feet_m`, empty when
//! the soles carry less than 5 % of the weight); forces in newtons
//! (`left_sole_n`, `right_sole_n`, `seat_n`, `chair_other_n`, `floor_other_n`);
//! `hip_x_m`, `hip_z_m`, `head_top_z_m`, `torso_tilt_rad`; contact flags
//! (`on_seat`, `left_sole_contact`, `right_sole_contact`, `chair_other_contact`,
//! `floor_other_contact`, 0 or 1); then `<joint>_target_rad` and
//! `<joint>_actual_rad` for every simulated joint. Numbers are written in
//! Rust's shortest round-trip form.

use std::fmt::Write;

use super::SimReport;

/// Force above which a contact flag is set, N (about 1 % of NAO's weight).
const FLAG_N: f64 = 0.5;

/// The trace of `report` as CSV text.
pub fn csv(report: &SimReport) -> String {
    let mut out = String::new();
    let mut header = vec![
        "time_s",
        "com_x_m",
        "com_y_m",
        "com_z_m",
        "com_x_feet_m",
        "cop_x_m",
        "cop_y_m",
        "cop_x_feet_m",
        "left_sole_n",
        "right_sole_n",
        "seat_n",
        "chair_other_n",
        "floor_other_n",
        "hip_x_m",
        "hip_z_m",
        "head_top_z_m",
        "torso_tilt_rad",
        "on_seat",
        "left_sole_contact",
        "right_sole_contact",
        "chair_other_contact",
        "floor_other_contact",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    for j in &report.joint_names {
        header.push(format!("{j}_target_rad"));
        header.push(format!("{j}_actual_rad"));
    }
    out.push_str(&header.join(","));
    out.push('\n');
    let flag = |f: f64| if f > FLAG_N { "1" } else { "0" };
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for s in &report.samples {
        let _ = write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.time_s,
            s.com_m[0],
            s.com_m[1],
            s.com_m[2],
            s.com_x_feet_m,
            opt(s.cop_m.map(|p| p[0])),
            opt(s.cop_m.map(|p| p[1])),
            opt(s.cop_x_feet_m),
            s.sole_force_n[0],
            s.sole_force_n[1],
            s.seat_force_n,
            s.chair_other_force_n,
            s.floor_other_force_n,
            s.hip_m[0],
            s.hip_m[2],
            s.head_top_z_m,
            s.torso_tilt_rad,
            u8::from(s.on_seat),
            flag(s.sole_force_n[0]),
            flag(s.sole_force_n[1]),
            flag(s.chair_other_force_n),
            flag(s.floor_other_force_n),
        );
        for (t, a) in s.target_rad.iter().zip(&s.actual_rad) {
            let _ = write!(out, ",{t},{a}");
        }
        out.push('\n');
    }
    out
}
