//! Output files: `report.json`, `report.md`, `model.toml` (the config with the effects
//! added, runnable by `aerodeck simulate`) and PNG plots: measured vs simulated before and
//! after (time histories and PSDs), the high-band envelope against the slow angle, and a
//! time–frequency map of the residual.

use super::spectral::{band_pass, envelope};
use super::{DiagnoseError, MeasuredRecord, Report};
use crate::report::heatmap::{heatmap, Grid};
use crate::report::plot::{stacked, Curve, Panel};
use crate::signal::welch;
use serde_json::json;
use std::fmt::Write;
use std::path::{Path, PathBuf};

fn out_err(path: &Path, e: impl std::fmt::Display) -> DiagnoseError {
    DiagnoseError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Write every output into `dir`; `measured_paths` (one per record, if the records came
/// from files) become the recorded wind of model.toml so that `aerodeck simulate` replays
/// the first record. Returns the files written.
pub fn write_outputs(
    report: &Report,
    records: &[MeasuredRecord],
    measured_paths: &[PathBuf],
    dir: &Path,
) -> Result<Vec<PathBuf>, DiagnoseError> {
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e))?;
    let mut files = Vec::new();
    let model = dir.join("model.toml");
    let mut cfg = report.config.clone();
    if let (Some(p), Some(r)) = (measured_paths.first(), records.first()) {
        cfg.wind.csv = Some(std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()));
        cfg.wind.mean_speed = r.mean_speed();
        cfg.wind.harmonics.clear();
        cfg.wind.turbulence = None;
        cfg.run.dt = r.dt;
        cfg.run.duration = r.duration();
    }
    let mut text = String::from(
        "# Written by `aerodeck diagnose`: the given model with the missing effects added.\n",
    );
    for e in &report.missing_effects {
        let _ = writeln!(
            text,
            "# added: {}{}",
            e.name,
            e.switch
                .as_ref()
                .map(|s| format!(" ({s})"))
                .unwrap_or_default()
        );
    }
    text.push_str(&cfg.to_toml());
    std::fs::write(&model, text).map_err(|e| out_err(&model, e))?;
    files.push(model.clone());

    let json_path = dir.join("report.json");
    let mut value = serde_json::to_value(report).expect("report serialises");
    value["model_config"] = json!(model.display().to_string());
    value["units"] = json!({
        "fit_percent": "% (Ljung NRMSE fit 100(1 − ‖y − ŷ‖/‖y − ȳ‖) on the held-out block)",
        "gap_percent": "% (100 − fit_percent)",
        "frequencies": "Hz", "times": "s", "speeds": "m/s",
        "statistic values": "- (ratios and correlations; see each `meaning`)",
    });
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&value).expect("JSON"),
    )
    .map_err(|e| out_err(&json_path, e))?;
    files.push(json_path);

    let md = dir.join("report.md");
    std::fs::write(&md, markdown(report, &model)).map_err(|e| out_err(&md, e))?;
    files.push(md);
    files.extend(plots(report, &report.used_records, dir)?);
    Ok(files)
}

