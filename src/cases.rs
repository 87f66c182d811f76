//! Built-in cases (filled in below).
