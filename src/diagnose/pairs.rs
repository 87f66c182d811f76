//! Pairs of candidates, tried when no single one closes enough of the excess over the
//! floor: two missing effects can each mimic part of the other (with the slow-angle
//! schedule missing, the training cost is lowest at wrong structural frequencies), so that
//! neither alone earns its place. The held-out criterion decides as for a single one.

use super::report::Trial;
use super::trials::{param_count, trials, Candidate, Round};
use super::{DiagnoseError, Effect, EFFECTS};

/// Singles the pairs are formed from [-]: the best three by held-out criterion (an effect
/// that stands in for a missing one closes part of its gap alone), and the most
/// significant one (the missing one, whose signature is strong, can alone make the gap
/// worse while the other is off). At most four members and six pairs, each one more trial
/// (a pair with the frequencies repeats their scan): a bounded cost. The bb3t cases have
/// three candidates (the other switches are on), so every pair of them.
pub(super) const PAIRS_FROM_BEST: usize = 3;

/// Step: fit the pairs of the best singles of the round ([`PAIRS_FROM_BEST`]). In a pair one member is applied
/// as its single trial fitted it (the one without parameters when there is one, else the
/// better) and the other is fitted with the first's structural parameters refitted (and
/// those of `r.refit_with`, the effects already added). Its Δcriterion counts both members'
/// parameters. Returned (every pair is logged): the pairs whose criterion is below both
/// members' own, so that each member earns its place.
pub(super) fn pair_trials(
    r: &Round,
    singles: &[Candidate],
    log: &mut Vec<Trial>,
    notes: &mut Vec<String>,
) -> Result<Vec<Candidate>, DiagnoseError> {
    let mut by_criterion: Vec<&Candidate> = singles.iter().collect();
    by_criterion.sort_by(|a, b| a.delta.total_cmp(&b.delta));
    let mut by_significance = by_criterion.clone();
    by_significance.sort_by_key(|c| c.significance_rank);
    let mut best: Vec<&Candidate> = by_criterion[..PAIRS_FROM_BEST.min(singles.len())].to_vec();
    for c in by_significance.into_iter().take(1) {
        if !best.iter().any(|b| b.effect == c.effect) {
            best.push(c);
        }
    }
    let ln_n = r.current.n_eff_held.ln();
    let mut out = Vec::new();
    for i in 0..best.len() {
        for j in i + 1..best.len() {
            let (fixed, free) = if best[j].parameters.is_empty() && !best[i].parameters.is_empty() {
                (best[j], best[i])
            } else {
                (best[i], best[j])
            };
            let mut refit = r.refit_with.to_vec();
            refit.push(fixed.effect);
            let skip: Vec<Effect> = EFFECTS
                .iter()
                .copied()
                .filter(|e| *e != free.effect)
                .collect();
            let mut pair_log = Vec::new();
            let with_fixed = Round {
                refit_with: &refit,
                ..*r
            };
            let found = trials(&with_fixed, &fixed.cfg, &skip, &mut pair_log, notes)?;
            let k_fixed = param_count(fixed.effect, &fixed.cfg) as f64 * ln_n;
            for mut t in pair_log {
                t.delta_criterion += k_fixed;
                t.with = Some(fixed.effect.name());
                t.significance_rank = free.significance_rank;
                log.push(t);
            }
            for mut c in found {
                c.delta += k_fixed;
                c.significance_rank = free.significance_rank;
                c.with = Some((fixed.effect, fixed.parameters.clone()));
                if c.delta < fixed.delta.min(free.delta) {
                    out.push(c);
                }
            }
        }
    }
    Ok(out)
}
