//! The multimode bridge analysis (src/bridge/) against the single-section analysis it must
//! reduce to, and the IABSE 2a data it reads.
//!
//! Reduction: a uniform deck with one sine mode per DOF (y, z, θ) of the same shape has,
//! with the same lumping for masses and forces, generalised equations that ARE the section's
//! on the length L_eff = Σ_j L_j φ_j² (mass per metre m, I). So the multimode p-k flutter
//! speed equals `analysis::pk::FlutterSection::pk_flutter` of that section to the two
//! bisection tolerances (independent code: projection, state matrix, continuation).

use aerodeck::aero::derivatives::{motion_transfer, qstc_motion_transfer};
use aerodeck::aero::Coefficients;
use aerodeck::analysis::pk::FlutterSection;
use aerodeck::bridge::aeroelastic::Aeroelastic;
use aerodeck::bridge::buffeting::{Buffeting, BuffetingOptions};
use aerodeck::bridge::model::{Mode, Node, Section, Turbulence};
use aerodeck::bridge::{bb3_derivatives, BridgeModel};
use aerodeck::structure::Structure;
use aerodeck::wind::field::Decay;
use nalgebra::Complex;
use std::f64::consts::{PI, TAU};

type T3 = [[Complex<f64>; 3]; 3];

/// Uniform deck of span ℓ on `n` nodes, sine modes in y, z, θ with per-metre mass m, m, I.
fn uniform_deck(n: usize, span: f64, mass: f64, inertia: f64, f: [f64; 3], xi: f64) -> BridgeModel {
    let dx = span / (n - 1) as f64;
    let nodes: Vec<Node> = (0..n)
        .map(|j| Node {
            id: j + 1,
            x: j as f64 * dx,
            z: 0.0,
        })
        .collect();
    let strip: Vec<f64> = (0..n)
        .map(|j| if j == 0 || j == n - 1 { 0.5 * dx } else { dx })
        .collect();
    let phi: Vec<f64> = nodes.iter().map(|p| (PI * p.x / span).sin()).collect();
    let l_eff: f64 = phi.iter().zip(&strip).map(|(p, l)| p * p * l).sum();
    let modes = (0..3)
        .map(|r| Mode {
            frequency: f[r],
            mass: [mass, mass, inertia][r] * l_eff,
            damping_ratio: xi,
            character: ["lateral", "vertical", "torsional"][r].into(),
            shape: phi
                .iter()
                .map(|&p| {
                    let mut s = [0.0; 3];
                    s[r] = p;
                    s
                })
                .collect(),
        })
        .collect();
    BridgeModel {
        nodes,
        strip,
        modes,
        section: Section {
            chord: 31.0,
            air_density: 1.22,
            coefficients: Coefficients {
                drag: 0.0463,
                lift: -0.2062,
                moment: 0.1202,
                drag_slope: -0.1507,
                lift_slope: 4.2284,
                moment_slope: 1.2247,
                outside: false,
            },
        },
        turbulence: Turbulence {
            intensity: [0.1, 0.05],
            length_scale: [200.0, 20.0],
            decay: [
                Decay {
                    span: 10.0,
                    vertical: 10.0,
                },
                Decay {
                    span: 6.5,
                    vertical: 3.0,
                },
            ],
        },
    }
}

fn section_of(deck: &BridgeModel) -> FlutterSection {
    let l_eff = deck.modes[0].mass / 22_740.0;
    let k = |m: &Mode| m.mass * (TAU * m.frequency).powi(2);
    let c = |m: &Mode| 2.0 * m.damping_ratio * (k(m) * m.mass).sqrt();
    FlutterSection {
        structure: Structure {
            mass: [0, 1, 2].map(|r| deck.modes[r].mass),
            damping: [0, 1, 2].map(|r| c(&deck.modes[r])),
            stiffness: [0, 1, 2].map(|r| k(&deck.modes[r])),
            restrained: [false; 3],
            rest: [0.0; 3],
        },
        chord: deck.section.chord,
        air_density: deck.section.air_density,
        length: l_eff,
    }
}

