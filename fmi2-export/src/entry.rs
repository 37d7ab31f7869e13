//! The C ABI: generic bodies of every FMI 2.0 Co-Simulation function, instantiated for one
//! model by [`export_fmi2_cosimulation!`](crate::export_fmi2_cosimulation).
//!
//! Each body checks its pointers, claims the instance (a concurrent or re-entrant call on the
//! same instance is refused, not raced), converts arguments to Rust types, calls
//! [`Instance`], logs a refusal through the instance's logger and returns the status. Every
//! body runs inside `catch_unwind`: a panic becomes fmi2Error and the Error state.
//!
//! There is one body per shape of call, generic where the C functions differ only in a type:
//! [`get`] and [`set`] serve `fmi2Get<Type>` / `fmi2Set<Type>` and [`get_status`] the five
//! status functions, for the value types of [`types`] ([`Real`], [`Integer`], [`Boolean`],
//! [`Str`], [`StatusCode`]); [`without_arguments`] serves the five calls that take only the
//! component. The exported `extern "C"` functions are one-line calls of these.

use crate::ffi::*;
use crate::instance::{CallResult, Instance, LogSink, Refusal, Status};
use crate::{Experiment, Model};
use std::cell::UnsafeCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

pub mod types;
pub use types::{Boolean, Integer, Real, StatusCode, StatusType, Str, ValueType};

/// What an `fmi2Component` points to.
pub struct Handle<M: Model> {
    magic: u64,
    /// True while a call runs on the instance. A flag, not a `Mutex`: the standard forbids
    /// concurrent calls on one instance, so a call that finds it set is refused instead of
    /// waiting, and one atomic exchange per call is all the claim costs.
    busy: AtomicBool,
    slot: UnsafeCell<Slot<M>>,
}

/// The claim of a call on its instance: clears [`Handle::busy`] when the call ends, by return
/// or by unwinding.
struct Claim<'a>(&'a AtomicBool);

impl Drop for Claim<'_> {
    #[inline]
    fn drop(&mut self) {
        // Release: the next call's Acquire sees everything this call wrote to the slot
        self.0.store(false, Ordering::Release);
    }
}

pub(crate) struct Slot<M: Model> {
    pub(crate) instance: Instance<M>,
    /// Strings returned by fmi2GetString stay valid until the next call on the instance.
    returned_strings: Vec<CString>,
}

fn magic_of<M: Model>() -> u64 {
    // evaluated at compile time: hashing the GUID on every call cost 170 instructions
    const { crate::fmu_state::guid_hash(M::GUID) ^ 0x5155_4152_5445_5243 }
}

pub fn status_code(status: Status) -> Fmi2Status {
    match status {
        Status::Ok => FMI2_OK,
        Status::Warning => FMI2_WARNING,
        Status::Discard => FMI2_DISCARD,
        Status::Error => FMI2_ERROR,
        Status::Fatal => FMI2_FATAL,
    }
}

/// The master's logger callback, with its environment and our instance name.
struct CallbackSink {
    logger: Option<Fmi2CallbackLogger>,
    environment: Fmi2ComponentEnvironment,
    instance_name: CString,
}

// SAFETY: the environment pointer is never dereferenced here; it is only handed back to the
// master's own logger, which the standard requires to accept it from any call.
unsafe impl Send for CallbackSink {}

fn c_text(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}

