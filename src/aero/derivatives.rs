//! Placeholder so the crate compiles on branch `rheology`; the real module is written on
//! its own branch and replaces this file at merge.