/// Multimode p-k of the uniform deck = the section p-k, for the BB3 derivatives and the
/// linearised QSTC, over several frequency sets and node counts.
#[test]
fn uniform_deck_flutter_is_the_section_flutter() {
    let fd = bb3_derivatives().unwrap();
    let bb3 = |vs: f64| motion_transfer(&fd.at(vs, 0.0), vs);
    let c = uniform_deck(5, 100.0, 1.0, 1.0, [0.1; 3], 0.0)
        .section
        .coefficients;
    let qstc = |vs: f64| qstc_motion_transfer(&c, [0.0, 0.0, 0.5], vs);
    let transfers: [(&str, &dyn Fn(f64) -> T3); 2] = [("bb3", &bb3), ("qstc", &qstc)];
    for (name, t) in transfers {
        for (n, f) in [
            (21, [0.05, 0.10, 0.278]),
            (41, [0.08, 0.14, 0.30]),
            (11, [0.04, 0.20, 0.45]),
        ] {
            let deck = uniform_deck(n, 1624.0, 22_740.0, 2.47e6, f, 0.003);
            let ae = Aeroelastic::new(&deck, t);
            let speeds: Vec<f64> = (1..=400).map(|k| 0.5 * k as f64).collect();
            let bridge = ae.flutter(&speeds, 1e-3).unwrap();
            let section = section_of(&deck).pk_flutter(t, &speeds, 1e-3).unwrap();
            let rel = (bridge.speed / section.speed - 1.0).abs();
            println!(
                "{name} n={n} f={f:?}: bridge {:.3} m/s {:.4} Hz, section {:.3} m/s {:.4} Hz",
                bridge.speed, bridge.frequency, section.speed, section.frequency
            );
            // both bisect to 1e-3 m/s; the bridge interpolates ζ in its bracket
            assert!(rel < 2e-3 / section.speed + 1e-6, "{name} {f:?}: {rel}");
            assert!((bridge.frequency / section.frequency - 1.0).abs() < 2e-3);
        }
    }
}

#[test]
fn iabse_data_reads_with_strips_and_normalised_shapes() {
    let b = BridgeModel::iabse_2a().unwrap();
    assert_eq!(b.nodes.len(), 71);
    assert_eq!(b.modes.len(), 12);
    // strips sum to the deck length: 2696 m along x plus the camber of the tilted elements
    let total: f64 = b.strip.iter().sum();
    assert!(total > 2696.0 && total < 2697.0, "{total}");
    // each shape is normalised to 1 on its dominant DOF (modal.csv `normalised_to`)
    for (m, mode) in b.modes.iter().enumerate() {
        let dof = match mode.character.as_str() {
            c if c.starts_with("lateral") => 0,
            c if c.starts_with("vertical") => 1,
            _ => 2,
        };
        let max = mode.shape.iter().map(|s| s[dof].abs()).fold(0.0, f64::max);
        assert!((max - 1.0).abs() < 1e-3, "mode {}: max {max}", m + 1);
    }
    assert!(b.node_index(0).is_err() && b.node_index(72).is_err());
    assert!(b
        .clone()
        .with_modes(&[13])
        .unwrap_err()
        .to_string()
        .contains("mode 13"));
}

/// Buffeting of the IABSE deck at 30 m/s (modes 1, 2, 9): finite, and the admittance gives
/// less response than quasi-steady forces. Full coherence gives more response at midspan
/// in z and θ, where the symmetric modes 1 and 9 act (an antisymmetric mode's generalised
/// force would vanish under full coherence, so no ordering holds in general).
#[test]
fn buffeting_orders_with_coherence_and_admittance() {
    let b = BridgeModel::iabse_2a()
        .unwrap()
        .with_modes(&[1, 2, 9])
        .unwrap();
    let fd = bb3_derivatives().unwrap();
    let t = |vs: f64| motion_transfer(&fd.at(vs, 0.0), vs);
    let ae = Aeroelastic::new(&b, &t);
    let v = 30.0;
    let narrowest = ae.sweep(&[v]).unwrap()[0]
        .iter()
        .map(|p| 2.0 * p.damping_ratio * p.frequency)
        .fold(f64::INFINITY, f64::min);
    let run = |admittance, coherence| {
        let o = BuffetingOptions {
            admittance,
            coherence,
            ..BuffetingOptions::default()
        };
        Buffeting::new(&ae, v, o)
            .unwrap()
            .node_stats(&[36, 26], narrowest)
            .unwrap()
    };
    let (base, full, qs) = (run(true, true), run(true, false), run(false, true));
    for i in 0..2 {
        for r in 0..3 {
            // (an antisymmetric mode has no motion at midspan: σ = 0 there exactly)
            let s = base[i].sigma[r];
            assert!(
                s.is_finite() && s >= 0.0,
                "node {} dof {r}: {s}",
                base[i].node
            );
            if s > 0.0 {
                // χ ≤ 1 scales the whole response PSD by χ²(f) < 1
                assert!(qs[i].sigma[r] > s);
            }
        }
    }
    assert!(full[0].sigma[2] > base[0].sigma[2]);
    assert!(Buffeting::new(&ae, 0.0, BuffetingOptions::default()).is_err());
}

