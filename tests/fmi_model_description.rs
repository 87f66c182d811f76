//! The checked-in modelDescription files equal the generator, parse with the `fmi` crate's
//! FMI 2.0 schema and agree with the variable tables.

use aerodeck::fmi2::model_description::model_description;
use aerodeck::fmi2::variables::{Causality, Type};
use aerodeck::fmi2::Fmu;
use std::str::FromStr;

#[test]
fn checked_in_model_descriptions_match_the_generator() {
    for fmu in Fmu::ALL {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("modelDescription")
            .join(format!("{}.xml", fmu.model_identifier()));
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == model_description(fmu).unwrap(),
            "{} drifted from the generator (variable table or default config changed); regenerate with \
             `cargo run -p fmu-build -- --write-model-descriptions` and commit",
            path.display()
        );
    }
}

#[test]
fn model_descriptions_parse_with_the_fmi_schema() {
    for fmu in Fmu::ALL {
        let xml = model_description(fmu).unwrap();
        let md = fmi::schema::fmi2::Fmi2ModelDescription::from_str(&xml)
            .unwrap_or_else(|e| panic!("{fmu:?}: {e}"));
        assert_eq!(md.guid, fmu.guid());
        let cs = md.co_simulation.as_ref().expect("CoSimulation element");
        assert_eq!(cs.model_identifier, fmu.model_identifier());
        let vars = &md.model_variables.variables;
        assert_eq!(vars.len(), fmu.variables().len());
        for (i, (x, v)) in vars.iter().zip(fmu.variables()).enumerate() {
            assert_eq!((x.name.as_str(), x.value_reference as usize), (v.name, i));
        }
        let outputs = fmu
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .count();
        assert_eq!(md.model_structure.outputs.unknowns.len(), outputs);
        assert_eq!(md.model_structure.initial_unknowns.unknowns.len(), outputs);
        assert!(
            fmu.variables().iter().any(|v| v.ty == Type::String),
            "config_file is declared"
        );
    }
}

/// The strips' own parameter `threads` is in their model description (an Integer
/// parameter, fixed, start 1, min 1, max 64), and in no single-section FMU's; the strips'
/// descriptions parse with the FMI schema too and agree with their tables.
#[test]
fn threads_is_a_parameter_of_the_strips_only() {
    for strip in [Fmu::Strip(16), Fmu::ForcesStrip(16)] {
        let xml = model_description(strip).unwrap();
        let md = fmi::schema::fmi2::Fmi2ModelDescription::from_str(&xml)
            .unwrap_or_else(|e| panic!("{strip:?}: {e}"));
        assert_eq!(md.guid, strip.guid());
        let vars = &md.model_variables.variables;
        assert_eq!(vars.len(), strip.variables().len());
        for (i, (x, v)) in vars.iter().zip(strip.variables()).enumerate() {
            assert_eq!((x.name.as_str(), x.value_reference as usize), (v.name, i));
        }
        let at = xml
            .find("name=\"threads\"")
            .unwrap_or_else(|| panic!("threads in {strip:?}"));
        let element = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
        for attr in [
            "causality=\"parameter\"",
            "variability=\"fixed\"",
            "<Integer min=\"1\" max=\"64\" start=\"1\"/>",
            "MIN_SECTIONS_PER_THREAD (256)",
        ] {
            assert!(element.contains(attr), "{strip:?}: {attr} in {element}");
        }
        let v = strip.variables().iter().find(|v| v.name == "threads");
        assert_eq!(v.map(|v| v.ty), Some(Type::Integer));
    }
    for fmu in Fmu::ALL {
        let xml = model_description(fmu).unwrap();
        assert!(!xml.contains("\"threads\""), "{fmu:?} lists threads");
    }
    assert!(aerodeck::fmi2::variables::THREADS
        .description
        .contains(&format!(
            "MIN_SECTIONS_PER_THREAD ({})",
            aerodeck::batch::MIN_SECTIONS_PER_THREAD
        )));
}
