//! Vehicle – CRTS I slab track – subgrade dynamics under uneven subgrade settlement.
//!
//! Displacements are positive downward, forces positive in compression, SI units, x along the
//! track in the direction of travel.
