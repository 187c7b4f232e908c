//! hydropos-figures: the PNG figures (plotters) — a run's plots ([`plot`]) and a study's
//! factor curves, heat maps and histograms ([`study`]). Reads the core's results; draws
//! nothing on a GPU.

pub mod bode;
pub mod locus;
pub mod plot;
pub mod spectrogram;
pub mod spectrum;
pub mod study;
