//! Regenerates the built-in datasets `data/flat-plate.toml`, `data/bb3nt.toml` and
//! `data/bb3t.toml` (run from the crate root: `cargo run --example make_datasets`).
//!
//! What is measured, printed in the thesis, reconstructed or analytic is written in each
//! file's header and in `docs/datasets.md`; the reconstruction rules live here, next to the
//! numbers they honour.

use aerodeck::aero::derivatives::{qstc_derivatives, FlutterDerivatives};
use aerodeck::aero::theodorsen::{flat_plate_derivatives, sears};
use aerodeck::aero::{B1Lengths, StaticCoefficients};
use aerodeck::dataset::{
    AdmittanceModel, AdmittanceSet, B1Table, Dataset, DerivativeSet, Provenance, StaticTable,
};
use nalgebra::Complex;
use std::f64::consts::PI;
use std::fmt::Write;

/// Model chord B [m] of BB3 (thesis §2.4.1, "one chord (1.17 m)"; V* of Table 2.6).
const BB3_CHORD: f64 = 1.17;
/// The shared CSV, copied unchanged into `data/`.
const BB3NT_CSV: &str = include_str!("../data/bb3-no-train-0deg-flutter-derivatives.csv");
/// Reduced velocity [-] of the last, quasi-steady knot of the reconstructed bb3t sets.
const QS_VSTAR: f64 = 50.0;

fn main() {
    write("data/flat-plate.toml", FLAT_HEADER, &flat_plate());
    write(
        "data/flat-plate-davenport.toml",
        DAVENPORT_HEADER,
        &flat_plate_davenport(),
    );
    let nt = bb3nt();
    write("data/bb3nt.toml", BB3NT_HEADER, &nt);
    write("data/bb3t.toml", BB3T_HEADER, &bb3t(&nt));
    write("data/greatbelt.toml", GREATBELT_HEADER, &greatbelt());
}

fn write(path: &str, header: &str, ds: &Dataset) {
    ds.validate(path).expect("generated dataset is valid");
    std::fs::write(path, format!("{header}\n{}", to_toml(ds))).expect("write dataset");
    println!("wrote {path}");
}

/// Round to 10 decimals so the files stay readable (far below any printed digit).
fn r(x: f64) -> f64 {
    (x * 1e10).round() / 1e10 + 0.0
}

fn list(v: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = v.into_iter().map(|x| format!("{:?}", r(x))).collect();
    format!("[{}]", items.join(", "))
}

fn prov(p: Provenance) -> &'static str {
    match p {
        Provenance::Measured => "\"measured\"",
        Provenance::FromText => "\"from-text\"",
        Provenance::Reconstructed => "\"reconstructed\"",
        Provenance::Analytic => "\"analytic\"",
    }
}

