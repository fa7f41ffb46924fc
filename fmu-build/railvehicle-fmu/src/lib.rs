//! The RailVehicle co-simulation FMU.
