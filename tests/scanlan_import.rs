//! User sections from published data: Scanlan-notation flutter derivatives imported through
//! the dataset loader (model-spec §4), drag on the depth D, `admittance =
//! "quasi-steady-davenport"`, and errors that name file, line and field.

use aerodeck::aero::derivatives::motion_transfer;
use aerodeck::dataset::convert::{polimi_set_to_scanlan, polimi_to_scanlan, scanlan_to_polimi};
use aerodeck::dataset::{load, parse, Dataset, DatasetError, VelocityBasis};
use nalgebra::Complex;
use std::f64::consts::TAU;

/// Rows of a CSV with a header line (comment lines `#` skipped): name → column.
fn csv(path: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|x| x.trim().parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// The published pair's Scanlan rows [P1..P6, H1..H6, A1..A6], their v = V/(ωB), V* and the
/// PoliMi rows [p1..p6, h1..h6, a1..a6].
fn published_pair() -> Vec<([f64; 18], f64, f64, [f64; 18])> {
    let (hs, scanlan) = csv("tests/data/iabse-2a/flutter-derivatives-scanlan.csv");
    let (hp, polimi) = csv("tests/data/iabse-2a/flutter-derivatives-polimi.csv");
    assert_eq!(scanlan.len(), polimi.len());
    let names = |prefix: [char; 3]| -> Vec<String> {
        prefix
            .iter()
            .flat_map(|p| (1..=6).map(move |i| format!("{p}{i}")))
            .collect()
    };
    let (sn, pn) = (names(['P', 'H', 'A']), names(['p', 'h', 'a']));
    scanlan
        .iter()
        .zip(&polimi)
        .map(|(s, p)| {
            let vstar = s[column(&hs, "V_star")];
            assert_eq!(vstar, p[column(&hp, "V_star")]);
            (
                std::array::from_fn(|i| s[column(&hs, &sn[i])]),
                s[column(&hs, "v_omega")],
                vstar,
                std::array::from_fn(|i| p[column(&hp, &pn[i])]),
            )
        })
        .collect()
}

/// wawi's self-excited force of the Scanlan file (tests/data/iabse-2a/README.md) per ½ρV²B
/// (×B on the moment row): (Bω²/V²)(K_se + iC_se)/S, for harmonic motion of (y, z, θ) at ω,
/// with chord `b`, V = 1 and ω = K = 1/v.
fn scanlan_force(s: &[f64; 18], v: f64, b: f64) -> [[Complex<f64>; 3]; 3] {
    let (p, h, a) = (&s[0..6], &s[6..12], &s[12..18]);
    let k = [
        [p[3], p[5], -b * p[2]],
        [h[5], h[3], -b * h[2]],
        [-b * a[5], -b * a[3], b * b * a[2]],
    ];
    let c = [
        [p[0], p[4], -b * p[1]],
        [h[4], h[0], -b * h[1]],
        [-b * a[4], -b * a[0], b * b * a[1]],
    ];
    let omega = 1.0 / (v * b); // V = 1: v = V/(ωB)
    let row_scale = [1.0, 1.0, b];
    std::array::from_fn(|r| {
        std::array::from_fn(|j| Complex::new(k[r][j], c[r][j]) * (b * omega * omega) / row_scale[r])
    })
}

/// The same force from PoliMi derivatives: T_rj·W_j with W = (−iω/V, −iω/V, 1), V = 1.
fn polimi_force(d: &[f64; 18], vstar: f64, b: f64) -> [[Complex<f64>; 3]; 3] {
    let t = motion_transfer(d, vstar);
    let omega = TAU / (vstar * b);
    let w = [
        Complex::new(0.0, -omega),
        Complex::new(0.0, -omega),
        Complex::new(1.0, 0.0),
    ];
    std::array::from_fn(|r| std::array::from_fn(|j| t[r][j] * w[j]))
}

/// The published pair (IABSE 2a, BB3): the Scanlan file imported with K = 1/v gives the PoliMi
/// file's numbers (to the files' 10 printed digits: 1e-8 relative of the row's largest value),
/// and the complex force of wawi's Scanlan form equals the PoliMi transfer functions
/// (B = 31 m; same rounding bound).
#[test]
fn published_scanlan_table_imports_to_its_polimi_pair() {
    let b = 31.0;
    for (s, v, vstar, p) in published_pair() {
        let d = scanlan_to_polimi(&s, 1.0 / v);
        let scale = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..18 {
            assert!(
                (d[i] - p[i]).abs() <= 1e-8 * scale,
                "V* {vstar}: derivative {i}: imported {} vs published {}",
                d[i],
                p[i]
            );
        }
        let (fs, fp) = (scanlan_force(&s, v, b), polimi_force(&p, vstar, b));
        let fscale = fp
            .iter()
            .flatten()
            .fold(0.0f64, |m, x: &Complex<f64>| m.max(x.norm()));
        for r in 0..3 {
            for j in 0..3 {
                assert!(
                    (fs[r][j] - fp[r][j]).norm() <= 1e-8 * fscale,
                    "V* {vstar}: force {r} on motion {j}: Scanlan {} vs PoliMi {}",
                    fs[r][j],
                    fp[r][j]
                );
            }
        }
    }
}

/// A dataset TOML with the given Scanlan sets instead of its PoliMi ones.
fn as_scanlan_toml(ds: &Dataset, basis: VelocityBasis) -> String {
    let mut s = ds.clone();
    s.scanlan_derivatives = ds
        .flutter_derivatives
        .iter()
        .map(|d| polimi_set_to_scanlan(d, basis))
        .collect();
    s.flutter_derivatives.clear();
    toml::to_string(&s).unwrap()
}

/// Round trip PoliMi → Scanlan → TOML file → loader → PoliMi on the shipped tables (bb3nt,
/// i.e. the bb3-no-train CSV; the Great Belt dataset; bb3t's four angles; the flat plate), on
/// both reduced-velocity bases: every derivative and every V* back to 1e-12 relative
/// (floating-point of K and K², no rounding in between).
#[test]
fn polimi_scanlan_round_trip_on_shipped_tables() {
    for name in ["bb3nt", "greatbelt", "bb3t", "flat-plate"] {
        let ds = load(name).unwrap();
        for basis in [VelocityBasis::Frequency, VelocityBasis::Circular] {
            let text = as_scanlan_toml(&ds, basis);
            let back = parse(&text, "round trip").unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(back.flutter_derivatives.len(), ds.flutter_derivatives.len());
            for (a, b) in ds.flutter_derivatives.iter().zip(&back.flutter_derivatives) {
                assert_eq!(a.angle_deg, b.angle_deg);
                for (x, y) in a.reduced_velocity.iter().zip(&b.reduced_velocity) {
                    assert!(
                        (x - y).abs() <= 1e-12 * x,
                        "{name} {basis:?}: V* {x} vs {y}"
                    );
                }
                for (ra, rb) in a.values.iter().zip(&b.values) {
                    let scale = ra.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
                    for i in 0..18 {
                        assert!(
                            (ra[i] - rb[i]).abs() <= 1e-12 * scale,
                            "{name} {basis:?}: {i}: {} vs {}",
                            ra[i],
                            rb[i]
                        );
                    }
                }
            }
        }
    }
}

/// The conversion is an exact inverse pair over a sweep of K (0.05…20, beyond any table).
#[test]
fn conversion_inverts_over_a_sweep_of_reduced_frequency() {
    let d: [f64; 18] = std::array::from_fn(|i| 0.4 - 0.13 * i as f64 + 0.007 * (i * i) as f64);
    for j in 0..60 {
        let k = 0.05 * 1.11f64.powi(j);
        let back = scanlan_to_polimi(&polimi_to_scanlan(&d, k), k);
        for i in 0..18 {
            assert!(
                (back[i] - d[i]).abs() <= 1e-13 * d[i].abs().max(1.0),
                "K {k}: {i}"
            );
        }
    }
}

const USER_DECK: &str = r#"name = "user-deck"
source = "test: a paper's table"
chord = 31.0
depth = 4.0
drag_reference = "depth"
admittance = "quasi-steady-davenport"

[static_coefficients]
angle_deg = [-2.0, 0.0, 2.0]
drag = [0.52371, 0.59675, 0.66979]
lift = [-0.08554, 0.067, 0.21954]
moment = [-0.01284, 0.028, 0.06884]
provenance = ["from-text", "from-text", "from-text"]

[b1]
angle_deg = [-10.0, 10.0]
y = [0.0, 0.0]
z = [0.0, 0.0]
theta = [0.0, 0.0]
provenance = ["reconstructed", "reconstructed"]

[[scanlan_derivatives]]
angle_deg = 0.0
reduced_velocity_basis = "V/(omega B)"
reduced_velocity = [1.0, 2.0, 4.0]
provenance = "measured"
values = [
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, -0.5, -1.0, 0.3, 0.0, 0.0, -0.1, 0.05, 0.3, 0.01, 0.0, 0.0],
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -2.0, -1.5, -4.0, 0.2, 0.0, 0.0, -0.3, 0.15, 1.2, 0.02, 0.0, 0.0],
  [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -4.0, -3.5, -16.0, 0.1, 0.0, 0.0, -0.6, 0.35, 4.8, 0.03, 0.0, 0.0],
]
"#;

