//! Evaluating runs: the paper's quality factors and its reported values.

pub mod estimates;
pub mod modes;
pub mod paper;
pub mod quality;
pub mod spectrum;
