//! The cylinder as an FMI 3.0 co-simulation FMU (docs/fmu_python.md).
//!
//! Built as a shared library (the FMU's binary) over the core crate alone: no GPU, window or
//! Rerun is linked into it (tests/layers.rs holds that). [`variables`] makes the FMU's
//! variables from the project's tables, [`description`] writes modelDescription.xml,
//! [`instance`] steps the run driver, [`api`] is the FMI 3.0 C API, and [`package`] writes the
//! archive `hydropos fmu` produces.

pub mod api;
pub mod description;
pub mod instance;
pub mod package;
pub mod variables;
