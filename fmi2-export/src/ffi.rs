//! The C side: one generic function per `fmi2*` symbol, called by the functions that
//! [`crate::export_fmu!`] generates. Each turns C pointers into Rust values (refusing NULLs),
//! checks the call against the state table, runs the safe [`Slave`] logic inside
//! `catch_unwind`, logs the outcome's reason once and applies the status's transition.
//!
//! Safety contract of every function here (that of the FMI 2.0 C API): `c` is NULL or a
//! component returned by `instantiate::<M>` for the same `M` and not yet freed; and every
//! non-NULL pointer is valid for the element count the standard gives it. Calls on one
//! instance must not overlap. A call made while another runs on the same instance (from the
//! master's logger, or from another thread) is refused with `fmi2Error` and a log line and
//! never reaches the instance's data; but a call from another thread that races
//! `fmi2FreeInstance` may still find the component freed, which no flag inside it can prevent.
//! An FMU state is a handle into this library's table of states, never an address a master
//! could get wrong.
//!
//! Inside, each function's `unsafe` block around `call` rests on that contract for `c`; the
//! conversions of the master's pointers within (`input`, `output`, `slot_of`, `array`) state
//! what they check and what they take from it.
#![allow(clippy::missing_safety_doc)]

use std::any::Any;
use std::borrow::Cow;
use std::cell::{Cell, UnsafeCell};
use std::collections::BTreeMap;
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::description;
use crate::envelope;
use crate::logging::{self, Category, Filter};
use crate::machine::{self, Function, State, Status};
use crate::model::{Model, Value, VarType};
use crate::slave::{Outcome, Slave};
use crate::sys::*;

type LoggerFn = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// The master's logger and the instance name, fixed at instantiation.
struct Sink {
    callback: LoggerFn,
    env: fmi2ComponentEnvironment,
    name: CString,
}

impl Sink {
    /// One line through the master's logger, if `filter` enables the status's category. The
    /// finished text is the `message` argument and no variadic arguments follow, so masters
    /// that read only `message` (FMPy) see the whole text.
    fn line(&self, filter: &Filter, status: Status, function: &str, reason: &str) {
        if filter.enabled(Category::of(status)) {
            self.write(status, function, reason);
        }
    }

    /// The line whatever a filter says.
    fn write(&self, status: Status, function: &str, reason: &str) {
        let category = Category::of(status);
        // `message` removes NUL bytes, so this cannot fail; an empty line is the fallback.
        let text = CString::new(logging::message(function, reason)).unwrap_or_default();
        // SAFETY: the callback is the master's logger with the standard's signature; every
        // string is NUL-terminated and outlives the call.
        unsafe {
            (self.callback)(
                self.env,
                self.name.as_ptr(),
                c_status(status),
                category.c_name().as_ptr(),
                text.as_ptr(),
            );
        }
    }
}

/// What an `fmi2Component` points to.
struct Component<M> {
    sink: Sink,
    /// Set while a call runs on the instance. The master's logger runs inside that call and
    /// may call back (or another thread may call) into the same component: the flag lets that
    /// call be refused without touching `instance`, which the running call holds as `&mut`.
    busy: AtomicBool,
    instance: UnsafeCell<Instance<M>>,
}

/// What the calls on a component change, reached only by the call that set its `busy` flag.
struct Instance<M> {
    filter: Filter,
    slave: Slave<M>,
}

