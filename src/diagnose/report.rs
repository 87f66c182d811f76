//! What the workflow returns: the verdict, the gaps and the noise floor, the effects added
//! with their evidence and parameters, every candidate fitted, and notes.

use super::blocks::{Band, Blocks, Gap};
use super::fit::Simulated;
use super::floor::NoiseFloor;
use super::signature::Evidence;
use super::{Effect, MeasuredRecord};
use crate::config::Config;
use serde::Serialize;

/// Outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Effects were added and the held-out gap is now within the noise floor.
    EffectsFound,
    /// The held-out gap of the given model is within the noise floor.
    NoMissingEffect,
    /// The held-out gap stays above the noise floor: no candidate (or no further
    /// candidate) closes it.
    Unexplained,
    /// No candidate closes the gap and the noise floor is too uncertain to call the gap
    /// noise: it cannot be told from zero (see the notes: a longer
    /// record, or one with response-free bins on both sides of the noise corner).
    Inconclusive,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::EffectsFound => "effects-found",
            Verdict::NoMissingEffect => "no-missing-effect",
            Verdict::Unexplained => "unexplained",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// A fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    pub key: String,
    pub value: f64,
    /// One standard deviation, from (RSS/N_eff)(JᵀJ)⁻¹ on the training blocks.
    pub std: f64,
    pub unit: &'static str,
    pub start_value: f64,
}

/// An effect the workflow added.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AddedEffect {
    pub name: &'static str,
    pub kind: &'static str,
    pub switch: Option<String>,
    pub evidence: Vec<Evidence>,
    pub parameters: Vec<Parameter>,
    pub gap_before: Gap,
    pub gap_after: Gap,
    /// Change of the held-out criterion when added [-] (negative = better).
    pub delta_criterion: f64,
    /// Share of the excess of G² over the floor's F² that the effect closed [-].
    pub excess_closed: f64,
    /// The other effect of the pair it was added with (fitted together; the gaps, Δcriterion
    /// and share closed are the pair's), when no single candidate closed enough.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub added_with: Option<&'static str>,
    #[serde(skip)]
    pub effect: Effect,
}

/// A candidate fitted in a round (also those not added).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    pub round: usize,
    pub name: &'static str,
    /// Rank of the candidate by its strongest significance in the round (1 = most
    /// significant signature); every candidate is fitted whatever its rank.
    pub significance_rank: usize,
    /// Smallest Bonferroni-corrected p-value of the candidate's statistics [-] (1 = none).
    pub best_p_value: f64,
    pub parameters: Vec<Parameter>,
    pub held_out_gap_percent: f64,
    pub delta_criterion: f64,
    /// Share of the excess of G² over the floor's F² that the candidate closes [-].
    pub excess_closed: f64,
    /// For a pair: the other effect, applied with its own fitted values (its structural
    /// parameters refitted with this candidate's and listed after them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub with: Option<&'static str>,
}

/// Where the given model diverges on a record whose measured response is bounded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    pub record: String,
    /// Time of the divergence \[s\] from the record's start.
    pub time_s: f64,
    /// What diverged (the state component or the angle θ against `run.divergence_angle`).
    pub reason: String,
}

/// Everything the workflow found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub verdict: Verdict,
    pub records: Vec<RecordInfo>,
    /// The records on which the given model diverges (empty when it runs through all):
    /// `gap_before` is then the record's own variance (ŷ = the block mean, 100 %), the
    /// baseline the first round's candidates are scored against.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub given_model_diverges: Vec<Divergence>,
    pub gap_before: Gap,
    pub gap_after: Gap,
    /// The part of the held-out gap that sensor noise explains, and how it was found.
    pub noise_floor: NoiseFloor,
    /// `noise_floor.overall_percent`, at the top level for scripts [%].
    pub noise_floor_percent: f64,
    pub missing_effects: Vec<AddedEffect>,
    /// Significant statistics left after the last effect (what is unexplained).
    pub unexplained_evidence: Vec<Evidence>,
    /// Every statistic of the first round.
    pub initial_tests: Vec<Evidence>,
    pub trials: Vec<Trial>,
    /// Effects added and then dropped by the final pass.
    pub dropped: Vec<&'static str>,
    pub notes: Vec<String>,
    pub options: OptionsInfo,
    #[serde(skip)]
    pub base_config: Config,
    #[serde(skip)]
    pub config: Config,
    /// The records as used: channels left out by the validation are removed (for plots).
    #[serde(skip)]
    pub used_records: Vec<MeasuredRecord>,
    /// Simulations of the base and final models (for plots).
    #[serde(skip)]
    pub sims_before: Vec<Simulated>,
    #[serde(skip)]
    pub sims_after: Vec<Simulated>,
    #[serde(skip)]
    pub blocks: Vec<Blocks>,
    #[serde(skip)]
    pub bands: Vec<Vec<Band>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RecordInfo {
    pub origin: String,
    pub samples: usize,
    pub sample_interval_s: f64,
    pub duration_s: f64,
    pub mean_speed_m_per_s: f64,
    pub channels: Vec<String>,
    /// Channels of the file left out (constant, or a restrained DOF), with the reason.
    pub channels_left_out: Vec<String>,
    pub training_block_s: [f64; 2],
    pub held_out_block_s: [f64; 2],
}

#[derive(Debug, Clone, Serialize)]
pub struct OptionsInfo {
    pub surrogates: usize,
    pub family_alpha: f64,
    pub criterion: &'static str,
}
