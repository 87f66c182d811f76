//! Must-show 1 and 3 of the core: the QSTC Jacobian equals the closed-form matrices of
//! eq. 1-43..1-45; steady runs settle at the Newton equilibrium; zero force at zero relative
//! wind; no energy gain without wind.

use aerodeck::aero::{Motion, Qstc};
use aerodeck::cases;
use aerodeck::section::build_model;
use aerodeck::wind::WindSample;
use nalgebra::{Matrix3, Matrix3x2};

fn bb3t_qstc(v: f64) -> Qstc {
    let cfg = cases::get("bb3t-c1-test1-3")
        .unwrap()
        .with_overrides(&[format!("wind.mean_speed={v}")])
        .unwrap();
    build_model(&cfg).unwrap().aero.qstc
}

/// Central-difference Jacobians of the nonlinear forces at rest at angle θ0 (slow angle θ0).
fn numerical(q: &Qstc, theta0: f64, v: f64) -> (Matrix3<f64>, Matrix3<f64>, Matrix3x2<f64>) {
    let f = |disp: [f64; 3], vel: [f64; 3], u: f64, w: f64| {
        let wind = WindSample {
            mean_speed: v,
            u,
            w,
        };
        q.forces(&Motion { disp, vel }, &wind, theta0).force
    };
    let base = [0.0, 0.0, theta0];
    let mut k = Matrix3::zeros();
    let mut r = Matrix3::zeros();
    let mut a = Matrix3x2::zeros();
    for j in 0..3 {
        // PCHIP is C¹ only: at a knot (the bb3t anchors 0°, 3°, 6° are knots) a central
        // difference errs by O(h·|jump of C''|); h = 1e-8 keeps that ~1e-8 relative, with
        // round-off ε/h ≈ 1e-8 as well — both far inside the 1e-6 tolerance.
        let h = 1e-8;
        let (mut dp, mut dm) = (base, base);
        dp[j] += h;
        dm[j] -= h;
        let (fp, fm) = (f(dp, [0.0; 3], 0.0, 0.0), f(dm, [0.0; 3], 0.0, 0.0));
        let (mut vp, mut vm) = ([0.0; 3], [0.0; 3]);
        vp[j] += h;
        vm[j] -= h;
        let (gp, gm) = (f(base, vp, 0.0, 0.0), f(base, vm, 0.0, 0.0));
        for i in 0..3 {
            // F ≈ F0 − K x̄ − R ẋ + A b
            k[(i, j)] = -(fp[i] - fm[i]) / (2.0 * h);
            r[(i, j)] = -(gp[i] - gm[i]) / (2.0 * h);
        }
    }
    for (j, (du, dw)) in [(1.0, 0.0), (0.0, 1.0)].iter().enumerate() {
        let h = 1e-8 * v; // b = (u/V, w/V): a step of 1e-8 in b (see the C¹ note above)
        let fp = f(base, [0.0; 3], du * h, dw * h);
        let fm = f(base, [0.0; 3], -du * h, -dw * h);
        for i in 0..3 {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * 1e-8);
        }
    }
    (k, r, a)
}

fn assert_close<const C: usize>(
    name: &str,
    num: &nalgebra::SMatrix<f64, 3, C>,
    closed: &nalgebra::SMatrix<f64, 3, C>,
) {
    // 1e-6 relative to the largest entry (the tolerance); the step sizes above keep
    // truncation and round-off near 1e-8.
    let scale = closed.amax().max(1e-30);
    let err = (num - closed).amax() / scale;
    assert!(
        err < 1e-6,
        "{name}: relative error {err:e}\nnumerical {num}\nclosed form {closed}"
    );
}