impl<M> Component<M> {
    /// Sets `busy` for the life of the guard; `None` if another call holds it.
    fn enter(&self) -> Option<Busy<'_>> {
        if self.busy.swap(true, Ordering::Acquire) {
            // Held by another call: no guard for this one, whose drop would release that hold.
            return None;
        }
        Some(Busy(&self.busy))
    }

    /// `fmi2Error` for the call `function` that overlaps another, with one line saying so. A
    /// logger that calls back on every line would be refused again from inside that line's
    /// logging, and so on without end: the refusals nested in a refusal's line go unsaid.
    fn refuse(&self, function: &str, consequence: &str) -> fmi2Status {
        thread_local! {
            static REFUSING: Cell<bool> = const { Cell::new(false) };
        }
        if !REFUSING.replace(true) {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                let why = format!(
                    "called while another call on this instance is still running (from the \
                     logger callback, or from another thread): FMI 2.0 calls on one instance \
                     must not overlap; refused, {consequence}"
                );
                self.sink.write(Status::Error, function, &why)
            }));
            REFUSING.set(false);
        }
        fmi2Status_fmi2Error
    }
}

/// A component's `busy` flag, cleared when the call that set it ends, however it ends.
struct Busy<'a>(&'a AtomicBool);

impl Drop for Busy<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

/// The C value of a status.
pub fn c_status(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown payload".to_owned());
    format!("internal panic caught (instance is now unusable): {what}")
}

/// The frame of every call on an instance: NULL check, overlap guard, state table, panic
/// guard, one log line, status transition.
unsafe fn call<M: Model>(
    c: fmi2Component,
    f: Function,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    // SAFETY: by the module's contract `c` is NULL or a live `Component<M>`; only shared
    // references to it are made, its mutable part being behind `UnsafeCell`.
    let Some(component) = (unsafe { (c as *const Component<M>).as_ref() }) else {
        return fmi2Status_fmi2Error;
    };
    let Some(_busy) = component.enter() else {
        return component.refuse(f.c_name(), "the instance is unchanged");
    };
    // SAFETY: this call set `busy`, so no other reference to the instance exists until `_busy`
    // clears it, after the last use of `inst`.
    let inst = unsafe { &mut *component.instance.get() };
    run_call(&component.sink, inst, f, body)
}

/// [`call`]'s part with the instance to itself.
fn run_call<M: Model>(
    sink: &Sink,
    inst: &mut Instance<M>,
    f: Function,
    body: impl FnOnce(&mut Instance<M>) -> Outcome,
) -> fmi2Status {
    let run = catch_unwind(AssertUnwindSafe(|| {
        let state = inst.slave.state;
        let legal = f.allowed_in();
        let outcome = if legal.contains(state) {
            body(inst)
        } else {
            let discarded = match (state, &inst.slave.discarded) {
                (State::StepFailed, Some(why)) => format!(" (the step was discarded: {why})"),
                _ => String::new(),
            };
            Outcome::error(format!(
                "illegal call in state {state:?}{discarded}; legal in {}",
                legal.describe()
            ))
        };
        if let Some(reason) = &outcome.reason {
            // A master that has just configured logging must learn which part of its request
            // was not understood, whatever the request itself switched off; and a refused
            // value is said as an error is, since no later call repeats it (a discarded step's
            // reason is repeated by the calls the step failed state refuses). Only Real and
            // Integer values have a range to be refused by.
            let refused_set = outcome.status == Status::Discard
                && matches!(f, Function::SetReal | Function::SetInteger);
            if f == Function::SetDebugLogging || refused_set {
                sink.write(outcome.logged_as(), f.c_name(), reason);
            } else {
                sink.line(&inst.filter, outcome.logged_as(), f.c_name(), reason);
            }
        }
        inst.slave.state = machine::after(inst.slave.state, outcome.status);
        c_status(outcome.status)
    }));
    run.unwrap_or_else(|payload| {
        inst.slave.state = State::Fatal;
        let text = panic_text(payload.as_ref());
        // A logger that itself panics must not unwind into C either.
        let _ = catch_unwind(AssertUnwindSafe(|| {
            sink.line(&inst.filter, Status::Fatal, f.c_name(), &text)
        }));
        fmi2Status_fmi2Fatal
    })
}

