use stsc::robot::Robot;
use stsc::{CompileRequest, compile};

#[test]
fn explore() {
    for cm in [8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0] {
        let c = compile(&CompileRequest::new(Robot::nao_v5(), cm / 100.0)).unwrap();
        let r = &c.check;
        let worst = r.torques.iter().max_by(|a, b| a.ratio.total_cmp(&b.ratio)).unwrap();
        println!(
            "{cm}: {} | off {:?} force {:?} | min margin {:?} seated {:?} at {:?} | zmp {:.1}..{:.1} pm {:.1}..{:.1} diff {:.1} | torque {} {:.0}% at {:.2}",
            r.verdict.name(), r.seat_off_s, r.seat_off_force_s, r.min_margin_unseated_m.map(|m| m*1000.0),
            r.min_margin_seated_m.map(|m| m*1000.0), r.min_margin_seated_s,
            r.zmp_x_m.min*1000.0, r.zmp_x_m.max*1000.0, r.zmp_point_mass_x_m.min*1000.0, r.zmp_point_mass_x_m.max*1000.0,
            r.zmp_difference_m*1000.0, worst.joint, worst.ratio*100.0, worst.peak_s
        );
        for v in &r.violations { println!("   {}", v.message); }
        if cm == 11.0 {
            for s in r.samples.iter().step_by(10) {
                println!("  t {:.2} seated {} share {:.2} com {:.1} zmp {:.1} pm {:.1} cop {:.1} margin {:.1} smargin {:?} edge {:?} tq {:.2}",
                    s.time_s, s.seated, s.seat_share, s.com_m[0]*1000.0, s.zmp_m[0]*1000.0, s.zmp_point_mass_m[0]*1000.0, s.cop_m[0]*1000.0, s.margin_m*1000.0, s.seated_margin_m.map(|m| (m*1000.0).round()), s.foot_edge_m.map(|m| (m*1000.0).round()), s.torque_ratio);
            }
            for t in &r.torques { println!("  {} {:.3} at {:.2} limit {:.2} ratio {:.2}", t.joint, t.peak_n_m, t.peak_s, t.limit_n_m, t.ratio); }
        }
    }
}
