//! The FMU's logger callback and what reaches the user of it (FMI 2.0 §2.1.5): messages with
//! their variable references by name, told at the communication point, and the problems of a
//! call held until it returns, to become its error's reason.

use super::ffi;
use crate::model_description::{ModelDescription, VarType};
use std::collections::{BTreeMap, HashMap};
use std::ffi::CStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// What an FMU logs that its user must see (FMI 2.0 §2.1.5), kept per instance by its log
/// callback: the communication point its messages are told at, and its problems (messages of
/// status Discard or worse), held until the call that logged them returns. A call that fails
/// takes the last one as its reason ([`Self::take`]); one that returns OK or Warning after all
/// has them printed ([`Self::flush`]). Either way each reaches the user once.
#[derive(Default)]
pub(super) struct LogSink {
    state: Mutex<SinkState>,
    /// The variables a message may refer to as `#<type><vr>#`, by type letter and value
    /// reference.
    names: HashMap<(char, u32), String>,
}

#[derive(Default)]
struct SinkState {
    /// The start time of `fmi2SetupExperiment` (s): its decimals are shown too.
    start: f64,
    /// The time the instance is at and the step whose decimals it is shown at (s); `None`
    /// before `fmi2SetupExperiment`.
    time: Option<(f64, f64)>,
    problems: Vec<Problem>,
    /// Whether a warning or worse was logged since the step began ([`LogSink::set_time`]):
    /// a step answered `fmi2Warning` with none says so itself ([`LogSink::step_done`]).
    warned_in_step: bool,
    /// Whether such an unexplained warning was told already (once per instance).
    unexplained_told: bool,
}

/// The sinks of the instances an FMU may still log for, by the number each instance is known
/// to its FMU by: its `componentEnvironment` is that number, not an address. A message comes
/// back with whatever the FMU holds, and a number is looked up, never trusted as a pointer: one
/// logged after its instance was freed, or with an environment the FMU made up, finds no sink
/// and is told as one without an environment is.
static SINKS: Mutex<BTreeMap<usize, Arc<LogSink>>> = Mutex::new(BTreeMap::new());

/// The next instance's number; from 1, so that no environment is null, and never reused.
static NEXT_ID: AtomicUsize = AtomicUsize::new(1);

fn sinks() -> std::sync::MutexGuard<'static, BTreeMap<usize, Arc<LogSink>>> {
    // A panic while holding it leaves the map whole: take it anyway.
    SINKS.lock().unwrap_or_else(|e| e.into_inner())
}

/// An instance's sink, registered for its FMU's messages under a number of its own, also the
/// instance's identity (the owner of its snapshots). Unregistered on drop, unless kept for an
/// FMU that is never freed and may log on ([`Self::keep`]).
pub(super) struct Registered {
    id: usize,
    sink: Arc<LogSink>,
    kept: bool,
}

impl Registered {
    pub(super) fn new(sink: LogSink) -> Registered {
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        let sink = Arc::new(sink);
        sinks().insert(id, Arc::clone(&sink));
        Registered {
            id,
            sink,
            kept: false,
        }
    }

    /// The number this instance is known by, unique in the process.
    pub(super) fn id(&self) -> usize {
        self.id
    }

    /// The `componentEnvironment` to give the FMU: the number as a pointer-sized value.
    pub(super) fn environment(&self) -> ffi::ComponentEnvironment {
        std::ptr::without_provenance_mut(self.id)
    }

    /// Leaves the sink registered for the rest of the process, for a component that is not
    /// freed and whose FMU may still log.
    pub(super) fn keep(&mut self) {
        self.kept = true;
    }
}

impl std::ops::Deref for Registered {
    type Target = LogSink;
    fn deref(&self) -> &LogSink {
        &self.sink
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        if !self.kept {
            sinks().remove(&self.id);
        }
    }
}

/// The sink registered under the environment `env`, if any.
fn registered(env: ffi::ComponentEnvironment) -> Option<Arc<LogSink>> {
    sinks().get(&env.addr()).cloned()
}

/// A held problem: the level it is printed at, the line printed, and the FMU's message.
pub(super) struct Problem {
    level: log::Level,
    line: String,
    message: String,
}

/// The letter FMI 2.0 §2.1.5 gives a base type in a variable reference `#<type><vr>#`: an
/// enumeration is an fmi2Integer.
fn reference_letter(ty: VarType) -> char {
    match ty {
        VarType::Real => 'r',
        VarType::Integer | VarType::Enumeration => 'i',
        VarType::Boolean => 'b',
        VarType::String => 's',
    }
}

