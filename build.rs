//! Link the cdylib (the FMU binary) with `-z nodelete`: importers dlclose FMUs, and
//! unloading a Rust cdylib that registered thread-local destructors can crash the process
//! later. The flag applies to the cdylib only, not to the rlib, binaries or tests.
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
