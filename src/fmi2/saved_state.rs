//! A saved FMU state (fmi2GetFMUstate, fmi2SerializeFMUstate): what it holds and its bytes.

use super::engine::{BuildKey, EngineSnapshot};
use super::error::FmuError;
use super::variables::Value;
use serde::{Deserialize, Serialize};

/// A saved FMU state (fmi2GetFMUstate); self-contained, so its JSON bytes
/// (fmi2SerializeFMUstate) restore in another process with the same FMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    pub(super) format: String,
    pub(super) version: u32,
    pub(super) guid: String,
    pub(super) state: String,
    pub(super) params: Vec<Option<Value>>,
    pub(super) explicit: Vec<bool>,
    pub(super) inputs: Vec<f64>,
    pub(super) start_time: f64,
    pub(super) last_successful_time: f64,
    pub(super) terminated: bool,
    pub(super) engine: Option<(BuildKey, EngineSnapshot)>,
    #[serde(default)]
    pub(super) stop_time: Option<f64>,
}

pub(super) const STATE_FORMAT: &str = "aerodeck-fmu-state";
pub(super) const STATE_VERSION: u32 = 1;

impl SavedState {
    /// GUID of the FMU the state belongs to.
    pub fn guid(&self) -> &str {
        &self.guid
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("FMU state is always serialisable")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FmuError> {
        let s: SavedState = serde_json::from_slice(bytes)
            .map_err(|e| FmuError::FmuState(format!("cannot read serialised state: {e}")))?;
        if s.format != STATE_FORMAT || s.version != STATE_VERSION {
            return Err(FmuError::FmuState(format!(
                "format {} v{} is not {STATE_FORMAT} v{STATE_VERSION}",
                s.format, s.version
            )));
        }
        Ok(s)
    }
}