/// A C array of `n` elements to read, refused when NULL with `n > 0`.
unsafe fn input<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    array(p, n, what)?;
    match n {
        0 => Ok(&[]),
        // SAFETY: checked by `array` and, by the contract, valid for `n` elements.
        _ => Ok(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// A C array of `n` elements to write, refused when NULL with `n > 0`.
unsafe fn output<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    array(p.cast_const(), n, what)?;
    match n {
        0 => Ok(&mut []),
        // SAFETY: checked by `array` and, by the contract, valid for `n` elements.
        _ => Ok(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

/// Whether `p` with `n` elements can be a C array: not NULL unless empty, and within the
/// largest array there can be (`isize::MAX` bytes; a count beyond is no array a master has,
/// and no slice may be made of it).
fn array<T>(p: *const T, n: usize, what: &str) -> Result<(), String> {
    let size = std::mem::size_of::<T>();
    if n > 0 && p.is_null() {
        return Err(format!("{what} is NULL with {n} elements"));
    }
    match n.checked_mul(size) {
        Some(bytes) if bytes <= isize::MAX as usize => Ok(()),
        _ => Err(format!(
            "{what} has {n} elements of {size} bytes, more than any array can hold"
        )),
    }
}

/// Whether the `n` elements at `a` and the `m` at `b` share memory.
fn overlap<A, B>(a: *const A, n: usize, b: *const B, m: usize) -> bool {
    let (a, b) = (a as usize, b as usize);
    let (a_end, b_end) = (
        a.saturating_add(n.saturating_mul(std::mem::size_of::<A>())),
        b.saturating_add(m.saturating_mul(std::mem::size_of::<B>())),
    );
    n > 0 && m > 0 && a < b_end && b < a_end
}

/// A C string argument as UTF-8, refused when NULL.
unsafe fn text<'a>(p: fmi2String, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-NULL and, by the contract, NUL-terminated.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not UTF-8"))
}

// ---- functions without an instance ---------------------------------------------------------

pub fn get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr().cast()
}

pub fn get_version() -> *const c_char {
    fmi2Version.as_ptr().cast()
}

/// `fmi2Instantiate`: NULL, with a log line when a logger exists, for anything but a
/// Co-Simulation instance of this model's GUID.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    _fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // Without callbacks there is no logger to explain the refusal to.
    // SAFETY: `functions` is NULL or valid by the contract.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return ptr::null_mut();
    };
    let Some(callback) = functions.logger else {
        return ptr::null_mut();
    };
    // SAFETY: NULL or NUL-terminated by the contract.
    let name = unsafe { text(instance_name, "instanceName") };
    let sink = Sink {
        callback,
        env: functions.componentEnvironment,
        name: CString::new(name.clone().unwrap_or_default()).unwrap_or_default(),
    };
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Slave<M>, String> {
        // FMI 2.0 §2.1.5: a name has at least one non-white-space character.
        if name?.trim().is_empty() {
            return Err("instanceName is empty or only white space".to_owned());
        }
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return Err(format!(
                "this FMU supports Co-Simulation only, fmuType {fmu_type} was requested"
            ));
        }
        let expected =
            description::guid::<M>().map_err(|e| format!("cannot derive this FMU's GUID: {e}"))?;
        // SAFETY: NULL or NUL-terminated by the contract.
        let guid = unsafe { text(fmu_guid, "fmuGUID") }?;
        if guid != expected {
            return Err(format!(
                "fmuGUID {guid} does not match this FMU's GUID {expected}"
            ));
        }
        Slave::new()
    }))
    .unwrap_or_else(|payload| Err(panic_text(payload.as_ref())));
    match made {
        Ok(slave) => Box::into_raw(Box::new(Component {
            sink,
            busy: AtomicBool::new(false),
            instance: UnsafeCell::new(Instance {
                filter: Filter::at_instantiation(logging_on != 0),
                slave,
            }),
        }))
        .cast(),
        Err(why) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                sink.write(Status::Error, "fmi2Instantiate", &why)
            }));
            ptr::null_mut()
        }
    }
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: by the module's contract `c` is NULL or a live `Component<M>`.
    let Some(component) = (unsafe { c.cast::<Component<M>>().as_ref() }) else {
        return;
    };
    let Some(busy) = component.enter() else {
        // Freed now, the instance would vanish under the call that is running on it.
        component.refuse("fmi2FreeInstance", "the instance is not freed");
        return;
    };
    // `busy` stays set until the component is gone: its memory goes with it.
    std::mem::forget(busy);
    // SAFETY: a live component made by `instantiate::<M>`, which no call is using, freed only
    // here.
    let boxed = unsafe { Box::from_raw(c.cast::<Component<M>>()) };
    let owner = owner_of(boxed.instance.get());
    let _ = catch_unwind(AssertUnwindSafe(move || {
        free_states_of(owner);
        drop(boxed)
    }));
}