impl LogSink for CallbackSink {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let category = c_text(category);
        let message = c_text(message);
        // SAFETY: all strings are NUL-terminated and outlive the call; the message goes in as
        // a "%s" argument so that '%' in it is never read as a format directive.
        unsafe {
            logger(
                self.environment,
                self.instance_name.as_ptr(),
                status_code(status),
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// Runs `body`, turning a panic into `fallback`.
fn guarded<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

/// Reads a C string argument; `None` for NULL or invalid UTF-8.
///
/// # Safety
/// `ptr` is NULL or points to a NUL-terminated string.
unsafe fn read_str<'a>(ptr: *const c_char) -> Option<&'a str> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(ptr) }.to_str().ok()
}

/// A slice from a C array argument; an empty slice for n = 0 whatever the pointer.
///
/// # Safety
/// When `n > 0` and `ptr` is not NULL, `ptr` points to `n` readable elements.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null, and `n` elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// # Safety
/// When `n > 0` and `ptr` is not NULL, `ptr` points to `n` writable elements.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null, and `n` writable elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Claims the instance behind `c` and runs `body` on it, logging a refusal; a panic anywhere
/// in `body` becomes fmi2Error and the Error state.
///
/// # Safety
/// `c` is NULL or a component returned by this FMU's fmi2Instantiate and not yet freed.
unsafe fn with_instance<M: Model>(
    c: Fmi2Component,
    body: impl FnOnce(&mut Slot<M>) -> Result<Status, Refusal>,
) -> Fmi2Status {
    if c.is_null() {
        return FMI2_ERROR;
    }
    // SAFETY: non-null, and created by `instantiate` as a Box<Handle<M>> (caller's contract).
    let handle = unsafe { &*(c as *const Handle<M>) };
    if handle.magic != magic_of::<M>() {
        return FMI2_ERROR;
    }
    if handle
        .busy
        .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
        .is_err()
    {
        return FMI2_ERROR;
    }
    let _claim = Claim(&handle.busy);
    // SAFETY: this call set `busy` and holds it until `_claim` drops, so no other reference
    // into the slot exists meanwhile; the Acquire above orders this after the previous
    // call's writes.
    let slot = unsafe { &mut *handle.slot.get() };
    let outcome = catch_unwind(AssertUnwindSafe(|| match body(&mut *slot) {
        Ok(status) => status_code(status),
        Err(refusal) => {
            slot.instance.report(&refusal);
            status_code(refusal.status)
        }
    }));
    match outcome {
        Ok(code) => code,
        // the report calls the master's logger and drops the payload: guarded in its turn
        Err(panic) => guarded(FMI2_ERROR, move || {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            drop(panic);
            slot.instance.fail(&format!(
                "internal fault, the instance is now in the Error state (fmi2Reset recovers it): {what}"
            ));
            FMI2_ERROR
        }),
    }
}

/// The body of every entry point but fmi2Instantiate and fmi2FreeInstance: `body` runs on the
/// claimed instance, a refusal is logged, a panic becomes fmi2Error. Only pointer checks and
/// the claim run outside [`with_instance`]'s `catch_unwind`s, and they cannot panic.
///
/// # Safety
/// `c` is NULL or a component returned by this FMU's fmi2Instantiate and not yet freed.
pub(crate) unsafe fn call<M: Model>(
    c: Fmi2Component,
    body: impl FnOnce(&mut Slot<M>) -> Result<Status, Refusal>,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says.
    unsafe { with_instance::<M>(c, body) }
}

fn bad_pointer(what: &str) -> Refusal {
    Refusal::error(format!("{what} is NULL"))
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Pointer arguments are NULL or valid as the FMI 2.0 standard describes.
pub unsafe fn instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    _fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guarded(std::ptr::null_mut(), || {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, and points to the master's callback struct (standard).
        let functions = unsafe { *functions };
        // SAFETY: NULL or NUL-terminated (standard).
        let name = unsafe { read_str(instance_name) };
        let sink = CallbackSink {
            logger: functions.logger,
            environment: functions.component_environment,
            instance_name: c_text(name.unwrap_or("")),
        };
        let refuse = |message: &str| {
            sink.log(Status::Error, crate::instance::CATEGORY_ERROR, message);
            std::ptr::null_mut()
        };
        let Some(name) = name else {
            return refuse("fmi2Instantiate: instanceName is NULL or not UTF-8");
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(&format!(
                "fmi2Instantiate: fmuType {fmu_type} requested, but {} supports Co-Simulation (fmi2CoSimulation = 1) only",
                M::MODEL_IDENTIFIER
            ));
        }
        // SAFETY: NULL or NUL-terminated (standard).
        let Some(guid) = (unsafe { read_str(fmu_guid) }) else {
            return refuse("fmi2Instantiate: fmuGUID is NULL or not UTF-8");
        };
        let sink_box: Box<dyn LogSink> = Box::new(CallbackSink {
            logger: sink.logger,
            environment: sink.environment,
            instance_name: sink.instance_name.clone(),
        });
        match Instance::<M>::new(name, guid, logging_on != FMI2_FALSE, sink_box) {
            Ok(instance) => {
                instance.log_call(|| format!("fmi2Instantiate(\"{name}\")"));
                let handle = Box::new(Handle {
                    magic: magic_of::<M>(),
                    busy: AtomicBool::new(false),
                    slot: UnsafeCell::new(Slot {
                        instance,
                        returned_strings: Vec::new(),
                    }),
                });
                Box::into_raw(handle) as Fmi2Component
            }
            Err(message) => refuse(&message),
        }
    })
}

/// # Safety
/// `c` is NULL or a live component of this FMU.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    guarded((), || {
        // SAFETY: forwarded contract.
        let status =
            unsafe { with_instance::<M>(c, |s| s.instance.free_instance().map(|_| Status::Ok)) };
        if status != FMI2_OK {
            return;
        }
        // SAFETY: `c` came from Box::into_raw in `instantiate` and the check above passed; the
        // magic is cleared first so a stale second free is caught while the memory is intact.
        unsafe {
            let handle = c as *mut Handle<M>;
            (*handle).magic = 0;
            drop(Box::from_raw(handle));
        }
    })
}

