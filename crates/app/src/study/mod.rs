//! The window's parameter study (the Study panel, `ui/study_panel.rs`): the form
//! ([`setup`]), the study running on background threads ([`job`]) and a point's run loaded
//! as a pin ([`pin`]). The runs are those of `hydropos sweep` ([`hydropos_core::study::run`]): a
//! point's factors are the sweep's row for that value, bit for bit.

pub mod job;
pub mod pin;
pub mod setup;