fn to_toml(ds: &Dataset) -> String {
    let mut s = String::new();
    let q = |t: &str| format!("{t:?}");
    writeln!(
        s,
        "name = {}\nsource = {}\nchord = {:?}\n",
        q(&ds.name),
        q(&ds.source),
        ds.chord
    )
    .unwrap();
    if ds.admittance == AdmittanceModel::QuasiSteadyDavenport {
        writeln!(s, "admittance = \"quasi-steady-davenport\"\n").unwrap();
    }
    let st = &ds.static_coefficients;
    writeln!(s, "[static_coefficients]").unwrap();
    writeln!(
        s,
        "# angle [deg]; C_D, C_L [-] on 1/2 rho V^2 B; C_M [-] on 1/2 rho V^2 B^2"
    )
    .unwrap();
    for (k, col) in [
        ("angle_deg", &st.angle_deg),
        ("drag", &st.drag),
        ("lift", &st.lift),
        ("moment", &st.moment),
    ] {
        writeln!(s, "{k} = {}", list(col.iter().copied())).unwrap();
    }
    writeln!(
        s,
        "provenance = [{}]\n",
        st.provenance
            .iter()
            .map(|p| prov(*p))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    let b = &ds.b1;
    writeln!(
        s,
        "[b1]\n# mean angle [deg]; B1/B [-] of y, z, theta (eq. 1-52)"
    )
    .unwrap();
    for (k, col) in [
        ("angle_deg", &b.angle_deg),
        ("y", &b.y),
        ("z", &b.z),
        ("theta", &b.theta),
    ] {
        writeln!(s, "{k} = {}", list(col.iter().copied())).unwrap();
    }
    writeln!(
        s,
        "provenance = [{}]",
        b.provenance
            .iter()
            .map(|p| prov(*p))
            .collect::<Vec<_>>()
            .join(", ")
    )
    .unwrap();
    for d in &ds.flutter_derivatives {
        writeln!(
            s,
            "\n[[flutter_derivatives]]\nangle_deg = {:?}\nprovenance = {}",
            d.angle_deg,
            prov(d.provenance)
        )
        .unwrap();
        writeln!(
            s,
            "reduced_velocity = {}",
            list(d.reduced_velocity.iter().copied())
        )
        .unwrap();
        writeln!(s, "# per V*: [p1..p6, h1..h6, a1..a6] [-]\nvalues = [").unwrap();
        for row in &d.values {
            writeln!(s, "  {},", list(row.iter().copied())).unwrap();
        }
        writeln!(s, "]").unwrap();
    }
    for a in &ds.admittances {
        writeln!(
            s,
            "\n[[admittances]]\nangle_deg = {:?}\nprovenance = {}",
            a.angle_deg,
            prov(a.provenance)
        )
        .unwrap();
        writeln!(
            s,
            "reduced_velocity = {}",
            list(a.reduced_velocity.iter().copied())
        )
        .unwrap();
        writeln!(
            s,
            "# per V*: [yu, yw, zu, zw, theta-u, theta-w] as [re, im] [-]\nvalues = ["
        )
        .unwrap();
        for row in &a.values {
            let pairs: Vec<String> = row.iter().map(|c| list(c.iter().copied())).collect();
            writeln!(s, "  [{}],", pairs.join(", ")).unwrap();
        }
        writeln!(s, "]").unwrap();
    }
    s
}

// ---------------------------------------------------------------- flat plate

const FLAT_HEADER: &str = "\
# Flat plate, analytic (model-spec section 4). Generated by `cargo run --example make_datasets`.
# - static: C_L = 2 pi alpha, C_M = (pi/2) alpha, C_D = 0 (thin-aerofoil theory)       [analytic]
# - B1/B: quasi-steady (k -> 0, C = 1) limit of the Theodorsen forces: the circulatory
#   downwash -z' + (b/2) theta' plus the non-circulatory pi rho b^2 U theta' give
#   B1z/B = -1/2; the mid-chord moment has no theta' term, B1theta/B = 0; no drag, B1y = 0 [analytic]
# - flutter derivatives: Theodorsen, `aero::theodorsen::flat_plate_derivatives`, V* 1..40 [analytic]
# - admittances: Sears function S(k), k = pi/V*: chi_zw = 2 pi S, chi_theta-w = (pi/2) S
#   (lift at the quarter chord), the other four are zero at alpha = 0            [analytic]";

fn flat_plate() -> Dataset {
    let angles: Vec<f64> = (-3..=3).map(|i| 5.0 * i as f64).collect();
    let n = angles.len();
    let v: Vec<f64> = [
        1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0,
        12.0, 14.0, 17.0, 20.0, 25.0, 30.0, 35.0, 40.0,
    ]
    .to_vec();
    let adm = |vs: f64| {
        let s = sears(PI / vs);
        let z = [0.0, 0.0];
        let c = |x: Complex<f64>| [x.re, x.im];
        [z, z, z, c(2.0 * PI * s), z, c(PI / 2.0 * s)]
    };
    Dataset {
        name: "flat-plate".into(),
        source: "Analytic: thin-aerofoil statics, Theodorsen flutter derivatives, Sears admittance (model-spec section 4)".into(),
        chord: 1.0,
        static_coefficients: StaticTable {
            angle_deg: angles.clone(),
            drag: vec![0.0; n],
            lift: angles.iter().map(|a| 2.0 * PI * a.to_radians()).collect(),
            moment: angles.iter().map(|a| PI / 2.0 * a.to_radians()).collect(),
            provenance: vec![Provenance::Analytic; n],
        },
        b1: B1Table {
            angle_deg: vec![-15.0, 15.0],
            y: vec![0.0; 2],
            z: vec![-0.5; 2],
            theta: vec![0.0; 2],
            provenance: vec![Provenance::Analytic; 2],
        },
        flutter_derivatives: vec![DerivativeSet {
            angle_deg: 0.0,
            reduced_velocity: v.clone(),
            values: v.iter().map(|&x| flat_plate_derivatives(x)).collect(),
            provenance: Provenance::Analytic,
        }],
        admittances: vec![AdmittanceSet { angle_deg: 0.0, reduced_velocity: v.clone(), values: v.iter().map(|&x| adm(x)).collect(), provenance: Provenance::Analytic }],
        depth: None,
        drag_reference: Default::default(),
        scanlan_derivatives: vec![],
        admittance: AdmittanceModel::Tabulated,
    }
}

const DAVENPORT_HEADER: &str = "\
# Flat plate with Davenport's admittance (IABSE TG3.1 step 11a, model-spec sections 7, 8).
# Generated by `cargo run --example make_datasets`. Identical to flat-plate.toml except:
# - admittance = quasi-steady-davenport: chi = chi_QS chi_D on the force amplitude (the
#   benchmark's convention; the force PSD carries chi_D^2), chi_D = 2(x - 1 + exp(-x))/x^2,
#   x = 7/V*; chi_QS at 0 deg: chi_zw = K_L + C_D = 2 pi, chi_theta-w = K_M = pi/2, the u
#   terms 2C_D = 2C_L = 2C_M = 0. The time domain realises chi_D by a minimum-phase
#   lag-lead fit (`aero::admittance`).                                        [analytic]";

fn flat_plate_davenport() -> Dataset {
    let mut ds = flat_plate();
    ds.name = "flat-plate-davenport".into();
    ds.source = "Analytic: thin-aerofoil statics, Theodorsen flutter derivatives, quasi-steady admittance times Davenport's amplitude admittance (model-spec sections 4, 7, 8)".into();
    ds.admittances = vec![];
    ds.admittance = AdmittanceModel::QuasiSteadyDavenport;
    ds
}

// ---------------------------------------------------------------- BB3 without train

const BB3NT_HEADER: &str = "\
# BB3 deck WITHOUT train, mean angle 0 deg. Generated by `cargo run --example make_datasets`.
# - flutter derivatives: data/bb3-no-train-0deg-flutter-derivatives.csv (provenance in its
#   header), unchanged values                                                    [measured]
#   The CSV gives heave-test derivatives (*1, *4, *5, *6, p1, p4..p6) at V* 1.3, 1.7, 3.4,
#   4.5, 5.7, 10.2, 13.5, 17 and torsional ones (*2, *3, p2, p3) at 1.7, 2.2, 3.4, 4.5, 5.7,
#   10.3, 13.5, 17. One V* axis per set: the union grid; a derivative not measured at a
#   union V* (h1, h4, a1, a4 at 2.2 and 10.3; h2, h3, a2, a3 at 1.3 and 10.2) is filled with
#   the PCHIP of its own measured points, held below its first V* (1.7) - exactly what
#   `FlutterDerivatives::at` returns there anyway. p*, *5, *6 are constants in the CSV.
# - static coefficients: linear around 0 deg, values and slopes from the high-V* limits of
#   the CSV (Table 2.1 + model-spec errata): C_D = p5/2, K_D = p3, C_L = h5/2,
#   K_L = h1(17) - C_D, C_M = a5/2, K_M = a3(17). Not consistent with every limit: h3(17)
#   = 4.078 vs K_L 4.034, a1(17) = 1.089 vs K_M 1.071; the thesis says C_M = 0 near 0 deg for
#   BB3NT while the CSV's a5 gives C_M(0) = 0.120. Curvature unknown -> linear     [reconstructed]
# - B1/B at 0 deg: ratios p2/p1, h2/h1, a2/a1 at the highest V* (17), eq. 1-52  [measured];
#   held constant at -10 and +10 deg                                             [reconstructed]
# - chord: the thesis gives only the BB3 model chord 1.17 m; used here too.
# - no admittances in the CSV: none tabulated.";

fn bb3nt() -> Dataset {
    let (grid, values) = polimi_csv_table(BB3NT_CSV);
    let last = values[values.len() - 1];
    let (c_d, k_d, c_l, c_m, k_m) = (
        last[4] / 2.0,
        last[2],
        last[10] / 2.0,
        last[16] / 2.0,
        last[14],
    );
    let k_l = last[6] - c_d;
    let angles = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
    let lin = |c0: f64, k: f64| {
        angles
            .iter()
            .map(|a: &f64| c0 + k * a.to_radians())
            .collect::<Vec<f64>>()
    };
    Dataset {
        name: "bb3nt".into(),
        source: "BB3 without train, 0 deg: flutter derivatives from data/bb3-no-train-0deg-flutter-derivatives.csv \
                 (knutankv/wawi, PoliMi tests, A. Pellegrini 2017); static coefficients and B1 from their high-V* limits; \
                 chord 1.17 m of the BB3 model (thesis section 2.4)"
            .into(),
        chord: BB3_CHORD,
        static_coefficients: StaticTable {
            drag: lin(c_d, k_d),
            lift: lin(c_l, k_l),
            moment: lin(c_m, k_m),
            provenance: vec![Provenance::Reconstructed; angles.len()],
            angle_deg: angles,
        },
        b1: B1Table {
            angle_deg: vec![-10.0, 0.0, 10.0],
            y: vec![last[1] / last[0]; 3],
            z: vec![last[7] / last[6]; 3],
            theta: vec![last[13] / last[12]; 3],
            provenance: vec![Provenance::Reconstructed, Provenance::Measured, Provenance::Reconstructed],
        },
        flutter_derivatives: vec![DerivativeSet { angle_deg: 0.0, reduced_velocity: grid, values, provenance: Provenance::Measured }],
        admittances: vec![],
        depth: None,
        drag_reference: Default::default(),
        scanlan_derivatives: vec![],
        admittance: AdmittanceModel::Tabulated,
    }
}

/// The 18 PoliMi derivatives of a `derivative,reduced_velocity,value` CSV on the union of
/// their V* grids; a derivative not given at a union V* is the PCHIP of its own points,
/// held beyond them (what `FlutterDerivatives::at` returns there anyway).
fn polimi_csv_table(csv: &str) -> (Vec<f64>, Vec<[f64; 18]>) {
    let mut per: Vec<(Vec<f64>, Vec<f64>)> = vec![(vec![], vec![]); 18];
    for line in csv.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (name, vs, val): (&str, f64, f64) =
            (f[0], f[1].parse().unwrap(), f[2].parse().unwrap());
        let group = ["p", "h", "a"]
            .iter()
            .position(|g| name.starts_with(g))
            .unwrap();
        let idx = 6 * group + name[1..].parse::<usize>().unwrap() - 1;
        per[idx].0.push(vs);
        per[idx].1.push(val);
    }
    let mut grid: Vec<f64> = per.iter().flat_map(|p| p.0.iter().copied()).collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let curves: Vec<aerodeck::aero::pchip::Pchip> = per
        .iter()
        .map(|(x, y)| aerodeck::aero::pchip::Pchip::new(x.clone(), y.clone()))
        .collect();
    let values: Vec<[f64; 18]> = grid
        .iter()
        .map(|&v| {
            std::array::from_fn(|j| {
                let (x, y) = &per[j];
                match x.iter().position(|&xv| xv == v) {
                    Some(i) => y[i],
                    None => curves[j].sample(v.clamp(x[0], x[x.len() - 1])).value,
                }
            })
        })
        .collect();
    (grid, values)
}