fn markdown(r: &Report, model: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Discrepancy diagnosis\n\n**Verdict: `{}`**\n",
        r.verdict.as_str()
    );
    if r.given_model_diverges.is_empty() {
        let _ = writeln!(
            s,
            "Held-out gap (RMS over channels of ‖y − ŷ‖/‖y − ȳ‖): {:.2} % before, {:.2} % after.\n",
            r.gap_before.overall_gap_percent, r.gap_after.overall_gap_percent
        );
    } else {
        for d in &r.given_model_diverges {
            let _ = writeln!(
                s,
                "**The given model diverges** on {} at t = {:.2} s ({}); the measured response is bounded.",
                d.record, d.time_s, d.reason
            );
        }
        let _ = writeln!(
            s,
            "\nHeld-out gap (RMS over channels of ‖y − ŷ‖/‖y − ȳ‖): before undefined (diverges; the first round is scored against the record's own variance, ŷ = the block means, 100 %), {:.2} % after.\n",
            r.gap_after.overall_gap_percent
        );
    }
    let _ = writeln!(
        s,
        "Noise floor (the gap sensor noise alone gives): {:.2} % (standard error of F² from the fit: {:.0} %, {}; estimated against {}); a gap is within it when G² ≤ F² × {:.3}. Method: {}.\n\n| record | channel | floor [%] | sensor noise [%] | inter-sample input [%] | noise σ | noise corner [Hz] | response-free bins [%] |\n|---|---|---|---|---|---|---|---|",
        r.noise_floor.overall_percent,
        100.0 * r.noise_floor.relative_error_of_square,
        if r.noise_floor.is_determined() {
            "determined"
        } else {
            "undetermined: it cannot call a gap noise"
        },
        r.noise_floor.estimated_against,
        r.noise_floor.tolerance_factor,
        r.noise_floor.method
    );
    for c in &r.noise_floor.channels {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.2} | {:.3} | {:.3e} {} | {} | {:.0} |",
            c.record,
            c.channel,
            c.floor_percent,
            c.sensor_noise_percent,
            c.inter_sample_input_percent,
            c.noise_std,
            super::blocks::unit(&c.channel),
            c.noise
                .and_then(|m| m.corner_hz())
                .map_or("white".to_string(), |f| format!("{f:.2}")),
            100.0 * c.free_bin_fraction
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "## Records\n\n| record | V [m/s] | dt [s] | duration [s] | channels | training [s] | held out [s] |\n|---|---|---|---|---|---|---|");
    for x in &r.records {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {:.1} | {} | {:.1}–{:.1} | {:.1}–{:.1} |",
            x.origin,
            x.mean_speed_m_per_s,
            x.sample_interval_s,
            x.duration_s,
            x.channels.join(", "),
            x.training_block_s[0],
            x.training_block_s[1],
            x.held_out_block_s[0],
            x.held_out_block_s[1]
        );
    }
    let _ = writeln!(s, "\n## Gap per channel and band (held-out block, fit %; gap = 100 − fit)\n\n| record | channel | fit before [%] | fit after [%] | bands before → after [%] |\n|---|---|---|---|---|");
    for (b, a) in r.gap_before.channels.iter().zip(&r.gap_after.channels) {
        let bands: Vec<String> = b
            .bands
            .iter()
            .zip(&a.bands)
            .map(|(x, y)| {
                format!(
                    "{} ({:.2}–{:.2} Hz): {:.1} → {:.1}",
                    x.band, x.f_lo_hz, x.f_hi_hz, x.fit_percent, y.fit_percent
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} [{}] | {:.2} | {:.2} | {} |",
            b.record,
            b.channel,
            b.unit,
            b.fit_percent,
            a.fit_percent,
            bands.join("; ")
        );
    }
    let _ = writeln!(s, "\n## Missing effects (in the order added)\n");
    if r.missing_effects.is_empty() {
        let _ = writeln!(s, "None.");
    }
    for e in &r.missing_effects {
        let _ = writeln!(s, "### `{}` ({})\n", e.name, e.kind);
        if let Some(sw) = &e.switch {
            let _ = writeln!(s, "Switch: `{sw}`.");
        }
        if let Some(w) = e.added_with {
            let _ = writeln!(
                s,
                "Added as a pair with `{w}` (no single candidate closed half the excess; the figures below are the pair's)."
            );
        }
        for p in &e.parameters {
            let _ = writeln!(
                s,
                "- `{}` = {:.5} ± {:.5} {} (was {:.5})",
                p.key, p.value, p.std, p.unit, p.start_value
            );
        }
        let _ = writeln!(
            s,
            "- held-out gap {:.2} % → {:.2} %, Δcriterion {:.1}",
            e.gap_before.overall_gap_percent, e.gap_after.overall_gap_percent, e.delta_criterion
        );
        for v in &e.evidence {
            let _ = writeln!(s, "- evidence: {}", evidence_line(v));
        }
        s.push('\n');
    }
    if !r.unexplained_evidence.is_empty() {
        let _ = writeln!(s, "## Significant gap no candidate explains\n");
        for v in &r.unexplained_evidence {
            let _ = writeln!(s, "- {}", evidence_line(v));
        }
    }
    if !r.trials.is_empty() {
        let _ = writeln!(s, "\n## Candidates fitted (every candidate, every round; the held-out criterion decides)\n\n| round | effect | significance rank | best p | held-out gap [%] | Δcriterion | excess over floor closed [%] | parameters |\n|---|---|---|---|---|---|---|---|");
        for t in &r.trials {
            let ps: Vec<String> = t
                .parameters
                .iter()
                .map(|p| format!("{} = {:.5} ± {:.5} {}", p.key, p.value, p.std, p.unit))
                .collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1e} | {:.2} | {:.1} | {:.0} | {} |",
                t.round,
                t.with
                    .map_or(t.name.to_string(), |w| format!("{w} + {}", t.name)),
                t.significance_rank,
                t.best_p_value,
                t.held_out_gap_percent,
                t.delta_criterion,
                100.0 * t.excess_closed,
                ps.join("; ")
            );
        }
    }
    for n in &r.notes {
        let _ = writeln!(s, "\nNote: {n}");
    }
    let _ = writeln!(
        s,
        "\nSignificance: {} phase-randomised surrogates of the training residual per test, Bonferroni at family level {}. Score: {}.\n\nUpdated model: `{}`. Plots: timeseries_*.png, psd_*.png, envelope_*.png, residual_tf_*.png.",
        r.options.surrogates, r.options.family_alpha, r.options.criterion, model.display()
    );
    s
}

