//! The batched section engine against N single-section runs: the same arithmetic, so the
//! same bits (no tolerance), over decks, RM switches, speeds from still air to above
//! flutter, per-section gusts, thread counts; and its divergence and input errors.

use aerodeck::aero::Motion;
use aerodeck::aero_state::{AeroInputs, AeroOutputs};
use aerodeck::batch::{
    Avx2Kernels, BatchError, ElementBatch, LaneKernel, LaneStages, LaneState, LaneSteps,
    RmLaneSteps, SectionBatch, MIN_SECTIONS_PER_THREAD,
};
use aerodeck::cases;
use aerodeck::config::Config;
use aerodeck::force_element::{ElementInputs, ForceElement};
use aerodeck::section::{build_model, Lane, SectionModel, SectionOutputs, WindLanes, LANES};
use aerodeck::simulation::{Simulation, StepSettings};
use aerodeck::wind::WindSample;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

fn config(case: &str, sets: &[&str]) -> Config {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    cases::get(case).unwrap().with_overrides(&sets).unwrap()
}

/// Section `i`'s wind at communication step `k`: its own mean speed from `speeds` and gusts
/// of its own phase (u up to 8 %, w up to 6 % of V: turbulence intensities of a real site).
fn wind(speeds: &[f64], i: usize, k: usize) -> WindSample {
    let v = speeds[i % speeds.len()];
    let (k, i) = (k as f64, i as f64);
    WindSample {
        mean_speed: v,
        u: 0.08 * v * (0.31 * k + i).sin(),
        w: 0.06 * v * (0.17 * k + 2.0 * i).cos(),
    }
}

/// The inputs of `n` force elements at communication step `k`: each its own wind
/// ([`wind`]) and a prescribed harmonic motion of its own phase (z up to 0.01 m, θ 0.05 ±
/// 0.01 rad) with its accelerations.
fn element_inputs(n: usize, k: usize) -> Vec<ElementInputs> {
    (0..n)
        .map(|i| {
            let phase = 0.05 * k as f64 + i as f64;
            ElementInputs {
                aero: AeroInputs {
                    wind: wind(&[0.1, 4.0, 13.3, 18.0], i, k),
                    motion: Motion {
                        disp: [0.0, 0.01 * phase.sin(), 0.05 + 0.01 * phase.cos()],
                        vel: [0.0, 0.12 * phase.cos(), -0.15 * phase.sin()],
                    },
                },
                acc: [0.0, -1.4 * phase.sin(), -2.2 * phase.cos()],
            }
        })
        .collect()
}

/// `sections` sections stepped `steps` times by `span` [s], batched (with `threads` and the
/// lane kernel `kernel`) and one by one: equal states, outputs and step counts, bit for bit.
fn compare(
    cfg: &Config,
    speeds: &[f64],
    sections: usize,
    steps: usize,
    span: f64,
    threads: usize,
    kernel: LaneKernel,
) {
    let model = build_model(cfg).unwrap();
    let settings = StepSettings::from_run(&cfg.run);
    let winds =
        |k: usize| -> Vec<WindSample> { (0..sections).map(|i| wind(speeds, i, k)).collect() };
    let offsets: Vec<[f64; 3]> = (0..sections)
        .map(|i| [0.0, 1e-3 * (i % 5) as f64, 2e-3 * (i % 3) as f64])
        .collect();
    let w0 = winds(0);
    let mut batch = SectionBatch::new(model.clone(), settings, 0.0, &w0, true, &offsets).unwrap();
    batch.set_threads(threads);
    batch.set_lane_kernel(kernel);
    let mut singles: Vec<Simulation> = (0..sections)
        .map(|i| Simulation::new(model.clone(), settings, 0.0, &w0[i], true, offsets[i]))
        .collect();
    let mut out = vec![SectionOutputs::default(); sections];
    for k in 0..steps {
        let w = winds(k);
        batch.advance_held(span, &w).unwrap();
        for (s, w) in singles.iter_mut().zip(&w) {
            s.advance_held(span, *w).unwrap();
        }
        batch.outputs(&w, &mut out).unwrap();
        for (i, s) in singles.iter_mut().enumerate() {
            assert_eq!(
                batch.state(i).to_vec(),
                s.state().as_slice(),
                "{} section {i} step {k}",
                cfg.name
            );
            assert_eq!(
                out[i],
                s.outputs(&w[i]),
                "{} section {i} step {k}",
                cfg.name
            );
        }
    }
    for (i, s) in singles.iter().enumerate() {
        assert_eq!(batch.steps(i), s.counters.steps, "section {i}");
    }
    assert_eq!(batch.time(), singles[0].time());
}

