//! Compiles the C shim that gives imported FMUs a variadic fmi2CallbackLogger.

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger_shim.c");
    cc::Build::new()
        .file("csrc/logger_shim.c")
        .warnings(true)
        .compile("suspension_logger_shim");
}