fn evidence_line(v: &super::Evidence) -> String {
    format!(
        "{} on {} / {} in {} ({:.3}–{:.3} Hz) = {:.4} {}, z = {:.2}, p = {:.2e} (level {:.1e}); largest gap at {:.1}–{:.1} s ({:.0} % of its energy)",
        v.statistic, v.record, v.channel, v.band, v.f_lo_hz, v.f_hi_hz, v.value, v.value_unit, v.z, v.p_value, v.alpha_per_test,
        v.gap_window_s[0], v.gap_window_s[1], 100.0 * v.gap_energy_fraction_in_window
    )
}

type Psds = (String, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn plots(
    r: &Report,
    records: &[MeasuredRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, DiagnoseError> {
    let mut files = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let b = &r.blocks[i];
        let held = b.held.clone();
        let t: Vec<f64> = held.clone().map(|k| k as f64 * rec.dt).collect();
        let shown = held.start..(held.start + (30.0 / rec.dt) as usize).min(held.end);
        let ts: Vec<f64> = shown.clone().map(|k| k as f64 * rec.dt).collect();
        let mut panels_ts = Vec::new();
        let mut panels_psd = Vec::new();
        // per channel: (name, frequencies, log10 PSD measured, before, after)
        let mut store: Vec<Psds> = Vec::new();
        for (c, (name, y)) in rec.channels.iter().enumerate() {
            let seg = (held.len() / 8).clamp(64, 8192).min(held.len());
            let psd = |x: &[f64]| welch(x, 1.0 / rec.dt, seg, 0.5);
            let (pm, pb, pa) = (
                psd(&y[held.clone()]),
                psd(&r.sims_before[i].channels[c][held.clone()]),
                psd(&r.sims_after[i].channels[c][held.clone()]),
            );
            let lg = |p: &crate::signal::Psd| {
                p.density
                    .iter()
                    .map(|d| d.max(1e-300).log10())
                    .collect::<Vec<f64>>()
            };
            store.push((name.clone(), pm.freq.clone(), lg(&pm), lg(&pb), lg(&pa)));
        }
        let fmax = r.bands[i].iter().map(|b| b.f_hi_hz).fold(0.0, f64::max) * 1.5;
        let labels: Vec<String> = rec
            .channels
            .iter()
            .map(|(n, _)| format!("{n} [{}]", super::blocks::unit(n)))
            .collect();
        let psd_labels: Vec<String> = rec
            .channels
            .iter()
            .map(|(n, _)| format!("log10 PSD {n} [{}²/Hz]", super::blocks::unit(n)))
            .collect();
        let cut: Vec<usize> = store
            .iter()
            .map(|s| s.1.iter().take_while(|f| **f <= fmax).count())
            .collect();
        for (c, (_, y)) in rec.channels.iter().enumerate() {
            panels_ts.push(Panel {
                y_label: &labels[c],
                curves: vec![
                    Curve {
                        label: "measured",
                        x: &ts,
                        y: &y[shown.clone()],
                    },
                    Curve {
                        label: "before",
                        x: &ts,
                        y: &r.sims_before[i].channels[c][shown.clone()],
                    },
                    Curve {
                        label: "after",
                        x: &ts,
                        y: &r.sims_after[i].channels[c][shown.clone()],
                    },
                ],
            });
            let (_, f, pm, pb, pa) = &store[c];
            let n = cut[c];
            panels_psd.push(Panel {
                y_label: &psd_labels[c],
                curves: vec![
                    Curve {
                        label: "measured",
                        x: &f[..n],
                        y: &pm[..n],
                    },
                    Curve {
                        label: "before",
                        x: &f[..n],
                        y: &pb[..n],
                    },
                    Curve {
                        label: "after",
                        x: &f[..n],
                        y: &pa[..n],
                    },
                ],
            });
        }
        let p = dir.join(format!("timeseries_{i}.png"));
        stacked(
            &p,
            &format!("{}: held-out block, measured vs simulated", rec.origin),
            "time [s]",
            &panels_ts,
        )
        .map_err(|e| out_err(&p, e))?;
        files.push(p);
        let p = dir.join(format!("psd_{i}.png"));
        stacked(
            &p,
            &format!("{}: PSD on the held-out block", rec.origin),
            "frequency [Hz]",
            &panels_psd,
        )
        .map_err(|e| out_err(&p, e))?;
        files.push(p);

        // high-band envelope against the slow angle
        let lo = r.bands[i][0].f_hi_hz;
        let slow: Vec<f64> = r.sims_after[i].slow_angle[held.clone()]
            .iter()
            .map(|a| a.to_degrees())
            .collect();
        let smooth = |x: Vec<f64>| {
            band_pass(&x, rec.dt, 0.0, lo)
                .iter()
                .zip(&x)
                .map(|(a, _)| *a + x.iter().sum::<f64>() / x.len() as f64)
                .collect::<Vec<f64>>()
        };
        let envs: Vec<[Vec<f64>; 3]> = rec
            .channels
            .iter()
            .enumerate()
            .map(|(c, (_, y))| {
                let e = |x: &[f64]| smooth(envelope(x, rec.dt, lo, fmax));
                [
                    e(&y[held.clone()]),
                    e(&r.sims_before[i].channels[c][held.clone()]),
                    e(&r.sims_after[i].channels[c][held.clone()]),
                ]
            })
            .collect();
        let env_labels: Vec<String> = rec
            .channels
            .iter()
            .map(|(n, _)| format!("HF envelope {n} [{}]", super::blocks::unit(n)))
            .collect();
        let mut panels = vec![Panel {
            y_label: "slow angle [deg]",
            curves: vec![Curve {
                label: "slow angle (final model)",
                x: &t,
                y: &slow,
            }],
        }];
        for (c, e) in envs.iter().enumerate() {
            panels.push(Panel {
                y_label: &env_labels[c],
                curves: vec![
                    Curve {
                        label: "measured",
                        x: &t,
                        y: &e[0],
                    },
                    Curve {
                        label: "before",
                        x: &t,
                        y: &e[1],
                    },
                    Curve {
                        label: "after",
                        x: &t,
                        y: &e[2],
                    },
                ],
            });
        }
        let p = dir.join(format!("envelope_{i}.png"));
        stacked(
            &p,
            &format!(
                "{}: high-band envelope ({lo:.2}–{fmax:.2} Hz) and slow angle",
                rec.origin
            ),
            "time [s]",
            &panels,
        )
        .map_err(|e| out_err(&p, e))?;
        files.push(p);

        // time-frequency map of the residual of the given model (short-time Fourier transform)
        for (c, (name, y)) in rec.channels.iter().enumerate() {
            let res: Vec<f64> = y
                .iter()
                .zip(&r.sims_before[i].channels[c])
                .map(|(a, b)| a - b)
                .collect();
            let (tx, fy, z) = stft_db(
                &res[b.train.start..],
                rec.dt,
                b.train.start as f64 * rec.dt,
                fmax,
            );
            let p = dir.join(format!("residual_tf_{i}_{name}.png"));
            heatmap(
                &p,
                &format!(
                    "{}: residual {name} of the given model, time–frequency map",
                    rec.origin
                ),
                "time [s]",
                "frequency [Hz]",
                &format!("10 log10 PSD [dB re 1 {}²/Hz]", super::blocks::unit(name)),
                &Grid {
                    x: &tx,
                    y: &fy,
                    z: &z,
                },
            )
            .map_err(|e| out_err(&p, e))?;
            files.push(p);
        }
    }
    Ok(files)
}

/// Short-time PSD [dB] on windows of ~1/16 of the series, up to `fmax` [Hz].
fn stft_db(x: &[f64], dt: f64, t0: f64, fmax: f64) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let win = (x.len() / 16).max(64).min(x.len());
    let seg = (win / 4).max(32);
    let mut times = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut freq = Vec::new();
    let mut start = 0;
    while start + win <= x.len() {
        let p = welch(&x[start..start + win], 1.0 / dt, seg, 0.5);
        let n = p.freq.iter().take_while(|f| **f <= fmax).count().max(2);
        freq = p.freq[..n].to_vec();
        cols.push(
            p.density[..n]
                .iter()
                .map(|d| 10.0 * d.max(1e-300).log10())
                .collect(),
        );
        times.push(t0 + (start + win / 2) as f64 * dt);
        start += win / 2;
    }
    let z = (0..freq.len())
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect();
    (times, freq, z)
}