// ---------------------------------------------------------------- BB3 with train

const BB3T_HEADER: &str = "\
# BB3 deck WITH train (the thesis's model). Generated by `cargo run --example make_datasets`.
# Only Tables 2.2-2.4 and a few chapter-3 point values are numbers; everything else is
# RECONSTRUCTED to honour them exactly (model-spec section 6). Mean angles 0, 3, 5, 6 deg.
# Printed numbers honoured (checked by tests/datasets.rs through the interpolation APIs):
#   C_D = (K_L+C_D) - K_L (Table 2.2) = 0.038, 0.038, 0.047, 0.057 at 0, 3, 5, 6 deg
#   K_L = 3.25, 5.201, 5.946, 6.467 /rad; K_M = 1.095, 1.448, 1.481, 1.499 /rad; C_M(3) = 0
#   B1z/B = [(K_L+C_D)B1z/B]/(K_L+C_D), B1theta/B = [K_M B1theta/B]/K_M at 0, 3, 6 deg
#   h1..h4, a1..a4 at V* = 25 (Tables 2.3-2.4; *4 columns printed as x4 (pi/2)K^2)
#   V* = 5.17: h1 2.8 (0 deg) -> 2.1 (6 deg, text: 2.0-2.2); a2 0.35 -> 0.68 (text 0.66-0.70);
#   |chi_zw| 2.8 -> 2.1; 3 and 5 deg linearly interpolated in angle.
# Static table [reconstructed]: -6..12 deg every 0.25 deg. K_L(alpha), K_M(alpha) are held at
#   the printed value on +-0.25 deg around each anchor (so the PCHIP slope at the anchor is
#   the printed one exactly), joined by smoothsteps, held constant beyond 0 and 6 deg
#   (shape-preserving: no stall information); C_L, C_M are their exact integrals. C_M from
#   C_M(3) = 0. C_L(0) is not printed: taken as the BB3NT value h5/2 = -0.206 (CSV), which
#   puts C_L(3) ~ 0, i.e. a small static heave at the 3 deg equilibrium (eq. 1-19).
#   C_D: PCHIP through the four anchors plus C_D = 0.038 + 0.0021 a^2 (a < 0, deg) and
#   0.038 + 0.0021 (a-3)^2 (a > 6), a parabola close to the 3->6 deg growth.
#   Row labels follow the least certain value of the row: all reconstructed.
# B1/B [reconstructed]: z, theta as above at 0, 3, 6 deg (ratios of printed numbers),
#   5 deg linearly interpolated between 3 and 6; y = 1 from BB3NT (p2/p1) at all angles.
# Flutter derivatives [reconstructed], V* 2..25 plus a quasi-steady knot at V* = 50:
#   - V* = 50: QSTC limits (Table 2.1 + errata) of this file's static table and B1; *4 = 0.
#   - V* <= 25, x in h1..h4, a1..a4: shaped on the BB3NT curve x_NT(V*) (PCHIP, held beyond
#     its V* range 1.3..17): x(V*) = x(25) + x_NT(V*) - x_NT(25); for h1 and a2, which have
#     a V* = 5.17 value too, x = x(5.17) + (x(25) - x(5.17)) (x_NT - x_NT(5.17)) /
#     (x_NT(25) - x_NT(5.17)) for V* >= 5.17 and x(5.17) + x_NT - x_NT(5.17) below.
#   - CALIBRATION (documented, docs/datasets.md, Calibration): the plain additive rule makes
#     the section flutter far below the tunnel's speeds (config 1 at 7.7 m/s at 0 deg, below
#     4 m/s at 5-6 deg) although tests 1-1..1-11 ran at 13.3 m/s with alpha_LF 0.5..6.5 deg.
#     Two rules replace it, both leave every printed number unchanged:
#     (a) h4, a4: the tables print the stiffness x4 (pi/2)K^2, so the offset from the BB3NT
#         shape is held in stiffness: x4 = x4_NT + (x4(25) - x4_NT(25)) (V*/25)^2;
#     (b) coupling terms h2, h3, h4, a1, a3, a4 at angles other than 3 deg: the change with
#         angle printed at V* = 25 is taken as a low-frequency effect that fades as K^2:
#         x(V*, a) = x(V*, 3) + (x(25, a) - x(25, 3)) (V*/25)^2. h1 and a2 (the damping
#         terms that chapter 3 prints at V* = 5.17) keep their own anchors.
#     Result (p-k, tests/datasets.rs): config 2 flutters at 15.0 m/s at 3 deg (thesis 14.64,
#     +2.5 %), config 1 flutters above 14 m/s at every angle 0..6 deg.
#   - 5 deg values missing in Tables 2.3-2.4 (h1, h4, a1, a4): linear between 3 and 6 deg.
#   - p1..p6 and h5, h6, a5, a6: quasi-steady values at every V*.
# Admittances [reconstructed]: chi(V*) = chi_QS * 1/(1 + i tau K), K = 2 pi/V*, a first-order
#   lag (phase lag atan(tau K)) with the reduced time constant tau per angle set so that
#   |chi_zw(5.17)| is the text value; the same lag on all six; chi_QS = 2C_D, K_D - C_L, 2C_L,
#   K_L + C_D, 2C_M, K_M; exact QSTC value at the last knot V* = 50.";

