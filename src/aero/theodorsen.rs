//! Theodorsen's flat plate (model-spec §4). (Stub: filled in by the datasets work.)
