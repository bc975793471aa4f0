//! Calls that overlap a running call on the same instance: made by the master's logger from
//! inside the call, or by another thread while it runs. FMI 2.0 forbids them; the export layer
//! refuses them with `fmi2Error` and a log line instead of letting them reach an instance that
//! the running call holds.

mod common;
#[path = "common/lag.rs"]
mod lag;

use std::ffi::{c_void, CString};
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::Mutex;
use std::time::Duration;

use common::*;
use lag::{Lag, U, Y, Y_WARN};

fmi2_export::export_fmu!(lag::Lag);

/// What the overlap refusal says.
const REFUSAL: &str = "another call on this instance is still running";

/// What the logger does on the first line it sees after being armed, from inside the call
/// that logged it.
#[derive(Clone, Copy)]
enum Reentry {
    GetReal,
    DoStep,
    SetDebugLogging,
    FreeInstance,
}

/// The logger's environment: the component it calls back into, and what it saw.
#[derive(Default)]
struct Env {
    c: AtomicPtr<c_void>,
    armed: AtomicBool,
    /// Re-enter on every line, not just the first after arming.
    always: AtomicBool,
    /// How many times the logger makes its call on a line it re-enters on (0: once).
    times: AtomicUsize,
    /// The status of each call the logger made, in order.
    statuses: Mutex<Vec<fmi2Status>>,
    reentry: Mutex<Option<Reentry>>,
    /// Status and message of every line, in order.
    lines: Mutex<Vec<(fmi2Status, String)>>,
    /// Set by a logger on another thread: the line it waits on before the test's thread may go.
    handshake: Mutex<Option<(mpsc::Sender<()>, mpsc::Receiver<()>)>>,
}

unsafe extern "C" fn reenter(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    _category: fmi2String,
    message: fmi2String,
) {
    let env = unsafe { &*(env as *const Env) };
    env.lines.lock().unwrap().push((status, owned(message)));
    if !(env.always.load(Ordering::SeqCst) || env.armed.swap(false, Ordering::SeqCst)) {
        return;
    }
    if let Some((ready, done)) = env.handshake.lock().unwrap().take() {
        // Hold this call open until the other thread has made its own.
        let _ = ready.send(());
        let _ = done.recv_timeout(Duration::from_secs(30));
        return;
    }
    let c = env.c.load(Ordering::SeqCst);
    let reentry = *env.reentry.lock().unwrap();
    for _ in 0..env.times.load(Ordering::SeqCst).max(1) {
        let Some(status) = (unsafe { reenter_once(env, c, reentry) }) else {
            return;
        };
        env.statuses.lock().unwrap().push(status);
    }
}

/// The logger's call `reentry` into `c`, and its status (`None`: no call to make).
unsafe fn reenter_once(
    env: &Env,
    c: fmi2Component,
    reentry: Option<Reentry>,
) -> Option<fmi2Status> {
    let status = unsafe {
        match reentry {
            Some(Reentry::GetReal) => {
                let mut y = f64::NAN;
                fmi2GetReal(c, &Y, 1, &mut y)
            }
            Some(Reentry::DoStep) => fmi2DoStep(c, 0.0, 0.1, 0),
            Some(Reentry::SetDebugLogging) => fmi2SetDebugLogging(c, 0, 0, ptr::null()),
            Some(Reentry::FreeInstance) => {
                fmi2FreeInstance(c);
                // No status to return: the refusal is its line.
                let lines = env.lines.lock().unwrap();
                match lines.last() {
                    Some((ERROR, m)) if m.contains("not freed") => ERROR,
                    _ => OK,
                }
            }
            None => return None,
        }
    };
    Some(status)
}

