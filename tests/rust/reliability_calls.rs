//! Call-sequence fuzzing of both FMUs through their C symbols (issue 6, item 1).
//!
//! Random sequences drive every `fmi2*` function of `ElasticGHV.so` and `AdaptivePIF.so` in
//! every state, with NULL (never dangling) pointers, NaN, ±inf, huge, zero and negative step
//! sizes and times, unknown and wrongly typed value references, corrupted serialized states,
//! and repeated instantiate/free. An oracle that knows only the standard's state table
//! (`fmi2_export::machine`), the settability rules (`fmi2_export::rules`), the variable tables
//! and the log filter checks after every call:
//! - no panic reaches C (the status is never `fmi2Fatal`) and nothing crashes;
//! - a call illegal in the current state, or with an argument the table refuses, returns
//!   `fmi2Error`, and the instance then accepts only what the table allows in `Error`;
//! - every other status and transition is the one the table gives (the model decides only
//!   between OK/Warning/Discard/Error of a valid step and OK/Error of initialisation);
//! - each non-OK status logs exactly one line (if its category is on) naming the function;
//! - every Real read is finite; `fmi2LastSuccessfulTime` is the oracle's time.
//!
//! CI runs `GHV_FUZZ_CALLS` calls (default 10⁵) from a fixed seed; the long run is
//! `GHV_FUZZ_CALLS=1000000 cargo test --release -p ghv-system-tests --test reliability_calls`
//! (`GHV_FUZZ_SEED` picks another seed).

use ghv_system_tests::fmi;

use fmi::{status, Kind, Line, Raw, Sink, Str, Vr};
use fmi2_export::logging::{Category, Filter};
use fmi2_export::machine::{Function, State, Status};
use fmi2_export::slave::TIME_TOLERANCE;
use fmi2_export::{rules, Value, VarType, Variable};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::{Cell, RefCell};
use std::collections::HashSet;
use std::ffi::{c_int, CStr, CString};
use std::ptr::{null, null_mut};

/// Operations per generated sequence (an operation is zero, one or several calls).
const SEQUENCE: usize = 200;
/// Live instances per sequence at most; instantiating beyond frees the oldest.
const POOL: usize = 3;

fn env_number(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .map(|s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{name}={s} is no number"))
        })
        .unwrap_or(default)
}

// ---- what a sequence is made of ------------------------------------------------------------

/// A value reference, as an index (taken modulo the count) into the variables that can be set
/// in the instance's state, those of the call's type, or all; or any number (mostly absent).
#[derive(Debug, Clone, Copy)]
enum VrArg {
    Settable(usize),
    Typed(usize),
    Any(usize),
    Number(u32),
}

/// A value to set; `Plausible` is the variable's start value scaled by the factor and kept in
/// its declared range.
#[derive(Debug, Clone, Copy)]
enum ValArg {
    Plausible(f64),
    /// The declared minimum (false) or maximum (true), else the start value.
    Bound(bool),
    Nan,
    Inf(bool),
    Huge(bool),
    BelowMin,
    AboveMax,
    Int(i32),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone)]
enum Cats {
    None,
    Known(Vec<usize>),
    Unknown,
    NullArray,
    NullEntry,
}

#[derive(Debug, Clone, Copy)]
enum Corruption {
    None,
    Truncate(usize),
    Flip(usize, u8),
    Empty,
    OtherModel,
}

#[derive(Debug, Clone, Copy)]
enum TimeArg {
    Exact,
    Off(f64),
    Nan,
}

#[derive(Debug, Clone)]
enum Call {
    DebugLogging(bool, Cats),
    Setup(f64, Option<f64>),
    Enter,
    Exit,
    /// Setup at 0, enter, exit: so that stepping states are reached often.
    Boot,
    /// Setup at 0 and enter: initialisation mode, where Progress stops once.
    SetupAndEnter,
    Terminate,
    Reset,
    /// The call the state leads to, so that sequences get deep: boot from Instantiated,
    /// exit initialisation, up to `n` valid 50 ms steps from StepComplete, terminate from
    /// StepFailed (if `n` is even), reset from Error and Terminated (if `n` is even).
    Progress(usize),
    /// Every Real that can be set to its declared minimum or maximum, then `Progress(40)`:
    /// for the plant full throttle and elevon, which soon leave the fits and then the domain.
    Dive(bool),
    Get {
        ty: Ty,
        vrs: Vec<VrArg>,
        null_vr: bool,
        null_value: bool,
    },
    Set {
        ty: Ty,
        pairs: Vec<(VrArg, ValArg)>,
        null_vr: bool,
        null_value: bool,
    },
    GetState {
        overwrite: Option<usize>,
        null_slot: bool,
    },
    SetState(Option<usize>),
    /// A pointer that is no live state where one is due (the address of a master's variable),
    /// or a live state where the address of a pointer to one is due: refused, nothing freed.
    ForeignState(u8),
    FreeState {
        which: Option<usize>,
        null_slot: bool,
    },
    StateSize {
        which: Option<usize>,
        null_size: bool,
    },
    Serialize {
        which: Option<usize>,
        size_delta: i8,
        null_buffer: bool,
    },
    DeSerialize {
        from: usize,
        corruption: Corruption,
        overwrite: Option<usize>,
    },
    Unsupported(u8),
    DoStep(TimeArg, f64),
    Status {
        function: u8,
        kind: c_int,
        null_value: bool,
    },
}

#[derive(Debug, Clone, Copy)]
enum Name {
    Valid,
    Empty,
    /// White space only, which FMI 2.0 §2.1.5 counts as empty.
    Blank,
    Null,
}

#[derive(Debug, Clone)]
enum Op {
    Instantiate {
        kind: Kind,
        name: Name,
        right_guid: Option<bool>,
        fmu_type: c_int,
        callbacks: bool,
        logging_on: bool,
    },
    Free(usize),
    Call(usize, Call),
    /// The call with a NULL component.
    Null(Kind, Call),
    Version(Kind),
}

fn vr_arg() -> impl Strategy<Value = VrArg> {
    prop_oneof![
        30 => any::<usize>().prop_map(VrArg::Settable),
        30 => any::<usize>().prop_map(VrArg::Typed),
        1 => any::<usize>().prop_map(VrArg::Any),
        1 => any::<u32>().prop_map(VrArg::Number),
    ]
}

fn val_arg() -> impl Strategy<Value = ValArg> {
    prop_oneof![
        40 => (0.98..1.02f64).prop_map(ValArg::Plausible),
        4 => any::<bool>().prop_map(ValArg::Bound),
        1 => Just(ValArg::Nan),
        1 => any::<bool>().prop_map(ValArg::Inf),
        1 => any::<bool>().prop_map(ValArg::Huge),
        1 => Just(ValArg::BelowMin),
        1 => Just(ValArg::AboveMax),
        1 => any::<i32>().prop_map(ValArg::Int),
    ]
}

fn ty() -> impl Strategy<Value = Ty> {
    prop_oneof![
        16 => Just(Ty::Real),
        1 => Just(Ty::Integer),
        1 => Just(Ty::Boolean),
        1 => Just(Ty::String),
    ]
}

fn time() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => Just(0.0),
        2 => -1e3..1e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        60 => Just(0.01),
        10 => 1e-4..0.1f64,
        1 => Just(1.0),
        1 => Just(0.0),
        1 => Just(-0.01),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        // Where nalgebra's matrix exponential of the command filter never returned.
        1 => Just(5.2e39),
        1 => Just(f64::MIN_POSITIVE),
    ]
}

fn index() -> impl Strategy<Value = Option<usize>> {
    prop_oneof![6 => any::<usize>().prop_map(Some), 1 => Just(None)]
}