// ---- common functions ----------------------------------------------------------------------

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::SetDebugLogging, |inst| {
            // A name that is not UTF-8 is no category this FMU knows: ignored with the other
            // unknown ones (a warning), as read with its bad bytes replaced.
            let names = input(categories, n_categories, "categories").and_then(|ptrs| {
                ptrs.iter()
                    .map(|&p| match p.is_null() {
                        true => Err("a category is NULL".to_owned()),
                        // SAFETY: non-NULL and, by the contract, NUL-terminated.
                        false => Ok(CStr::from_ptr(p).to_string_lossy()),
                    })
                    .collect::<Result<Vec<_>, _>>()
            });
            let names = match names {
                Ok(n) => n,
                Err(why) => return Outcome::error(why),
            };
            let names: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
            let unknown = inst.filter.apply(logging_on != 0, &names);
            // Errors cannot be switched off (`Category::always_on`): a master that names them
            // to is told so, rather than answered fmi2OK and then shown them anyway.
            let kept: Vec<&str> = names
                .iter()
                .copied()
                .filter(|n| {
                    logging_on == 0 && Category::from_name(n).is_some_and(Category::always_on)
                })
                .collect();
            let mut said = Vec::new();
            if !unknown.is_empty() {
                said.push(format!(
                    "unknown log categor{} {} ignored, the others applied; known: {}",
                    if unknown.len() == 1 { "y" } else { "ies" },
                    unknown.join(", "),
                    Category::ALL.map(Category::name).join(", ")
                ));
            }
            if !kept.is_empty() {
                said.push(format!(
                    "{} stay{} on: why a call failed is always logged",
                    kept.join(", "),
                    if kept.len() == 1 { "s" } else { "" }
                ));
            }
            match said.is_empty() {
                true => Outcome::OK,
                false => Outcome::new(Status::Warning, said.join("; ")),
            }
        })
    }
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let stop = (stop_time_defined != 0).then_some(stop_time);
    unsafe {
        call::<M>(c, Function::SetupExperiment, |inst| {
            inst.slave.setup_experiment(start_time, stop)
        })
    }
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::EnterInitializationMode, |inst| {
            inst.slave.enter_initialization()
        })
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::ExitInitializationMode, |inst| {
            inst.slave.exit_initialization()
        })
    }
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, Function::Terminate, |inst| inst.slave.terminate()) }
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { call::<M>(c, Function::Reset, |inst| inst.slave.reset()) }
}

// ---- getting and setting values ------------------------------------------------------------

/// An FMI base type and its C representation.
pub trait CType {
    type C: Copy;
    const TYPE: VarType;
    const GET: Function;
    const SET: Function;
    /// The C value of a value of this type, `None` for a value of another type.
    fn to_c(v: Value) -> Option<Self::C>;
    fn from_c(c: Self::C) -> Value;
}

pub struct Real;
pub struct Integer;
pub struct Boolean;

impl CType for Real {
    type C = fmi2Real;
    const TYPE: VarType = VarType::Real;
    const GET: Function = Function::GetReal;
    const SET: Function = Function::SetReal;
    fn to_c(v: Value) -> Option<f64> {
        match v {
            Value::Real(x) => Some(x),
            _ => None,
        }
    }
    fn from_c(c: f64) -> Value {
        Value::Real(c)
    }
}