/// An initialised lag instance whose logger is `reenter` on `env`.
fn instance(env: &Env) -> fmi2Component {
    let functions = fmi2CallbackFunctions {
        logger: Some(variadic(reenter)),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env as *const Env as *mut c_void,
    };
    let c = instantiate(
        &functions,
        fmi2_export::description::guid::<Lag>().unwrap(),
        true,
    );
    assert!(!c.is_null());
    env.c.store(c, Ordering::SeqCst);
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    env.lines.lock().unwrap().clear();
    c
}

fn get_y(c: fmi2Component) -> (fmi2Status, f64) {
    let mut y = f64::NAN;
    let s = unsafe { fmi2GetReal(c, &Y, 1, &mut y) };
    (s, y)
}

/// A call that logs a warning and leaves the instance as it was.
fn warn(c: fmi2Component) -> fmi2Status {
    let unknown = CString::new("logEvents").unwrap();
    let categories = [unknown.as_ptr()];
    unsafe { fmi2SetDebugLogging(c, 1, 1, categories.as_ptr()) }
}

/// The lines since the last look.
fn take(env: &Env) -> Vec<(fmi2Status, String)> {
    std::mem::take(&mut *env.lines.lock().unwrap())
}

/// `reentry` made from the logger inside a warning call: refused with one error line, the
/// outer call's own line and status as without it, the instance usable after: stepped until
/// it warns, at the time returned.
fn refused_inside(reentry: Reentry) -> (Box<Env>, fmi2Component, f64) {
    // Boxed: the instance keeps its address as its environment.
    let env = Box::<Env>::default();
    let c = instance(&env);
    let before = get_y(c);
    assert_eq!(before.0, OK);
    *env.reentry.lock().unwrap() = Some(reentry);
    env.armed.store(true, Ordering::SeqCst);
    assert_eq!(warn(c), WARNING);
    assert_eq!(*env.statuses.lock().unwrap(), [ERROR]);
    let lines = take(&env);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!(lines[0].0, WARNING, "{lines:?}");
    assert!(lines[0].1.contains("logEvents"), "{lines:?}");
    assert_eq!(lines[1].0, ERROR, "{lines:?}");
    assert!(lines[1].1.contains(REFUSAL), "{lines:?}");
    // Unchanged and usable: the same output, then a step and a warning of its own.
    assert_eq!(get_y(c), before);
    unsafe {
        assert_eq!(fmi2SetReal(c, &U, 1, &(2.0 * Y_WARN)), OK);
    }
    let mut t = 0.0;
    loop {
        let status = unsafe { fmi2DoStep(c, t, 1.0, 0) };
        t += 1.0;
        if status == WARNING {
            break;
        }
        assert_eq!(status, OK, "{:?}", take(&env));
        assert!(t < 100.0, "the lag never passed {Y_WARN}");
    }
    // Filtered as before the refused call: its warning category still on.
    let lines = take(&env);
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert_eq!(lines[0].0, WARNING);
    assert!(lines[0].1.contains("beyond"), "{lines:?}");
    (env, c, t)
}

