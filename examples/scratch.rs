use stsc::robot::Robot;
use stsc::robot::kinematics::Body;
use stsc::{CompileRequest, compile};
use stsc::pose::Pose;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = if args.get(1).map(|s| s.as_str()) == Some("paper") { Robot::paper() } else { Robot::nao_v5() };
    let h: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(11.0) / 100.0;
    let req = CompileRequest::new(model.clone(), h);
    let c = compile(&req).unwrap();
    println!("seated: knee {:.2} hip {:.2} (unclamped {:.2}) gap {:.4}", c.seated_pose.knee_rad.to_degrees(), c.seated_pose.hip_rad.to_degrees(), c.seated_pose.hip_unclamped_rad.to_degrees(), c.seated_pose.seat_gap_m);
    println!("prepared: {:?} ahead {:.4}->{:.4} com@lean {:.4} legs {:.1} {:.1} {:.1}", c.prepared_pose.tuck_stopped_by, c.prepared_pose.ankle_ahead_of_hip_before_m, c.prepared_pose.ankle_ahead_of_hip_m, c.prepared_pose.com_x_at_lean_limit_m, c.prepared_pose.legs.hip_rad.to_degrees(), c.prepared_pose.legs.knee_rad.to_degrees(), c.prepared_pose.legs.ankle_rad.to_degrees());
    println!("estimate: {:?}", c.com_estimate);
    println!("update: {:?}", c.joint_update);
    for p in &c.phase_plan.phases { println!("phase {} {:.2}-{:.2}", p.name, p.start_s, p.end_s); }
    for w in &c.warnings { println!("warning: {}", w.message); }
    // physical check on nao
    let robot = Robot::nao_v5();
    let tl = &c.timeline;
    let dur = tl.duration_s();
    let n = (dur / 0.01).round() as usize;
    let mut xs = vec![]; 
    for i in 0..=n {
        let t = i as f64 * 0.01;
        let mut pose = Pose::zeros(&robot);
        for (j, joint) in robot.joints.iter().enumerate() {
            if let Some(cv) = tl.curve(&joint.name) { pose.set(j, cv.evaluate(t)); } else if joint.name.ends_with("Hand") { pose.set(j, 0.25); }
        }
        let b = Body::new(&robot, &pose);
        let hip = b.hip_m(&robot);
        xs.push((t, b.com_m.x, b.com_m.z, hip.z));
    }
    let seat = h + robot.seat.hip_above_seat_m;
    let mut off = None;
    for i in 1..xs.len()-1 {
        let (t, x, z, hz) = xs[i];
        let acc = (xs[i+1].1 - 2.0*x + xs[i-1].1) / 1e-4;
        let zacc = (xs[i+1].2 - 2.0*z + xs[i-1].2) / 1e-4;
        let zmp = x - z * acc / (zacc + 9.81);
        if off.is_none() && hz > seat + 0.001 { off = Some(t); }
        if i % 10 == 0 { println!("t {:.2} com x {:6.1} z {:6.1} zmp {:6.1} hip z-seat {:6.1} {}", t, x*1000.0, z*1000.0, zmp*1000.0, (hz-seat)*1000.0, if off.is_some() {"OFF"} else {""}); }
    }
}