/// Mean angles [deg] of the thesis tables.
const ANCHORS: [f64; 4] = [0.0, 3.0, 5.0, 6.0];
/// Half-width [deg] of the constant-slope plateau around each anchor.
const PLATEAU: f64 = 0.25;

/// Piecewise slope K(α) [1/rad] (α in deg): printed value on ±PLATEAU around the anchors,
/// smoothstep between plateaus, constant outside; and its exact integral from 0° [rad⁻¹·rad].
fn slope_and_integral(k: [f64; 4], alpha: f64) -> (f64, f64) {
    // breakpoints: (start, end, k_start, k_end) segments in deg
    let mut segs = vec![(f64::NEG_INFINITY, ANCHORS[0] + PLATEAU, k[0], k[0])];
    for i in 0..3 {
        segs.push((
            ANCHORS[i] + PLATEAU,
            ANCHORS[i + 1] - PLATEAU,
            k[i],
            k[i + 1],
        ));
        let end = if i + 1 < 3 {
            ANCHORS[i + 1] + PLATEAU
        } else {
            f64::INFINITY
        };
        segs.push((ANCHORS[i + 1] - PLATEAU, end, k[i + 1], k[i + 1]));
    }
    // integral of K over [a, b] ∩ segment, K in 1/rad, angles converted to rad
    let seg_int = |(s, e, k0, k1): (f64, f64, f64, f64), a: f64, b: f64| -> f64 {
        let (lo, hi) = (a.max(s), b.min(e));
        if hi <= lo {
            return 0.0;
        }
        if k0 == k1 {
            return k0 * (hi - lo).to_radians();
        }
        let h = e - s;
        let prim = |x: f64| {
            let t = (x - s) / h;
            (k0 * t + (k1 - k0) * (t.powi(3) - t.powi(4) / 2.0)) * h.to_radians()
        };
        prim(hi) - prim(lo)
    };
    let kval = segs
        .iter()
        .find(|(s, e, _, _)| alpha >= *s && alpha <= *e)
        .map(|&(s, e, k0, k1)| {
            if k0 == k1 {
                k0
            } else {
                let t = (alpha - s) / (e - s);
                k0 + (k1 - k0) * (3.0 * t * t - 2.0 * t.powi(3))
            }
        })
        .unwrap();
    let (a, b, sign) = if alpha >= 0.0 {
        (0.0, alpha, 1.0)
    } else {
        (alpha, 0.0, -1.0)
    };
    let int: f64 = segs.iter().map(|&sg| seg_int(sg, a, b)).sum();
    (kval, sign * int)
}

