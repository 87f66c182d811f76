//! `aerodeck cases [--export DIR]`

use super::{io_error, CliError};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CasesArgs {
    /// Write every case as DIR/<name>.toml (and the built-in datasets as DIR/datasets/*.toml).
    #[arg(long, value_name = "DIR")]
    export: Option<PathBuf>,
}

pub fn run(a: &CasesArgs) -> Result<(), CliError> {
    let cases = crate::cases::all();
    match &a.export {
        None => {
            for c in &cases {
                println!("{:<18} {}", c.name, c.description);
            }
        }
        Some(dir) => {
            let ds_dir = dir.join("datasets");
            std::fs::create_dir_all(&ds_dir).map_err(|e| io_error(&ds_dir, e))?;
            for c in &cases {
                let path = dir.join(format!("{}.toml", c.name));
                let text = format!(
                    "# aerodeck case {}: {}\n# Keys: docs/config.md\n\n{}",
                    c.name,
                    c.description,
                    c.config.to_toml()
                );
                std::fs::write(&path, text).map_err(|e| io_error(&path, e))?;
            }
            for name in crate::dataset::builtin_names() {
                let path = ds_dir.join(format!("{name}.toml"));
                let text = crate::dataset::builtin(name).unwrap_or_default();
                std::fs::write(&path, text).map_err(|e| io_error(&path, e))?;
            }
            println!(
                "wrote {} cases and {} datasets to {}",
                cases.len(),
                crate::dataset::builtin_names().len(),
                dir.display()
            );
        }
    }
    Ok(())
}
