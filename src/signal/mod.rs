//! Spectra and statistics of sampled signals.