/// Full model (QSTC + RM states) and QSTC-only on both BB3T suspensions, the IABSE plate and
/// the Great Belt section (IABSE 11c), speeds 0.05 m/s (still air) to 20 m/s (above
/// configuration 2's flutter at 14.64 m/s): the sections' RK4 sub-step counts differ with V.
#[test]
fn batch_equals_single_runs_bit_for_bit() {
    let speeds = [0.05, 0.1, 0.5, 3.0, 9.0, 13.3, 16.0, 20.0];
    let qstc_only = ["aero.rm.self_excited=false", "aero.rm.buffeting=false"];
    for (case, sets) in [
        (cases::DEFAULT_CASE, &[][..]),
        (cases::DEFAULT_CASE, &qstc_only[..]),
        ("bb3t-c2-decay", &["wind.mean_speed=12.0"][..]),
        ("bb3t-c2-decay", &qstc_only[..]),
        ("iabse-11a", &[][..]),
        ("iabse-11c", &[][..]),
    ] {
        let cfg = config(case, sets);
        compare(&cfg, &speeds, 11, 60, 1e-3, 1, LaneKernel::Baseline);
        // a communication step of several RK4 steps, not a multiple of the step
        compare(&cfg, &speeds, 3, 10, 7.3e-3, 1, LaneKernel::Baseline);
    }
}

/// The outputs of a lane group flag a look-up beyond the static table as the single section
/// does, and count it: vertical gusts up to 30 % of V (flow angles up to ±17°, the bb3t
/// table ends at −6°), so that lanes of one group fall inside and outside the table at the
/// same step; QSTC-only and full model, with the baseline kernel and the CPU's fastest.
#[test]
fn lane_outputs_flag_the_table_ends_like_single_sections() {
    let qstc_only = ["aero.rm.self_excited=false", "aero.rm.buffeting=false"];
    let kernels = [LaneKernel::Baseline, aerodeck::fmi2::lane_kernel()];
    for (sets, kernel) in [&[][..], &qstc_only[..]]
        .into_iter()
        .flat_map(|s| kernels.map(|k| (s, k)))
    {
        let cfg = config(cases::DEFAULT_CASE, sets);
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let sections = 10;
        let winds = |k: usize| -> Vec<WindSample> {
            (0..sections)
                .map(|i| WindSample {
                    mean_speed: 13.3,
                    u: 0.0,
                    w: 0.3 * 13.3 * (0.4 * k as f64 + 1.3 * i as f64).sin(),
                })
                .collect()
        };
        let (w0, offsets) = (winds(0), vec![[0.0; 3]; sections]);
        let mut batch =
            SectionBatch::new(model.clone(), settings, 0.0, &w0, true, &offsets).unwrap();
        batch.set_lane_kernel(kernel);
        let mut singles: Vec<Simulation> = (0..sections)
            .map(|i| Simulation::new(model.clone(), settings, 0.0, &w0[i], true, offsets[i]))
            .collect();
        let mut out = vec![SectionOutputs::default(); sections];
        let mut flagged = [0, 0];
        for k in 0..6 {
            let w = winds(k);
            batch.advance_held(1e-3, &w).unwrap();
            batch.outputs(&w, &mut out).unwrap();
            for (i, s) in singles.iter_mut().enumerate() {
                s.advance_held(1e-3, w[i]).unwrap();
                assert_eq!(
                    out[i],
                    s.outputs(&w[i]),
                    "{sets:?} {} section {i} step {k}",
                    kernel.name()
                );
                flagged[usize::from(out[i].outside_table)] += 1;
            }
        }
        assert!(
            flagged[0] > 0 && flagged[1] > 0,
            "{sets:?} {}: inside/outside {flagged:?}",
            kernel.name()
        );
        let counted = batch.snapshot().outside_table;
        for (i, s) in singles.iter().enumerate() {
            assert_eq!(counted[i], s.counters.outside_table, "{sets:?} section {i}");
        }
    }
}

