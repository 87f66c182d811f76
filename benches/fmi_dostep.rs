//! fmi2DoStep of AeroDeckSection.fmu through the FMI 2.0 API (the `fmi` crate importer):
//! a 10 ms communication step with 1 ms internal RK4 steps (10 sub-steps), default case,
//! V = 6 m/s with a small gust set before each step (the cost does not depend on the
//! amplitude; a stable case keeps millions of steps finite). Two figures: the master's
//! whole step (set w, doStep, get θ) and fmi2DoStep alone, timed around the call as the
//! fmpy benchmark times it. Needs `cargo run --release -p fmu-build` first.

use aerodeck::fmi2::Fmu;
use criterion::{criterion_group, criterion_main, Criterion};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiInstance;
use std::time::{Duration, Instant};

/// The section FMU initialised at V = 6 m/s with 1 ms internal steps, and the value
/// references of w and θ.
fn initialised(import: &Fmi2Import) -> (InstanceCS, u32, u32) {
    let mut inst = import
        .instantiate_cs("bench", false, false)
        .expect("instantiate");
    let vr = |name: &str| {
        Fmu::Section
            .variables()
            .iter()
            .position(|v| v.name == name)
            .expect("variable") as u32
    };
    inst.set_real(&[vr("internal_step"), vr("V")], &[1e-3, 6.0])
        .expect("parameters");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).expect("init");
    Common::exit_initialization_mode(&mut inst).expect("init");
    (inst, vr("w"), vr("theta"))
}

/// Vertical gust [m/s] at `t` [s].
fn gust(t: f64) -> f64 {
    0.05 * (std::f64::consts::TAU * 0.5 * t).sin()
}

fn dostep(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/AeroDeckSection.fmu");
    assert!(
        path.exists(),
        "{} missing: run `cargo run --release -p fmu-build` first",
        path.display()
    );
    let import: Fmi2Import = fmi::import::from_path(&path).expect("import");
    let h = 0.01;

    let (mut inst, w, theta) = initialised(&import);
    let (mut t, mut out) = (0.0, [0.0]);
    c.bench_function(
        "set w + fmi2DoStep H=10ms internal=1ms + get theta (AeroDeckSection)",
        |b| {
            b.iter(|| {
                inst.set_real(&[w], &[gust(t)]).expect("set w");
                inst.do_step(t, h, true).expect("doStep");
                t += h;
                inst.get_real(&[theta], &mut out).expect("get theta");
            })
        },
    );
    assert!(out[0].is_finite());

    let (mut inst, w, theta) = initialised(&import);
    let mut t = 0.0;
    c.bench_function(
        "fmi2DoStep alone H=10ms internal=1ms (AeroDeckSection)",
        |b| {
            b.iter_custom(|steps| {
                let mut inside = Duration::ZERO;
                for _ in 0..steps {
                    inst.set_real(&[w], &[gust(t)]).expect("set w");
                    let start = Instant::now();
                    inst.do_step(t, h, true).expect("doStep");
                    inside += start.elapsed();
                    t += h;
                }
                inside
            })
        },
    );
    inst.get_real(&[theta], &mut out).expect("get theta");
    assert!(out[0].is_finite());
}

criterion_group!(benches, dostep);
criterion_main!(benches);
