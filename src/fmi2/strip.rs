//! The variable table of a strip FMU ([`Fmu::Strip`], [`Fmu::ForcesStrip`]): the base FMU's
//! table with every
//! per-section input and output repeated N times as one contiguous block of value
//! references (`z[1]`…`z[N]`, FMI 2.0 structured naming), so a master sets or gets a whole
//! channel with one call. The mean wind speed `V` and the parameters belong to the deck
//! (one model, its static equilibrium at the initial V) and appear once. A strip has one
//! parameter of its own, [`THREADS`], after the base table's.
//!
//! N is fixed when the FMU is built: each size has its own table and GUID, made on first
//! use and kept for the life of the process (a few hundred bytes per variable).

use super::variables::{guid_of, Fmu, In, Role, Variable, THREADS};
use std::sync::Mutex;

/// Largest section count of a strip (61 440 per-section variables, a 20 MB model
/// description).
pub const MAX_SECTIONS: u32 = 4096;

struct Table {
    fmu: Fmu,
    vars: &'static [Variable],
    guid: &'static str,
}

static TABLES: Mutex<Vec<Table>> = Mutex::new(Vec::new());

/// Whether `v` of the base table has one value per section.
fn per_section(v: &Variable) -> bool {
    match v.role {
        Role::Input(i) => i != In::V,
        Role::Output(_) => true,
        Role::Param(_) => false,
    }
}

fn build(fmu: Fmu) -> Table {
    let n = fmu.sections();
    let mut vars = Vec::new();
    for v in fmu.base().variables() {
        if per_section(v) {
            vars.extend((0..n).map(|s| Variable {
                name: Box::leak(format!("{}[{}]", v.name, s + 1).into_boxed_str()),
                section: Some(s as u32),
                ..*v
            }));
        } else {
            vars.push(*v);
        }
    }
    // the strip's own parameter, after the base table's
    vars.push(THREADS);
    let vars: &'static [Variable] = Vec::leak(vars);
    let guid = Box::leak(guid_of(fmu.model_identifier(), vars).into_boxed_str());
    Table { fmu, vars, guid }
}

fn with_table<T>(fmu: Fmu, f: impl FnOnce(&Table) -> T) -> T {
    let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    let i = match tables.iter().position(|t| t.fmu == fmu) {
        Some(i) => i,
        None => {
            tables.push(build(fmu));
            tables.len() - 1
        }
    };
    f(&tables[i])
}

/// The variable table of the strip `fmu`.
pub(super) fn table(fmu: Fmu) -> &'static [Variable] {
    with_table(fmu, |t| t.vars)
}

/// The GUID of the strip `fmu` (a hash of its whole table, so of N too).
pub(super) fn guid(fmu: Fmu) -> String {
    with_table(fmu, |t| t.guid.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::variables::Causality;

    #[test]
    fn channels_are_contiguous_blocks_and_guids_differ_by_size() {
        for (n, strip) in [1, 3, 64]
            .into_iter()
            .flat_map(|n| [Fmu::strip(n).unwrap(), Fmu::forces_strip(n).unwrap()].map(|s| (n, s)))
        {
            let vars = strip.variables();
            for v in strip.base().variables() {
                let block = strip.channel(v.name).unwrap();
                let expected = if per_section(v) { n } else { 1 };
                assert_eq!(block.len(), expected, "{}", v.name);
                for (s, vr) in block.enumerate() {
                    let w = &vars[vr as usize];
                    assert_eq!(
                        (w.role, w.causality, w.range),
                        (v.role, v.causality, v.range)
                    );
                    if per_section(v) {
                        assert_eq!(w.name, format!("{}[{}]", v.name, s + 1));
                        assert_eq!(w.section, Some(s as u32));
                    }
                }
            }
            let inputs = vars.iter().filter(|v| v.causality == Causality::Input);
            let base_inputs = strip.base().variables().iter();
            let base_inputs = base_inputs
                .filter(|v| v.causality == Causality::Input)
                .count();
            assert_eq!(inputs.count(), 1 + (base_inputs - 1) * n);
            assert_ne!(strip.guid(), strip.base().guid());
        }
        assert_ne!(Fmu::Strip(16).guid(), Fmu::Strip(64).guid());
        assert_ne!(Fmu::Strip(16).guid(), Fmu::ForcesStrip(16).guid());
        assert!(Fmu::strip(0).is_err());
        assert!(Fmu::strip(MAX_SECTIONS as usize + 1).is_err());
    }
}
