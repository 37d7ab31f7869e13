//! The FMI 2.0 value types as the generic bodies of [`super`] see them: one marker type per
//! C type, telling [`get`](super::get), [`set`](super::set) and
//! [`get_status`](super::get_status) its C element, how to convert it, its name in messages
//! and logs, and which [`VariableStore`] accessor or [`Instance`] method serves it.
//!
//! The markers are uninhabited enums: they only ever appear as type arguments, e.g.
//! `get::<M, Real>`.

use super::{bad_pointer, c_text, read_str};
use crate::ffi::*;
use crate::instance::{CallResult, Instance, Value};
use crate::{Model, ValueKind, VariableStore};
use std::ffi::CString;
use std::fmt::Debug;

/// `fmi2Real` (f64).
pub enum Real {}
/// `fmi2Integer` (Integer and Enumeration variables).
pub enum Integer {}
/// `fmi2Boolean` (an int, anything but fmi2False is true).
pub enum Boolean {}
/// `fmi2String` (a NUL-terminated C string).
pub enum Str {}
/// `fmi2Status`, the value type of fmi2GetStatus.
pub enum StatusCode {}

/// One variable type, for `fmi2Get<Type>` and `fmi2Set<Type>`.
pub trait ValueType {
    /// The element of the master's value array.
    type C: Copy + Debug;
    /// What the model's variables give for one value reference (owned: it outlives the read).
    type Read;
    /// The variable type looked up, and named in messages ("no Real variable has value
    /// reference 7").
    const KIND: ValueKind;
    /// The name a set is logged under (logCalls, with its value references and values);
    /// `None`: the set is not logged (fmi2SetString).
    const SET_LOGGED_AS: Option<&'static str>;

    /// This type's [`VariableStore`] getter.
    fn read<V: VariableStore>(vars: &V, vr: u32) -> Option<Self::Read>;

    /// Writes the values read (one per element of `out`) into the master's array. Strings are
    /// kept in `strings`, which the instance holds on to after the call.
    fn write(got: Vec<Self::Read>, out: &mut [Self::C], strings: &mut Vec<CString>);

    /// A value read as the master's array element, for the types that need no storage of
    /// their own (all but String): their get writes straight into the master's array.
    fn direct(_read: Self::Read) -> Option<Self::C> {
        None
    }

    /// Whether [`Self::direct`] converts every value of this type.
    const DIRECT: bool = false;

    /// One element of the master's array as the [`Value`] that [`Instance::set`] checks.
    ///
    /// # Safety
    /// For [`Str`]: `*c` is NULL or points to a NUL-terminated string that stays valid while
    /// `c` is borrowed. The other types read nothing through `c`.
    unsafe fn value(c: &Self::C) -> CallResult<Value<'_>>;

    /// The master's array as Reals, for the type whose set has a fast path
    /// ([`Instance::set_reals`]); `None` for the others.
    fn as_reals(_values: &[Self::C]) -> Option<&[f64]> {
        None
    }
}

/// One value type of the `fmi2Get<Type>Status` functions.
pub trait StatusType {
    /// The type of the master's out-value.
    type C;
    /// The C function, named in its refusal.
    const CALL: &'static str;

    /// The value of status `kind`; `None` when this function does not report on `kind` (the
    /// call then answers as [`Instance::no_such_status`] says).
    fn read<M: Model>(instance: &Instance<M>, kind: Fmi2StatusKind) -> Option<CallResult<Self::C>> {
        let _ = (instance, kind);
        None
    }
}

fn fmi2_boolean(value: bool) -> Fmi2Boolean {
    if value {
        FMI2_TRUE
    } else {
        FMI2_FALSE
    }
}

impl ValueType for Real {
    type C = Fmi2Real;
    type Read = f64;
    const KIND: ValueKind = ValueKind::Real;
    const SET_LOGGED_AS: Option<&'static str> = Some("fmi2SetReal");

    fn read<V: VariableStore>(vars: &V, vr: u32) -> Option<f64> {
        vars.get_real(vr)
    }

    fn write(got: Vec<f64>, out: &mut [Fmi2Real], _: &mut Vec<CString>) {
        out.copy_from_slice(&got);
    }

    const DIRECT: bool = true;
    fn direct(read: f64) -> Option<Fmi2Real> {
        Some(read)
    }