/// Split over 2 threads (enough sections for the split to happen), still bit for bit.
#[test]
fn threaded_batch_equals_single_runs() {
    let cfg = config(cases::DEFAULT_CASE, &[]);
    compare(
        &cfg,
        &[13.3, 11.0, 16.0],
        2 * MIN_SECTIONS_PER_THREAD + 3,
        4,
        1e-3,
        2,
        LaneKernel::Baseline,
    );
}

/// The force-element batch against N [`ForceElement`]s with prescribed motion and
/// accelerations of their own.
#[test]
fn element_batch_equals_single_elements() {
    for sets in [&[][..], &["aero.rm.buffeting=false"][..]] {
        let cfg = config(cases::DEFAULT_CASE, sets);
        let model = build_model(&cfg).unwrap().aero;
        let n = 9;
        let inputs = |k: usize| element_inputs(n, k);
        let (max_step, angle) = (2.5e-4, 0.5);
        let i0 = inputs(0);
        let mut batch = ElementBatch::new(model.clone(), max_step, angle, 0.0, &i0);
        let mut singles: Vec<ForceElement> = i0
            .iter()
            .map(|i| ForceElement::new(model.clone(), max_step, angle, 0.0, &i.aero))
            .collect();
        let mut out = vec![Default::default(); n];
        for k in 0..80 {
            let inp = inputs(k);
            batch.advance_extrapolated(1e-3, &inp).unwrap();
            for (s, i) in singles.iter_mut().zip(&inp) {
                s.advance_extrapolated(1e-3, i).unwrap();
            }
            batch.outputs(&inp, &mut out).unwrap();
            for (i, s) in singles.iter_mut().enumerate() {
                assert_eq!(batch.aux(i).to_vec(), s.aux(), "element {i} step {k}");
                assert_eq!(out[i], s.outputs(&inp[i]), "element {i} step {k}");
            }
        }
    }
}

/// Above flutter one section grows to the divergence angle: the batch names it, keeps every
/// section at the time before the step (as a single run keeps its state), refuses further
/// steps, and a snapshot from before the divergence brings it back. Full model (sections one
/// by one) and QSTC-only (a group of 8 structure-of-arrays lanes).
#[test]
fn diverging_section_stops_the_batch_at_its_time() {
    diverging_section_stops_at_its_time(&[], LaneKernel::Baseline);
    diverging_section_stops_at_its_time(&QSTC_ONLY, LaneKernel::Baseline);
}

const QSTC_ONLY: [&str; 2] = ["aero.rm.self_excited=false", "aero.rm.buffeting=false"];

