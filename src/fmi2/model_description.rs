//! `modelDescription.xml` generated from the variable table with quick-xml. Start values
//! of parameters come from the default configuration shipped in the FMU's `resources/`
//! (the built-in case [`crate::cases::DEFAULT_CASE`]).

use super::error::{FmuError, LOG_CATEGORIES};
use super::resources::resolve_chord;
use super::variables::{Causality, Fmu, Out, Role, Type, Value, Variability, Variable};
use crate::config::Config;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;

/// DefaultExperiment: (startTime, stopTime, stepSize) \[s\].
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.01);

/// A unit: name, SI base-unit exponents (kg, m, s, rad), display unit (name, factor).
type UnitDefinition = (&'static str, [i32; 4], Option<(&'static str, f64)>);

/// The units of the variable table.
const UNITS: &[UnitDefinition] = &[
    ("m", [0, 1, 0, 0], None),
    ("m/s", [0, 1, -1, 0], None),
    ("m/s2", [0, 1, -2, 0], None),
    ("rad", [0, 0, 0, 1], Some(("deg", 57.29577951308232))),
    ("rad/s", [0, 0, -1, 1], Some(("deg/s", 57.29577951308232))),
    ("rad/s2", [0, 0, -2, 1], Some(("deg/s2", 57.29577951308232))),
    ("N", [1, 1, -2, 0], None),
    ("N.m", [1, 2, -2, 0], None),
    ("kg/m", [1, -1, 0, 0], None),
    ("kg.m2/m", [1, 1, 0, 0], None),
    ("kg/m3", [1, -3, 0, 0], None),
    ("Hz", [0, 0, -1, 0], None),
    ("s", [0, 0, 1, 0], None),
];

/// The configuration whose values are the parameter start values.
pub fn default_config() -> Result<Config, FmuError> {
    resolve_chord(crate::cases::get(crate::cases::DEFAULT_CASE)?)
}

/// Output variables whose value depends directly on the inputs (ModelStructure/Outputs
/// dependencies): the forces and the angle of attack; the states and the slow angle do not.
fn direct_feedthrough(fmu: Fmu, out: Out) -> bool {
    match out {
        Out::Fy | Out::Fz | Out::Ftheta | Out::Alpha => true,
        // the force element passes its motion inputs through
        Out::Y | Out::Z | Out::Theta | Out::Ydot | Out::Zdot | Out::Thetadot => {
            fmu.base() == Fmu::Forces
        }
        Out::SlowAngle | Out::Status => false,
    }
}

/// `structured` for a strip (`z[1]`, FMI 2.0 §2.2.9), `flat` otherwise.
fn naming_convention(fmu: Fmu) -> &'static str {
    if fmu.is_strip() {
        "structured"
    } else {
        "flat"
    }
}

type W = Writer<Vec<u8>>;

fn start(w: &mut W, tag: &str, attrs: &[(&str, String)]) {
    let e = BytesStart::new(tag).with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())));
    w.write_event(Event::Start(e))
        .expect("writing to a Vec cannot fail");
}

fn empty(w: &mut W, tag: &str, attrs: &[(&str, String)]) {
    let e = BytesStart::new(tag).with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())));
    w.write_event(Event::Empty(e))
        .expect("writing to a Vec cannot fail");
}

fn end(w: &mut W, tag: &str) {
    w.write_event(Event::End(BytesEnd::new(tag)))
        .expect("writing to a Vec cannot fail");
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn type_tag(t: Type) -> &'static str {
    match t {
        Type::Real => "Real",
        Type::Integer => "Integer",
        Type::Boolean => "Boolean",
        Type::String => "String",
    }
}

