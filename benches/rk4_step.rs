//! One RK4 step of the bb3t section (QSTC + slow angle + whatever RM states the model
//! carries), the cost that bounds every time-domain run and every FMU step.

use aerodeck::cases;
use aerodeck::integrate::Rk4;
use aerodeck::section::{build_model, Driven};
use aerodeck::wind::{Steady, WindSample};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn rk4_step(c: &mut Criterion) {
    for (label, sets) in [
        ("rk4_step_bb3t_full_model", vec![]),
        (
            "rk4_step_bb3t_qstc_only",
            vec![
                "aero.rm.self_excited=false".to_string(),
                "aero.rm.buffeting=false".to_string(),
            ],
        ),
    ] {
        let cfg = cases::get(cases::DEFAULT_CASE)
            .unwrap()
            .with_overrides(&sets)
            .unwrap();
        let model = build_model(&cfg).unwrap();
        let wind = Steady(WindSample {
            mean_speed: cfg.wind.mean_speed,
            u: 0.1,
            w: 0.2,
        });
        let mut x = model.initial_state(&wind.0, true, [0.0, 0.001, 0.001]);
        let mut rk = Rk4::new(x.len());
        let sys = Driven {
            model: &model,
            wind: &wind,
        };
        let label = format!("{label} ({} states)", x.len());
        c.bench_function(&label, |b| {
            b.iter(|| {
                rk.step(&sys, 0.0, &mut x, black_box(1e-3));
            })
        });
    }
}

criterion_group!(benches, rk4_step);
criterion_main!(benches);