    unsafe fn value(c: &Fmi2Real) -> CallResult<Value<'_>> {
        Ok(Value::Real(*c))
    }

    fn as_reals(values: &[Fmi2Real]) -> Option<&[f64]> {
        Some(values)
    }
}

impl ValueType for Integer {
    type C = Fmi2Integer;
    type Read = i32;
    const KIND: ValueKind = ValueKind::Integer;
    const SET_LOGGED_AS: Option<&'static str> = Some("fmi2SetInteger");

    fn read<V: VariableStore>(vars: &V, vr: u32) -> Option<i32> {
        vars.get_integer(vr)
    }

    fn write(got: Vec<i32>, out: &mut [Fmi2Integer], _: &mut Vec<CString>) {
        out.copy_from_slice(&got);
    }

    const DIRECT: bool = true;
    fn direct(read: i32) -> Option<Fmi2Integer> {
        Some(read)
    }

    unsafe fn value(c: &Fmi2Integer) -> CallResult<Value<'_>> {
        Ok(Value::Integer(*c))
    }
}

impl ValueType for Boolean {
    type C = Fmi2Boolean;
    type Read = bool;
    const KIND: ValueKind = ValueKind::Boolean;
    const SET_LOGGED_AS: Option<&'static str> = Some("fmi2SetBoolean");

    fn read<V: VariableStore>(vars: &V, vr: u32) -> Option<bool> {
        vars.get_boolean(vr)
    }

    fn write(got: Vec<bool>, out: &mut [Fmi2Boolean], _: &mut Vec<CString>) {
        for (o, g) in out.iter_mut().zip(got) {
            *o = fmi2_boolean(g);
        }
    }

    const DIRECT: bool = true;
    fn direct(read: bool) -> Option<Fmi2Boolean> {
        Some(fmi2_boolean(read))
    }

    unsafe fn value(c: &Fmi2Boolean) -> CallResult<Value<'_>> {
        Ok(Value::Boolean(*c != FMI2_FALSE))
    }
}

impl ValueType for Str {
    type C = Fmi2String;
    type Read = String;
    const KIND: ValueKind = ValueKind::String;
    const SET_LOGGED_AS: Option<&'static str> = None;

    fn read<V: VariableStore>(vars: &V, vr: u32) -> Option<String> {
        vars.get_string(vr).map(str::to_string)
    }

    /// The previous fmi2GetString's strings are released here; the new ones stay valid until
    /// the next fmi2GetString (or fmi2FreeInstance).
    fn write(got: Vec<String>, out: &mut [Fmi2String], strings: &mut Vec<CString>) {
        *strings = got.iter().map(|g| c_text(g)).collect();
        for (o, g) in out.iter_mut().zip(strings.iter()) {
            *o = g.as_ptr();
        }
    }

    unsafe fn value(c: &Fmi2String) -> CallResult<Value<'_>> {
        // SAFETY: `*c` is NULL or a NUL-terminated string valid while `c` is borrowed, by this
        // function's contract; NULL is caught by `read_str`.
        unsafe { read_str(*c) }
            .map(Value::String)
            .ok_or_else(|| bad_pointer("a string value"))
    }
}

impl StatusType for StatusCode {
    type C = Fmi2Status;
    const CALL: &'static str = "fmi2GetStatus";
}

impl StatusType for Real {
    type C = Fmi2Real;
    const CALL: &'static str = "fmi2GetRealStatus";

    fn read<M: Model>(instance: &Instance<M>, kind: Fmi2StatusKind) -> Option<CallResult<f64>> {
        (kind == FMI2_LAST_SUCCESSFUL_TIME).then(|| instance.last_successful_time())
    }
}

impl StatusType for Integer {
    type C = Fmi2Integer;
    const CALL: &'static str = "fmi2GetIntegerStatus";
}

impl StatusType for Boolean {
    type C = Fmi2Boolean;
    const CALL: &'static str = "fmi2GetBooleanStatus";

    fn read<M: Model>(
        instance: &Instance<M>,
        kind: Fmi2StatusKind,
    ) -> Option<CallResult<Fmi2Boolean>> {
        (kind == FMI2_TERMINATED).then(|| instance.terminated_status().map(fmi2_boolean))
    }
}

impl StatusType for Str {
    type C = Fmi2String;
    const CALL: &'static str = "fmi2GetStringStatus";
}
