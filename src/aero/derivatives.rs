//! Flutter derivatives and admittances in PoliMi notation. (Stub: filled in by the datasets work.)
