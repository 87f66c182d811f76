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
