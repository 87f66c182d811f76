//! `aerodeck equilibrium [--case|--config] [--set …]`

use super::{CaseArgs, CliError};

pub fn run(a: &CaseArgs) -> Result<(), CliError> {
    let cfg = a.load()?;
    let model = crate::section::build_model(&cfg)?;
    let eq = model.equilibrium;
    let json = serde_json::json!({
        "case": cfg.name,
        "mean_speed_m_per_s": eq.mean_speed,
        "y_m": eq.disp[0],
        "z_m": eq.disp[1],
        "theta_rad": eq.disp[2],
        "theta_deg": eq.disp[2].to_degrees(),
        "Fy_N": eq.force[0],
        "Fz_N": eq.force[1],
        "Ftheta_Nm": eq.force[2],
        "newton_iterations": eq.iterations,
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&json).expect("JSON of numbers")
    );
    Ok(())
}