fn diverging_section_stops_at_its_time(sets: &[&str], kernel: LaneKernel) {
    let cfg = config("bb3t-c2-decay", sets);
    let model = build_model(&cfg).unwrap();
    let settings = StepSettings::from_run(&cfg.run);
    // one full lane group: section 2 well above configuration 2's flutter speed
    // (14.64 m/s), the others below
    let speeds = [8.0, 10.0, 17.0, 12.0, 9.0, 11.0, 7.0, 13.0];
    let winds: Vec<WindSample> = (0..LANES)
        .map(|i| WindSample {
            mean_speed: speeds[i % speeds.len()],
            u: 0.0,
            w: 0.0,
        })
        .collect();
    let n = winds.len();
    let offsets = vec![[0.0, 0.01, 0.01]; n];
    let mut batch = SectionBatch::new(model, settings, 0.0, &winds, true, &offsets).unwrap();
    batch.set_lane_kernel(kernel);
    // 0.04 rad (2.3°) of growth beyond the largest initial rotation counts as diverged
    let theta0 = (0..n).map(|i| batch.state(i)[2].abs()).fold(0.0, f64::max);
    batch.settings.divergence_angle = theta0 + 0.04;
    let start = batch.snapshot();
    let mut diverged = None;
    for _ in 0..60_000 {
        let before: Vec<Vec<f64>> = (0..n).map(|i| batch.state(i).to_vec()).collect();
        let t = batch.time();
        match batch.advance_held(1e-3, &winds) {
            Ok(()) => {}
            Err(BatchError::Diverged { time, section, .. }) => {
                assert_eq!(time, t);
                for (i, b) in before.iter().enumerate() {
                    assert_eq!(batch.state(i).to_vec(), &b[..], "section {i} kept");
                }
                diverged = Some(section);
                break;
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert_eq!(
        diverged,
        Some(2),
        "the section above flutter diverges, first"
    );
    assert!(batch.state(2)[2].is_finite());
    assert!(matches!(
        batch.advance_held(1e-3, &winds),
        Err(BatchError::AlreadyDiverged { .. })
    ));
    batch.restore(&start).unwrap();
    assert_eq!(batch.time(), 0.0);
    batch.advance_held(1e-3, &winds).unwrap();
}

/// A snapshot restored into a batch that has run elsewhere continues as the original, bit
/// for bit: two full lane groups and a remainder of 3, full model and QSTC-only, per-section
/// gusts, the states, step counts and outputs after each of 20 further advances.
#[test]
fn restored_snapshot_continues_bit_for_bit() {
    for sets in [&[][..], &QSTC_ONLY[..]] {
        let cfg = config(cases::DEFAULT_CASE, sets);
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let n = 2 * LANES + 3;
        let speeds = [9.0, 11.0, 13.3];
        let winds = |k: usize| -> Vec<WindSample> { (0..n).map(|i| wind(&speeds, i, k)).collect() };
        let offsets: Vec<[f64; 3]> = (0..n).map(|i| [0.0, 1e-3 * i as f64, 1e-4]).collect();
        let new_batch = |offsets: &[[f64; 3]]| {
            SectionBatch::new(model.clone(), settings, 0.0, &winds(0), true, offsets).unwrap()
        };
        let mut original = new_batch(&offsets);
        for k in 0..20 {
            original.advance_held(1e-3, &winds(k)).unwrap();
        }
        let snapshot = original.snapshot();
        // another start, advanced elsewhere: nothing of its own state may survive the restore
        let mut restored = new_batch(&vec![[0.0, -0.01, -0.01]; n]);
        for k in 0..7 {
            restored.advance_held(1e-3, &winds(k)).unwrap();
        }
        restored.restore(&snapshot).unwrap();
        assert_eq!(restored.snapshot(), snapshot);
        let (mut a, mut b) = (
            vec![SectionOutputs::default(); n],
            vec![SectionOutputs::default(); n],
        );
        for k in 20..40 {
            for (batch, out) in [(&mut original, &mut a), (&mut restored, &mut b)] {
                batch.advance_held(1e-3, &winds(k)).unwrap();
                batch.outputs(&winds(k), out).unwrap();
            }
            for i in 0..n {
                let bits =
                    |b: &SectionBatch| b.state(i).iter().map(f64::to_bits).collect::<Vec<_>>();
                assert_eq!(
                    bits(&restored),
                    bits(&original),
                    "{sets:?} section {i} step {k}"
                );
                assert_eq!(restored.steps(i), original.steps(i));
                assert_eq!(b[i], a[i], "{sets:?} section {i} step {k}");
            }
        }
        let swing = (0..n).map(|i| {
            (original.state(i)[2] - snapshot.states[i * original.state(0).len() + 2]).abs()
        });
        assert!(
            swing.fold(0.0, f64::max) > 0.0,
            "the sections move after the snapshot"
        );
    }
}

/// Wrong input counts, bad steps and a non-RK4 integrator are refused with a clear error.
#[test]
fn bad_batch_input_is_refused() {
    let cfg = config(cases::DEFAULT_CASE, &[]);
    let model = build_model(&cfg).unwrap();
    let settings = StepSettings::from_run(&cfg.run);
    let w = vec![WindSample::default(); 3];
    let mut batch =
        SectionBatch::new(model.clone(), settings, 0.0, &w, true, &[[0.0; 3]; 3]).unwrap();
    let e = batch.advance_held(1e-3, &w[..2]).unwrap_err();
    assert!(
        e.to_string().contains("2 values given for a batch of 3"),
        "{e}"
    );
    for span in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            batch.advance_held(span, &w),
            Err(BatchError::InvalidStep(_))
        ));
    }
    let dopri = StepSettings {
        integrator: aerodeck::config::IntegratorKind::Dopri5,
        ..settings
    };
    let e = SectionBatch::new(model, dopri, 0.0, &w, true, &[[0.0; 3]; 3]).unwrap_err();
    assert_eq!(e, BatchError::Integrator);
    let mut elements = ElementBatch::new(
        build_model(&cfg).unwrap().aero,
        1e-3,
        0.3,
        0.0,
        &[ElementInputs::default()],
    );
    let mut tilted = ElementInputs::default();
    tilted.aero.motion.disp[2] = 0.4;
    let e = elements.advance_extrapolated(1e-3, &[tilted]).unwrap_err();
    assert!(
        e.to_string().contains("section 0") && e.to_string().contains("0.400"),
        "{e}"
    );
}

