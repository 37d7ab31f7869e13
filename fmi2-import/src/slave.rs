//! One instance of an imported FMU, with its own logger.

use super::{Functions, ImportError, Status};
use fmi2_sys::*;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// A message an FMU sent to its logger.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

type Sink = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// Matches `suspension_log_environment` in csrc/logger_shim.c.
#[repr(C)]
struct ShimEnvironment {
    sink: Sink,
    context: *mut c_void,
}

unsafe extern "C" {
    fn suspension_fmi2_logger(
        env: *mut c_void,
        name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

struct LogBuffer {
    records: Mutex<Vec<LogRecord>>,
    /// Set after a record is pushed: a master collecting the log at every communication
    /// point finds it empty without taking the lock.
    pending: AtomicBool,
    echo: bool,
}

unsafe extern "C" fn collect(
    context: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if context.is_null() {
            return;
        }
        // SAFETY: `context` is the LogBuffer owned by the Slave that registered this callback,
        // which outlives the FMU instance.
        let buffer = unsafe { &*(context as *const LogBuffer) };
        let text = |p: *const c_char| -> String {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the shim and the FMU pass NUL-terminated strings.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let record = LogRecord {
            instance: text(name),
            status: super::status_from_code(status),
            category: text(category),
            message: text(message),
        };
        if buffer.echo {
            eprintln!(
                "[{}] {:?} {}: {}",
                record.instance, record.status, record.category, record.message
            );
        }
        if let Ok(mut records) = buffer.records.lock() {
            records.push(record);
            buffer.pending.store(true, Ordering::Release);
        }
    });
}

/// A live FMU instance. Dropping it frees the instance.
pub struct Slave {
    functions: Arc<Functions>,
    component: Fmi2Component,
    name: String,
    // The FMU holds pointers into these three for its whole life.
    _callbacks: Box<Fmi2CallbackFunctions>,
    _environment: Box<ShimEnvironment>,
    log: Box<LogBuffer>,
    /// The FMU's unpacked files, which outlive the instance even when the [`crate::Fmu`] is
    /// dropped first (dropped after `fmi2FreeInstance`, in `Drop`).
    _files: Option<Arc<tempfile::TempDir>>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls on it do not
// overlap; `Slave` methods take `&mut self` (or `&self` only for reads of our own buffers),
// so the borrow checker serialises them.
unsafe impl Send for Slave {}

impl Slave {
    pub(super) fn new(
        functions: Arc<Functions>,
        files: Option<Arc<tempfile::TempDir>>,
        name: &str,
        guid: &str,
        resource_uri: &str,
        logging_on: bool,
    ) -> Result<Self, ImportError> {
        let log = Box::new(LogBuffer {
            records: Mutex::new(Vec::new()),
            pending: AtomicBool::new(false),
            echo: std::env::var_os("SUSPENSION_ECHO_FMU_LOG").is_some(),
        });
        let mut environment = Box::new(ShimEnvironment {
            sink: collect,
            context: &*log as *const LogBuffer as *mut c_void,
        });
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(suspension_fmi2_logger),
            allocate_memory: Some(allocate),
            free_memory: Some(free),
            step_finished: None,
            component_environment: &mut *environment as *mut ShimEnvironment as *mut c_void,
        });
        let c = |s: &str| CString::new(s).unwrap_or_default();
        let (c_name, c_guid, c_resources) = (c(name), c(guid), c(resource_uri));
        // SAFETY: all pointers are valid for the call; the callbacks and the environment are
        // boxed and kept in the Slave, so they outlive the instance.
        let component = unsafe {
            (functions.instantiate)(
                c_name.as_ptr(),
                FMI2_CO_SIMULATION,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                if logging_on { FMI2_TRUE } else { FMI2_FALSE },
            )
        };
        let messages = log
            .records
            .lock()
            .map(|r| r.iter().map(|r| r.message.clone()).collect())
            .unwrap_or_default();
        if component.is_null() {
            return Err(ImportError::Call {
                instance: name.to_string(),
                function: "fmi2Instantiate",
                status: Status::Error,
                messages,
            });
        }
        Ok(Slave {
            functions,
            component,
            name: name.to_string(),
            _callbacks: callbacks,
            _environment: environment,
            log,
            _files: files,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn raw(&self) -> (Fmi2Component, &Functions) {
        (self.component, &self.functions)
    }

    /// Whether the FMU logged anything since the last [`Slave::take_log`]: one plain load.
    #[inline]
    pub fn has_log(&self) -> bool {
        self.log.pending.load(Ordering::Acquire)
    }

    /// Messages the FMU logged so far, oldest first; they are removed from the buffer.
    #[inline]
    pub fn take_log(&self) -> Vec<LogRecord> {
        // a plain load first: the swap is a locked instruction, and the buffer is empty at
        // almost every communication point
        if !self.has_log() || !self.log.pending.swap(false, Ordering::Acquire) {
            return Vec::new();
        }
        self.log
            .records
            .lock()
            .map(|mut r| std::mem::take(&mut *r))
            .unwrap_or_default()
    }

    #[inline]
    fn check(&self, function: &'static str, code: Fmi2Status) -> Result<Status, ImportError> {
        if code == FMI2_OK {
            return Ok(Status::Ok);
        }
        self.check_failed(function, code)
    }

    /// [`Self::check`] for any status but fmi2OK, out of line: a call costs one comparison.
    #[cold]
    #[inline(never)]
    fn check_failed(
        &self,
        function: &'static str,
        code: Fmi2Status,
    ) -> Result<Status, ImportError> {
        let status = super::status_from_code(code);
        if super::is_success(status) {
            return Ok(status);
        }
        let messages = self
            .log
            .records
            .lock()
            .map(|r| {
                r.iter()
                    .rev()
                    .take(3)
                    .rev()
                    .filter(|m| m.status >= Status::Discard)
                    .map(|m| m.message.clone())
                    .collect()
            })
            .unwrap_or_default();
        Err(ImportError::Call {
            instance: self.name.clone(),
            function,
            status,
            messages,
        })
    }

    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[&str],
    ) -> Result<Status, ImportError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds `len` valid C strings for the call.
        let code = unsafe {
            (self.functions.set_debug_logging)(
                self.component,
                i32::from(on),
                ptrs.len(),
                ptrs.as_ptr(),
            )
        };
        self.check("fmi2SetDebugLogging", code)
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<Status, ImportError> {
        // SAFETY: plain values.
        let code = unsafe {
            (self.functions.setup_experiment)(
                self.component,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", code)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<Status, ImportError> {
        // SAFETY: live component.
        let code = unsafe { (self.functions.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", code)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<Status, ImportError> {
        // SAFETY: live component.
        let code = unsafe { (self.functions.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", code)
    }

    pub fn terminate(&mut self) -> Result<Status, ImportError> {
        // SAFETY: live component.
        let code = unsafe { (self.functions.terminate)(self.component) };
        self.check("fmi2Terminate", code)
    }

    pub fn reset(&mut self) -> Result<Status, ImportError> {
        // SAFETY: live component.
        let code = unsafe { (self.functions.reset)(self.component) };
        self.check("fmi2Reset", code)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(self.misbehaved("set_real: value references and values differ in number"));
        }
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", code)
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(self.misbehaved("get_real: value references and values differ in number"));
        }
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        };
        self.check("fmi2GetReal", code)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(
                self.misbehaved("set_integer: value references and values differ in number")
            );
        }
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", code)
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(
                self.misbehaved("get_integer: value references and values differ in number")
            );
        }
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.get_integer)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check("fmi2GetInteger", code)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(
                self.misbehaved("set_boolean: value references and values differ in number")
            );
        }
        let ints: Vec<Fmi2Boolean> = values.iter().map(|b| i32::from(*b)).collect();
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), ints.as_ptr())
        };
        self.check("fmi2SetBoolean", code)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(
                self.misbehaved("get_boolean: value references and values differ in number")
            );
        }
        let mut ints = vec![0; vrs.len()];
        // SAFETY: both slices hold `len` elements.
        let code = unsafe {
            (self.functions.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr())
        };
        let status = self.check("fmi2GetBoolean", code)?;
        for (v, i) in values.iter_mut().zip(ints) {
            *v = i != FMI2_FALSE;
        }
        Ok(status)
    }

    /// The strings are copied out at once: the FMU's pointers are valid only until its next
    /// call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, ImportError> {
        let mut pointers: Vec<Fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both slices hold `len` elements; the FMU writes `len` pointers.
        let code = unsafe {
            (self.functions.get_string)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_mut_ptr(),
            )
        };
        self.check("fmi2GetString", code)?;
        let mut values = Vec::with_capacity(vrs.len());
        for (vr, p) in vrs.iter().zip(pointers) {
            if p.is_null() {
                return Err(self.misbehaved(&format!(
                    "fmi2GetString returned a NULL string for value reference {vr}"
                )));
            }
            // SAFETY: a non-NULL pointer the FMU returned for this call points at a
            // NUL-terminated string that stays valid until its next call; it is copied here.
            values.push(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned());
        }
        Ok(values)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[String]) -> Result<Status, ImportError> {
        if vrs.len() != values.len() {
            return Err(self.misbehaved("set_string: value references and values differ in number"));
        }
        let owned = values
            .iter()
            .map(|v| CString::new(v.as_str()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| self.misbehaved("set_string: a value holds a NUL character"))?;
        let pointers: Vec<Fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: both slices hold `len` elements; the strings outlive the call.
        let code = unsafe {
            (self.functions.set_string)(self.component, vrs.as_ptr(), vrs.len(), pointers.as_ptr())
        };
        self.check("fmi2SetString", code)
    }

    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<Status, ImportError> {
        // SAFETY: plain values.
        let code = unsafe { (self.functions.do_step)(self.component, time, step, FMI2_TRUE) };
        self.check("fmi2DoStep", code)
    }

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<Status, ImportError> {
        if vrs.len() != values.len() || vrs.len() != orders.len() {
            return Err(self.misbehaved("set_real_input_derivatives: arrays differ in length"));
        }
        // SAFETY: the three slices hold `len` elements.
        let code = unsafe {
            (self.functions.set_real_input_derivatives)(
                self.component,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", code)
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): whether the FMU has ended the run (asked after
    /// fmi2DoStep answered fmi2Discard).
    pub fn terminated(&mut self) -> Result<bool, ImportError> {
        let mut flag: Fmi2Boolean = FMI2_FALSE;
        // SAFETY: `flag` is writable.
        let code = unsafe {
            (self.functions.get_boolean_status)(self.component, FMI2_TERMINATED, &mut flag)
        };
        self.check("fmi2GetBooleanStatus", code)
            .map(|_| flag != FMI2_FALSE)
    }

    pub fn last_successful_time(&mut self) -> Result<f64, ImportError> {
        let mut t = f64::NAN;
        // SAFETY: `t` is writable.
        let code = unsafe {
            (self.functions.get_real_status)(self.component, FMI2_LAST_SUCCESSFUL_TIME, &mut t)
        };
        self.check("fmi2GetRealStatus", code).map(|_| t)
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> Result<FmuState, ImportError> {
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: `state` is writable.
        let code = unsafe { (self.functions.get_fmu_state)(self.component, &mut state) };
        self.check("fmi2GetFMUstate", code)?;
        Ok(FmuState(state))
    }

    pub fn set_state(&mut self, state: &FmuState) -> Result<Status, ImportError> {
        // SAFETY: the state came from this instance.
        let code = unsafe { (self.functions.set_fmu_state)(self.component, state.0) };
        self.check("fmi2SetFMUstate", code)
    }

    pub fn free_state(&mut self, mut state: FmuState) -> Result<Status, ImportError> {
        // SAFETY: the state came from this instance; the FMU sets it to NULL.
        let code = unsafe { (self.functions.free_fmu_state)(self.component, &mut state.0) };
        self.check("fmi2FreeFMUstate", code)
    }

    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>, ImportError> {
        let mut size = 0usize;
        // SAFETY: `size` is writable.
        let code = unsafe {
            (self.functions.serialized_fmu_state_size)(self.component, state.0, &mut size)
        };
        self.check("fmi2SerializedFMUstateSize", code)?;
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` writable bytes.
        let code = unsafe {
            (self.functions.serialize_fmu_state)(
                self.component,
                state.0,
                bytes.as_mut_ptr() as *mut Fmi2Byte,
                size,
            )
        };
        self.check("fmi2SerializeFMUstate", code)?;
        Ok(bytes)
    }

    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState, ImportError> {
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: `bytes` holds `len` readable bytes; `state` is writable.
        let code = unsafe {
            (self.functions.deserialize_fmu_state)(
                self.component,
                bytes.as_ptr() as *const Fmi2Byte,
                bytes.len(),
                &mut state,
            )
        };
        self.check("fmi2DeSerializeFMUstate", code)?;
        Ok(FmuState(state))
    }

    fn misbehaved(&self, message: &str) -> ImportError {
        ImportError::Misbehaved {
            instance: self.name.clone(),
            message: message.to_string(),
        }
    }
}

/// An FMU state owned by the FMU; free it with [`Slave::free_state`] (or with the instance).
#[derive(Debug)]
pub struct FmuState(Fmi2FmuState);

impl Drop for Slave {
    fn drop(&mut self) {
        // SAFETY: the component is live and freed exactly once, here.
        unsafe { (self.functions.free_instance)(self.component) };
    }
}

unsafe extern "C" fn allocate(count: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc with any arguments is defined; it returns NULL on overflow.
    unsafe { libc_calloc(count, size) }
}

unsafe extern "C" fn free(ptr: *mut c_void) {
    // SAFETY: the FMU passes back what `allocate` returned (or NULL).
    unsafe { libc_free(ptr) }
}

unsafe extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(count: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(ptr: *mut c_void);
}
