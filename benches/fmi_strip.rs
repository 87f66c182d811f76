//! The strip FMUs from Rust through the FMI 2.0 API (the `fmi` crate importer), as the fmpy
//! master of `scripts/bench-deck --strip` drives them: per step set `u[1..N]` and `w[1..N]`
//! (one call), fmi2DoStep of 1 ms with 1 ms internal steps, get every real output and the
//! statuses (two calls); full model at V = 6 m/s with small per-section gusts (stable over the
//! millions of steps criterion takes). Criterion's time is per step of all N sections.
//! Needs `cargo run --release -p fmu-build` first.

use aerodeck::fmi2::Fmu;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiInstance;

const OUTPUTS: [&str; 11] = [
    "y",
    "z",
    "theta",
    "ydot",
    "zdot",
    "thetadot",
    "Fy",
    "Fz",
    "Ftheta",
    "alpha",
    "slow_angle",
];

fn strip(c: &mut Criterion) {
    let mut group = c.benchmark_group("strip_fmu_step");
    for n in [16, 64, 256] {
        let fmu = Fmu::strip(n).expect("strip size");
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("target/fmu/{}.fmu", fmu.file_stem()));
        assert!(
            path.exists(),
            "{} missing: run `cargo run --release -p fmu-build` first",
            path.display()
        );
        let import: Fmi2Import = fmi::import::from_path(&path).expect("import");
        let mut inst = import
            .instantiate_cs("bench", false, false)
            .expect("instantiate");
        let block = |name: &str| fmu.channel(name).expect("channel");
        inst.set_real(&[block("V").start], &[6.0]).expect("V");
        FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).expect("init");
        Common::exit_initialization_mode(&mut inst).expect("init");
        let inputs: Vec<u32> = block("u").chain(block("w")).collect();
        let outputs: Vec<u32> = OUTPUTS.iter().flat_map(|o| block(o)).collect();
        let status: Vec<u32> = block("status").collect();
        let (mut real, mut flags) = (vec![0.0; outputs.len()], vec![0; n]);
        let mut t = 0.0;
        group.bench_function(BenchmarkId::new("full model, N", n), |b| {
            b.iter(|| {
                let values: Vec<f64> = (0..2 * n)
                    .map(|i| 0.05 * (std::f64::consts::TAU * 0.5 * t + i as f64).sin())
                    .collect();
                inst.set_real(&inputs, &values).expect("set");
                inst.do_step(t, 1e-3, true).expect("doStep");
                t += 1e-3;
                inst.get_real(&outputs, &mut real).expect("get");
                inst.get_integer(&status, &mut flags).expect("status");
            })
        });
        assert!(real.iter().all(|x| x.is_finite()) && flags.iter().all(|s| *s == 0));
    }
    group.finish();
}

criterion_group!(benches, strip);
criterion_main!(benches);
