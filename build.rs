//! Links the `hydropos` executable position-dependent (no PIE) on Linux.
//!
//! Why: the program carries eframe, wgpu and Rerun, so a position-independent executable
//! holds ~240 000 relative relocations (a 5.9 MB table in the debug build) that the dynamic
//! loader applies at every start, writing into ~3 MB of pointer tables: thousands of page
//! faults before `main`, most of the 2.3 ms that `hydropos --version` took. Linked at a fixed
//! address the table is gone and pages are only read when used. Only the executable's own
//! image loses address randomisation (libraries, stack and heap keep theirs); the library
//! and the test binaries are linked as before.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if os == "linux" {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
}