#[test]
fn a_get_from_the_logger_is_refused() {
    let (_env, c, _) = refused_inside(Reentry::GetReal);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_step_from_the_logger_is_refused() {
    let (env, c, t) = refused_inside(Reentry::DoStep);
    // The refused step moved no time: the instance is where the steps after it took it.
    let mut reached = f64::NAN;
    let s = unsafe { fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut reached) };
    assert_eq!(s, OK);
    assert_eq!(reached, t);
    assert_eq!(
        unsafe { fmi2DoStep(c, t, 1.0, 0) },
        WARNING,
        "{:?}",
        take(&env)
    );
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn logging_switched_from_the_logger_is_refused() {
    // The refused call would have switched every category off, the step's warning with them.
    let (_env, c, _) = refused_inside(Reentry::SetDebugLogging);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_free_from_the_logger_frees_nothing() {
    // The instance served every call after the refused free (checked inside); freed now,
    // outside any call.
    let (_env, c, _) = refused_inside(Reentry::FreeInstance);
    unsafe { fmi2FreeInstance(c) };
}

/// Every overlapping call is refused, not only the first: a refused call leaves the running
/// call's hold on the instance as it was. (A guard that the refused call built and dropped
/// once released it, so that the second overlapping call ran: a free among them freed the
/// instance under the running call.)
#[test]
fn every_overlapping_call_is_refused_not_only_the_first() {
    for reentry in [Reentry::GetReal, Reentry::DoStep, Reentry::FreeInstance] {
        let env = Box::<Env>::default();
        let c = instance(&env);
        *env.reentry.lock().unwrap() = Some(reentry);
        env.times.store(3, Ordering::SeqCst);
        env.armed.store(true, Ordering::SeqCst);
        assert_eq!(warn(c), WARNING);
        assert_eq!(*env.statuses.lock().unwrap(), [ERROR; 3]);
        let lines = take(&env);
        assert_eq!(lines.len(), 4, "the warning and three refusals: {lines:?}");
        assert!(lines[1..]
            .iter()
            .all(|l| l.0 == ERROR && l.1.contains(REFUSAL)));
        assert_eq!(get_y(c).0, OK);
        unsafe { fmi2FreeInstance(c) };
    }
}

/// A logger that calls back on every line, the refusal's own included: one refusal line, the
/// refusals nested in its logging unsaid, and no end without it.
#[test]
fn a_logger_calling_back_on_every_line_gets_one_refusal_line() {
    let env = Box::<Env>::default();
    let c = instance(&env);
    *env.reentry.lock().unwrap() = Some(Reentry::GetReal);
    env.always.store(true, Ordering::SeqCst);
    assert_eq!(warn(c), WARNING);
    env.always.store(false, Ordering::SeqCst);
    // Inside the warning's line, and inside the refusal's line.
    assert_eq!(*env.statuses.lock().unwrap(), [ERROR; 2]);
    let lines = take(&env);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert_eq!((lines[0].0, lines[1].0), (WARNING, ERROR), "{lines:?}");
    assert!(lines[1].1.contains(REFUSAL), "{lines:?}");
    // A later overlap is said again.
    env.armed.store(true, Ordering::SeqCst);
    assert_eq!(warn(c), WARNING);
    let lines = take(&env);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[1].1.contains(REFUSAL), "{lines:?}");
    assert_eq!(get_y(c).0, OK);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn a_call_from_another_thread_during_a_call_is_refused() {
    let env = Env::default();
    let c = instance(&env);
    let (ready_tx, ready_rx) = mpsc::channel();
    let (done_tx, done_rx) = mpsc::channel();
    *env.handshake.lock().unwrap() = Some((ready_tx, done_rx));
    env.armed.store(true, Ordering::SeqCst);
    struct Component(fmi2Component);
    // SAFETY: the component is used by the other thread only while this one waits for it.
    unsafe impl Send for Component {}
    let shared = Component(c);
    let other = std::thread::spawn(move || {
        let shared = shared;
        ready_rx.recv_timeout(Duration::from_secs(30)).unwrap();
        // Every one of them while the call runs, not only the first.
        let got: Vec<(fmi2Status, f64)> = (0..3).map(|_| get_y(shared.0)).collect();
        done_tx.send(()).unwrap();
        got
    });
    // This thread's call logs its warning, and its logger holds it open until the other
    // thread's call has returned.
    assert_eq!(warn(c), WARNING);
    let got = other.join().unwrap();
    for (status, y) in got {
        assert_eq!(status, ERROR);
        assert!(y.is_nan(), "the refused call wrote {y}");
    }
    let lines = take(&env);
    assert_eq!(lines.len(), 4, "{lines:?}");
    let refusals = lines
        .iter()
        .filter(|l| l.0 == ERROR && l.1.contains(REFUSAL));
    assert_eq!(refusals.count(), 3, "{lines:?}");
    // Both calls are over: the next is served.
    assert_eq!(get_y(c).0, OK);
    unsafe { fmi2FreeInstance(c) };
}
