//! The C types and function signatures of FMI 2.0 and FMI 3.0: one definition, shared by the
//! exporting side (`slabtrack-fmi-export`, the FMUs) and the importing side
//! (`slabtrack-fmi-import`, the co-simulation master).
//!
//! # What is here
//!
//! - [`fmi2`] and [`fmi3`]: every typedef of the standard's platform and function-type headers
//!   that crosses the boundary (`fmi2Real`, `fmi3Instance`, the callback structures and callback
//!   function types), the enumerator values the workspace uses, and one function pointer type
//!   per function of the standard, named as the headers name it (`fmi2GetRealTYPE`,
//!   `fmi3DoStepTYPE`, …). All are re-exported at the crate root (the `fmi2` / `fmi3` prefixes
//!   keep them apart).
//! - [`fmi2_functions!`] and [`fmi3_functions!`]: the list of every function of each standard
//!   with its parameters, the one place the signatures are written. The function pointer types
//!   are generated from it here, the exporter generates its `#[no_mangle]` symbols from it, and
//!   [`signatures`] gives it as text for the ABI test.
//! - [`Causality`]: the FMI `causality` vocabulary, read by the importer and written by the
//!   exporter.
//!
//! # Integers where the standard has `enum` and `bool`
//!
//! Everything an FMU or an importer hands across the boundary is declared as a plain integer:
//! `fmi2Status`, `fmi2Type`, `fmi3DependencyKind`, … are C `enum`s (an `int`) and `fmi3Boolean`
//! is C99 `bool` (one byte), but here they are `c_int` and `u8`. A Rust `enum` or `bool` that
//! receives a value outside its range (an importer passing `fmuType = 7`, an FMU returning
//! status 9, a `bool` byte of 2) is undefined behaviour; an integer is read and checked. The
//! representation is the same: the ABI test asserts size, alignment and the enumerator values.
//!
//! # Checked against the standard's headers
//!
//! `headers/` holds the unchanged C headers of FMI 2.0.4 (`fmi2Functions.h`,
//! `fmi2FunctionTypes.h`, `fmi2TypesPlatform.h`) and FMI 3.0.1 (`fmi3Functions.h`,
//! `fmi3FunctionTypes.h`, `fmi3PlatformTypes.h`), as shipped by the `fmi-sys` 0.6.0 crate
//! (2-Clause BSD License of the Modelica Association, `headers/LICENSE.txt`). Nothing is compiled
//! from them into a build (so no `libclang` or `bindgen` is needed); `tests/abi.rs` writes a C
//! file from the Rust definitions and compiles it with the system C compiler against them: the
//! size, alignment and kind (pointer, floating point, signed or unsigned integer) of every
//! typedef, the field offsets and field types of both callback structures, the enumerator
//! values, and every function signature and callback type as a `__builtin_types_compatible_p`
//! assertion against the header's own typedef, so that a wrong parameter type, a missing
//! `const`, a parameter too many or too few is a compile error naming the function. It also
//! checks that the lists name every function and typedef the headers declare.
#![allow(non_camel_case_types)]

pub mod fmi2;
pub mod fmi3;
pub mod signatures;

pub use fmi2::*;
pub use fmi3::*;

use std::ffi::c_int;

/// `fmi2Status` / `fmi3Status`: the return code of every function (the same numbering in
/// both; FMI 2 adds `fmi2Pending`).
pub type FmiStatusCode = c_int;
/// `fmi2OK` / `fmi3OK`.
pub const OK: FmiStatusCode = 0;
/// `fmi2Warning` / `fmi3Warning`.
pub const WARNING: FmiStatusCode = 1;
/// `fmi2Discard` / `fmi3Discard`.
pub const DISCARD: FmiStatusCode = 2;
/// `fmi2Error` / `fmi3Error`.
pub const ERROR: FmiStatusCode = 3;
/// `fmi2Fatal` / `fmi3Fatal`.
pub const FATAL: FmiStatusCode = 4;
/// `fmi2Pending` (FMI 2 only: an asynchronous step still running).
pub const PENDING: FmiStatusCode = 5;

/// What role a variable plays (FMI `causality`, the same seven values in FMI 2 and 3; FMI 2
/// has no `structuralParameter`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialization (fixed or tunable).
    Parameter,
    /// Computed from other parameters.
    CalculatedParameter,
    /// Set by the importer at communication points.
    Input,
    /// Computed by the FMU.
    Output,
    /// Internal to the FMU.
    Local,
    /// The independent variable (time).
    Independent,
    /// FMI 3: a parameter that changes the structure (array sizes).
    StructuralParameter,
}

impl Causality {
    /// The value of the `causality` attribute.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
            Causality::StructuralParameter => "structuralParameter",
        }
    }

    /// The causality an attribute value names, if it names one.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            "structuralParameter" => Causality::StructuralParameter,
            _ => return None,
        })
    }
}

/// Internal: one function pointer type per entry of a function list, named as the header names
/// it (`$ty`), for [`fmi2`] and [`fmi3`].
#[doc(hidden)]
#[macro_export]
macro_rules! __function_types {
    ($( $name:ident : $ty:ident ( $($arg:ident : $t:ty),* ) -> $ret:ty ;)*) => {$(
        #[doc = concat!("`", stringify!($ty), "`: the signature of `", stringify!($name), "`.")]
        pub type $ty = unsafe extern "C" fn($($t),*) -> $ret;
    )*};
}

/// Internal: one `Option<unsafe extern "C" fn …>` type per entry of a callback list (`; ...`
/// marks a variadic one), for [`fmi2`] and [`fmi3`].
#[doc(hidden)]
#[macro_export]
macro_rules! __callback_types {
    ($( $name:ident ( $($arg:ident : $t:ty),* $(; $dots:tt)? ) -> $ret:ty ;)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: a callback of the importer (null when not given).")]
        pub type $name = Option<unsafe extern "C" fn($($t,)* $($dots)?) -> $ret>;
    )*};
}

#[cfg(test)]
mod tests {
    use super::Causality;

    #[test]
    fn causality_names_round_trip() {
        for c in [
            Causality::Parameter,
            Causality::CalculatedParameter,
            Causality::Input,
            Causality::Output,
            Causality::Local,
            Causality::Independent,
            Causality::StructuralParameter,
        ] {
            assert_eq!(Causality::parse(c.as_str()), Some(c));
        }
        assert_eq!(Causality::parse("Input"), None);
    }
}