impl CType for Integer {
    type C = fmi2Integer;
    const TYPE: VarType = VarType::Integer;
    const GET: Function = Function::GetInteger;
    const SET: Function = Function::SetInteger;
    fn to_c(v: Value) -> Option<fmi2Integer> {
        match v {
            Value::Integer(i) => Some(i),
            _ => None,
        }
    }
    fn from_c(c: fmi2Integer) -> Value {
        Value::Integer(c)
    }
}

impl CType for Boolean {
    type C = fmi2Boolean;
    const TYPE: VarType = VarType::Boolean;
    const GET: Function = Function::GetBoolean;
    const SET: Function = Function::SetBoolean;
    fn to_c(v: Value) -> Option<fmi2Boolean> {
        match v {
            Value::Boolean(b) => Some((if b { fmi2True } else { fmi2False }) as fmi2Boolean),
            _ => None,
        }
    }
    fn from_c(c: fmi2Boolean) -> Value {
        Value::Boolean(c != 0)
    }
}

pub unsafe fn get<M: Model, T: CType>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T::C,
) -> fmi2Status {
    unsafe {
        call::<M>(c, T::GET, |inst| {
            // One buffer for both, the references read and the values written over them, is
            // a C master's right: the references are then copied first, since they must not
            // alias the values written.
            // Both arrays checked before either is a slice or copied (a count no array has
            // would make the copy abort).
            let vrs = array(vr, nvr, "vr[]")
                .and_then(|()| array(value.cast_const(), nvr, "value[]"))
                .and_then(|()| input(vr, nvr, "vr[]"))
                .map(|vrs| match overlap(vr, nvr, value, nvr) {
                    true => Cow::Owned(vrs.to_vec()),
                    false => Cow::Borrowed(vrs),
                });
            let fetched = vrs.and_then(|vrs| {
                let out = output(value, nvr, "value[]")?;
                // `Slave::get` has checked each value's type against the table.
                inst.slave.get(&vrs, Some(T::TYPE), |k, v| {
                    out[k] =
                        T::to_c(v).ok_or_else(|| format!("value {v:?} is not {:?}", T::TYPE))?;
                    Ok(())
                })
            });
            Outcome::from(fetched)
        })
    }
}

pub unsafe fn set<M: Model, T: CType>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T::C,
) -> fmi2Status {
    unsafe {
        call::<M>(c, T::SET, |inst| {
            let args =
                input(vr, nvr, "vr[]").and_then(|vrs| Ok((vrs, input(value, nvr, "value[]")?)));
            match args {
                Ok((vrs, cs)) => {
                    inst.slave
                        .set(vrs, cs.iter().map(|&x| T::from_c(x)), Some(T::TYPE))
                }
                Err(why) => Outcome::error(why),
            }
        })
    }
}

/// `fmi2GetString`/`fmi2SetString`: no model here has a String variable, so these succeed
/// only for `nvr = 0` and otherwise name the first reference as unknown or of another type.
pub unsafe fn strings<M: Model, T>(
    c: fmi2Component,
    f: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |inst| {
            let checked = input(vr, nvr, "vr[]").and_then(|vrs| {
                // Checked, not read: for fmi2GetString it is the master's output.
                array(value, nvr, "value[]")?;
                inst.slave.get(vrs, None, |_, _| Ok(()))
            });
            Outcome::from(checked)
        })
    }
}

// ---- FMU state ----------------------------------------------------------------------------

#[cfg(not(target_pointer_width = "64"))]
compile_error!(
    "FMU-state handles take the top 16 bits no user-space address has, which holds on the \
     64-bit platforms only (linux64, win64, darwin64)"
);