/// Many advances of a batch large enough to split, on 1, 2 and 3 threads (QSTC-only and full
/// model, per-section gusts, sub-step counts that differ between sections): the same states,
/// step counts and outputs bit for bit at every step; a clone of the 2-thread batch taken
/// half way (it starts workers of its own) goes on in step with it.
#[test]
fn thread_counts_give_the_same_bits_over_many_advances() {
    let qstc_only = ["aero.rm.self_excited=false", "aero.rm.buffeting=false"];
    for sets in [&[][..], &qstc_only[..]] {
        let cfg = config(cases::DEFAULT_CASE, sets);
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let sections = 3 * MIN_SECTIONS_PER_THREAD + 5;
        let speeds = [0.1, 6.0, 9.0, 11.0, 12.5];
        let winds =
            |k: usize| -> Vec<WindSample> { (0..sections).map(|i| wind(&speeds, i, k)).collect() };
        let offsets: Vec<[f64; 3]> = (0..sections)
            .map(|i| [0.0, 1e-3 * (i % 7) as f64, 1e-3 * (i % 3) as f64])
            .collect();
        let mut batches: Vec<SectionBatch> = [1, 2, 3]
            .iter()
            .map(|&threads| {
                let mut b =
                    SectionBatch::new(model.clone(), settings, 0.0, &winds(0), true, &offsets)
                        .unwrap();
                b.set_threads(threads);
                assert_eq!(b.threads(), threads);
                b
            })
            .collect();
        let mut out = vec![vec![SectionOutputs::default(); sections]; 4];
        let steps = 40;
        for k in 0..steps {
            if k == steps / 2 {
                let clone = batches[1].clone();
                assert_eq!(clone.threads(), 2);
                batches.push(clone);
            }
            let w = winds(k);
            for (b, out) in batches.iter_mut().zip(&mut out) {
                b.advance_held(1e-3, &w).unwrap();
                b.outputs(&w, out).unwrap();
            }
            for (b, o) in batches[1..].iter().zip(&out[1..]) {
                for i in 0..sections {
                    assert_eq!(
                        b.state(i).to_vec(),
                        batches[0].state(i).to_vec(),
                        "section {i} step {k}"
                    );
                    assert_eq!(b.steps(i), batches[0].steps(i), "section {i} step {k}");
                    assert_eq!(o[i], out[0][i], "section {i} step {k}");
                }
                assert_eq!(b.time(), batches[0].time());
            }
        }
    }
}

/// The force-element batch on 1, 2 and 3 threads: the same auxiliary states and outputs bit
/// for bit.
#[test]
fn threaded_element_batch_equals_one_thread() {
    let cfg = config(cases::DEFAULT_CASE, &[]);
    let model = build_model(&cfg).unwrap().aero;
    let n = 3 * MIN_SECTIONS_PER_THREAD + 1;
    let inputs = |k: usize| element_inputs(n, k);
    let mut batches: Vec<ElementBatch> = [1, 2, 3]
        .iter()
        .map(|&threads| {
            let mut b = ElementBatch::new(model.clone(), 2.5e-4, 0.5, 0.0, &inputs(0));
            b.set_threads(threads);
            assert_eq!(b.threads(), threads);
            b
        })
        .collect();
    let mut out = vec![vec![AeroOutputs::default(); n]; 3];
    for k in 0..20 {
        let inp = inputs(k);
        for (b, out) in batches.iter_mut().zip(&mut out) {
            b.advance_extrapolated(1e-3, &inp).unwrap();
            b.outputs(&inp, out).unwrap();
        }
        for (b, o) in batches[1..].iter().zip(&out[1..]) {
            for i in 0..n {
                assert_eq!(
                    b.aux(i).to_vec(),
                    batches[0].aux(i).to_vec(),
                    "element {i} step {k}"
                );
                assert_eq!(o[i], out[0][i], "element {i} step {k}");
            }
        }
    }
}

