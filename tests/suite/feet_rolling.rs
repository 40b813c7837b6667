//! The rolling-feet rule (issue 13, item 5): a foot's CoP held within 5 mm
//! of its sole's edge for longer than 40 ms fails the check.

use stsc::pose::Pose;
use stsc::robot::Robot;
use stsc::robot::kinematics::Body;
use stsc::simulate::hold_timeline;
use stsc::stability::{CheckOptions, ROLLING_EDGE_M, Rule, check};

/// Straight legs, StandInit arms, the ankles tilting the body so that the
/// CoM is `com_x` in front of the ankles.
fn leaning(robot: &Robot, com_x: f64) -> Pose {
    let mut base = Pose::zeros(robot);
    base.apply(robot.posture("standinit").unwrap());
    let with_ankle = |a: f64| {
        let mut p = base.clone();
        for (name, v) in [("LHipPitch", 0.0), ("RHipPitch", 0.0), ("LKneePitch", 0.0), ("RKneePitch", 0.0)] {
            p.set(robot.joint_index(name).unwrap(), v);
        }
        p.set(robot.joint_index("LAnklePitch").unwrap(), a);
        p.set(robot.joint_index("RAnklePitch").unwrap(), a);
        p
    };
    let x = |a: f64| Body::new(robot, &with_ankle(a)).com_m.x - com_x;
    // AnklePitch > 0 tilts the body back.
    let (mut lo, mut hi) = (-0.6, 0.6);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if x(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    with_ankle(0.5 * (lo + hi))
}

fn rules_held_at(robot: &Robot, com_x: f64, seconds: f64) -> Vec<Rule> {
    let timeline = hold_timeline(robot, &leaning(robot, com_x), seconds);
    let report = check(robot, &timeline, &CheckOptions::default());
    report.violations.iter().map(|v| v.rule).collect()
}

#[test]
fn a_cop_held_at_the_toes_rolls_the_feet() {
    let robot = Robot::nao_v5();
    let toes = robot.sole.front_m;
    // Held still, the CoP is below the CoM, under both feet alike.
    let at_edge = rules_held_at(&robot, toes - 0.5 * ROLLING_EDGE_M, 0.5);
    assert!(at_edge.contains(&Rule::FeetRolling), "{at_edge:?}");
    // 2 cm inside the toes: neither rolling nor outside the margin.
    let inside = rules_held_at(&robot, toes - 0.02, 0.5);
    assert!(!inside.contains(&Rule::FeetRolling), "{inside:?}");
    // At the heels too.
    let heels = rules_held_at(&robot, -robot.sole.back_m + 0.5 * ROLLING_EDGE_M, 0.5);
    assert!(heels.contains(&Rule::FeetRolling), "{heels:?}");
}
