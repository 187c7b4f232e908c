//! Evaluating runs: the paper's quality factors and its reported values.

pub mod paper;
pub mod quality;
