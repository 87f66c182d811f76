//! A stateful run (filled in below).