fn start_text(v: &Value) -> String {
    match v {
        Value::Real(x) => format!("{x:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        Value::String(s) => s.clone(),
    }
}

fn scalar_variable(w: &mut W, vr: usize, v: &Variable, cfg: &Config) {
    start(
        w,
        "ScalarVariable",
        &[
            ("name", v.name.into()),
            ("valueReference", vr.to_string()),
            ("description", v.description.into()),
            ("causality", causality(v.causality).into()),
            ("variability", variability(v.variability).into()),
        ],
    );
    let mut attrs: Vec<(&str, String)> = Vec::new();
    if let Some(unit) = v.unit {
        attrs.push(("unit", unit.into()));
        if let Some((_, _, Some((display, _)))) = UNITS.iter().find(|u| u.0 == unit) {
            attrs.push(("displayUnit", (*display).into()));
        }
    }
    if v.ty == Type::Real {
        let (lo, hi) = v.range.xml_bounds();
        attrs.extend(lo.map(|x| ("min", format!("{x:?}"))));
        attrs.extend(hi.map(|x| ("max", format!("{x:?}"))));
    }
    if v.ty == Type::Integer && v.causality == Causality::Parameter {
        let (lo, hi) = v.range.xml_bounds();
        attrs.extend(lo.map(|x| ("min", (x as i64).to_string())));
        attrs.extend(hi.map(|x| ("max", (x as i64).to_string())));
    }
    if let Some(s) = v.start(cfg) {
        attrs.push(("start", start_text(&s)));
    }
    empty(w, type_tag(v.ty), &attrs);
    end(w, "ScalarVariable");
}

/// The modelDescription.xml text of `fmu`.
pub fn model_description(fmu: Fmu) -> Result<String, FmuError> {
    let cfg = default_config()?;
    let vars = fmu.variables();
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .expect("writing to a Vec cannot fail");
    start(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0".into()),
            ("modelName", fmu.model_identifier().into()),
            ("guid", fmu.guid()),
            ("description", fmu.description().into()),
            ("version", env!("CARGO_PKG_VERSION").into()),
            ("license", env!("CARGO_PKG_LICENSE").into()),
            (
                "generationTool",
                format!("aerodeck {}", env!("CARGO_PKG_VERSION")),
            ),
            ("variableNamingConvention", naming_convention(fmu).into()),
            ("numberOfEventIndicators", "0".into()),
        ],
    );
    let yes_no = |b: bool| b.to_string();
    empty(
        &mut w,
        "CoSimulation",
        &[
            ("modelIdentifier", fmu.model_identifier().into()),
            ("needsExecutionTool", yes_no(false)),
            ("canHandleVariableCommunicationStepSize", yes_no(true)),
            ("canInterpolateInputs", yes_no(false)),
            ("maxOutputDerivativeOrder", "0".into()),
            ("canRunAsynchronuously", yes_no(false)),
            ("canBeInstantiatedOnlyOncePerProcess", yes_no(false)),
            ("canNotUseMemoryManagementFunctions", yes_no(true)),
            ("canGetAndSetFMUstate", yes_no(true)),
            ("canSerializeFMUstate", yes_no(true)),
            ("providesDirectionalDerivative", yes_no(false)),
        ],
    );

    start(&mut w, "UnitDefinitions", &[]);
    for (name, exps, display) in UNITS
        .iter()
        .filter(|u| vars.iter().any(|v| v.unit == Some(u.0)))
    {
        start(&mut w, "Unit", &[("name", (*name).into())]);
        let base: Vec<(&str, String)> = ["kg", "m", "s", "rad"]
            .iter()
            .zip(exps)
            .filter(|(_, e)| **e != 0)
            .map(|(k, e)| (*k, e.to_string()))
            .collect();
        empty(&mut w, "BaseUnit", &base);
        if let Some((d, factor)) = display {
            empty(
                &mut w,
                "DisplayUnit",
                &[("name", (*d).into()), ("factor", format!("{factor:?}"))],
            );
        }
        end(&mut w, "Unit");
    }
    end(&mut w, "UnitDefinitions");

    start(&mut w, "LogCategories", &[]);
    for (name, description) in LOG_CATEGORIES {
        empty(
            &mut w,
            "Category",
            &[("name", name.into()), ("description", description.into())],
        );
    }
    end(&mut w, "LogCategories");

    let (t0, t1, h) = DEFAULT_EXPERIMENT;
    empty(
        &mut w,
        "DefaultExperiment",
        &[
            ("startTime", format!("{t0:?}")),
            ("stopTime", format!("{t1:?}")),
            ("stepSize", format!("{h:?}")),
        ],
    );

    start(&mut w, "ModelVariables", &[]);
    for (vr, v) in vars.iter().enumerate() {
        scalar_variable(&mut w, vr, v, &cfg);
    }
    end(&mut w, "ModelVariables");

    // ScalarVariable indices are 1-based positions in ModelVariables; an output of a
    // strip's section depends on that section's inputs and the deck's (V)
    let inputs_of = |section: Option<u32>| -> String {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Input)
            .filter(|(_, v)| v.section.is_none() || v.section == section)
            .map(|(i, _)| (i + 1).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    start(&mut w, "ModelStructure", &[]);
    start(&mut w, "Outputs", &[]);
    for (i, v) in vars.iter().enumerate() {
        if let Role::Output(o) = v.role {
            let deps = if direct_feedthrough(fmu, o) {
                inputs_of(v.section)
            } else {
                String::new()
            };
            empty(
                &mut w,
                "Unknown",
                &[("index", (i + 1).to_string()), ("dependencies", deps)],
            );
        }
    }
    end(&mut w, "Outputs");
    // every output has initial = "calculated": all are initial unknowns, each depending on
    // all knowns (inputs and parameters), which an absent `dependencies` attribute states
    start(&mut w, "InitialUnknowns", &[]);
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            empty(&mut w, "Unknown", &[("index", (i + 1).to_string())]);
        }
    }
    end(&mut w, "InitialUnknowns");
    end(&mut w, "ModelStructure");
    end(&mut w, "fmiModelDescription");
    let mut text = String::from_utf8(w.into_inner()).expect("quick-xml writes UTF-8");
    text.push('\n');
    Ok(text)
}