fn bb3t(nt: &Dataset) -> Dataset {
    let k_l = [3.25, 5.201, 5.946, 6.467];
    let k_m = [1.095, 1.448, 1.481, 1.499];
    let kl_cd = [3.288, 5.239, 5.993, 6.524];
    let c_d: Vec<f64> = (0..4).map(|i| kl_cd[i] - k_l[i]).collect();
    let c_l0 = nt.flutter_derivatives[0].values[0][10] / 2.0; // BB3NT h5/2
    let c_m3 = -slope_and_integral(k_m, 3.0).1; // so that C_M(3°) = 0
    let angles: Vec<f64> = (0..=72).map(|i| -6.0 + 0.25 * i as f64).collect();
    let drag_knots = [-6.0, -3.0, 0.0, 3.0, 5.0, 6.0, 9.0, 12.0];
    let par = |a: f64| {
        if a < 0.0 {
            0.038 + 0.0021 * a * a
        } else {
            0.038 + 0.0021 * (a - 3.0) * (a - 3.0)
        }
    };
    let drag_vals: Vec<f64> = drag_knots
        .iter()
        .map(|&a| {
            ANCHORS
                .iter()
                .position(|&x| x == a)
                .map(|i| c_d[i])
                .unwrap_or_else(|| par(a))
        })
        .collect();
    let drag_curve = aerodeck::aero::pchip::Pchip::new(drag_knots.to_vec(), drag_vals);
    let n = angles.len();
    let static_table = StaticTable {
        drag: angles.iter().map(|&a| drag_curve.sample(a).value).collect(),
        lift: angles
            .iter()
            .map(|&a| c_l0 + slope_and_integral(k_l, a).1)
            .collect(),
        moment: angles
            .iter()
            .map(|&a| c_m3 + slope_and_integral(k_m, a).1)
            .collect(),
        provenance: vec![Provenance::Reconstructed; n],
        angle_deg: angles,
    };
    // B1 ratios: printed products over printed slopes; 5° interpolated.
    let z = [-1.007 / 3.288, -0.232 / 5.239, f64::NAN, 11.724 / 6.524];
    let th = [0.541 / 1.095, 0.8313 / 1.448, f64::NAN, 1.895 / 1.499];
    let mid = |v: [f64; 4]| [v[0], v[1], v[1] + 2.0 / 3.0 * (v[3] - v[1]), v[3]];
    let b1 = B1Table {
        angle_deg: ANCHORS.to_vec(),
        y: vec![1.0; 4],
        z: mid(z).to_vec(),
        theta: mid(th).to_vec(),
        provenance: vec![Provenance::Reconstructed; 4],
    };
    let coeffs = StaticCoefficients::from_table(&static_table);
    let b1l = B1Lengths::from_table(&b1, 1.0);
    let ntd = FlutterDerivatives::new(&nt.flutter_derivatives).unwrap();
    let nt_at = |v: f64| ntd.at(v, 0.0);

    // Tables 2.3-2.4 at V* = 25 (h1..h4, a1..a4); *4 printed times (π/2)K², K = 2π/25.
    let stiff = PI / 2.0 * (2.0 * PI / 25.0f64).powi(2);
    let tab = |h: [f64; 4], a: [f64; 4]| {
        [
            h[0],
            h[1],
            h[2],
            h[3] / stiff,
            a[0],
            a[1],
            a[2],
            a[3] / stiff,
        ]
    };
    let mut t25 = [
        tab(
            [2.833, -0.8672, 2.894, -0.2334],
            [0.982, 0.485, 1.032, -0.1072],
        ),
        tab(
            [3.173, -0.141, 3.181, -0.1510],
            [1.007, 0.5778, 1.031, -0.0709],
        ),
        tab(
            [f64::NAN, 5.579, 4.758, f64::NAN],
            [f64::NAN, 1.07, 1.293, f64::NAN],
        ),
        tab(
            [6.523, 11.72, 5.483, -0.6370],
            [1.890, 2.389, 1.541, -0.1749],
        ),
    ];
    for j in [0, 3, 4, 7] {
        t25[2][j] = t25[1][j] + 2.0 / 3.0 * (t25[3][j] - t25[1][j]);
    }
    // V* = 5.17 anchors of h1 and a2 (text), linear in angle between 0 and 6°.
    let p517 = |a: f64, v0: f64, v6: f64| v0 + (v6 - v0) * a / 6.0;
    let chi517 = |a: f64| p517(a, 2.8, 2.1);
    let vgrid: Vec<f64> = [
        2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.17, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 17.0, 20.0,
        25.0, QS_VSTAR,
    ]
    .to_vec();
    let hidx = [6, 7, 8, 9, 12, 13, 14, 15]; // h1..h4, a1..a4 in the 18-vector
    const COUPLING: [usize; 6] = [7, 8, 9, 12, 14, 15]; // h2, h3, h4, a1, a3, a4
    let mut derivs = vec![];
    let mut adms = vec![];
    for (ia, &ang) in ANCHORS.iter().enumerate() {
        let c = coeffs.at(ang.to_radians());
        let limit = qstc_derivatives(&c, b1l.at(ang.to_radians()));
        let anchors517: [(usize, f64); 2] = [(6, p517(ang, 2.8, 2.1)), (13, p517(ang, 0.35, 0.68))];
        let values: Vec<[f64; 18]> = vgrid
            .iter()
            .map(|&v| {
                let mut d = limit;
                if v < QS_VSTAR {
                    let (ntv, nt25) = (nt_at(v), nt_at(25.0));
                    // calibration (b): the angle change printed at V* = 25 fades as K²
                    let fade = (v.min(25.0) / 25.0).powi(2);
                    for (m, &j) in hidx.iter().enumerate() {
                        let x25 = t25[ia][m];
                        let nt_shaped = |x25: f64| match j {
                            // calibration (a): the *4 offset held in stiffness x4 (π/2)K²
                            9 | 15 => ntv[j] + (x25 - nt25[j]) * fade,
                            _ => x25 + ntv[j] - nt25[j],
                        };
                        d[j] = match anchors517.iter().find(|(jj, _)| *jj == j) {
                            None if COUPLING.contains(&j) => {
                                nt_shaped(t25[1][m]) + (x25 - t25[1][m]) * fade
                            }
                            None => nt_shaped(x25),
                            Some(&(_, x517)) => {
                                let n517 = nt_at(5.17)[j];
                                if v >= 5.17 {
                                    x517 + (x25 - x517) * (ntv[j] - n517) / (nt25[j] - n517)
                                } else {
                                    x517 + ntv[j] - n517
                                }
                            }
                        };
                    }
                }
                d
            })
            .collect();
        derivs.push(DerivativeSet {
            angle_deg: ang,
            reduced_velocity: vgrid.clone(),
            values,
            provenance: Provenance::Reconstructed,
        });
        // admittances: first-order lag, τ from |χ_zw(5.17)|
        let qs = [
            2.0 * c.drag,
            c.drag_slope - c.lift,
            2.0 * c.lift,
            c.lift_slope + c.drag,
            2.0 * c.moment,
            c.moment_slope,
        ];
        let ratio = chi517(ang) / qs[3];
        let tau = ((1.0 / (ratio * ratio) - 1.0).sqrt()) / (2.0 * PI / 5.17);
        let values = vgrid
            .iter()
            .map(|&v| {
                let lag = if v < QS_VSTAR {
                    Complex::new(1.0, 0.0) / Complex::new(1.0, tau * 2.0 * PI / v)
                } else {
                    Complex::new(1.0, 0.0)
                };
                qs.map(|x| {
                    let c = lag * x;
                    [c.re, c.im]
                })
            })
            .collect();
        adms.push(AdmittanceSet {
            angle_deg: ang,
            reduced_velocity: vgrid.clone(),
            values,
            provenance: Provenance::Reconstructed,
        });
    }
    Dataset {
        name: "bb3t".into(),
        source: "BB3 with train (thesis sections 2.4, 3.2): reconstructed to honour Tables 2.2-2.4 and the V* = 5.17 \
                 values of chapter 3 exactly; V*-shapes from the BB3NT derivatives (data/bb3nt.toml); see the header and \
                 docs/datasets.md"
            .into(),
        chord: BB3_CHORD,
        static_coefficients: static_table,
        b1,
        flutter_derivatives: derivs,
        admittances: adms,
        depth: None,
        drag_reference: Default::default(),
        scanlan_derivatives: vec![],
        admittance: AdmittanceModel::Tabulated,
    }
}