fn call() -> impl Strategy<Value = Call> {
    // NULL arrays one call in eight.
    let nulls = (prop::bool::weighted(0.125), prop::bool::weighted(0.125));
    prop_oneof![
        1 => (any::<bool>(), prop_oneof![
            Just(Cats::None),
            prop::collection::vec(0..Category::ALL.len(), 1..3).prop_map(Cats::Known),
            Just(Cats::Unknown),
            Just(Cats::NullArray),
            Just(Cats::NullEntry),
        ]).prop_map(|(on, c)| Call::DebugLogging(on, c)),
        2 => (time(), prop::option::of(time())).prop_map(|(s, e)| Call::Setup(s, e)),
        3 => Just(Call::Enter),
        3 => Just(Call::Exit),
        4 => Just(Call::Boot),
        3 => Just(Call::Terminate),
        4 => Just(Call::Reset),
        30 => (1..40usize).prop_map(Call::Progress),
        6 => any::<bool>().prop_map(Call::Dive),
        8 => (ty(), prop::collection::vec(vr_arg(), 0..5), nulls).prop_map(
            |(ty, vrs, (null_vr, null_value))| Call::Get { ty, vrs, null_vr, null_value }),
        8 => (ty(), prop::collection::vec((vr_arg(), val_arg()), 0..4), nulls).prop_map(
            |(ty, pairs, (null_vr, null_value))| Call::Set { ty, pairs, null_vr, null_value }),
        2 => (prop::option::weighted(0.2, any::<usize>()), prop::bool::weighted(0.1))
            .prop_map(|(overwrite, null_slot)| Call::GetState { overwrite, null_slot }),
        2 => index().prop_map(Call::SetState),
        1 => any::<u8>().prop_map(Call::ForeignState),
        1 => (index(), prop::bool::weighted(0.1))
            .prop_map(|(which, null_slot)| Call::FreeState { which, null_slot }),
        1 => (index(), prop::bool::weighted(0.1))
            .prop_map(|(which, null_size)| Call::StateSize { which, null_size }),
        2 => (index(), prop_oneof![4 => Just(0i8), 1 => any::<i8>()], prop::bool::weighted(0.1))
            .prop_map(|(which, size_delta, null_buffer)| Call::Serialize { which, size_delta, null_buffer }),
        2 => (any::<usize>(), prop_oneof![
            3 => Just(Corruption::None),
            1 => any::<usize>().prop_map(Corruption::Truncate),
            2 => (any::<usize>(), 1..=255u8).prop_map(|(i, m)| Corruption::Flip(i, m)),
            1 => Just(Corruption::Empty),
            1 => Just(Corruption::OtherModel),
        ], prop::option::weighted(0.2, any::<usize>()))
            .prop_map(|(from, corruption, overwrite)| Call::DeSerialize { from, corruption, overwrite }),
        3 => (0..4u8).prop_map(Call::Unsupported),
        10 => (prop_oneof![
            40 => Just(TimeArg::Exact),
            1 => prop_oneof![Just(1.0), Just(-1.0), Just(1e-3)].prop_map(TimeArg::Off),
            1 => Just(TimeArg::Nan),
        ], step_size()).prop_map(|(t, h)| Call::DoStep(t, h)),
        4 => (0..5u8, 0..5 as c_int, prop::bool::weighted(0.1))
            .prop_map(|(function, kind, null_value)| Call::Status { function, kind, null_value }),
    ]
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![Just(Kind::Plant), Just(Kind::Controller)]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (kind(), prop_oneof![8 => Just(Name::Valid), 1 => Just(Name::Empty), 1 => Just(Name::Blank), 1 => Just(Name::Null)],
              prop_oneof![8 => Just(Some(true)), 1 => Just(Some(false)), 1 => Just(None)],
              prop_oneof![8 => Just(1 as c_int), 1 => Just(0), 1 => Just(7)],
              prop::bool::weighted(0.95), any::<bool>())
            .prop_map(|(kind, name, right_guid, fmu_type, callbacks, logging_on)| Op::Instantiate {
                kind, name, right_guid, fmu_type, callbacks, logging_on }),
        1 => any::<usize>().prop_map(Op::Free),
        60 => (any::<usize>(), call()).prop_map(|(i, c)| Op::Call(i, c)),
        1 => (kind(), call()).prop_map(|(k, c)| Op::Null(k, c)),
        1 => kind().prop_map(Op::Version),
    ]
}

// ---- the oracle ----------------------------------------------------------------------------

/// What a snapshot restores besides the model: the machine state, the time and the stop time.
#[derive(Debug, Clone, Copy)]
struct Clock {
    state: State,
    time: f64,
    stop: Option<f64>,
}

/// A snapshot the FMU holds, with what it must restore and the instance it belongs to (which
/// frees it with itself: the one that made it, or last wrote it).
struct Saved {
    ptr: fmi::FmuState,
    clock: Clock,
    owner: fmi::Component,
}

struct Bytes {
    bytes: Vec<u8>,
    clock: Clock,
}

/// One live instance and what the oracle expects of it.
struct Live {
    raw: Raw,
    state: State,
    time: f64,
    stop: Option<f64>,
    filter: Filter,
}

impl Live {
    fn clock(&self) -> Clock {
        Clock {
            state: self.state,
            time: self.time,
            stop: self.stop,
        }
    }

    fn restore(&mut self, c: Clock) {
        (self.state, self.time, self.stop) = (c.state, c.time, c.stop);
    }
}

/// Snapshots and serialized states of one FMU (any instance of it may use them while the
/// instance that owns them lives).
#[derive(Default)]
struct Store {
    saved: Vec<Saved>,
    bytes: Vec<Bytes>,
}