/// The generalised buffeting force spectrum of the IABSE 2a deck is the double sum over node
/// pairs Σ_ij P_mi P_nj S_c Coh_c(i, j) (χ ½ρVB)², summed here pair by pair with the wind
/// field's own coherence function, over speeds and frequencies where the coherence of
/// separations of several hundred metres is not negligible (C_w Δx f/V ≈ 1 at 400 m,
/// 0.02 Hz, 60 m/s). Agreement to round-off (1e-9 of the diagonal), so a coherence lost for
/// far node pairs (the separation once recovered as −ln exp(−d), +∞ for d > 745) fails.
#[test]
fn modal_force_spectrum_is_the_double_sum_over_node_pairs() {
    use aerodeck::aero::admittance::davenport;
    use aerodeck::aero::derivatives::qstc_admittance;
    use aerodeck::wind::field::coherence;
    use aerodeck::wind::turbulence::{von_karman_u, von_karman_w};
    let b = BridgeModel::iabse_2a().unwrap();
    let fd = bb3_derivatives().unwrap();
    let t = |vs: f64| motion_transfer(&fd.at(vs, 0.0), vs);
    let ae = Aeroelastic::new(&b, &t);
    let (sec, tu) = (b.section, b.turbulence);
    let g = qstc_admittance(&sec.coefficients).map(|x| x.re);
    let s = [1.0, 1.0, sec.chord];
    let p = |m: usize, j: usize, c: usize| -> f64 {
        (0..3)
            .map(|r| b.strip[j] * b.modes[m].shape[j][r] * s[r] * g[2 * r + c])
            .sum()
    };
    for v in [15.0, 60.0] {
        let buf = Buffeting::new(&ae, v, BuffetingOptions::default()).unwrap();
        for f in [0.005, 0.02, 0.1, 0.3] {
            let sq = buf.modal_force_psd(f);
            let q2 = (0.5 * sec.air_density * v * sec.chord * davenport(f, sec.chord, v)).powi(2);
            let spectra = [
                von_karman_u(f, tu.intensity[0] * v, tu.length_scale[0], v),
                von_karman_w(f, tu.intensity[1] * v, tu.length_scale[1], v),
            ];
            for (m, n) in [(1, 1), (2, 2), (8, 8), (0, 0), (2, 4), (2, 8)] {
                let mut direct = 0.0;
                for (c, sc) in spectra.iter().enumerate() {
                    for (i, a) in b.nodes.iter().enumerate() {
                        for (j, bn) in b.nodes.iter().enumerate() {
                            let coh = coherence(tu.decay[c], [a.x, a.z], [bn.x, bn.z], f, v);
                            direct += q2 * sc * p(m, i, c) * p(n, j, c) * coh;
                        }
                    }
                }
                let scale = (sq[(m, m)].re * sq[(n, n)].re).sqrt();
                assert!(
                    (sq[(m, n)].re - direct).abs() <= 1e-9 * scale
                        && sq[(m, n)].im.abs() <= 1e-9 * scale,
                    "V {v} m/s, f {f} Hz, S_Q[{}][{}] = {} against the double sum {direct}",
                    m + 1,
                    n + 1,
                    sq[(m, n)]
                );
            }
        }
    }
}

