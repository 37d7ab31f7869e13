//! The FMU binary's entry points, resolved once with libloading.

use fmi2_sys::*;
use std::ffi::c_char;
use std::path::Path;

/// libloading's message with the system's reason, which it keeps as the source ("dlopen
/// failed: ...: invalid ELF header").
fn with_source(e: &libloading::Error) -> String {
    match std::error::Error::source(e) {
        Some(source) => format!("{e}: {source}"),
        None => e.to_string(),
    }
}

macro_rules! functions {
    ($($field:ident : $symbol:literal => fn($($arg:ty),*) $(-> $ret:ty)?;)*) => {
        /// Every FMI 2.0 common and Co-Simulation function of one binary. The library stays
        /// loaded as long as this value (and so every instance that holds it) lives.
        pub struct Functions {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
            _library: libloading::Library,
        }

        impl Functions {
            pub fn load(binary: &Path) -> Result<Self, String> {
                // SAFETY: loading runs the library's initialisers; an FMU binary is trusted
                // to be a shared library built for this platform (that is what importing is).
                let library = unsafe { libloading::Library::new(binary) }.map_err(|e| with_source(&e))?;
                $(
                    // SAFETY: the symbol is declared with the signature of the FMI 2.0 headers.
                    let $field = unsafe {
                        *library
                            .get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($symbol, "\0").as_bytes())
                            .map_err(|e| format!("missing FMI function {}: {}", $symbol, with_source(&e)))?
                    };
                )*
                Ok(Functions { $($field,)* _library: library })
            }
        }
    };
}

functions! {
    get_types_platform: "fmi2GetTypesPlatform" => fn() -> *const c_char;
    get_version: "fmi2GetVersion" => fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" => fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
    instantiate: "fmi2Instantiate" => fn(Fmi2String, Fmi2Type, Fmi2String, Fmi2String, *const Fmi2CallbackFunctions, Fmi2Boolean, Fmi2Boolean) -> Fmi2Component;
    free_instance: "fmi2FreeInstance" => fn(Fmi2Component);
    setup_experiment: "fmi2SetupExperiment" => fn(Fmi2Component, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> Fmi2Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => fn(Fmi2Component) -> Fmi2Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => fn(Fmi2Component) -> Fmi2Status;
    terminate: "fmi2Terminate" => fn(Fmi2Component) -> Fmi2Status;
    reset: "fmi2Reset" => fn(Fmi2Component) -> Fmi2Status;
    get_real: "fmi2GetReal" => fn(Fmi2Component, *const u32, usize, *mut f64) -> Fmi2Status;
    get_integer: "fmi2GetInteger" => fn(Fmi2Component, *const u32, usize, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean: "fmi2GetBoolean" => fn(Fmi2Component, *const u32, usize, *mut Fmi2Boolean) -> Fmi2Status;
    get_string: "fmi2GetString" => fn(Fmi2Component, *const u32, usize, *mut Fmi2String) -> Fmi2Status;
    set_real: "fmi2SetReal" => fn(Fmi2Component, *const u32, usize, *const f64) -> Fmi2Status;
    set_integer: "fmi2SetInteger" => fn(Fmi2Component, *const u32, usize, *const Fmi2Integer) -> Fmi2Status;
    set_boolean: "fmi2SetBoolean" => fn(Fmi2Component, *const u32, usize, *const Fmi2Boolean) -> Fmi2Status;
    set_string: "fmi2SetString" => fn(Fmi2Component, *const u32, usize, *const Fmi2String) -> Fmi2Status;
    get_fmu_state: "fmi2GetFMUstate" => fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    set_fmu_state: "fmi2SetFMUstate" => fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
    free_fmu_state: "fmi2FreeFMUstate" => fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" => fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => fn(Fmi2Component, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> Fmi2Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => fn(Fmi2Component, *const u32, usize, *const u32, usize, *const f64, *mut f64) -> Fmi2Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => fn(Fmi2Component, *const u32, usize, *const Fmi2Integer, *const f64) -> Fmi2Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => fn(Fmi2Component, *const u32, usize, *const Fmi2Integer, *mut f64) -> Fmi2Status;
    do_step: "fmi2DoStep" => fn(Fmi2Component, f64, f64, Fmi2Boolean) -> Fmi2Status;
    cancel_step: "fmi2CancelStep" => fn(Fmi2Component) -> Fmi2Status;
    get_status: "fmi2GetStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
    get_real_status: "fmi2GetRealStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut f64) -> Fmi2Status;
    get_integer_status: "fmi2GetIntegerStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
    get_boolean_status: "fmi2GetBooleanStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Boolean) -> Fmi2Status;
    get_string_status: "fmi2GetStringStatus" => fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;
}
