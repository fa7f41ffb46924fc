//! Compiles the C shim that turns the FMI 2 variadic (printf-style) logger into a plain callback:
//! C-variadic function definitions are not available in stable Rust.

fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("slabtrack_fmi2_logger");
}