/// The section model of the co-simulation's force FMUs (examples/python/iabse_2a_section.toml).
fn fmu_section() -> aerodeck::aero_state::AeroModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/python/iabse_2a_section.toml");
    let cfg = aerodeck::config::Config::from_file(&path).unwrap();
    aerodeck::section::build_model(&cfg).unwrap().aero
}

#[test]
fn linearised_section_depends_on_reduced_velocity_only_and_realises_the_derivatives() {
    use aerodeck::bridge::section_transfer::LinearisedSection;
    let aero = fmu_section();
    let fd = bb3_derivatives().unwrap();
    let (slow, fast) = (
        LinearisedSection::new(&aero, 12.0, 0.0).unwrap(),
        LinearisedSection::new(&aero, 70.0, 0.0).unwrap(),
    );
    // the data's V* range (1.3–17), swept on points between the tabulated ones
    for vs in [1.6, 2.7, 4.3, 6.1, 8.8, 11.9, 15.2] {
        let (a, b) = (slow.motion_transfer(vs), fast.motion_transfer(vs));
        let m = motion_transfer(&fd.at(vs, 0.0), vs);
        for r in 0..3 {
            for c in 0..3 {
                // the model is written in reduced time: equal to the central differences'
                // error (≈ 1e-10 relative), bounded here at 1e-6 of the row's scale
                let scale = m[r].iter().map(|x| x.norm()).fold(0.1, f64::max);
                assert!(
                    (a[r][c] - b[r][c]).norm() < 1e-6 * scale,
                    "V* {vs} T{r}{c}: {} at 12 m/s, {} at 70 m/s",
                    a[r][c],
                    b[r][c]
                );
                // QSTC + RM realise the tabulated derivatives to the RM fit errors of
                // data/rm/bb3nt-errors.csv (≤ 2 % mean per term, up to ≈ 5× that locally)
                assert!(
                    (a[r][c] - m[r][c]).norm() < 0.1 * scale,
                    "V* {vs} T{r}{c}: section {} vs derivatives {}",
                    a[r][c],
                    m[r][c]
                );
            }
        }
    }
    assert!(LinearisedSection::new(&aero, 0.0, 0.0).is_err());
    assert!(LinearisedSection::new(&aero, 30.0, f64::NAN).is_err());
}

#[test]
fn every_branch_keeps_its_own_mode_and_the_section_flutters_as_its_derivatives() {
    use aerodeck::bridge::section_transfer::LinearisedSection;
    let b = BridgeModel::iabse_2a().unwrap();
    let fd = bb3_derivatives().unwrap();
    let t = |vs: f64| motion_transfer(&fd.at(vs, 0.0), vs);
    let ae = Aeroelastic::new(&b, &t);
    // close modes (7/8 at 0.1827/0.1866 Hz, 9/10 at 0.2784/0.2815 Hz) stay distinct when
    // followed from 15 m/s to 60 m/s
    let at60 = &ae.sweep_from(15.0, &[60.0]).unwrap()[0];
    for i in 0..at60.len() {
        for j in 0..i {
            let (p, q) = (at60[i], at60[j]);
            assert!(
                (p.frequency - q.frequency).abs() > 1e-6
                    || (p.damping_ratio - q.damping_ratio).abs() > 1e-6,
                "branches {} and {} merged at 60 m/s: {p:?}",
                j + 1,
                i + 1
            );
        }
    }
    // branches started at 60 m/s (every damping ratio positive there, both models)
    let scan: Vec<f64> = (121..=160).map(|k| k as f64 * 0.5).collect();
    let f_derivatives = ae.flutter_from(60.0, &scan, 0.01).unwrap();
    let aero = fmu_section();
    let lin = LinearisedSection::new(&aero, 30.0, 0.0).unwrap();
    let tl = |vs: f64| lin.motion_transfer(vs);
    let f_section = Aeroelastic::new(&b, &tl)
        .flutter_from(60.0, &scan, 0.01)
        .unwrap();
    // the RMs realise the derivatives to ≈ 2 % per term (bb3nt-errors.csv); the flutter
    // speed, an integral of them, moves by less than 1 %
    assert_eq!(f_derivatives.mode, f_section.mode);
    assert!(
        (f_section.speed / f_derivatives.speed - 1.0).abs() < 0.01,
        "{f_section:?} vs {f_derivatives:?}"
    );
}