// ---------------------------------------------------------------- Great Belt East (IABSE 11c)

/// The shared CSV, copied unchanged into `data/`.
const GREATBELT_CSV: &str = include_str!("../data/greatbelt-flutter-derivatives.csv");
/// Deck chord B [m] and depth D [m] of the Great Belt East deck (model-spec section 8).
const GREATBELT_CHORD: f64 = 31.0;
const GREATBELT_DEPTH: f64 = 4.0;

const GREATBELT_HEADER: &str = "\
# Great Belt East Bridge deck (IABSE TG3.1 step 11c, model-spec section 8), mean angle 0 deg.
# Generated by `cargo run --example make_datasets`.
# - flutter derivatives: data/greatbelt-flutter-derivatives.csv (a verbatim copy of the shared
#   CSV; its header: knutankv/wawi model_11c, Scanlan derivatives converted to PoliMi notation),
#   unchanged values, V* = V/(fB) 5..35, one V* grid for all 18                    [measured]
# - static coefficients at 0 deg, model-spec section 8                            [from-text]
#   C_L = 0.067, K_L = 4.37 /rad, C_M = 0.028, K_M = 1.17 /rad on B;
#   C_D = 0.59675 and K_D = 2.0925 /rad are on the depth D = 4 m: times D/B = 4/31 on the
#   chord B = 31 m, C_D = 0.0770, K_D = 0.2700 /rad (p3(35) = 0.272, p5(35)/2 = 0.0905).
#   Table on -10..10 deg: linear in the angle with those slopes (curvature unknown); the
#   0 deg row is from the text, the others                                      [reconstructed]
# - B1/B at 0 deg (eq. 1-52, ratios at the highest V* = 35): z = h2/h1 = 0.3845,
#   theta = a2/a1 = 0.6321                                                         [measured]
#   y: p2/p1 = 10.5 is not a length (p1 = -0.011 at V* 35 does not approach its quasi-steady
#   limit K_D - C_L = 0.203), so B1y = B1z: the drag sees the flow angle of the lift
#                                                                               [reconstructed]
#   held constant at -10 and +10 deg                                             [reconstructed]
# - admittance = quasi-steady-davenport: the benchmark's buffeting, quasi-steady coefficients
#   times Davenport's amplitude admittance on every term (model-spec sections 7, 8); the time
#   domain realises chi_D by a minimum-phase lag-lead fit (`aero::admittance`). [from-text]";