/// Drag given on D is referenced to B on loading (C_D·D/B, slope likewise), the Scanlan set
/// lands on V* = 2π·V/(ωB), and the admittance key is kept for the RM identification.
#[test]
fn user_deck_drag_on_depth_and_scanlan_axis() {
    let ds = parse(USER_DECK, "user.toml").unwrap();
    let ratio = 4.0 / 31.0;
    for (got, given) in ds
        .static_coefficients
        .drag
        .iter()
        .zip([0.52371, 0.59675, 0.66979])
    {
        assert!((got - given * ratio).abs() < 1e-15);
    }
    let d = &ds.flutter_derivatives[0];
    for (vs, v) in d.reduced_velocity.iter().zip([1.0, 2.0, 4.0]) {
        assert!((vs - TAU * v).abs() < 1e-14);
    }
    // h1 = −K H1 with K = 1/v: 1.0, 1.0, 1.0
    for row in &d.values {
        assert!((row[6] - 1.0).abs() < 1e-14, "{row:?}");
    }
    assert_eq!(
        ds.admittance,
        aerodeck::dataset::AdmittanceModel::QuasiSteadyDavenport
    );
}

/// Errors name the file, the line and the field.
#[test]
fn bad_user_deck_errors_name_file_line_and_field() {
    let no_depth = USER_DECK.replace("depth = 4.0\n", "");
    let e = parse(&no_depth, "user.toml").unwrap_err();
    assert!(
        matches!(&e, DatasetError::InvalidAt { field, .. } if field == "depth"),
        "{e}"
    );
    let short = USER_DECK.replace(
        "reduced_velocity = [1.0, 2.0, 4.0]",
        "reduced_velocity = [1.0, 2.0]",
    );
    let e = parse(&short, "user.toml").unwrap_err();
    let line = USER_DECK
        .lines()
        .position(|l| l.starts_with("values = ["))
        .unwrap()
        + 1;
    assert_eq!(
        e.to_string(),
        format!(
            "user.toml:{line}: field `scanlan_derivatives[0].values` has 3 entries, expected 2"
        )
    );
    let bad_basis = USER_DECK.replace("\"V/(omega B)\"", "\"V/(2 pi f B)\"");
    let e = parse(&bad_basis, "user.toml").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("user.toml:") && msg.contains("V/(fB)"),
        "{msg}"
    );
    let both = format!(
        "{USER_DECK}\n[[admittances]]\nangle_deg = 0.0\nprovenance = \"measured\"\nreduced_velocity = [1.0, 2.0]\nvalues = [{r}, {r}]\n",
        r = "[[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]"
    );
    let e = parse(&both, "user.toml").unwrap_err();
    assert!(e.to_string().contains("field `admittance`"), "{e}");
}