/// A message as its reader should see it (FMI 2.0 §2.1.5): `##` is one `#`, and a reference
/// `#r12#` (or `i`, `b`, `s`) is the name of that variable, left as written, both its `#`
/// included, when `name_of` knows none. Any other `#` stays.
fn expand_references<'a>(message: &str, name_of: impl Fn(char, u32) -> Option<&'a str>) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find('#') {
        out.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        if let Some(tail) = after.strip_prefix('#') {
            out.push('#');
            rest = tail;
            continue;
        }
        // A well-formed reference: a type letter and digits, then the closing `#`.
        let reference = after.split_once('#').filter(|(inside, _)| {
            let mut chars = inside.chars();
            let letter = chars.next().is_some_and(|c| "ribs".contains(c));
            let digits = chars.as_str();
            letter && !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
        });
        match reference {
            Some((inside, tail)) => {
                let named = inside[1..]
                    .parse()
                    .ok()
                    .and_then(|vr| name_of(inside.as_bytes()[0] as char, vr));
                match named {
                    Some(name) => out.push_str(name),
                    None => {
                        out.push('#');
                        out.push_str(inside);
                        out.push('#');
                    }
                }
                rest = tail;
            }
            None => {
                out.push('#');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

impl LogSink {
    /// The sink of an instance of the FMU `description` describes.
    pub(super) fn for_description(description: &ModelDescription) -> LogSink {
        let names = description
            .variables
            .iter()
            .map(|v| ((reference_letter(v.ty), v.value_reference), v.name.clone()))
            .collect();
        LogSink {
            names,
            ..LogSink::default()
        }
    }

    /// `message` with its variable references by name and `##` as `#`.
    pub(super) fn expand(&self, message: &str) -> String {
        expand_references(message, |letter, vr| {
            self.names.get(&(letter, vr)).map(String::as_str)
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, SinkState> {
        // A panic while holding it cannot leave the state inconsistent: take it anyway.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The last problem, the reason of the call that failed; earlier ones are printed.
    pub(super) fn take(&self) -> Option<String> {
        reason_of(self.hold())
    }

    /// The problems logged so far, taken out of the sink (so that a later call's do not mix
    /// with them).
    pub(super) fn hold(&self) -> Vec<Problem> {
        std::mem::take(&mut self.lock().problems)
    }

    /// Drops the problems of a call whose failure the master expected.
    pub(super) fn forget(&self) {
        self.lock().problems.clear();
    }

    /// Prints the problems of a call that returned OK or Warning.
    pub(super) fn flush(&self) {
        let problems = std::mem::take(&mut self.lock().problems);
        print_problems(problems);
    }

    /// Messages from now on are told at the experiment's start (s).
    pub(super) fn set_start(&self, start: f64) {
        let mut s = self.lock();
        s.start = start;
        s.time = Some((start, start));
    }

    /// Messages from now on are told at `t`, a point of the grid from the start in steps of
    /// `step` (s).
    pub(super) fn set_time(&self, t: f64, step: f64) {
        let mut s = self.lock();
        s.time = Some((t, step));
        s.warned_in_step = false;
    }

    /// A step of `instance` that returned OK or Warning (`warning`): its problems are
    /// printed, and messages from now on are told at `t_next`, the point it reached (s). A
    /// warning the FMU logged nothing for (FMI 2.0 §2.1.3 asks it to) is told by the master,
    /// once per instance, so that the status is not lost.
    pub(super) fn step_done(&self, instance: &str, warning: bool, t_next: f64, step: f64) {
        let (problems, unexplained) = {
            let mut s = self.lock();
            let unexplained = warning && !s.warned_in_step && !s.unexplained_told;
            s.unexplained_told |= unexplained;
            let line = unexplained.then(|| {
                s.line(
                    instance,
                    "fmi2DoStep returned fmi2Warning and logged no warning (told once per \
                     instance)",
                )
            });
            s.time = Some((t_next, step));
            (std::mem::take(&mut s.problems), line)
        };
        print_problems(problems);
        if let Some(line) = unexplained {
            log::warn!("{line}");
        }
    }

    /// `t` (s) as the grid from the start in steps of `step` writes it.
    pub(super) fn shown(&self, t: f64, step: f64) -> f64 {
        crate::master::shown_time(t, &[self.lock().start, step])
    }
}

impl SinkState {
    /// The line that tells the user `message` of `instance`: `<instance> at t = <t> s: ...`.
    fn line(&self, instance: &str, message: &str) -> String {
        let shown = self
            .time
            .map(|(t, step)| crate::master::shown_time(t, &[self.start, step]));
        user_line(instance, shown, message)
    }
}

/// The last of `problems`, the reason of the call that failed; the earlier ones are printed.
pub(super) fn reason_of(mut problems: Vec<Problem>) -> Option<String> {
    let last = problems.pop();
    print_problems(problems);
    last.map(|p| p.message)
}

/// The last of `problems`' messages, after all of them are shown as they were logged.
pub(super) fn shown_and_last(problems: Vec<Problem>) -> Option<String> {
    let last = problems.last().map(|p| p.message.clone());
    print_problems(problems);
    last
}

fn print_problems(problems: Vec<Problem>) {
    for p in problems {
        log::log!(p.level, "{}", p.line);
    }
}

/// `t`: the time to tell, already as shown (s).
fn user_line(instance: &str, t: Option<f64>, message: &str) -> String {
    match t {
        Some(t) => format!(
            "{instance} at t = {} s: {message}",
            crate::csv::format_number(t)
        ),
        None => format!("{instance}: {message}"),
    }
}

/// The level at which a message reaches the user: by its status, or by the `logStatus*`
/// category an FMU logs it under (FMI 2.0 §2.1.5 suggests them; some FMUs log a warning with
/// status OK). A discard is a warning: the FMU declines a step, which is no error of the
/// master's. `None`: information, shown only when `RUST_LOG` asks for target `fmu`.
fn severity(status: ffi::Status, category: &str) -> Option<log::Level> {
    match (status, category) {
        (ffi::ERROR | ffi::FATAL, _) | (_, "logStatusError" | "logStatusFatal") => {
            Some(log::Level::Error)
        }
        (ffi::WARNING | ffi::DISCARD, _) | (_, "logStatusWarning" | "logStatusDiscard") => {
            Some(log::Level::Warn)
        }
        _ => None,
    }
}

pub(super) fn c_text(p: ffi::Str) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings, valid for the call or callback that
        // hands them over.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Where the logger shim sends every instance's messages, formatted. Each goes to the `log`
/// facade under target `fmu` at its [`severity`] (info when none), off unless `RUST_LOG` asks;
/// warnings and errors also reach the user by default as `<instance> at t = ... s: <message>`
/// (the master's own target): at once, or, for a status of Discard or worse, once the call
/// that logged it returns ([`LogSink`]).
pub(super) unsafe extern "C" fn log_message(
    env: ffi::ComponentEnvironment,
    instance: ffi::Str,
    status: ffi::Status,
    category: ffi::Str,
    message: ffi::Str,
) {
    // Called from C: a panic here (a logging backend's own, say) must not unwind into the
    // FMU, which would abort the master; the message is lost instead.
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the caller's guarantees, passed on unchanged.
        unsafe { log_message_unguarded(env, instance, status, category, message) }
    });
}

/// [`log_message`]'s body. Safety: `instance`, `category` and `message` are NUL-terminated
/// strings (or null) valid for the call; `env` may be anything.
unsafe fn log_message_unguarded(
    env: ffi::ComponentEnvironment,
    instance: ffi::Str,
    status: ffi::Status,
    category: ffi::Str,
    message: ffi::Str,
) {
    let (instance, category) = (c_text(instance), c_text(category));
    let sink = registered(env);
    let message = match &sink {
        Some(sink) => sink.expand(&c_text(message)),
        None => expand_references(&c_text(message), |_, _| None),
    };
    let level = severity(status, &category);
    log::log!(target: "fmu", level.unwrap_or(log::Level::Info), "{instance} [{category}] {message}");
    let Some(level) = level else {
        return;
    };
    let Some(sink) = sink else {
        log::log!(level, "{}", user_line(&instance, None, &message));
        return;
    };
    let mut s = sink.lock();
    s.warned_in_step = true;
    let line = s.line(&instance, &message);
    if matches!(status, ffi::OK | ffi::WARNING | ffi::PENDING) {
        drop(s);
        log::log!(level, "{line}");
    } else {
        s.problems.push(Problem {
            level,
            line,
            message,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_discards_and_errors_reach_the_user_by_status_or_category() {
        use log::Level::{Error, Warn};
        assert_eq!(severity(ffi::OK, "logAll"), None);
        assert_eq!(severity(ffi::WARNING, "logAll"), Some(Warn));
        assert_eq!(severity(ffi::OK, "logStatusWarning"), Some(Warn));
        // A discard is the FMU declining a step: a warning, not an error of the master.
        assert_eq!(severity(ffi::DISCARD, "logStatusDiscard"), Some(Warn));
        assert_eq!(severity(ffi::OK, "logStatusDiscard"), Some(Warn));
        assert_eq!(severity(ffi::ERROR, "logAll"), Some(Error));
        assert_eq!(severity(ffi::OK, "logStatusFatal"), Some(Error));
    }

    #[test]
    fn variable_references_read_as_names_and_a_double_hash_as_one() {
        let names = |letter, vr| match (letter, vr) {
            ('r', 12) => Some("V"),
            ('i', 3) => Some("method"),
            _ => None,
        };
        for (message, shown) in [
            ("#r12# = 5 at #i3#", "V = 5 at method"),
            ("category ##2 and ## alone", "category #2 and # alone"),
            ("unknown #r99# and #b1#", "unknown #r99# and #b1#"),
            (
                "not a reference: #x12#, #r# #r1a# #",
                "not a reference: #x12#, #r# #r1a# #",
            ),
            ("####r12##", "##r12#"),
            ("#r99##r12#", "#r99#V"),
            ("#r99#r12#", "#r99#r12#"),
            ("#r99999999999# x", "#r99999999999# x"),
            ("end #r12", "end #r12"),
            ("", ""),
        ] {
            assert_eq!(expand_references(message, names), shown, "{message}");
        }
    }

    #[test]
    fn a_sink_names_the_references_of_its_fmus_variables() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="7" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="parameter" variability="fixed"><Integer start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="7" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let sink = LogSink::for_description(&ModelDescription::parse(xml).unwrap());
        assert_eq!(sink.expand("#r7#, #i7#, #b7#, #s7#"), "x, n, on, #s7#");
    }

    /// What an FMU hands back as its environment is looked up, never dereferenced: a number
    /// no live instance has (freed, kept or made up) finds nothing, and a message with it is
    /// told without one.
    #[test]
    fn an_environment_is_a_number_looked_up_while_its_instance_lives() {
        let first = Registered::new(LogSink::default());
        let second = Registered::new(LogSink::default());
        assert_ne!(first.id(), second.id());
        let env = first.environment();
        assert!(!env.is_null());
        assert!(Arc::ptr_eq(&registered(env).unwrap(), &first.sink));
        drop(first);
        assert!(registered(env).is_none(), "unregistered with its instance");
        let mut kept = second;
        kept.keep();
        let kept_env = kept.environment();
        drop(kept);
        assert!(
            registered(kept_env).is_some(),
            "kept for an FMU never freed"
        );
        assert!(registered(std::ptr::without_provenance_mut(usize::MAX)).is_none());
        let text = |t: &CStr| t.as_ptr();
        for env in [
            env,
            std::ptr::null_mut(),
            std::ptr::without_provenance_mut(usize::MAX - 1),
        ] {
            // SAFETY: NUL-terminated strings valid for the call.
            unsafe {
                log_message(
                    env,
                    text(c"plant"),
                    ffi::ERROR,
                    text(c"logStatusError"),
                    text(c"after its free"),
                )
            };
        }
    }

    #[test]
    fn a_held_problem_is_the_reason_of_the_failed_call_or_printed() {
        let sink = LogSink::default();
        assert_eq!(
            sink.lock().line("plant", "m"),
            "plant: m",
            "no time before fmi2SetupExperiment"
        );
        sink.set_time(635.0 * 0.01, 0.01);
        assert_eq!(sink.lock().line("plant", "m"), "plant at t = 6.35 s: m");
        // A start with more decimals than the step shows them (the grid 0.125, 0.375, ...).
        sink.set_start(0.125);
        sink.set_time(0.125 + 0.25, 0.25);
        assert_eq!(sink.lock().line("plant", "m"), "plant at t = 0.375 s: m");
        sink.set_start(0.0);
        sink.set_time(635.0 * 0.01, 0.01);
        for message in ["first", "second"] {
            let line = sink.lock().line("plant", message);
            sink.lock().problems.push(Problem {
                level: log::Level::Warn,
                line,
                message: message.into(),
            });
        }
        assert_eq!(sink.take().as_deref(), Some("second"));
        assert!(sink.lock().problems.is_empty(), "the first is printed");
        assert_eq!(sink.take(), None);
    }
}