struct Run {
    live: Vec<Live>,
    stores: [Store; 2],
    calls: usize,
    /// How many calls returned each status, for the summary line.
    statuses: [usize; 5],
    /// Every (function, state as its index in `State::ALL`) pair judged.
    covered: HashSet<(&'static str, usize)>,
}

fn store_index(k: Kind) -> usize {
    match k {
        Kind::Plant => 0,
        Kind::Controller => 1,
    }
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// The variable `arg` names on `k` in `state` for a call of type `ty`, and the value
/// reference passed.
fn resolve(k: Kind, state: State, ty: Ty, arg: VrArg) -> (Option<(usize, &'static Variable)>, Vr) {
    let vars = k.info().variables;
    let pick = |keep: &dyn Fn(&Variable) -> bool, j: usize| {
        let matching: Vec<usize> = (0..vars.len()).filter(|&i| keep(&vars[i])).collect();
        let i = match matching.len() {
            0 => j % vars.len(),
            n => matching[j % n],
        };
        (Some((i, &vars[i])), vars[i].vr)
    };
    match arg {
        VrArg::Settable(j) => pick(&|v| var_ty(v) == ty && rules::settable(v, state), j),
        VrArg::Typed(j) => pick(&|v| var_ty(v) == ty, j),
        VrArg::Any(j) => pick(&|_| true, j),
        VrArg::Number(vr) => (vars.iter().enumerate().find(|(_, v)| v.vr == vr), vr),
    }
}

fn var_ty(v: &Variable) -> Ty {
    match v.ty {
        VarType::Real => Ty::Real,
        VarType::Integer => Ty::Integer,
        VarType::Boolean => Ty::Boolean,
    }
}

/// The number to set for `arg` on `v` (as f64; integers and booleans are converted by the
/// caller), and whether the table's range and finiteness accept it.
fn value_for(k: Kind, v: Option<(usize, &Variable)>, arg: ValArg) -> (f64, bool) {
    let (lo, hi) = v.map_or((None, None), |(_, v)| (v.min, v.max));
    let (open_lo, open_hi) = v.map_or((false, false), |(_, v)| v.open);
    let start = v.map_or(1.0, |(i, _)| match k.starts()[i] {
        Value::Real(x) => x,
        Value::Integer(n) => f64::from(n),
        Value::Boolean(b) => f64::from(u8::from(b)),
    });
    let x = match arg {
        ValArg::Plausible(f) => {
            let x = start * f;
            x.clamp(lo.unwrap_or(f64::MIN), hi.unwrap_or(f64::MAX))
        }
        ValArg::Bound(upper) => (if upper { hi } else { lo }).unwrap_or(start),
        ValArg::Nan => f64::NAN,
        ValArg::Inf(neg) => {
            if neg {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            }
        }
        ValArg::Huge(neg) => {
            if neg {
                -1e300
            } else {
                1e300
            }
        }
        ValArg::BelowMin => lo.map_or(-1e300, |lo| lo - 1.0),
        ValArg::AboveMax => hi.map_or(1e300, |hi| hi + 1.0),
        ValArg::Int(n) => f64::from(n),
    };
    // An excluded bound (a quantity that must be positive, say) is itself refused; a
    // saturating input takes any finite value.
    let saturates = v.is_some_and(|(_, v)| v.saturates);
    let ok = x.is_finite()
        && (saturates
            || lo.is_none_or(|lo| x > lo || (x == lo && !open_lo))
                && hi.is_none_or(|hi| x < hi || (x == hi && !open_hi)));
    (x, ok)
}

/// Whether setting `x` on `v` clips it: `fmi2Warning` when the input starts saturating, else
/// `fmi2OK` (which of the two depends on the sets before).
fn clips(v: Option<(usize, &Variable)>, x: f64) -> bool {
    v.is_some_and(|(_, v)| {
        v.saturates
            && x.is_finite()
            && v.min
                .zip(v.max)
                .is_some_and(|(lo, hi)| x.clamp(lo, hi) != x)
    })
}

impl Run {
    fn check_log(
        lines: Vec<Line>,
        filter: &Filter,
        f: Function,
        s: Status,
    ) -> Result<(), TestCaseError> {
        // A line about fmi2SetDebugLogging itself, and a discarded set, are shown whatever
        // the filter says. Every step either FMU discards ends the simulation (the plant's
        // vehicle lost), which it says as a warning.
        let set = matches!(f, Function::SetReal | Function::SetInteger);
        let said = match (f, s) {
            (Function::DoStep, Status::Discard) => Status::Warning,
            _ => s,
        };
        let expected = s != Status::Ok
            && (filter.enabled(Category::of(said))
                || f == Function::SetDebugLogging
                || (set && s == Status::Discard));
        let prefix = format!("{}: ", f.c_name());
        match (expected, lines.as_slice()) {
            (false, []) => Ok(()),
            (true, [line])
                if line.message.starts_with(&prefix)
                    && status(line.status) == Some(said)
                    && line.category == Category::of(said).name() =>
            {
                Ok(())
            }
            _ => Err(fail(format!(
                "{} returned {s:?}: expected {} log line(s), got {lines:?}",
                f.c_name(),
                u8::from(expected)
            ))),
        }
    }

    /// Checks one call's status against the expected ones, its log line, and applies the
    /// transition: `legal` is whether the table allows `f` in the state, `valid` whether
    /// the arguments are acceptable, and `model` the statuses the model may add for a legal
    /// call with valid arguments (`[Ok]` when it has no say).
    fn judge(
        &mut self,
        i: usize,
        f: Function,
        raw_status: c_int,
        valid: bool,
        model: &[Status],
    ) -> Result<Status, TestCaseError> {
        self.calls += 1;
        let live = &mut self.live[i];
        let lines = live.raw.sink.take();
        let s = status(raw_status)
            .ok_or_else(|| fail(format!("{} returned {raw_status}", f.c_name())))?;
        let legal = f.allowed_in().contains(live.state);
        let allowed: &[Status] = if legal && valid {
            model
        } else {
            &[Status::Error]
        };
        if !allowed.contains(&s) {
            return Err(fail(format!(
                "{} in state {:?} (legal {legal}, valid arguments {valid}) returned {s:?}, expected one of {allowed:?}; log {lines:?}",
                f.c_name(),
                live.state
            )));
        }
        Self::check_log(lines, &live.filter, f, s)?;
        self.statuses[s as usize] += 1;
        self.covered.insert((f.c_name(), live.state as usize));
        if s == Status::Error {
            live.state = State::Error;
        }
        Ok(s)
    }

    fn null_call(&mut self, k: Kind, call: &Call) -> Result<(), TestCaseError> {
        let api = k.api();
        let c = null_mut();
        let mut x = 0.0f64;
        let mut n: c_int = 0;
        let mut st: fmi::FmuState = null_mut();
        let mut size = 0usize;
        // SAFETY: a NULL component with valid or NULL other arguments; the FMU must refuse.
        let r = unsafe {
            match call {
                Call::DebugLogging(..) => (api.set_debug_logging)(c, 1, 0, null()),
                Call::Setup(..)
                | Call::Boot
                | Call::SetupAndEnter
                | Call::Progress(_)
                | Call::Dive(_) => (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                Call::Enter => (api.enter_initialization_mode)(c),
                Call::Exit => (api.exit_initialization_mode)(c),
                Call::Terminate => (api.terminate)(c),
                Call::Reset => (api.reset)(c),
                Call::Get { .. } => (api.get_real)(c, &0, 1, &mut x),
                Call::Set { .. } => (api.set_real)(c, &0, 1, &x),
                Call::GetState { .. } => (api.get_fmu_state)(c, &mut st),
                Call::SetState(_) | Call::ForeignState(_) => (api.set_fmu_state)(c, st),
                Call::FreeState { .. } => (api.free_fmu_state)(c, &mut st),
                Call::StateSize { .. } => (api.serialized_fmu_state_size)(c, st, &mut size),
                Call::Serialize { .. } => (api.serialize_fmu_state)(c, st, null_mut(), 0),
                Call::DeSerialize { .. } => (api.de_serialize_fmu_state)(c, null(), 0, &mut st),
                Call::Unsupported(_) => (api.cancel_step)(c),
                Call::DoStep(..) => (api.do_step)(c, 0.0, 0.01, 1),
                Call::Status { .. } => (api.get_boolean_status)(c, 3, &mut n),
            }
        };
        self.calls += 1;
        if status(r) != Some(Status::Error) || !st.is_null() {
            return Err(fail(format!("{call:?} on a NULL component returned {r}")));
        }
        // SAFETY: freeing NULL must be a no-op.
        unsafe { (api.free_instance)(c) };
        Ok(())
    }

    fn instantiate(&mut self, op: &Op) -> Result<(), TestCaseError> {
        let Op::Instantiate {
            kind,
            name,
            right_guid,
            fmu_type,
            callbacks,
            logging_on,
        } = *op
        else {
            unreachable!()
        };
        if self.live.len() >= POOL {
            self.free(0);
        }
        let sink = Box::new(Sink::default());
        let cb = fmi::callbacks(&sink);
        let name_c = CString::new("fuzzed").unwrap();
        let guid_c = CString::new(match right_guid {
            Some(true) => kind.guid(),
            _ => "{not-this-fmu}",
        })
        .unwrap();
        let name_p = match name {
            Name::Valid => name_c.as_ptr(),
            Name::Empty => c"".as_ptr(),
            Name::Blank => c" \t ".as_ptr(),
            Name::Null => null(),
        };
        let guid_p = right_guid.map_or(null(), |_| guid_c.as_ptr());
        let cb_p = if callbacks {
            &*cb as *const fmi::Callbacks
        } else {
            null()
        };
        // SAFETY: every pointer is NULL or valid; the callbacks outlive the instance.
        let c = unsafe {
            (kind.api().instantiate)(
                name_p,
                fmu_type,
                guid_p,
                null(),
                cb_p,
                0,
                c_int::from(logging_on),
            )
        };
        self.calls += 1;
        let valid = matches!(name, Name::Valid) && right_guid == Some(true) && fmu_type == 1;
        let lines = sink.take();
        if c.is_null() {
            if valid && callbacks {
                return Err(fail(format!(
                    "valid fmi2Instantiate returned NULL: {lines:?}"
                )));
            }
            // A refusal explains itself when there is a logger to explain it to.
            let logged = lines.len() == 1 && status(lines[0].status) == Some(Status::Error);
            if callbacks && !logged {
                return Err(fail(format!("refused fmi2Instantiate logged {lines:?}")));
            }
            return Ok(());
        }
        let raw = Raw::from_parts(kind, c, sink, cb);
        if !(valid && callbacks) {
            return Err(fail(format!(
                "invalid fmi2Instantiate {op:?} returned an instance"
            )));
        }
        if !lines.is_empty() {
            return Err(fail(format!("fmi2Instantiate logged {lines:?}")));
        }
        self.live.push(Live {
            raw,
            state: State::Instantiated,
            time: 0.0,
            stop: None,
            filter: Filter::at_instantiation(logging_on),
        });
        Ok(())
    }

    fn free(&mut self, i: usize) {
        if !self.live.is_empty() {
            let i = i % self.live.len();
            self.drop_instance(i);
            self.calls += 1;
        }
    }

    /// Frees instance `i`, and with it (FMI 2.0 §2.1.5) the snapshots it owns.
    fn drop_instance(&mut self, i: usize) {
        let gone = self.live.remove(i);
        let c = gone.raw.c;
        drop(gone);
        for store in &mut self.stores {
            store.saved.retain(|s| s.owner != c);
        }
    }

    fn run(&mut self, op: &Op) -> Result<(), TestCaseError> {
        match op {
            Op::Instantiate { .. } => self.instantiate(op),
            Op::Free(i) => {
                self.free(*i);
                Ok(())
            }
            Op::Null(k, c) => self.null_call(*k, c),
            Op::Version(k) => {
                // SAFETY: both return static C strings.
                let (p, v) = unsafe {
                    (
                        CStr::from_ptr((k.api().get_types_platform)()),
                        CStr::from_ptr((k.api().get_version)()),
                    )
                };
                self.calls += 2;
                if p != c"default" || v != c"2.0" {
                    return Err(fail(format!("platform {p:?}, version {v:?}")));
                }
                Ok(())
            }
            Op::Call(i, c) if !self.live.is_empty() => self.call(*i % self.live.len(), c),
            Op::Call(..) => Ok(()),
        }
    }

    fn call(&mut self, i: usize, call: &Call) -> Result<(), TestCaseError> {
        let k = self.live[i].raw.kind;
        let api = k.api();
        let c = self.live[i].raw.c;
        let store = store_index(k);
        match call {
            Call::DebugLogging(on, cats) => {
                let names: Vec<&'static str> = match cats {
                    Cats::Known(ix) => ix.iter().map(|&j| Category::ALL[j].name()).collect(),
                    Cats::Unknown => vec!["logAll", "logBogus"],
                    _ => vec![],
                };
                let c_names: Vec<CString> =
                    names.iter().map(|n| CString::new(*n).unwrap()).collect();
                let mut ptrs: Vec<Str> = c_names.iter().map(|n| n.as_ptr()).collect();
                let (n, p) = match cats {
                    Cats::None => (0, null()),
                    Cats::NullArray => (2, null()),
                    Cats::NullEntry => {
                        ptrs = vec![c"logAll".as_ptr(), null()];
                        (2, ptrs.as_ptr())
                    }
                    _ => (ptrs.len(), ptrs.as_ptr()),
                };
                // SAFETY: `p` is NULL or holds `n` NULL-or-valid strings.
                let r = unsafe { (api.set_debug_logging)(c, c_int::from(*on), n, p) };
                let valid = matches!(cats, Cats::None | Cats::Known(_) | Cats::Unknown);
                // An unknown category is a warning, and so is switching off by name one that
                // stays on (errors); the known ones are applied all the same.
                let kept_on = !*on
                    && names
                        .iter()
                        .any(|n| Category::from_name(n).is_some_and(Category::always_on));
                let expected = if matches!(cats, Cats::Unknown) || kept_on {
                    Status::Warning
                } else {
                    Status::Ok
                };
                if self.judge(i, Function::SetDebugLogging, r, valid, &[expected])? == expected {
                    // The line (if any) is checked first, so the oracle's filter changes after.
                    let unknown = self.live[i].filter.apply(*on, &names);
                    if unknown
                        != names
                            .iter()
                            .copied()
                            .filter(|n| *n == "logBogus")
                            .collect::<Vec<_>>()
                    {
                        return Err(fail(format!("unknown categories {unknown:?}")));
                    }
                }
            }
            Call::Setup(start, stop) => {
                // SAFETY: scalars only.
                let r = unsafe {
                    (api.setup_experiment)(
                        c,
                        0,
                        0.0,
                        *start,
                        c_int::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                };
                let valid = start.is_finite() && stop.is_none_or(|e| e >= *start);
                if self.judge(i, Function::SetupExperiment, r, valid, &[Status::Ok])? == Status::Ok
                {
                    self.live[i].time = *start;
                    self.live[i].stop = *stop;
                }
            }
            Call::Enter => {
                // SAFETY: live component.
                let r = unsafe { (api.enter_initialization_mode)(c) };
                if self.judge(i, Function::EnterInitializationMode, r, true, &[Status::Ok])?
                    == Status::Ok
                {
                    self.live[i].state = State::InitializationMode;
                }
            }
            Call::Exit => {
                // SAFETY: live component.
                let r = unsafe { (api.exit_initialization_mode)(c) };
                // Parameters set before may leave the plant without a trim, or with one outside
                // its calibrated envelope (a warning).
                let s = self.judge(
                    i,
                    Function::ExitInitializationMode,
                    r,
                    true,
                    &[Status::Ok, Status::Warning, Status::Error],
                )?;
                if matches!(s, Status::Ok | Status::Warning) {
                    self.live[i].state = State::StepComplete;
                }
            }
            Call::Boot => {
                self.call(i, &Call::SetupAndEnter)?;
                self.call(i, &Call::Exit)?;
            }
            Call::SetupAndEnter => {
                self.call(i, &Call::Setup(0.0, None))?;
                self.call(i, &Call::Enter)?;
            }
            Call::Progress(n) => {
                let state = self.live[i].state;
                // Odd n leaves StepFailed and Terminated alone, so that more calls meet them.
                if n % 2 == 1 && matches!(state, State::StepFailed | State::Terminated) {
                    return Ok(());
                }
                let next = match state {
                    State::Instantiated => Call::SetupAndEnter,
                    State::InitializationMode => Call::Exit,
                    State::StepComplete => Call::DoStep(TimeArg::Exact, 0.05),
                    State::StepFailed => Call::Terminate,
                    _ => Call::Reset,
                };
                let repeat = if matches!(next, Call::DoStep(..)) {
                    *n
                } else {
                    1
                };
                // Steps stop where the instance leaves StepComplete (a discard, say), so that
                // the next operations meet the new state.
                for _ in 0..repeat {
                    self.call(i, &next)?;
                    if self.live[i].state != State::StepComplete {
                        break;
                    }
                }
            }
            Call::Dive(upper) => {
                let settable = k
                    .info()
                    .variables
                    .iter()
                    .filter(|v| v.ty == VarType::Real && rules::settable(v, self.live[i].state))
                    .count();
                let pairs = (0..settable.max(1))
                    .map(|j| (VrArg::Settable(j), ValArg::Bound(*upper)))
                    .collect();
                let set = Call::Set {
                    ty: Ty::Real,
                    pairs,
                    null_vr: false,
                    null_value: false,
                };
                self.call(i, &set)?;
                self.call(i, &Call::Progress(40))?;
            }
            Call::Terminate => {
                // SAFETY: live component.
                let r = unsafe { (api.terminate)(c) };
                if self.judge(i, Function::Terminate, r, true, &[Status::Ok])? == Status::Ok {
                    self.live[i].state = State::Terminated;
                }
            }
            Call::Reset => {
                // SAFETY: live component.
                let r = unsafe { (api.reset)(c) };
                if self.judge(i, Function::Reset, r, true, &[Status::Ok])? == Status::Ok {
                    self.live[i].restore(Clock {
                        state: State::Instantiated,
                        time: 0.0,
                        stop: None,
                    });
                }
            }
            Call::Get {
                ty,
                vrs,
                null_vr,
                null_value,
            } => self.get(i, *ty, vrs, *null_vr, *null_value)?,
            Call::Set {
                ty,
                pairs,
                null_vr,
                null_value,
            } => self.set(i, *ty, pairs, *null_vr, *null_value)?,
            Call::GetState {
                overwrite,
                null_slot,
            } => {
                let saved = &mut self.stores[store].saved;
                let target = overwrite
                    .filter(|_| !saved.is_empty())
                    .map(|j| j % saved.len());
                let mut ptr = target.map_or(null_mut(), |j| saved[j].ptr);
                let slot: *mut fmi::FmuState = if *null_slot { null_mut() } else { &mut ptr };
                // SAFETY: `slot` is NULL or holds NULL or a live snapshot of this FMU.
                let r = unsafe { (api.get_fmu_state)(c, slot) };
                let clock = self.live[i].clock();
                if self.judge(i, Function::GetFmuState, r, !null_slot, &[Status::Ok])? == Status::Ok
                {
                    let saved = &mut self.stores[store].saved;
                    match target {
                        Some(j) if saved[j].ptr == ptr => {
                            (saved[j].clock, saved[j].owner) = (clock, c);
                        }
                        Some(_) => return Err(fail("overwriting a snapshot moved it".into())),
                        None => saved.push(Saved {
                            ptr,
                            clock,
                            owner: c,
                        }),
                    }
                }
            }
            Call::SetState(which) => {
                let saved = &self.stores[store].saved;
                let target = which.filter(|_| !saved.is_empty()).map(|j| j % saved.len());
                let ptr = target.map_or(null_mut(), |j| saved[j].ptr);
                // SAFETY: NULL or a live snapshot of this FMU.
                let r = unsafe { (api.set_fmu_state)(c, ptr) };
                if self.judge(i, Function::SetFmuState, r, target.is_some(), &[Status::Ok])?
                    == Status::Ok
                {
                    let clock = self.stores[store].saved[target.unwrap()].clock;
                    self.live[i].restore(clock);
                }
            }
            Call::ForeignState(which) => {
                let mut decoy: fmi::FmuState = null_mut();
                let foreign: fmi::FmuState = (&mut decoy as *mut fmi::FmuState).cast();
                let mut held = foreign;
                // A live snapshot passed as the slot, where there is one; else the decoy.
                let as_slot: *mut fmi::FmuState = match self.stores[store].saved.first() {
                    Some(s) => s.ptr.cast(),
                    None => &mut held,
                };
                // SAFETY: every pointer is valid memory; the FMU must refuse each without
                // following it.
                let (f, r) = unsafe {
                    match which % 5 {
                        0 => (Function::SetFmuState, (api.set_fmu_state)(c, foreign)),
                        1 => {
                            let mut size = 0usize;
                            let r = (api.serialized_fmu_state_size)(c, foreign, &mut size);
                            (Function::SerializedFmuStateSize, r)
                        }
                        2 => (Function::FreeFmuState, (api.free_fmu_state)(c, &mut held)),
                        3 => (Function::FreeFmuState, (api.free_fmu_state)(c, as_slot)),
                        _ => (Function::GetFmuState, (api.get_fmu_state)(c, as_slot)),
                    }
                };
                self.judge(i, f, r, false, &[Status::Ok])?;
                if !decoy.is_null() || held != foreign {
                    return Err(fail(format!(
                        "{} wrote through a foreign state",
                        f.c_name()
                    )));
                }
            }
            Call::FreeState { which, null_slot } => {
                let saved = &self.stores[store].saved;
                let target = which.filter(|_| !saved.is_empty()).map(|j| j % saved.len());
                let mut ptr = target.map_or(null_mut(), |j| saved[j].ptr);
                let slot: *mut fmi::FmuState = if *null_slot { null_mut() } else { &mut ptr };
                // SAFETY: NULL, or a slot holding NULL or a live snapshot of this FMU.
                let r = unsafe { (api.free_fmu_state)(c, slot) };
                // A NULL slot is ignored (FMI 2.0 §2.1.8), and frees nothing.
                if self.judge(i, Function::FreeFmuState, r, true, &[Status::Ok])? == Status::Ok
                    && !null_slot
                {
                    if !ptr.is_null() {
                        return Err(fail("fmi2FreeFMUstate left the slot set".into()));
                    }
                    if let Some(j) = target {
                        self.stores[store].saved.remove(j);
                    }
                }
            }
            Call::StateSize { which, null_size } => {
                let saved = &self.stores[store].saved;
                let target = which.filter(|_| !saved.is_empty()).map(|j| j % saved.len());
                let ptr = target.map_or(null_mut(), |j| saved[j].ptr);
                let mut size = 0usize;
                let p: *mut usize = if *null_size { null_mut() } else { &mut size };
                // SAFETY: NULL or valid pointers.
                let r = unsafe { (api.serialized_fmu_state_size)(c, ptr, p) };
                let valid = target.is_some() && !null_size;
                self.judge(i, Function::SerializedFmuStateSize, r, valid, &[Status::Ok])?;
            }
            Call::Serialize {
                which,
                size_delta,
                null_buffer,
            } => self.serialize(i, *which, *size_delta, *null_buffer)?,
            Call::DeSerialize {
                from,
                corruption,
                overwrite,
            } => self.de_serialize(i, *from, *corruption, *overwrite)?,
            Call::Unsupported(which) => {
                let mut out = [0.0f64; 1];
                // SAFETY: the arguments are valid for one element; the FMU refuses anyway.
                let (f, r) = unsafe {
                    match which {
                        0 => (
                            Function::GetDirectionalDerivative,
                            (api.get_directional_derivative)(
                                c,
                                &0,
                                1,
                                &0,
                                1,
                                &1.0,
                                out.as_mut_ptr(),
                            ),
                        ),
                        1 => (
                            Function::SetRealInputDerivatives,
                            (api.set_real_input_derivatives)(c, &1, 1, &1, &0.0),
                        ),
                        2 => (
                            Function::GetRealOutputDerivatives,
                            (api.get_real_output_derivatives)(c, &10, 1, &1, out.as_mut_ptr()),
                        ),
                        _ => (Function::CancelStep, (api.cancel_step)(c)),
                    }
                };
                self.judge(i, f, r, false, &[Status::Ok])?;
            }
            Call::DoStep(t_arg, h) => {
                let (now, stop) = (self.live[i].time, self.live[i].stop);
                let t = match t_arg {
                    TimeArg::Exact => now,
                    TimeArg::Off(d) => now + d * now.abs().max(1.0),
                    TimeArg::Nan => f64::NAN,
                };
                // SAFETY: scalars only.
                let r = unsafe { (api.do_step)(c, t, *h, 1) };
                let before_stop =
                    stop.is_none_or(|e| t + h <= e + TIME_TOLERANCE * e.abs().max(1.0));
                let valid =
                    matches!(t_arg, TimeArg::Exact) && h.is_finite() && *h > 0.0 && before_stop;
                match self.judge(
                    i,
                    Function::DoStep,
                    r,
                    valid,
                    &[Status::Ok, Status::Warning, Status::Discard, Status::Error],
                )? {
                    Status::Ok | Status::Warning => self.live[i].time = t + h,
                    Status::Discard => self.live[i].state = State::StepFailed,
                    _ => {}
                }
            }
            Call::Status {
                function,
                kind,
                null_value,
            } => self.status(i, *function, *kind, *null_value)?,
        }
        Ok(())
    }

    fn get(
        &mut self,
        i: usize,
        ty: Ty,
        vrs: &[VrArg],
        null_vr: bool,
        null_value: bool,
    ) -> Result<(), TestCaseError> {
        let k = self.live[i].raw.kind;
        let api = k.api();
        let c = self.live[i].raw.c;
        let state = self.live[i].state;
        let resolved: Vec<_> = vrs.iter().map(|&a| resolve(k, state, ty, a)).collect();
        let raw: Vec<Vr> = resolved.iter().map(|r| r.1).collect();
        let n = raw.len();
        let types_ok = resolved
            .iter()
            .all(|r| r.0.is_some_and(|(_, v)| var_ty(v) == ty));
        let nulls_ok = n == 0 || !(null_vr || null_value);
        let vr_p = if null_vr { null() } else { raw.as_ptr() };
        let mut reals = vec![f64::NAN; n];
        let mut ints: Vec<c_int> = vec![0; n];
        let mut strs: Vec<Str> = vec![null(); n];
        // SAFETY: every buffer is NULL or holds `n` elements.
        let (f, r) = unsafe {
            match ty {
                Ty::Real => {
                    let p = if null_value {
                        null_mut()
                    } else {
                        reals.as_mut_ptr()
                    };
                    (Function::GetReal, (api.get_real)(c, vr_p, n, p))
                }
                Ty::Integer | Ty::Boolean => {
                    let p = if null_value {
                        null_mut()
                    } else {
                        ints.as_mut_ptr()
                    };
                    if ty == Ty::Integer {
                        (Function::GetInteger, (api.get_integer)(c, vr_p, n, p))
                    } else {
                        (Function::GetBoolean, (api.get_boolean)(c, vr_p, n, p))
                    }
                }
                Ty::String => {
                    let p = if null_value {
                        null_mut()
                    } else {
                        strs.as_mut_ptr()
                    };
                    (Function::GetString, (api.get_string)(c, vr_p, n, p))
                }
            }
        };
        // In Initialization Mode a read may first compute the initial values, which fails
        // for parameters without a trim or design. In Error those may have failed already,
        // leaving values from parameters nothing was computed from (a k_n of −1e300 gave
        // My = inf): a value that is not finite is then an error, never a result.
        let model: &[Status] = if matches!(state, State::InitializationMode | State::Error) {
            &[Status::Ok, Status::Error]
        } else {
            &[Status::Ok]
        };
        let s = self.judge(i, f, r, types_ok && nulls_ok, model)?;
        if s == Status::Ok && ty == Ty::Real {
            if let Some((vr, x)) = raw.iter().zip(&reals).find(|(_, x)| !x.is_finite()) {
                return Err(fail(format!(
                    "{}: fmi2GetReal of vr {vr} in state {:?} gave {x}",
                    k.info().model_name,
                    self.live[i].state
                )));
            }
        }
        Ok(())
    }

    fn set(
        &mut self,
        i: usize,
        ty: Ty,
        pairs: &[(VrArg, ValArg)],
        null_vr: bool,
        null_value: bool,
    ) -> Result<(), TestCaseError> {
        let k = self.live[i].raw.kind;
        let api = k.api();
        let c = self.live[i].raw.c;
        let state = self.live[i].state;
        let mut valid = pairs.is_empty() || !(null_vr || null_value);
        // A refused value of a parameter is discarded (FMI 2.0 §2.2.3), of an input an error.
        let mut discarded = false;
        let mut clipped = false;
        let (mut raw, mut reals, mut ints) = (Vec::new(), Vec::new(), Vec::<c_int>::new());
        for &(a, val) in pairs {
            let (v, vr) = resolve(k, state, ty, a);
            let (x, in_range) = value_for(k, v, val);
            // An Integer gets the nearest i32 (NaN as 0), judged by the number passed; a
            // Boolean is any int.
            let m = x.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as c_int;
            let accepted = match ty {
                Ty::Real => in_range,
                Ty::Integer => value_for(k, v, ValArg::Int(m)).1,
                Ty::Boolean => true,
                Ty::String => false,
            };
            let parameter =
                v.is_some_and(|(_, v)| v.causality == fmi2_export::Causality::Parameter);
            valid &= (accepted || parameter)
                && v.is_some_and(|(_, v)| var_ty(v) == ty && rules::settable(v, state));
            discarded |= !accepted && parameter;
            clipped |= ty == Ty::Real && clips(v, x);
            raw.push(vr);
            reals.push(x);
            ints.push(if ty == Ty::Boolean {
                c_int::from(x != 0.0)
            } else {
                m
            });
        }
        let n = raw.len();
        let vr_p = if null_vr { null() } else { raw.as_ptr() };
        let strs: Vec<Str> = vec![c"x".as_ptr(); n];
        // SAFETY: every buffer is NULL or holds `n` elements.
        let (f, r) = unsafe {
            match ty {
                Ty::Real => {
                    let p = if null_value { null() } else { reals.as_ptr() };
                    (Function::SetReal, (api.set_real)(c, vr_p, n, p))
                }
                Ty::Integer => {
                    let p = if null_value { null() } else { ints.as_ptr() };
                    (Function::SetInteger, (api.set_integer)(c, vr_p, n, p))
                }
                Ty::Boolean => {
                    let p = if null_value { null() } else { ints.as_ptr() };
                    (Function::SetBoolean, (api.set_boolean)(c, vr_p, n, p))
                }
                Ty::String => {
                    let p = if null_value { null() } else { strs.as_ptr() };
                    (Function::SetString, (api.set_string)(c, vr_p, n, p))
                }
            }
        };
        let model: &[Status] = match (discarded, clipped) {
            (true, _) => &[Status::Discard],
            (false, true) => &[Status::Ok, Status::Warning],
            (false, false) => &[Status::Ok],
        };
        self.judge(i, f, r, valid, model)?;
        Ok(())
    }

    fn serialize(
        &mut self,
        i: usize,
        which: Option<usize>,
        delta: i8,
        null_buffer: bool,
    ) -> Result<(), TestCaseError> {
        let k = self.live[i].raw.kind;
        let api = k.api();
        let c = self.live[i].raw.c;
        let store = store_index(k);
        let saved = &self.stores[store].saved;
        let target = which.filter(|_| !saved.is_empty()).map(|j| j % saved.len());
        let ptr = target.map_or(null_mut(), |j| saved[j].ptr);
        let mut size = 0usize;
        // SAFETY: NULL or a live snapshot; `size` lives for the call.
        let r = unsafe { (api.serialized_fmu_state_size)(c, ptr, &mut size) };
        if self.judge(
            i,
            Function::SerializedFmuStateSize,
            r,
            target.is_some(),
            &[Status::Ok],
        )? != Status::Ok
        {
            return Ok(());
        }
        let asked = size.saturating_add_signed(isize::from(delta));
        let mut buf = vec![0u8; asked];
        let p = if null_buffer {
            null_mut()
        } else {
            buf.as_mut_ptr()
        };
        // SAFETY: `p` is NULL or holds `asked` bytes.
        let r = unsafe { (api.serialize_fmu_state)(c, ptr, p, asked) };
        // A larger buffer is fine: the state fills its start.
        let valid = asked >= size && !(null_buffer && asked > 0);
        if self.judge(i, Function::SerializeFmuState, r, valid, &[Status::Ok])? == Status::Ok {
            let clock = self.stores[store].saved[target.unwrap()].clock;
            buf.truncate(size);
            self.stores[store].bytes.push(Bytes { bytes: buf, clock });
        }
        Ok(())
    }

    fn de_serialize(
        &mut self,
        i: usize,
        from: usize,
        corruption: Corruption,
        overwrite: Option<usize>,
    ) -> Result<(), TestCaseError> {
        let k = self.live[i].raw.kind;
        let api = k.api();
        let c = self.live[i].raw.c;
        let store = store_index(k);
        let source = match corruption {
            Corruption::OtherModel => &self.stores[1 - store].bytes,
            _ => &self.stores[store].bytes,
        };
        let Some(src) = (!source.is_empty()).then(|| &source[from % source.len()]) else {
            return Ok(());
        };
        let clock = src.clock;
        let mut bytes = src.bytes.clone();
        match corruption {
            Corruption::Truncate(n) => bytes.truncate(n % bytes.len()),
            Corruption::Flip(j, mask) => {
                let j = j % bytes.len();
                bytes[j] ^= mask;
            }
            Corruption::Empty => bytes.clear(),
            Corruption::None | Corruption::OtherModel => {}
        }
        let saved = &self.stores[store].saved;
        let target = overwrite
            .filter(|_| !saved.is_empty())
            .map(|j| j % saved.len());
        let mut ptr = target.map_or(null_mut(), |j| saved[j].ptr);
        // SAFETY: `bytes` is valid for its length; the slot holds NULL or a live snapshot.
        let r = unsafe { (api.de_serialize_fmu_state)(c, bytes.as_ptr(), bytes.len(), &mut ptr) };
        let valid = matches!(corruption, Corruption::None);
        if self.judge(i, Function::DeSerializeFmuState, r, valid, &[Status::Ok])? == Status::Ok {
            let saved = &mut self.stores[store].saved;
            match target {
                Some(j) if saved[j].ptr == ptr => (saved[j].clock, saved[j].owner) = (clock, c),
                Some(_) => return Err(fail("overwriting a snapshot moved it".into())),
                None => saved.push(Saved {
                    ptr,
                    clock,
                    owner: c,
                }),
            }
        }
        Ok(())
    }

    fn status(
        &mut self,
        i: usize,
        function: u8,
        kind: c_int,
        null_value: bool,
    ) -> Result<(), TestCaseError> {
        const LAST_SUCCESSFUL_TIME: c_int = 2;
        const TERMINATED: c_int = 3;
        let api = self.live[i].raw.kind.api();
        let c = self.live[i].raw.c;
        let mut real = f64::NAN;
        let mut int: c_int = -1;
        let mut text: Str = null();
        // SAFETY: each out pointer is NULL or valid for one element.
        let (f, r, answers) = unsafe {
            match function {
                0 => (
                    Function::GetStatus,
                    (api.get_status)(c, kind, if null_value { null_mut() } else { &mut int }),
                    false,
                ),
                1 => (
                    Function::GetRealStatus,
                    (api.get_real_status)(c, kind, if null_value { null_mut() } else { &mut real }),
                    kind == LAST_SUCCESSFUL_TIME,
                ),
                2 => (
                    Function::GetIntegerStatus,
                    (api.get_integer_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut int },
                    ),
                    false,
                ),
                3 => (
                    Function::GetBooleanStatus,
                    (api.get_boolean_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut int },
                    ),
                    kind == TERMINATED,
                ),
                _ => (
                    Function::GetStringStatus,
                    (api.get_string_status)(
                        c,
                        kind,
                        if null_value { null_mut() } else { &mut text },
                    ),
                    false,
                ),
            }
        };
        let time = self.live[i].time;
        // A kind without an answer is fmi2Discard (FMI 2.0 §4.2.3), which changes no state.
        let expected = if answers { Status::Ok } else { Status::Discard };
        if self.judge(i, f, r, !null_value, &[expected])? == Status::Ok {
            // StepFailed is reached only by a discarded step, and every step these FMUs
            // discard ends the simulation (or by restoring a snapshot of that state).
            let ended = self.live[i].state == State::StepFailed;
            let right = match f {
                Function::GetRealStatus => real.to_bits() == time.to_bits(),
                _ => int == i32::from(ended),
            };
            if !right {
                return Err(fail(format!(
                    "{} answered {real} / {int}, time is {time}",
                    f.c_name()
                )));
            }
        }
        Ok(())
    }

    /// Frees every snapshot through an instance of its FMU, then every instance.
    fn finish(&mut self) -> Result<(), TestCaseError> {
        for k in Kind::BOTH {
            let saved = std::mem::take(&mut self.stores[store_index(k)].saved);
            if saved.is_empty() {
                continue;
            }
            let freer = Raw::new(k, "freer").ok_or_else(|| fail("instantiate failed".into()))?;
            for mut s in saved {
                // SAFETY: a live snapshot of this FMU, freed once.
                let r = unsafe { (k.api().free_fmu_state)(freer.c, &mut s.ptr) };
                self.calls += 1;
                if r != 0 {
                    return Err(fail(format!(
                        "freeing a snapshot returned {r}: {:?}",
                        freer.sink.take()
                    )));
                }
            }
        }
        self.calls += self.live.len();
        self.live.clear();
        Ok(())
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "10⁵ FMI calls: use --release")]
fn random_call_sequences_follow_the_state_table() {
    let target = env_number("GHV_FUZZ_CALLS", 100_000);
    let seed = env_number("GHV_FUZZ_SEED", 0x6876_2d66_6d69);
    let calls = Cell::new(0usize);
    let statuses = Cell::new([0usize; 5]);
    let covered = RefCell::new(HashSet::new());
    // Small rounds (a sequence makes a few hundred calls), so the total ends near the target.
    let cases = target.div_ceil(4 * SEQUENCE as u64) as u32;
    // Rounds of `cases` sequences, each from its own seed, until the target is reached.
    for round in 0.. {
        if calls.get() as u64 >= target {
            break;
        }
        let config = Config {
            cases,
            failure_persistence: None,
            max_shrink_iters: 2_000,
            ..Config::default()
        };
        let mut seed_bytes = [0u8; 32];
        seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
        seed_bytes[8..16].copy_from_slice(&(round as u64).to_le_bytes());
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes);
        let mut runner = TestRunner::new_with_rng(config, rng);
        let result = runner.run(&prop::collection::vec(op(), SEQUENCE), |ops| {
            let mut run = Run::new();
            let outcome = ops.iter().try_for_each(|op| run.run(op));
            let finished = run.finish();
            calls.set(calls.get() + run.calls);
            let mut sum = statuses.get();
            sum.iter_mut().zip(run.statuses).for_each(|(a, b)| *a += b);
            statuses.set(sum);
            covered.borrow_mut().extend(run.covered);
            outcome.and(finished)
        });
        if let Err(e) = result {
            panic!("round {round} (seed {seed:#x}): {e}");
        }
    }
    let [ok, warning, discard, error, _] = statuses.get();
    eprintln!(
        "{} calls in sequences of {SEQUENCE} operations (seed {seed:#x}); on instances: {ok} OK, {warning} Warning, {discard} Discard, {error} Error",
        calls.get()
    );
    assert!(
        calls.get() as u64 >= target,
        "only {} calls made",
        calls.get()
    );
    eprintln!(
        "(function, state) pairs met: {} (every_function_in_every_state covers all)",
        covered.into_inner().len()
    );
}

/// One call of every function with an instance (valid arguments where there are any).
fn probes() -> Vec<Call> {
    let get = |ty| Call::Get {
        ty,
        vrs: vec![VrArg::Typed(0)],
        null_vr: false,
        null_value: false,
    };
    let set = |ty| Call::Set {
        ty,
        pairs: vec![(VrArg::Settable(0), ValArg::Plausible(1.0))],
        null_vr: false,
        null_value: false,
    };
    let mut calls = vec![
        Call::DebugLogging(true, Cats::None),
        Call::Setup(0.0, None),
        Call::Enter,
        Call::Exit,
        Call::Terminate,
        Call::Reset,
        Call::GetState {
            overwrite: None,
            null_slot: false,
        },
        Call::SetState(Some(0)),
        Call::FreeState {
            which: Some(0),
            null_slot: false,
        },
        Call::StateSize {
            which: Some(0),
            null_size: false,
        },
        Call::Serialize {
            which: Some(0),
            size_delta: 0,
            null_buffer: false,
        },
        Call::DeSerialize {
            from: 0,
            corruption: Corruption::None,
            overwrite: None,
        },
        Call::DoStep(TimeArg::Exact, 0.01),
    ];
    for ty in [Ty::Real, Ty::Integer, Ty::Boolean, Ty::String] {
        calls.push(get(ty));
        calls.push(set(ty));
    }
    calls.extend((0..4).map(Call::Unsupported));
    calls.extend((0..5).map(|function| Call::Status {
        function,
        kind: if function == 1 { 2 } else { 3 },
        null_value: false,
    }));
    calls
}

impl Run {
    fn new() -> Run {
        Run {
            live: Vec::new(),
            stores: [Store::default(), Store::default()],
            calls: 0,
            statuses: [0; 5],
            covered: HashSet::new(),
        }
    }