/// The FMU states this library handed out and has not freed, by handle. The `fmi2FMUstate` a
/// master gets is a handle, not an address: a number never handed out twice, with the top 16
/// bits set, which no user-space address has. So a state freed twice, used after its free
/// (even when a newer state took its memory), or passed where the address of a pointer to one
/// is due (fmusim 0.0.39's `fmi2FreeFMUstate` does that) is recognised and refused, and no
/// pointer a master passes as a state is ever followed. One table for the library, so that a
/// state one instance made can be set into another instance of the same FMU, which the
/// standard does not forbid; each state is read and written under its lock.
///
/// Every library that links this crate (each FMU, and each copy of one FMU unpacked to its own
/// folder) has a table of its own, so its handles start at a random offset of its own: counted
/// from 0 in each, the first state of the plant would have been taken for the controller's
/// first. Two libraries' handles meet only if their ranges of 2⁴⁸ overlap where both issued.
struct States {
    /// The first handle's low bits, drawn at the first state; `None` before.
    base: Option<usize>,
    /// The number of states handed out so far.
    issued: usize,
    live: BTreeMap<usize, Saved>,
}

/// A live state and the instance it belongs to, which frees it with itself
/// (`fmi2FreeInstance` "frees all the allocated memory ... allocated by the functions of the
/// FMU interface", FMI 2.0 §2.1.5).
struct Saved {
    owner: usize,
    slave: Box<dyn Any + Send>,
}

static STATES: Mutex<States> = Mutex::new(States {
    base: None,
    issued: 0,
    live: BTreeMap::new(),
});

/// The bits every handle has set.
const HANDLE_TAG: usize = usize::MAX << (usize::BITS - 16);

fn states() -> MutexGuard<'static, States> {
    STATES.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The owner key of an instance: its address, unique while it lives (its states go with it).
fn owner_of<M>(inst: *const Instance<M>) -> usize {
    inst as usize
}

/// A new FMU state holding `saved`, owned by the instance `owner`.
fn adopt<M: Model>(owner: usize, saved: Slave<M>) -> Result<fmi2FMUstate, String> {
    let mut states = states();
    let base = *states.base.get_or_insert_with(|| {
        use std::hash::BuildHasher;
        // std's hasher keys are drawn from the operating system's random source, afresh in
        // each library's own copy of std.
        std::collections::hash_map::RandomState::new().hash_one(0_u8) as usize
    });
    if states.issued > !HANDLE_TAG {
        return Err("this FMU has handed out all 2^48 of its FMU state handles".to_owned());
    }
    let handle = HANDLE_TAG | (base.wrapping_add(states.issued) & !HANDLE_TAG);
    states.issued += 1;
    states.live.insert(
        handle,
        Saved {
            owner,
            slave: Box::new(saved),
        },
    );
    Ok(handle as fmi2FMUstate)
}

/// Frees the states `owner` made (and did not free), when the instance is freed.
fn free_states_of(owner: usize) {
    let freed: Vec<Saved> = {
        let mut states = states();
        let (mine, others) = std::mem::take(&mut states.live)
            .into_iter()
            .partition(|(_, s)| s.owner == owner);
        states.live = others;
        mine.into_values().collect()
    };
    drop(freed);
}

/// `f` of the live state `state` of this FMU and its owner, under the table's lock; why not,
/// if `state` is none (NULL included).
fn with_state<M: Model, R>(
    state: fmi2FMUstate,
    f: impl FnOnce(&mut usize, &mut Slave<M>) -> R,
) -> Result<R, String> {
    if state.is_null() {
        return Err("FMUstate is NULL".to_owned());
    }
    let mut states = states();
    let Some(Saved { owner, slave }) = states.live.get_mut(&(state as usize)) else {
        return Err(not_made_here(state));
    };
    match slave.downcast_mut::<Slave<M>>() {
        Some(slave) => Ok(f(owner, slave)),
        None => Err(not_made_here(state)),
    }
}

fn not_made_here(state: fmi2FMUstate) -> String {
    format!("FMUstate {state:p} is not a state this FMU made, or it was freed")
}

