//! Passes the target triple to tests/abi.rs, which compiles a C file for the same target.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let target = std::env::var("TARGET").unwrap_or_default();
    println!("cargo:rustc-env=FMI_TYPES_TARGET={target}");
}