    /// Drives the newest instance from Instantiated into `target` through legal calls;
    /// false if the model cannot get there (only the plant ever discards a step).
    fn drive_to(&mut self, target: State) -> Result<bool, TestCaseError> {
        let i = self.live.len() - 1;
        let path: &[Call] = match target {
            State::Instantiated => &[],
            State::InitializationMode => &[Call::SetupAndEnter],
            State::StepComplete => &[Call::Boot],
            State::Terminated => &[Call::Boot, Call::Terminate],
            State::Error => &[Call::Boot, Call::Unsupported(3)],
            // Full throttle and elevon, then steps (odd n: Progress stops at a discard).
            State::StepFailed => &[Call::Boot, Call::Dive(true), Call::Progress(999)],
            State::Fatal => return Ok(false),
        };
        for c in path {
            self.call(i, c)?;
        }
        Ok(self.live[i].state == target)
    }
}

#[test]
fn every_function_in_every_state_follows_the_table() {
    let mut run = Run::new();
    let mut reached = HashSet::new();
    for k in Kind::BOTH {
        for &target in &State::ALL {
            for probe in probes() {
                let make = Op::Instantiate {
                    kind: k,
                    name: Name::Valid,
                    right_guid: Some(true),
                    fmu_type: 1,
                    callbacks: true,
                    logging_on: true,
                };
                run.run(&make).unwrap();
                // A snapshot and its bytes for the FMU-state probes.
                let i = run.live.len() - 1;
                if run.drive_to(target).unwrap() {
                    reached.insert((k.info().model_name, target as usize));
                    let keep = run.live[i].state;
                    run.call(
                        i,
                        &Call::GetState {
                            overwrite: None,
                            null_slot: false,
                        },
                    )
                    .unwrap();
                    run.call(
                        i,
                        &Call::Serialize {
                            which: Some(0),
                            size_delta: 0,
                            null_buffer: false,
                        },
                    )
                    .unwrap();
                    assert_eq!(run.live[i].state, keep);
                    run.call(i, &probe)
                        .unwrap_or_else(|e| panic!("{k:?} in {target:?}: {e}"));
                }
                run.finish().unwrap();
            }
        }
    }
    // Fatal needs a panic, which neither model has; the plant alone ever discards a step.
    assert_eq!(reached.len(), 2 * (State::ALL.len() - 1) - 1, "{reached:?}");
    let functions: HashSet<&str> = run.covered.iter().map(|(f, _)| *f).collect();
    assert_eq!(functions.len(), 30, "{functions:?}");
}

/// FMI 2.0 §4.2.4 through the shared libraries: in Initialization Mode the initial unknowns are
/// functions of what was set so far, and the exit keeps them.
#[test]
fn initialization_mode_reads_follow_what_was_set() {
    let k = Kind::Plant;
    let mut p = Raw::new(k, "plant").unwrap();
    let api = k.api();
    let (v, h, trim) = (k.vr("V"), k.vr("h"), k.vr("trim_throttle"));
    assert_eq!(p.set_reals(&[k.vr("V0")], &[3100.0]), Some(Status::Ok));
    p.enter_initialization();
    let (s, read) = p.get_reals(&[v, trim, k.vr("throttle")]);
    assert_eq!(s, Some(Status::Ok));
    assert_eq!(read[0], 3100.0);
    let default = k.starts();
    let at = |vr| k.info().variables.iter().position(|v| v.vr == vr).unwrap();
    assert_eq!(
        Value::Real(read[2]),
        default[at(k.vr("throttle"))],
        "the unset throttle keeps its start value"
    );
    assert_ne!(read[1], read[2], "the new trim is another");
    assert_eq!(p.set_reals(&[k.vr("h0")], &[31_000.0]), Some(Status::Ok));
    let (_, moved) = p.get_reals(&[h, trim]);
    assert_eq!(moved[0], 31_000.0);
    assert_ne!(moved[1], read[1]);
    // SAFETY: live component.
    assert_eq!(unsafe { (api.exit_initialization_mode)(p.c) }, 0);
    assert_eq!(p.get_reals(&[h, trim]).1, moved);
    assert_eq!(p.sink.take(), []);

    let k = Kind::Controller;
    let mut c = Raw::new(k, "controller").unwrap();
    c.enter_initialization();
    let kappa = c.get_reals(&[k.vr("kappa_X"), k.vr("eq25_bound")]).1;
    assert!(kappa[0] > 1.0 && kappa[1] > 0.0, "{kappa:?}");
    assert_eq!(c.set_integer(k.vr("method"), 3), Some(Status::Ok));
    let m2b = c.get_reals(&[k.vr("kappa_X")]).1[0];
    assert!(m2b > kappa[0], "M2b's κ₂ {m2b} is above M1's {}", kappa[0]);
    assert_eq!(c.sink.take(), []);
}

/// FMI 2.0 §2.1.6 on both FMUs: an accumulating master reaches stopTime, the step after it is
/// an error. The state at the end, a rounding past stopTime (three steps of 0.1 s end at
/// 0.30000000000000004 s), serializes and deserializes like any other.
#[test]
fn both_fmus_refuse_to_compute_past_stop_time() {
    for k in Kind::BOTH {
        let mut f = Raw::new(k, "stop").unwrap();
        let api = k.api();
        // SAFETY: live component; scalars only.
        unsafe {
            assert_eq!((api.setup_experiment)(f.c, 0, 0.0, 0.0, 1, 0.3), 0);
            assert_eq!((api.enter_initialization_mode)(f.c), 0);
            assert_eq!((api.exit_initialization_mode)(f.c), 0);
        }
        let mut t = 0.0;
        for _ in 0..3 {
            assert_eq!(f.do_step(t, 0.1), Some(Status::Ok), "{k:?} at {t}");
            t += 0.1;
        }
        assert!(t > 0.3);
        let end = f.get_fmu_state();
        let bytes = f.serialize_fmu_state(end);
        // SAFETY: live component; `bytes` holds its length; a valid out-pointer.
        unsafe {
            let mut back = null_mut();
            let s = (api.de_serialize_fmu_state)(f.c, bytes.as_ptr(), bytes.len(), &mut back);
            assert_eq!(status(s), Some(Status::Ok), "{k:?}: {:?}", f.sink.take());
            assert_eq!((api.set_fmu_state)(f.c, back), 0);
            for mut state in [end, back] {
                assert_eq!((api.free_fmu_state)(f.c, &mut state), 0);
            }
        }
        assert_eq!(f.sink.take(), []);
        assert_eq!(f.do_step(t, 0.1), Some(Status::Error), "{k:?}");
        let lines = f.sink.take();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].message.contains("past stopTime 0.3 s"),
            "{lines:?}"
        );
    }
}

