//! The SlabTrack co-simulation FMU.