#[test]
fn jacobian_matches_closed_form_at_0_3_6_degrees() {
    let v = 12.0;
    let q = bb3t_qstc(v);
    for deg in [0.0f64, 3.0, 6.0] {
        let theta0 = deg.to_radians();
        let (k, r, a) = numerical(&q, theta0, v);
        let m = q.linearization(theta0, v);
        assert_close(&format!("K_aQ at {deg}°"), &k, &m.stiffness);
        assert_close(&format!("R_aQ at {deg}°"), &r, &m.damping);
        assert_close(&format!("A_mQ at {deg}°"), &a, &m.admittance);
        // the B1 terms are really present in the θ̇ column
        assert!(m.damping[(1, 2)].abs() > 0.0 && m.damping[(2, 2)].abs() > 0.0);
    }
}

#[test]
fn zero_relative_wind_gives_zero_force() {
    let q = bb3t_qstc(10.0);
    // the section moves with the air: V + u − ẏ = 0 and w − ż − B1 θ̇ = 0 for every component
    let wind = WindSample {
        mean_speed: 10.0,
        u: -2.0,
        w: 0.7,
    };
    let motion = Motion {
        disp: [0.01, -0.02, 0.03],
        vel: [8.0, 0.7, 0.0],
    };
    let f = q.forces(&motion, &wind, 0.03).force;
    assert_eq!(f, [0.0; 3]);
}

#[test]
fn steady_wind_run_settles_at_newton_equilibrium() {
    // Start at rest at zero, not at the equilibrium; after the transient has decayed the
    // mean over the last 20 s equals the Newton solution. Damping ξ≈0.4 % + aerodynamic
    // damping: 200 s is > 40 decay time constants 1/(ξω) of the slowest mode... the residual
    // transient amplitude e^{-ξωt}·x0 is checked against the tolerance below.
    let mut cfg = cases::get("bb3t-c1-test1-3").unwrap();
    cfg.wind.harmonics.clear();
    cfg.wind.mean_speed = 10.0;
    cfg.run.duration = 200.0;
    cfg.run.dt = 0.01;
    cfg.run.substeps = 2;
    cfg.run.start_at_equilibrium = false;
    let out = aerodeck::run::run(&cfg, None).unwrap();
    let eq = out.equilibrium;
    assert!(
        eq.disp[2].abs() > 1e-4,
        "wind must deflect the section (θ0 = {})",
        eq.disp[2]
    );
    let n = out.series.len();
    let tail = n - 2000;
    for (i, name) in [(1, "z"), (2, "theta")] {
        let x = &out.series.channel(name).unwrap()[tail..];
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        // 1e-4 relative to the static deflection: far above integration error (RK4 at
        // ωh ≈ 0.075, ~1e-8) and the decayed transient.
        assert!(
            (mean - eq.disp[i]).abs() < 1e-4 * eq.disp[i].abs().max(1e-6),
            "{name}: mean {mean} vs Newton {}",
            eq.disp[i]
        );
    }
}

#[test]
fn mechanical_energy_never_increases_without_wind() {
    let cfg = cases::get("bb3t-c1-decay").unwrap();
    let model = build_model(&cfg).unwrap();
    let out = aerodeck::run::run(&cfg, None).unwrap();
    let s = &out.series;
    let ch = |n| s.channel(n).unwrap();
    let (y, z, th, yd, zd, thd) = (
        ch("y"),
        ch("z"),
        ch("theta"),
        ch("ydot"),
        ch("zdot"),
        ch("thetadot"),
    );
    let first = model
        .structure
        .energy(&[y[0], z[0], th[0]], &[yd[0], zd[0], thd[0]]);
    assert!(first > 0.0);
    let mut last = f64::INFINITY;
    for i in 0..s.len() {
        let e = model
            .structure
            .energy(&[y[i], z[i], th[i]], &[yd[i], zd[i], thd[i]]);
        // RK4 on a damped oscillator is dissipative at ωh ≈ 0.075: the energy must not grow
        // by more than round-off between samples.
        assert!(
            e <= last * (1.0 + 1e-12),
            "energy grew at sample {i}: {e} > {last}"
        );
        last = e;
    }
    assert!(
        last < 0.5 * first,
        "the structural damping must dissipate energy: {last} vs {first}"
    );
}