fn greatbelt() -> Dataset {
    let (grid, values) = polimi_csv_table(GREATBELT_CSV);
    let on_chord = GREATBELT_DEPTH / GREATBELT_CHORD;
    let (c_d, k_d) = (0.59675 * on_chord, 2.0925 * on_chord);
    let (c_l, k_l, c_m, k_m) = (0.067, 4.37, 0.028, 1.17);
    let angles = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
    let lin = |c0: f64, k: f64| {
        angles
            .iter()
            .map(|a: &f64| c0 + k * a.to_radians())
            .collect::<Vec<f64>>()
    };
    let static_provenance = angles
        .iter()
        .map(|&a| {
            if a == 0.0 {
                Provenance::FromText
            } else {
                Provenance::Reconstructed
            }
        })
        .collect();
    let last = values[values.len() - 1];
    let b1_z = last[7] / last[6];
    Dataset {
        name: "greatbelt".into(),
        source: "Great Belt East deck, 0 deg (IABSE TG3.1 step 11c): flutter derivatives from \
                 data/greatbelt-flutter-derivatives.csv (knutankv/wawi model_11c, converted from Scanlan notation); \
                 static coefficients of model-spec section 8 (C_D, K_D converted from the depth D = 4 m to B = 31 m); \
                 B1 from the derivatives' high-V* ratios"
            .into(),
        chord: GREATBELT_CHORD,
        static_coefficients: StaticTable {
            drag: lin(c_d, k_d),
            lift: lin(c_l, k_l),
            moment: lin(c_m, k_m),
            provenance: static_provenance,
            angle_deg: angles.clone(),
        },
        b1: B1Table {
            angle_deg: vec![-10.0, 0.0, 10.0],
            y: vec![b1_z; 3],
            z: vec![b1_z; 3],
            theta: vec![last[13] / last[12]; 3],
            provenance: vec![Provenance::Reconstructed; 3],
        },
        flutter_derivatives: vec![DerivativeSet {
            angle_deg: 0.0,
            reduced_velocity: grid,
            values,
            provenance: Provenance::Measured,
        }],
        admittances: vec![],
        depth: None,
        drag_reference: Default::default(),
        scanlan_derivatives: vec![],
        admittance: AdmittanceModel::QuasiSteadyDavenport,
    }
}
