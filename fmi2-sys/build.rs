//! Compiles the C shim that gives imported FMUs a variadic fmi2CallbackLogger, when the
//! importer asks for it (feature `logger-shim`).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger_shim.c");
    if std::env::var_os("CARGO_FEATURE_LOGGER_SHIM").is_some() {
        cc::Build::new()
            .file("csrc/logger_shim.c")
            .warnings(true)
            .compile("suspension_logger_shim");
    }
}
