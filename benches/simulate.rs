//! How long `simulate` takes on the default plan for an 11 cm stool: a
//! 4.6 s motion plus 0.5 s settling and up to 2 s hold (ended once NAO is
//! at rest), and how long robustness trials take.

use criterion::{Criterion, criterion_group, criterion_main};
use stsc::robot::Robot;
use stsc::simulate::{ChairStyle, SimOptions, simulate};
use stsc::trials::Outcome;
use stsc::{CompileRequest, compile};

fn bench(c: &mut Criterion) {
    let robot = Robot::nao_v5();
    let compiled = compile(&CompileRequest::new(Robot::nao_v5(), 0.11)).expect("the default plan compiles");
    let options = SimOptions::with_chair(ChairStyle::Stool, 0.11);
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("default plan, 11 cm stool", |b| {
        b.iter(|| simulate(&robot, std::hint::black_box(&compiled.timeline), &options).expect("simulates"))
    });
    // A 6 s motion: the same plan with slower phases.
    let mut request = CompileRequest::new(Robot::nao_v5(), 0.11);
    request.planner.prepare_s = 1.6;
    request.planner.transfer_s = 1.4;
    request.planner.rise_s = 2.2;
    let six = compile(&request).expect("the slower plan compiles");
    group.bench_function(format!("{:.1} s plan, 11 cm stool", six.timeline.duration_s()), |b| {
        b.iter(|| simulate(&robot, std::hint::black_box(&six.timeline), &options).expect("simulates"))
    });
    group.finish();

    // Robustness trials: 10 trials of the default plan on an 11 cm stool,
    // rayon on every core (`stsc simulate --trials`).
    let mut group = c.benchmark_group("trials");
    group.sample_size(10);
    let model = robot.trials;
    let options = SimOptions { chair: Some(compiled.chair), ..options.clone() };
    group.bench_function("10 trials, default plan, 11 cm stool", |b| {
        b.iter(|| {
            stsc::trials::run(
                &robot,
                std::hint::black_box(stsc::simulate::Program::of(&compiled)),
                &options,
                &model,
                1,
                10,
                Outcome::Stood,
                &|| {},
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