/// FMI 2.0 §2.2.7's `min` and `max` are inclusive: through the shared libraries, every
/// settable Real accepts its declared bounds as the packed model descriptions write them (a
/// sweep over [min, max] takes both ends) and refuses the next number beyond each, and a bound
/// its table excludes (a mass is positive, 0 < α < 2) is declared inside the range, so the
/// excluded value is outside it, and refused: so is a subnormal above an excluded 0, which
/// the declared smallest normal number keeps out (it once passed, and `c_id = 5e-324` made
/// the controller's outputs NaN).
#[test]
fn declared_bounds_are_accepted_and_excluded_ones_lie_outside_them() {
    use ghv_harness::model_description::{Causality, ModelDescription};
    let mut excluded = 0;
    for (k, xml) in [
        (Kind::Plant, ghv_harness::pack::PLANT.xml),
        (Kind::Controller, ghv_harness::pack::CONTROLLER.xml),
    ] {
        let md = ModelDescription::parse(xml).unwrap();
        for v in &md.variables {
            let input = v.causality == Causality::Input;
            let settable = input || v.causality == Causality::Parameter;
            if !settable || v.ty != ghv_harness::model_description::VarType::Real {
                continue;
            }
            // Parameters before initialisation, inputs in Initialization Mode (FMI 2.0 §4.2.4).
            let fresh = |name| {
                let mut f = Raw::new(k, name).unwrap();
                if input {
                    f.enter_initialization();
                }
                f
            };
            let row = k
                .info()
                .variables
                .iter()
                .find(|r| r.name == v.name)
                .unwrap();
            let ends = [
                (
                    &v.min,
                    row.min,
                    row.open.0,
                    f64::next_down as fn(f64) -> f64,
                ),
                (&v.max, row.max, row.open.1, f64::next_up),
            ];
            // A parameter's value is discarded (FMI 2.0 §2.2.3), an input's an error.
            let refusal = if input {
                Status::Error
            } else {
                Status::Discard
            };
            for (declared, bound, open, beyond) in ends {
                let Some(declared) = declared else { continue };
                let declared: f64 = declared.parse().unwrap();
                let mut f = fresh("bounds");
                let vr = [v.value_reference];
                let at = f.set_reals(&vr, &[declared]);
                assert_eq!(
                    at,
                    Some(Status::Ok),
                    "{} = {declared}: {:?}",
                    v.name,
                    f.sink.take()
                );
                // Saturating inputs clip what is beyond their range instead of refusing it.
                if !row.saturates {
                    let outside = beyond(declared);
                    let mut f = fresh("outside");
                    assert_eq!(
                        f.set_reals(&vr, &[outside]),
                        Some(refusal),
                        "{} = {outside:e}",
                        v.name
                    );
                    let lines = f.sink.take();
                    assert_eq!(lines.len(), 1, "{}: one line says why", v.name);
                    if bound == Some(0.0) && open {
                        assert!(lines[0].message.contains("subnormal"), "{:?}", lines[0]);
                    }
                }
                let bound = bound.unwrap();
                if open {
                    excluded += 1;
                    assert_ne!(declared, bound, "{}", v.name);
                    let mut f = fresh("excluded");
                    assert_eq!(f.set_reals(&vr, &[bound]), Some(refusal), "{}", v.name);
                    assert_eq!(f.sink.take().len(), 1, "{}: one line says why", v.name);
                } else {
                    assert_eq!(declared, bound, "{}", v.name);
                }
            }
        }
    }
    // The plant's masses, lengths and condition, the controller's gains and envelope.
    assert!(excluded > 30, "{excluded} excluded bounds");
}