/// The master's `fmi2FMUstate*` argument as the slot it points to, `None` when NULL; refused
/// when it is a handle itself, a state passed where the address of the master's pointer to
/// one is due.
///
/// # Safety
/// A non-NULL `slot` that is no handle is valid to read and write.
unsafe fn slot_of<'a>(slot: *mut fmi2FMUstate) -> Result<Option<&'a mut fmi2FMUstate>, String> {
    no_handle(slot)?;
    // SAFETY: by the caller's contract.
    Ok(unsafe { slot.as_mut() })
}

/// Refuses a state passed where the address of the master's pointer to one is due.
fn no_handle(slot: *mut fmi2FMUstate) -> Result<(), String> {
    if slot as usize & HANDLE_TAG == HANDLE_TAG {
        return Err(format!(
            "FMUstate {slot:p} is a state of this FMU (live or freed), where the address of a \
             pointer to one is due"
        ));
    }
    Ok(())
}

/// `*slot` becomes `value`, owned by `owner` from now on: written into the state it holds,
/// which the standard lets a master hand back for reuse, or into a new one when it is NULL.
fn store<M: Model>(owner: usize, slot: &mut fmi2FMUstate, value: Slave<M>) -> Outcome {
    if slot.is_null() {
        return match adopt(owner, value) {
            Ok(handle) => {
                *slot = handle;
                Outcome::OK
            }
            Err(why) => Outcome::error(why),
        };
    }
    Outcome::from(with_state(*slot, |made_by, slave| {
        *made_by = owner;
        *slave = value;
    }))
}

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::GetFmuState, |inst| match slot_of(state) {
            Ok(Some(slot)) => store(owner_of(inst), slot, inst.slave.clone()),
            Ok(None) => Outcome::error("FMUstate is NULL"),
            Err(why) => Outcome::error(why),
        })
    }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::SetFmuState, |inst| {
            match with_state::<M, _>(state, |_, saved| saved.clone()) {
                Ok(saved) => {
                    inst.slave = saved;
                    Outcome::OK
                }
                Err(why) => Outcome::error(why),
            }
        })
    }
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::FreeFmuState, |_| {
            // FMI 2.0 §2.1.8: "If a null pointer is provided, the call is ignored."
            let slot = match slot_of(state) {
                Ok(Some(slot)) => slot,
                Ok(None) => return Outcome::OK,
                Err(why) => return Outcome::error(why),
            };
            if slot.is_null() {
                return Outcome::OK;
            }
            let handle = *slot as usize;
            let mut states = states();
            if !states
                .live
                .get(&handle)
                .is_some_and(|s| s.slave.is::<Slave<M>>())
            {
                return Outcome::error(format!(
                    "FMUstate {:p} is not a state this FMU made, or it was freed already",
                    *slot
                ));
            }
            let freed = states.live.remove(&handle);
            if states.live.is_empty() {
                // A map emptied by removals keeps its root node, and a static is never
                // dropped: once every state is freed the master may unload this library, and
                // the table must then own no memory.
                states.live.clear();
            }
            drop(states);
            drop(freed);
            *slot = ptr::null_mut();
            Outcome::OK
        })
    }
}

fn sealed<M: Model>(saved: &Slave<M>) -> Result<Vec<u8>, String> {
    let guid = description::guid::<M>().map_err(|e| e.to_string())?;
    envelope::seal(guid, saved).map_err(|e| e.to_string())
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::SerializedFmuStateSize, |_| {
            let Some(size) = size.as_mut() else {
                return Outcome::error("size is NULL");
            };
            let bytes = with_state(state, |_, saved| sealed::<M>(saved)).and_then(|b| b);
            Outcome::from(bytes.map(|bytes| *size = bytes.len()))
        })
    }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    serialized: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::SerializeFmuState, |_| {
            // A larger buffer is fine (the state fills its start); a smaller one cannot hold it.
            let bytes = with_state(state, |_, saved| sealed::<M>(saved)).and_then(|b| b);
            let written = bytes.and_then(|bytes| {
                if bytes.len() > size {
                    return Err(format!(
                        "size {size} is less than the {} bytes fmi2SerializedFMUstateSize gives",
                        bytes.len()
                    ));
                }
                // Only what is written is taken as a slice: a master may state any size it
                // knows to be enough.
                let out = output(serialized.cast::<u8>(), bytes.len(), "serializedState")?;
                out.copy_from_slice(&bytes);
                Ok(())
            });
            Outcome::from(written)
        })
    }
}