/// Sections above flutter only in the later chunks (on 2 threads all in the second, on 3 in
/// the second and the third), diverging at the same step: every thread count names the
/// first of them in index order at the same time, keeps every section at its state before
/// that step, and ends with the same bits.
#[test]
fn a_section_diverging_in_a_later_chunk_stops_the_batch() {
    for sets in [&[][..], &QSTC_ONLY[..]] {
        diverging_in_a_later_chunk(sets, LaneKernel::Baseline);
    }
}

fn diverging_in_a_later_chunk(sets: &[&str], kernel: LaneKernel) {
    {
        let cfg = config("bb3t-c2-decay", sets);
        let model = build_model(&cfg).unwrap();
        let settings = StepSettings::from_run(&cfg.run);
        let sections = 3 * MIN_SECTIONS_PER_THREAD + 5;
        // chunks of 392 sections on 2 threads, 264 on 3 (whole groups of 8 lanes)
        let above = [450, 451, 700];
        let winds: Vec<WindSample> = (0..sections)
            .map(|i| WindSample {
                mean_speed: if above.contains(&i) {
                    25.0
                } else {
                    [8.0, 10.0, 12.0][i % 3]
                },
                u: 0.0,
                w: 0.0,
            })
            .collect();
        let offsets = vec![[0.0, 0.01, 0.01]; sections];
        let mut ends = Vec::new();
        for threads in [1, 2, 3] {
            let mut batch =
                SectionBatch::new(model.clone(), settings, 0.0, &winds, true, &offsets).unwrap();
            batch.set_threads(threads);
            batch.set_lane_kernel(kernel);
            // 0.04 rad of growth beyond the largest initial rotation counts as diverged
            let theta0 = (0..sections)
                .map(|i| batch.state(i)[2].abs())
                .fold(0.0, f64::max);
            batch.settings.divergence_angle = theta0 + 0.04;
            let mut diverged = None;
            for _ in 0..60_000 {
                let before = batch.snapshot();
                match batch.advance_held(1e-3, &winds) {
                    Ok(()) => {}
                    Err(BatchError::Diverged { time, section, .. }) => {
                        assert_eq!(time, before.time);
                        let after = batch.snapshot();
                        assert_eq!(after.time, before.time);
                        assert!(after.states == before.states, "{threads} threads: all kept");
                        diverged = Some((section, time));
                        break;
                    }
                    Err(e) => panic!("{e}"),
                }
            }
            let (section, time) = diverged.expect("the sections above flutter diverge");
            assert_eq!(
                section, above[0],
                "{threads} threads: the first in index order"
            );
            ends.push((time, batch.snapshot()));
        }
        assert!(
            ends.iter().all(|e| e == &ends[0]),
            "{}: same ends",
            cfg.name
        );
    }
}

/// The AVX2 kernels of `aerodeck::fmi2::lane_kernel`, if this CPU has AVX2 (else the AVX2
/// tests say so and pass without running them).
fn avx2_kernel() -> Option<Avx2Kernels> {
    match aerodeck::fmi2::lane_kernel() {
        LaneKernel::Avx2(kernels) => Some(kernels),
        LaneKernel::Baseline => {
            eprintln!("no AVX2 on this CPU: the AVX2 kernels are not tested");
            None
        }
    }
}

/// The kernel is AVX2 exactly when the CPU has AVX2.
#[test]
fn lane_kernel_is_avx2_when_the_cpu_has_it() {
    let avx2 = matches!(aerodeck::fmi2::lane_kernel(), LaneKernel::Avx2(..));
    #[cfg(target_arch = "x86_64")]
    assert_eq!(avx2, std::arch::is_x86_feature_detected!("avx2"));
    #[cfg(not(target_arch = "x86_64"))]
    assert!(!avx2);
}

/// Lane groups the AVX2 lane kernels advanced (through [`counted_avx2`] and
/// [`counted_rm_avx2`]), QSTC-only and with RM states.
static AVX2_GROUPS: AtomicUsize = AtomicUsize::new(0);
static AVX2_RM_GROUPS: AtomicUsize = AtomicUsize::new(0);
static AVX2_STEPS: OnceLock<(LaneSteps, RmLaneSteps)> = OnceLock::new();