/// Errors reach the logger whatever `fmi2SetDebugLogging` switched off.
#[test]
fn both_fmus_log_errors_with_debug_logging_off() {
    for k in Kind::BOTH {
        for categories in [&[][..], &[c"logStatusWarning".as_ptr()][..]] {
            let f = Raw::new(k, "quiet").unwrap();
            let on = c_int::from(!categories.is_empty());
            // SAFETY: `categories` holds its length of valid strings.
            let r = unsafe {
                (k.api().set_debug_logging)(f.c, on, categories.len(), categories.as_ptr())
            };
            assert_eq!(r, 0);
            let (s, _) = f.get_reals(&[k.vr("V")]);
            assert_eq!(s, Some(Status::Error), "a read in Instantiated is illegal");
            let lines = f.sink.take();
            assert_eq!(lines.len(), 1, "{k:?}: {lines:?}");
            assert_eq!(lines[0].category, "logStatusError");
        }
    }
}

/// `fmi2GetFMUstate` of `f`, required to succeed.
/// Each FMU's library hands out FMU state handles of its own: the plant's state is not taken
/// for one of the controller's (counted from 0 in each library, the first of each were the
/// same number), and refusing it frees nothing of either.
#[test]
fn a_state_of_the_other_fmu_is_refused_and_frees_nothing() {
    let [plant, controller] = Kind::BOTH.map(|k| {
        let mut f = Raw::new(k, "own states").unwrap();
        f.initialise(|_| {});
        f
    });
    let (mut ps, cs) = (plant.get_fmu_state(), controller.get_fmu_state());
    assert_ne!(ps, cs);
    let api = controller.api();
    let plant_state = ps;
    // SAFETY: live component; the state is passed as a value, and `ps` is a valid slot.
    let (set, free) = unsafe {
        (
            (api.set_fmu_state)(controller.c, ps),
            (api.free_fmu_state)(controller.c, &mut ps),
        )
    };
    assert_eq!(status(set), Some(Status::Error));
    assert_eq!(status(free), Some(Status::Error));
    assert_eq!(ps, plant_state, "the slot is left as it was");
    let lines = controller.sink.take();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(
        lines
            .iter()
            .all(|l| l.message.contains("is not a state this FMU made")),
        "{lines:?}"
    );
    // Both states live on: each serializes in its own FMU and is freed there.
    for (f, mut state) in [(&plant, ps), (&controller, cs)] {
        let mut size = 0;
        // SAFETY: live component and state; valid out-pointers.
        unsafe {
            let s = (f.api().serialized_fmu_state_size)(f.c, state, &mut size);
            assert_eq!(status(s), Some(Status::Ok), "{:?}", f.sink.take());
            assert!(size > 0);
            assert_eq!((f.api().free_fmu_state)(f.c, &mut state), 0);
        }
        assert!(state.is_null());
    }
}