pub unsafe fn de_serialize_fmu_state<M: Model>(
    c: fmi2Component,
    serialized: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::DeSerializeFmuState, |inst| {
            if state.is_null() {
                return Outcome::error("FMUstate is NULL");
            }
            if let Err(why) = no_handle(state) {
                return Outcome::error(why);
            }
            let opened = input(serialized.cast::<u8>(), size, "serializedState").and_then(|b| {
                let guid = description::guid::<M>().map_err(|e| e.to_string())?;
                let restored = envelope::open::<Slave<M>>(guid, b).map_err(|e| e.to_string())?;
                restored.check_restored()?;
                Ok(restored)
            });
            match opened {
                // SAFETY: not NULL and no handle (checked), so valid by the contract. Taken
                // only now that the serialized bytes are no longer borrowed: the master's
                // pointer may lie among them.
                Ok(restored) => store(owner_of(inst), &mut *state, restored),
                Err(why) => Outcome::error(why),
            }
        })
    }
}

// ---- unsupported capabilities --------------------------------------------------------------

/// A function whose capability flag is false in the XML: legal calls are refused with a reason.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, f: Function, flag: &str) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |_| {
            Outcome::error(format!("not supported by this FMU ({flag})"))
        })
    }
}

// ---- Co-Simulation -------------------------------------------------------------------------

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call::<M>(c, Function::DoStep, |inst| {
            inst.slave
                .do_step(current_communication_point, communication_step_size)
        })
    }
}

/// The status functions: only `fmi2LastSuccessfulTime` and `fmi2Terminated` have answers,
/// as nothing here runs asynchronously; any other kind is `fmi2Discard` (FMI 2.0 §4.2.3: "If
/// a status is required which cannot be retrieved by the slave it returns fmi2Discard"), which
/// leaves the state as it was.
pub unsafe fn status<M: Model, T>(
    c: fmi2Component,
    f: Function,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&Slave<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    unsafe {
        call::<M>(c, f, |inst| {
            let Some(out) = value.as_mut() else {
                return Outcome::error("value is NULL");
            };
            match answer(&inst.slave, kind) {
                Some(v) => {
                    *out = v;
                    Outcome::OK
                }
                None => Outcome::new(
                    Status::Discard,
                    format!(
                        "status kind {kind} has no answer from this function: the FMU answers \
                         fmi2LastSuccessfulTime (fmi2GetRealStatus) and fmi2Terminated \
                         (fmi2GetBooleanStatus) only, as it never runs a step asynchronously"
                    ),
                ),
            }
        })
    }
}

pub fn last_successful_time<M>(s: &Slave<M>, kind: fmi2StatusKind) -> Option<fmi2Real> {
    (kind == fmi2StatusKind_fmi2LastSuccessfulTime).then_some(s.time)
}

/// True in the step-failed state that a step ending the simulation left
/// ([`crate::StepOutcome::End`]): the question FMI 2.0 §4.2.3 lets a master ask after that
/// discard. A restored state, a reset or `fmi2Terminate` leaves that state, and the answer is
/// false again.
pub fn terminated<M>(s: &Slave<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    let ended = s.ended && s.state == State::StepFailed;
    (kind == fmi2StatusKind_fmi2Terminated)
        .then_some((if ended { fmi2True } else { fmi2False }) as fmi2Boolean)
}

pub fn no_answer<M, T>(_: &Slave<M>, _: fmi2StatusKind) -> Option<T> {
    None
}