/// # Safety
/// `c` is NULL or a live component; `categories` holds `n` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: `c` and `categories` (`n` elements, each NULL or NUL-terminated) are as this
    // function's contract says.
    unsafe {
        call::<M>(c, |s| {
            let list = slice(categories, n).ok_or_else(|| bad_pointer("categories"))?;
            let mut names = Vec::with_capacity(n);
            for p in list {
                names.push(read_str(*p).ok_or_else(|| bad_pointer("a category name"))?);
            }
            s.instance
                .set_debug_logging(logging_on != FMI2_FALSE, &names)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says.
    unsafe {
        call::<M>(c, |s| {
            s.instance.log_call(|| {
                format!("fmi2SetupExperiment(tolerance {tolerance} defined {tolerance_defined}, start {start_time}, stop {stop_time} defined {stop_time_defined})")
            });
            s.instance.setup_experiment(Experiment {
                start_time,
                stop_time: (stop_time_defined != FMI2_FALSE).then_some(stop_time),
                tolerance: (tolerance_defined != FMI2_FALSE).then_some(tolerance),
            })
        })
    }
}

/// fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset and
/// fmi2CancelStep: logged (logCalls) as `name`, then `method` of the instance.
///
/// # Safety
/// `c` is NULL or a live component.
pub unsafe fn without_arguments<M: Model>(
    c: Fmi2Component,
    name: &'static str,
    method: fn(&mut Instance<M>) -> CallResult<Status>,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says.
    unsafe {
        call::<M>(c, |s| {
            s.instance.log_call(|| name.to_string());
            method(&mut s.instance)
        })
    }
}

/// `fmi2Get<Type>` for the value type `T`.
///
/// # Safety
/// `c` is NULL or a live component; `vr` and `value` hold `n` elements.
pub unsafe fn get<M: Model, T: ValueType>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut T::C,
) -> Fmi2Status {
    // SAFETY: `c`, `vr` (`n` readable elements) and `value` (`n` writable elements) are as
    // this function's contract says; `slice` and `slice_mut` catch NULL.
    unsafe {
        call::<M>(c, |s| {
            let vrs = slice(vr, n).ok_or_else(|| bad_pointer("vr"))?;
            let out = slice_mut(value, n).ok_or_else(|| bad_pointer("value"))?;
            if T::DIRECT {
                // no buffer in between: a get allocates nothing
                s.instance.get_into(T::KIND, vrs, out, |vars, r| {
                    T::read(vars, r).and_then(T::direct)
                })?;
            } else {
                let got = s.instance.get(T::KIND, vrs, |vars, r| T::read(vars, r))?;
                T::write(got, out, &mut s.returned_strings);
            }
            Ok(Status::Ok)
        })
    }
}

/// `fmi2Set<Type>` for the value type `T`. Every value is converted and checked before any is
/// applied ([`Instance::set`]), so a refused call changes nothing.
///
/// # Safety
/// `c` is NULL or a live component; `vr` and `value` hold `n` elements; for [`Str`] each
/// value is NULL or NUL-terminated.
pub unsafe fn set<M: Model, T: ValueType>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const T::C,
) -> Fmi2Status {
    // SAFETY: `c`, `vr` and `value` (`n` readable elements each, strings NUL-terminated) are
    // as this function's contract says, which is also what `T::value` requires; `slice`
    // catches NULL arrays.
    unsafe {
        call::<M>(c, |s| {
            let vrs = slice(vr, n).ok_or_else(|| bad_pointer("vr"))?;
            let vals = slice(value, n).ok_or_else(|| bad_pointer("value"))?;
            if let Some(name) = T::SET_LOGGED_AS {
                s.instance.log_call(|| format!("{name}({vrs:?}, {vals:?})"));
            }
            if let Some(reals) = T::as_reals(vals) {
                return s.instance.set_reals(vrs, reals);
            }
            // each value converted where it lies: a set allocates nothing
            s.instance.set_each(T::KIND, vrs, |i| T::value(&vals[i]))
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; arrays hold `n` elements.
pub unsafe fn set_real_input_derivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    order: *const Fmi2Integer,
    value: *const f64,
) -> Fmi2Status {
    // SAFETY: `c` and the three arrays (`n` readable elements each) are as this function's
    // contract says; `slice` catches NULL.
    unsafe {
        call::<M>(c, |s| {
            let vrs = slice(vr, n).ok_or_else(|| bad_pointer("vr"))?;
            let orders = slice(order, n).ok_or_else(|| bad_pointer("order"))?;
            let vals = slice(value, n).ok_or_else(|| bad_pointer("value"))?;
            s.instance.set_real_input_derivatives(vrs, orders, vals)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; arrays hold `n` elements.
pub unsafe fn get_real_output_derivatives<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    n: usize,
    order: *const Fmi2Integer,
    value: *mut f64,
) -> Fmi2Status {
    // SAFETY: `c`, `vr` and `order` (`n` readable elements) and `value` (`n` writable
    // elements) are as this function's contract says; `slice` and `slice_mut` catch NULL.
    unsafe {
        call::<M>(c, |s| {
            let vrs = slice(vr, n).ok_or_else(|| bad_pointer("vr"))?;
            let orders = slice(order, n).ok_or_else(|| bad_pointer("order"))?;
            let out = slice_mut(value, n).ok_or_else(|| bad_pointer("value"))?;
            let got = s.instance.get_real_output_derivatives(vrs, orders)?;
            out.copy_from_slice(&got);
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component.
pub unsafe fn get_directional_derivative<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says.
    unsafe { call::<M>(c, |s| s.instance.get_directional_derivative()) }
}

/// # Safety
/// `c` is NULL or a live component.
pub unsafe fn do_step<M: Model>(
    c: Fmi2Component,
    time: f64,
    size: f64,
    _no_prior: Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says.
    unsafe {
        call::<M>(c, |s| {
            s.instance
                .log_call(|| format!("fmi2DoStep({time}, {size})"));
            s.instance.do_step(time, size)
        })
    }
}

/// fmi2GetStatus and `fmi2Get<Type>Status` for the value type `S`.
///
/// # Safety
/// `c` is NULL or a live component; `value` is NULL or writable.
pub unsafe fn get_status<M: Model, S: StatusType>(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut S::C,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says; `value` is checked for NULL before it
    // is written, and is writable otherwise (contract).
    unsafe {
        call::<M>(c, |s| {
            if value.is_null() {
                return Err(bad_pointer("value"));
            }
            match S::read(&s.instance, kind) {
                Some(read) => {
                    *value = read?;
                    Ok(Status::Ok)
                }
                None => s.instance.no_such_status(S::CALL),
            }
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; `state` is NULL or points to a writable fmi2FMUstate.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says; `state` is checked for NULL before it
    // is read or written, and points to an fmi2FMUstate otherwise (contract).
    unsafe {
        call::<M>(c, |s| {
            if state.is_null() {
                return Err(bad_pointer("FMUstate"));
            }
            let existing = (!(*state).is_null()).then(|| *state as usize);
            let handle = s.instance.get_fmu_state(existing)?;
            *state = handle as Fmi2FmuState;
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component. `state` is never dereferenced.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says; `state` is only looked up as a number.
    unsafe { call::<M>(c, |s| s.instance.set_fmu_state(state as usize)) }
}

/// # Safety
/// `c` is NULL or a live component; `state` is NULL or points to an fmi2FMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says; `state` is checked for NULL before it
    // is read or written, and points to an fmi2FMUstate otherwise (contract).
    unsafe {
        call::<M>(c, |s| {
            if state.is_null() {
                return Err(bad_pointer("FMUstate"));
            }
            if (*state).is_null() {
                return Ok(Status::Ok);
            }
            let status = s.instance.free_fmu_state(*state as usize)?;
            *state = std::ptr::null_mut();
            Ok(status)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; `size` is NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: `c` is as this function's contract says; `size` is checked for NULL before it is
    // written, and is writable otherwise (contract).
    unsafe {
        call::<M>(c, |s| {
            if size.is_null() {
                return Err(bad_pointer("size"));
            }
            *size = s.instance.serialized_size(state as usize)?;
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; `buffer` holds `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    buffer: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: `c` and `buffer` (`size` writable bytes) are as this function's contract says;
    // `slice_mut` catches NULL.
    unsafe {
        call::<M>(c, |s| {
            let bytes = s.instance.serialize_fmu_state(state as usize)?;
            if bytes.len() != size {
                return Err(Refusal::error(format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes given, the state needs exactly {} (ask fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            let out =
                slice_mut(buffer as *mut u8, size).ok_or_else(|| bad_pointer("serializedState"))?;
            out.copy_from_slice(&bytes);
            Ok(Status::Ok)
        })
    }
}

/// # Safety
/// `c` is NULL or a live component; `buffer` holds `size` readable bytes; `state` is NULL or writable.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    buffer: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: `c` and `buffer` (`size` readable bytes) are as this function's contract says;
    // `slice` catches a NULL buffer, and `state` is checked for NULL before it is read or
    // written.
    unsafe {
        call::<M>(c, |s| {
            if state.is_null() {
                return Err(bad_pointer("FMUstate"));
            }
            let bytes =
                slice(buffer as *const u8, size).ok_or_else(|| bad_pointer("serializedState"))?;
            let existing = (!(*state).is_null()).then(|| *state as usize);
            let handle = s.instance.deserialize_fmu_state(bytes, existing)?;
            *state = handle as Fmi2FmuState;
            Ok(Status::Ok)
        })
    }
}

/// Marker so the macro can name `c_void` without the FMU crate importing it.
pub type Opaque = c_void;

/// Exports every FMI 2.0 common and Co-Simulation function for `$model`, with the standard
/// C names and signatures. Use once, in the FMU's `cdylib` crate.
#[macro_export]
macro_rules! export_fmi2_cosimulation {
    ($model:ty) => {
        mod fmi2_exports {
            use super::*;
            use $crate::entry as e;
            use $crate::ffi::*;
            type M = $model;
            type I = $crate::instance::Instance<M>;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> Fmi2String {
                e::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> Fmi2String {
                e::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                cats: *const Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                ty: Fmi2Type,
                guid: Fmi2String,
                resources: Fmi2String,
                functions: *const Fmi2CallbackFunctions,
                visible: Fmi2Boolean,
                logging_on: Fmi2Boolean,
            ) -> Fmi2Component {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe {
                    e::instantiate::<M>(name, ty, guid, resources, functions, visible, logging_on)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component,
                tol_defined: Fmi2Boolean,
                tol: Fmi2Real,
                start: Fmi2Real,
                stop_defined: Fmi2Boolean,
                stop: Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe {
                    e::without_arguments::<M>(
                        c,
                        "fmi2EnterInitializationMode",
                        I::enter_initialization_mode,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe {
                    e::without_arguments::<M>(
                        c,
                        "fmi2ExitInitializationMode",
                        I::exit_initialization_mode,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::without_arguments::<M>(c, "fmi2Terminate", I::terminate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::without_arguments::<M>(c, "fmi2Reset", I::reset) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get::<M, e::Real>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get::<M, e::Integer>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get::<M, e::Boolean>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get::<M, e::Str>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set::<M, e::Real>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set::<M, e::Integer>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set::<M, e::Boolean>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                v: *const Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set::<M, e::Str>(c, vr, n, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: Fmi2Component,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: Fmi2Component,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::free_fmu_state::<M>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                s: Fmi2FmuState,
                size: *mut usize,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                s: Fmi2FmuState,
                buf: *mut Fmi2Byte,
                size: usize,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::serialize_fmu_state::<M>(c, s, buf, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                buf: *const Fmi2Byte,
                size: usize,
                s: *mut Fmi2FmuState,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::deserialize_fmu_state::<M>(c, buf, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                _u: *const Fmi2ValueReference,
                _nu: usize,
                _z: *const Fmi2ValueReference,
                _nz: usize,
                _dv: *const Fmi2Real,
                _dz: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_directional_derivative::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                order: *const Fmi2Integer,
                v: *const Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::set_real_input_derivatives::<M>(c, vr, n, order, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                n: usize,
                order: *const Fmi2Integer,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_real_output_derivatives::<M>(c, vr, n, order, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: Fmi2Real,
                h: Fmi2Real,
                no_prior: Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::do_step::<M>(c, t, h, no_prior) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::without_arguments::<M>(c, "fmi2CancelStep", I::cancel_step) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Status,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_status::<M, e::StatusCode>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Real,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_status::<M, e::Real>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Integer,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_status::<M, e::Integer>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2Boolean,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_status::<M, e::Boolean>(c, k, v) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Fmi2Component,
                k: Fmi2StatusKind,
                v: *mut Fmi2String,
            ) -> Fmi2Status {
                // SAFETY: the caller follows the FMI 2.0 contract for these pointers.
                unsafe { e::get_status::<M, e::Str>(c, k, v) }
            }
        }
    };
}