/// `fmi2FreeInstance` frees the states its instance made and did not free (FMI 2.0 §2.1.5),
/// so a master that leaves them to it leaks nothing; until then another instance may use
/// them, after that none can.
#[test]
fn freeing_an_instance_frees_the_states_it_made() {
    for k in Kind::BOTH {
        let mut maker = Raw::new(k, "maker").unwrap();
        maker.initialise(|_| {});
        let mut user = Raw::new(k, "user").unwrap();
        user.initialise(|_| {});
        let (left, freed_by_hand) = (maker.get_fmu_state(), maker.get_fmu_state());
        let mut kept = user.get_fmu_state();
        let api = k.api();
        // SAFETY: live components and states.
        unsafe {
            assert_eq!((api.set_fmu_state)(user.c, left), 0, "{k:?}");
            let mut slot = freed_by_hand;
            assert_eq!((api.free_fmu_state)(maker.c, &mut slot), 0);
        }
        drop(maker);
        // SAFETY: live component; `left` is only compared by the FMU, never followed.
        let s = unsafe { (api.set_fmu_state)(user.c, left) };
        assert_eq!(status(s), Some(Status::Error), "{k:?}");
        let lines = user.sink.take();
        assert!(
            lines.iter().any(|l| l.message.contains("or it was freed")),
            "{lines:?}"
        );
        // The user's own state outlived the maker.
        // SAFETY: live component and state.
        unsafe {
            assert_eq!((api.reset)(user.c), 0);
            assert_eq!((api.set_fmu_state)(user.c, kept), 0, "{k:?}");
            assert_eq!((api.free_fmu_state)(user.c, &mut kept), 0);
        }
    }
}

