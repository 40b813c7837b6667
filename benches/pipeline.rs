//! Speed of stsc's hot paths, with the targets of docs/performance.md:
//!
//! * `compile/11cm`: compile one motion with its full check (< 1 ms);
//! * `check/10s-26-joints`: check a 10 s, 26-joint timeline every 10 ms (< 2 ms,
//!   issue 13; `examples/profile.rs` counts its instructions);
//! * `read/xar-5MB`: parse a 5 MB `.xar` generated here (< 10 ms);
//! * `bezier/sampler`: ALMath Bezier samples at increasing times, the way the
//!   check, plots, exports and simulation read curves (>= 50 million per second
//!   per core); `bezier/evaluate` is the same work through `Curve::evaluate`,
//!   which looks the segment up for every sample (no target);
//! * `sweep/1000-heights`: compile and check 1,000 chair heights (< 1 s on 2 cores);
//! * `process/compile`: `stsc compile --chair 11 -o stand.py` from process start
//!   to finish (< 10 ms).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use stsc::robot::Robot;
use stsc::stability::{CheckOptions, check};
use stsc::{CompileRequest, compile};

mod common;
use common::{big_xar, ten_second_timeline};

fn benches(c: &mut Criterion) {
    let nao = Robot::nao_v5();

    c.bench_function("compile/11cm", |b| {
        let request = CompileRequest::new(nao.clone(), 0.11);
        b.iter(|| compile(black_box(&request)).unwrap())
    });

    let options = CheckOptions { chair_height_m: Some(0.11), ..CheckOptions::default() };
    let timeline = ten_second_timeline(&nao, true);
    c.bench_function("check/10s-26-joints", |b| b.iter(|| check(&nao, black_box(&timeline), &options)));
    let independent = ten_second_timeline(&nao, false);
    c.bench_function("check/10s-26-joints-feet-moving", |b| b.iter(|| check(&nao, black_box(&independent), &options)));

    let xar = big_xar(5 << 20);
    let mut group = c.benchmark_group("read");
    group.throughput(Throughput::Bytes(xar.len() as u64));
    group.bench_function("xar-5MB", |b| b.iter(|| stsc::read::xar::read(black_box(&xar), "bench.xar").unwrap()));
    group.finish();

    let mut group = c.benchmark_group("bezier");
    let curve = &independent.curves[5];
    let end = curve.keys.last().unwrap().time_s;
    const SAMPLES: u64 = 100_000;
    group.throughput(Throughput::Elements(SAMPLES));
    // Increasing times through a sampler (how the check, plots, Webots
    // export and simulation evaluate curves).
    group.bench_function("sampler", |b| {
        b.iter(|| {
            let mut sampler = stsc::timeline::CurveSampler::new(curve);
            let mut sum = 0.0;
            for i in 0..SAMPLES {
                sum += sampler.sample(end * (i as f64) / (SAMPLES as f64)).value;
            }
            black_box(sum)
        })
    });
    // One time at a time (a search for the segment every sample).
    group.bench_function("evaluate", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for i in 0..SAMPLES {
                sum += curve.evaluate(end * (i as f64) / (SAMPLES as f64));
            }
            black_box(sum)
        })
    });
    group.finish();

    let mut group = c.benchmark_group("sweep");
    group.sample_size(10).measurement_time(Duration::from_secs(10));
    group.bench_function("1000-heights", |b| {
        let template = CompileRequest::new(nao.clone(), 0.11);
        let heights: Vec<f64> = (0..1000).map(|i| 0.08 + 0.06 * f64::from(i) / 999.0).collect();
        b.iter(|| stsc::sweep::sweep(&template, black_box(&heights), &|| {}))
    });
    group.finish();

    let mut group = c.benchmark_group("process");
    group.sample_size(20);
    let dir = std::env::temp_dir().join("stsc-bench");
    std::fs::create_dir_all(&dir).unwrap();
    let binary = env!("CARGO_BIN_EXE_stsc");
    group.bench_function("compile", |b| {
        b.iter(|| {
            let status = std::process::Command::new(binary)
                .args(["compile", "--chair", "11", "-q", "-o"])
                .arg(dir.join("stand.py"))
                .status()
                .unwrap();
            assert!(status.success());
        })
    });
    group.finish();
}

criterion_group!(pipeline, benches);
criterion_main!(pipeline);