/// The AVX2 QSTC-only lane kernel, counting its calls.
fn counted_avx2(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut LaneState,
    stages: &mut LaneStages,
) {
    AVX2_GROUPS.fetch_add(1, Ordering::Relaxed);
    AVX2_STEPS.get().expect("set before use").0(model, winds, h, n, x, stages);
}

/// The AVX2 lane kernel with RM states, counting its calls.
fn counted_rm_avx2(
    model: &SectionModel,
    winds: &WindLanes,
    h: f64,
    n: usize,
    x: &mut [Lane],
    scratch: &mut [Lane],
) {
    AVX2_RM_GROUPS.fetch_add(1, Ordering::Relaxed);
    AVX2_STEPS.get().expect("set before use").1(model, winds, h, n, x, scratch);
}

/// The AVX2 kernels against the single runs bit for bit, as the baseline kernel above: the
/// full model and QSTC-only on both BB3T suspensions and the IABSE plate over still air to
/// above flutter, 11 and 3 sections (a remainder of 3 advancing one by one; 3: no full
/// group), several RK4 steps per advance; both models in 67 sections whose every full group
/// advances in lanes (counted; the full model also on the Great Belt section), and on 2
/// threads.
#[test]
fn avx2_kernel_equals_single_runs_bit_for_bit() {
    let Some(avx2) = avx2_kernel() else {
        return;
    };
    AVX2_STEPS.set((avx2.steps, avx2.rm_steps)).ok();
    let kernel = LaneKernel::Avx2(Avx2Kernels {
        steps: counted_avx2,
        rm_steps: counted_rm_avx2,
        rhs: avx2.rhs,
        outputs: avx2.outputs,
    });
    let speeds = [0.05, 0.1, 0.5, 3.0, 9.0, 13.3, 16.0, 20.0];
    for (case, sets) in [
        (cases::DEFAULT_CASE, &[][..]),
        (cases::DEFAULT_CASE, &QSTC_ONLY[..]),
        ("bb3t-c2-decay", &["wind.mean_speed=12.0"][..]),
        ("bb3t-c2-decay", &QSTC_ONLY[..]),
        ("iabse-11a", &[][..]),
    ] {
        let cfg = config(case, sets);
        compare(&cfg, &speeds, 11, 60, 1e-3, 1, kernel);
        compare(&cfg, &speeds, 3, 10, 7.3e-3, 1, kernel);
    }
    for (case, sets, counter) in [
        (cases::DEFAULT_CASE, &QSTC_ONLY[..], &AVX2_GROUPS),
        ("bb3t-c2-decay", &QSTC_ONLY[..], &AVX2_GROUPS),
        (cases::DEFAULT_CASE, &[][..], &AVX2_RM_GROUPS),
        ("bb3t-c2-decay", &[][..], &AVX2_RM_GROUPS),
        ("iabse-11a", &[][..], &AVX2_RM_GROUPS),
        ("iabse-11c", &[][..], &AVX2_RM_GROUPS),
    ] {
        let cfg = config(case, sets);
        let before = counter.load(Ordering::Relaxed);
        compare(&cfg, &[6.0, 9.0, 11.0, 12.5], 67, 40, 1e-3, 1, kernel);
        compare(&cfg, &[6.0, 9.0, 11.0, 12.5], 67, 5, 7.3e-3, 1, kernel);
        let groups = counter.load(Ordering::Relaxed) - before;
        assert_eq!(
            groups,
            45 * (67 / LANES),
            "{case} {sets:?}: every full group in the AVX2 kernel"
        );
    }
    let sections = 2 * MIN_SECTIONS_PER_THREAD + 3;
    for sets in [&[][..], &QSTC_ONLY[..]] {
        let cfg = config(cases::DEFAULT_CASE, sets);
        compare(&cfg, &[13.3, 11.0, 16.0, 9.0], sections, 4, 1e-3, 2, kernel);
    }
}

/// With the AVX2 kernels a section above flutter stops the batch at the same step and keeps
/// every section, also in a later thread's chunk, as with the baseline kernel.
#[test]
fn avx2_kernel_divergence_stops_the_batch_at_its_time() {
    let Some(avx2) = avx2_kernel() else {
        return;
    };
    let kernel = LaneKernel::Avx2(avx2);
    for sets in [&[][..], &QSTC_ONLY[..]] {
        diverging_section_stops_at_its_time(sets, kernel);
        diverging_in_a_later_chunk(sets, kernel);
    }
}