/// A serialized state whose envelope holds but whose content no saved state can have, sealed
/// afresh as anyone can, is refused: a NaN time would pass every time check after, a NaN
/// parameter or an input beyond its range would be flown (the model's own `set` skips the
/// checks `fmi2SetReal` makes).
#[test]
fn a_forged_serialized_state_is_refused() {
    use fmi2_export::slave::Slave;
    use fmi2_export::{Model, Value};
    let k = Kind::Plant;
    type Forge = fn(&mut Slave<ghv_plant::fmu::Plant>);
    let forgeries: [(&str, Forge); 4] = [
        ("serialized FMU state has time NaN", |s| s.time = f64::NAN),
        (
            "serialized FMU state: V0 = NaN is no value it can hold",
            |s| {
                s.model
                    .set(Kind::Plant.vr("V0"), Value::Real(f64::NAN))
                    .unwrap()
            },
        ),
        (
            "serialized FMU state: throttle = 2 is no value it can hold",
            |s| {
                s.model
                    .set(Kind::Plant.vr("throttle"), Value::Real(2.0))
                    .unwrap()
            },
        ),
        (
            "serialized FMU state: max_step = 0 is no value it can hold",
            |s| {
                s.model
                    .set(Kind::Plant.vr("max_step"), Value::Real(0.0))
                    .unwrap()
            },
        ),
    ];
    for (why, forge) in forgeries {
        let mut forged = Slave::<ghv_plant::fmu::Plant>::new().unwrap();
        forged.state = State::StepComplete;
        forge(&mut forged);
        let bytes = fmi2_export::envelope::seal(k.guid(), &forged).unwrap();
        let f = Raw::new(k, "forged").unwrap();
        let mut state = null_mut();
        // SAFETY: live component; `bytes` holds its length; `state` is a NULL slot.
        let s = unsafe {
            (f.api().de_serialize_fmu_state)(f.c, bytes.as_ptr(), bytes.len(), &mut state)
        };
        assert_eq!(status(s), Some(Status::Error), "{why}");
        assert!(state.is_null());
        let lines = f.sink.take();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(lines[0].message.contains(why), "{lines:?}");
    }
    // The same state unforged is restored.
    let mut saved = Slave::<ghv_plant::fmu::Plant>::new().unwrap();
    saved.state = State::StepComplete;
    let bytes = fmi2_export::envelope::seal(k.guid(), &saved).unwrap();
    let f = Raw::new(k, "saved").unwrap();
    let mut state = null_mut();
    // SAFETY: as above.
    let s =
        unsafe { (f.api().de_serialize_fmu_state)(f.c, bytes.as_ptr(), bytes.len(), &mut state) };
    assert_eq!(status(s), Some(Status::Ok), "{:?}", f.sink.take());
    // SAFETY: live component and the state it has just made.
    unsafe { assert_eq!((f.api().free_fmu_state)(f.c, &mut state), 0) };
}

/// The controller's hidden state is checked too: a warm-start X of the wrong size, which no
/// variable shows, is refused.
#[test]
fn a_forged_controller_state_with_a_misshapen_warm_start_is_refused() {
    use fmi2_export::slave::Slave;
    use ghv_controller::fmu::Controller;
    let k = Kind::Controller;
    let mut running = Slave::<Controller>::new().unwrap();
    assert_eq!(running.enter_initialization().status, Status::Ok);
    assert_eq!(running.exit_initialization().status, Status::Ok);
    let deserialize = |bytes: &[u8]| {
        let f = Raw::new(k, "forged").unwrap();
        let mut state = null_mut();
        // SAFETY: live component; `bytes` holds its length; `state` is a NULL slot.
        let s = unsafe {
            (f.api().de_serialize_fmu_state)(f.c, bytes.as_ptr(), bytes.len(), &mut state)
        };
        if !state.is_null() {
            // SAFETY: live component and the state it has just made.
            unsafe { assert_eq!((f.api().free_fmu_state)(f.c, &mut state), 0) };
        }
        (status(s), f.sink.take())
    };
    let sealed = |slave: &Slave<Controller>| fmi2_export::envelope::seal(k.guid(), slave).unwrap();
    assert_eq!(deserialize(&sealed(&running)), (Some(Status::Ok), vec![]));
    // Through JSON, the one way to reach the private matrix from here.
    let mut json = serde_json::to_value(&running).unwrap();
    json["model"]["running"]["in_use"]["x"] =
        serde_json::to_value(nalgebra::DMatrix::<f64>::zeros(3, 27)).unwrap();
    let forged: Slave<Controller> = serde_json::from_value(json).unwrap();
    let (s, lines) = deserialize(&sealed(&forged));
    assert_eq!(s, Some(Status::Error));
    assert!(
        lines.len() == 1
            && lines[0]
                .message
                .contains("has a 3×27 X (9×9 and finite expected)"),
        "{lines:?}"
    );
}

/// In Initialization Mode a read of parameters only is what was set and computes nothing, so a
/// master that reads each parameter back as it sets it gets through a combination that has no
/// trim on the way (V0 changed before h0); a read of an output there fails, naming the trim.
#[test]
fn reading_parameters_back_in_initialization_mode_does_not_trim() {
    let k = Kind::Plant;
    let mut p = Raw::new(k, "read back").unwrap();
    let api = k.api();
    let (v0, h0, v) = (k.vr("V0"), k.vr("h0"), k.vr("V"));
    p.enter_initialization();
    assert_eq!(
        p.set_reals(&[v0, h0], &[4000.0, 40_000.0]),
        Some(Status::Ok)
    );
    assert_eq!(p.get_reals(&[v]), (Some(Status::Ok), vec![4000.0]));
    // 2000 m/s at 40 km is no condition the vehicle trims at, on the way to (2000, 35 000).
    assert_eq!(p.set_reals(&[v0], &[2000.0]), Some(Status::Ok));
    assert_eq!(
        p.get_reals(&[v0, h0]),
        (Some(Status::Ok), vec![2000.0, 40_000.0])
    );
    assert_eq!(p.sink.take(), []);
    let probe = Raw::new(k, "probe").map(|mut q| {
        q.enter_initialization();
        assert_eq!(
            q.set_reals(&[v0, h0], &[2000.0, 40_000.0]),
            Some(Status::Ok)
        );
        let (s, _) = q.get_reals(&[v]);
        (s, q.sink.take())
    });
    let (s, lines) = probe.unwrap();
    assert_eq!(
        s,
        Some(Status::Error),
        "an output of that combination needs its trim"
    );
    assert!(lines[0].message.contains("trim"), "{lines:?}");
    assert_eq!(p.set_reals(&[h0], &[35_000.0]), Some(Status::Ok));
    // Mach 6.7 trims, outside the calibrated Mach 9 to 11.5: a warning, and the flight goes on.
    // SAFETY: live component.
    let s = unsafe { (api.exit_initialization_mode)(p.c) };
    assert_eq!(status(s), Some(Status::Warning));
    let lines = p.sink.take();
    assert!(lines[0].message.contains("starts outside"), "{lines:?}");
    assert_eq!(p.get_reals(&[v]), (Some(Status::Ok), vec![2000.0]));
}
