//! Numerical faults through the FMUs' C symbols (issue 6, item 2; interfaces §1): the plant
//! leaving its fits' range warns once per excursion naming the variable and value; a
//! meaningless state is discarded with a line naming it, the state and every output staying
//! at the last valid, finite values; no trim is an fmi2Error naming the condition. The
//! controller refuses a non-finite measurement with fmi2Error and keeps its command readable;
//! an absurd finite one is a warning and the command is held.

use ghv_system_tests::fmi;

use fmi::{status, Kind, Raw};
use fmi2_export::logging::exact;
use fmi2_export::machine::Status;
use ghv_plant::limits::{ELEVON_MAX_RAD, MACH_FIT};

const STEP: f64 = 0.01;

/// Every Real variable's value reference of `k`.
fn reals(k: Kind) -> Vec<u32> {
    k.info()
        .variables
        .iter()
        .filter(|v| v.ty == fmi2_export::VarType::Real)
        .map(|v| v.vr)
        .collect()
}

fn read_all(r: &Raw) -> Vec<f64> {
    let (s, values) = r.get_reals(&reals(r.kind));
    assert_eq!(s, Some(Status::Ok), "{:?}", r.sink.take());
    let names = r
        .kind
        .info()
        .variables
        .iter()
        .filter(|v| v.ty == fmi2_export::VarType::Real);
    for (v, x) in names.zip(&values) {
        assert!(x.is_finite(), "{} = {x}", v.name);
    }
    values
}

fn plant(init: impl FnOnce(&mut Raw)) -> Raw {
    let mut p = Raw::new(Kind::Plant, "plant").unwrap();
    p.initialise(init);
    p
}

/// Steps the plant at full elevon deflection until it discards a step; the warnings on the
/// way and the discard's reason.
fn fly_to_discard(p: &mut Raw, elevon: f64) -> (Vec<String>, String, f64) {
    let vr = Kind::Plant.vr("elevon");
    assert_eq!(p.set_reals(&[vr], &[elevon]), Some(Status::Ok));
    let mut warnings = Vec::new();
    let mut t = 0.0;
    for k in 0..60_000 {
        let before = read_all(p);
        match p.do_step(t, STEP) {
            Some(Status::Ok) => {}
            Some(Status::Warning) => warnings.extend(p.sink.take().into_iter().map(|l| l.message)),
            Some(Status::Discard) => {
                let lines = p.sink.take();
                assert_eq!(lines.len(), 1, "{lines:?}");
                assert_eq!(read_all(p), before, "outputs changed by a discarded step");
                return (warnings, lines[0].message.clone(), t);
            }
            other => panic!("step {k}: {other:?} {:?}", p.sink.take()),
        }
        t = (k + 1) as f64 * STEP;
    }
    panic!("full elevon never left the model's domain");
}

#[test]
fn plant_warns_once_per_fit_excursion_then_discards_a_meaningless_state() {
    for sign in [1.0, -1.0] {
        let mut p = plant(|_| {});
        let (warnings, reason, t) = fly_to_discard(&mut p, sign * ELEVON_MAX_RAD);
        let alpha_eff: Vec<&String> = warnings
            .iter()
            .filter(|w| w.contains("alpha_eff = "))
            .collect();
        assert_eq!(alpha_eff.len(), 1, "{warnings:?}");
        assert!(alpha_eff[0].starts_with("fmi2DoStep: "), "{}", alpha_eff[0]);
        // The discard names the variable and a number.
        let named = ["alpha = ", "h = ", "V = ", "is not finite"];
        assert!(named.iter().any(|n| reason.contains(n)), "{reason}");
        assert!(reason.chars().any(|c| c.is_ascii_digit()), "{reason}");
        // The standard's StepFailed: the reached time is the last good one; no further step.
        let mut last = f64::NAN;
        // SAFETY: live component; `last` lives for the call.
        let s = unsafe { (p.api().get_real_status)(p.c, 2, &mut last) };
        assert_eq!((s, last), (0, t), "{:?}", p.sink.take());
        assert_eq!(p.do_step(t, STEP), Some(Status::Error));
    }
}

/// A plant trimmed beyond the calibrated Mach range warns once, naming Mach, when its
/// initialisation ends (fmi2Warning from fmi2ExitInitializationMode), and flies on: the steps
/// that stay beyond say nothing more.
#[test]
fn plant_beyond_the_calibrated_mach_range_warns_naming_mach() {
    let reference = plant(|_| {});
    let (mach, v) = {
        let (_, x) = reference.get_reals(&[Kind::Plant.vr("Mach"), Kind::Plant.vr("V")]);
        (x[0], x[1])
    };
    // 3 % beyond the top of the range at the default altitude.
    let v0 = 1.03 * MACH_FIT.1 * v / mach;
    let mut p = Raw::new(Kind::Plant, "plant").unwrap();
    let api = p.api();
    p.enter_initialization();
    assert_eq!(
        p.set_reals(&[Kind::Plant.vr("V0")], &[v0]),
        Some(Status::Ok)
    );
    // SAFETY: live component.
    let s = unsafe { (api.exit_initialization_mode)(p.c) };
    assert_eq!(status(s), Some(Status::Warning));
    let lines = p.sink.take();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].message.contains("Mach = 11.") && lines[0].message.contains("(9 to 11.5)"),
        "{:?}",
        lines[0]
    );
    for k in 0..2 {
        let t = k as f64 * STEP;
        assert_eq!(p.do_step(t, STEP), Some(Status::Ok), "{:?}", p.sink.take());
    }
    read_all(&p);
}

#[test]
fn plant_without_a_trim_is_an_error_naming_the_condition() {
    for (name, value) in [("V0", 300.0), ("V0", 1.0)] {
        let mut p = Raw::new(Kind::Plant, "plant").unwrap();
        p.enter_initialization();
        assert_eq!(
            p.set_reals(&[Kind::Plant.vr(name)], &[value]),
            Some(Status::Ok)
        );
        // SAFETY: live component.
        let s = unsafe { (p.api().exit_initialization_mode)(p.c) };
        let lines = p.sink.take();
        assert_eq!(s, 3, "{lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].message.contains(&format!("{name} = {value}")),
            "{:?}",
            lines[0]
        );
        // Sticky: stepping is refused.
        assert_eq!(p.do_step(0.0, STEP), Some(Status::Error));
    }
}

/// Parameters inside their declared ranges but far outside anything physical can trim and
/// yet leave a computed value beyond the float range (R_E = 1e120 m: the rigid model's
/// gravity terms are NaN; CL_de = 1e305: the lift is infinite). Initialisation fails then,
/// naming the value, instead of ending with fmi2OK and the first read failing.
#[test]
fn initial_values_beyond_the_float_range_fail_the_initialisation() {
    for (name, value, needle) in [("R_E", 1e120, "A0_21"), ("CL_de", 1e305, "L (vr")] {
        let mut p = Raw::new(Kind::Plant, "plant").unwrap();
        assert_eq!(
            p.set_reals(&[Kind::Plant.vr(name)], &[value]),
            Some(Status::Ok)
        );
        p.enter_initialization();
        // SAFETY: live component.
        let s = unsafe { (p.api().exit_initialization_mode)(p.c) };
        let lines = p.sink.take();
        assert_eq!(s, 3, "{name}: {lines:?}");
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].message.contains("model initialisation failed")
                && lines[0].message.contains(needle)
                && lines[0].message.contains("float range"),
            "{name}: {:?}",
            lines[0]
        );
        assert_eq!(p.do_step(0.0, STEP), Some(Status::Error));
    }
}

/// A condition that is no flight at all (h0 or V0 not positive, h0 above the atmosphere
/// table, a vertical flight path) is refused when set, naming the range, before any trim is
/// tried.
#[test]
fn plant_refuses_a_condition_outside_the_trim_domain_at_set() {
    for (name, value, range) in [
        ("h0", -100.0, "(0, 85999.95290624202) m"),
        ("h0", 0.0, "(0, 85999.95290624202) m"),
        ("h0", 90_000.0, "(0, 85999.95290624202) m"),
        ("V0", 0.0, "(0, inf) m/s"),
        (
            "gamma0",
            2.0,
            "(-1.5707963267948966, 1.5707963267948966) rad",
        ),
    ] {
        let mut p = Raw::new(Kind::Plant, "plant").unwrap();
        assert_eq!(
            p.set_reals(&[Kind::Plant.vr(name)], &[value]),
            Some(Status::Discard)
        );
        let lines = p.sink.take();
        assert_eq!(lines.len(), 1, "{lines:?}");
        assert!(
            lines[0].message.contains(&format!("for {name} ")) && lines[0].message.contains(range),
            "{:?}",
            lines[0]
        );
    }
}

/// A communication step too long for the plant's 1 ms sub-steps to count (over 10^7 of them)
/// is an error naming the step, and the state before it stays readable: nothing integrated.
#[test]
fn a_step_beyond_the_sub_step_count_is_an_error_before_integrating() {
    let mut p = plant(|_| {});
    let before = read_all(&p);
    assert_eq!(p.do_step(0.0, 1e5), Some(Status::Error));
    let lines = p.sink.take();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0]
            .message
            .contains("a step of 100000.0 s would need more than 10000000 RK4"),
        "{:?}",
        lines[0]
    );
    // Error is sticky (FMI 2.0 §2.1.3), and the last values stay readable for diagnosis.
    assert_eq!(p.do_step(0.0, 0.01), Some(Status::Error));
    assert_eq!(read_all(&p), before);
}

#[test]
fn plant_refuses_non_finite_inputs_naming_them() {
    let mut p = plant(|_| {});
    let before = read_all(&p);
    let throttle = Kind::Plant.vr("throttle");
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut fresh = plant(|_| {});
        assert_eq!(fresh.set_reals(&[throttle], &[bad]), Some(Status::Error));
        let lines = fresh.sink.take();
        assert_eq!(lines.len(), 1);
        assert!(
            lines[0].message.contains("throttle") && lines[0].message.contains(&format!("{bad}")),
            "{:?}",
            lines[0]
        );
        assert_eq!(
            read_all(&fresh),
            before,
            "a refused input changed an output"
        );
    }
    assert_eq!(p.do_step(0.0, STEP), Some(Status::Ok));
}

/// Plant spec §9: the inputs saturate. A finite value beyond a limit is flown at the limit;
/// fmi2Warning and one log line when the input starts saturating.
#[test]
fn plant_inputs_beyond_their_limits_saturate_and_say_so_once() {
    let limit = 20f64.to_radians();
    for (name, (beyond, at), other) in [
        ("throttle", (2.0, 1.0), (-1.0, 0.0)),
        ("throttle", (-1.0, 0.0), (2.0, 1.0)),
        ("elevon", (0.5, limit), (-0.5, -limit)),
        ("elevon", (-1e300, -limit), (1e300, limit)),
    ] {
        let vr = Kind::Plant.vr(name);
        let mut clipped = plant(|_| {});
        let mut at_limit = plant(|_| {});
        assert_eq!(at_limit.set_reals(&[vr], &[at]), Some(Status::Ok));
        assert_eq!(clipped.set_reals(&[vr], &[beyond]), Some(Status::Warning));
        let lines = clipped.sink.take();
        assert_eq!(lines.len(), 1, "{name} = {beyond}: {lines:?}");
        assert!(
            lines[0].message.contains(&format!("{name} = "))
                && lines[0].message.contains("saturates at"),
            "{:?}",
            lines[0]
        );
        assert_eq!(
            clipped.get_reals(&[vr]).1,
            vec![at],
            "{name} reads its limit"
        );
        // Still beyond: clipped again, without a second warning.
        assert_eq!(clipped.set_reals(&[vr], &[beyond * 1.5]), Some(Status::Ok));
        assert!(clipped.sink.take().is_empty(), "{name}: said twice");
        assert_eq!(
            clipped.get_reals(&[vr]).1,
            vec![at],
            "{name} reads its limit"
        );
        for p in [&mut clipped, &mut at_limit] {
            assert_eq!(p.do_step(0.0, STEP), Some(Status::Ok));
        }
        assert_eq!(read_all(&clipped), read_all(&at_limit), "{name} = {beyond}");
        // Back inside and out again: a new excursion, said again.
        assert_eq!(clipped.set_reals(&[vr], &[at]), Some(Status::Ok));
        assert_eq!(clipped.set_reals(&[vr], &[beyond]), Some(Status::Warning));
        assert_eq!(
            clipped.sink.take().len(),
            1,
            "{name}: second excursion unsaid"
        );
        // Straight to the other limit: another excursion, said.
        assert_eq!(clipped.set_reals(&[vr], &[other.0]), Some(Status::Warning));
        let lines = clipped.sink.take();
        let said = format!("saturates at {}", exact(other.1));
        assert!(
            lines.len() == 1 && lines[0].message.contains(&said),
            "{name}: {lines:?}"
        );
        assert_eq!(clipped.get_reals(&[vr]).1, vec![other.1]);
    }
}

/// A controller initialised on the plant's trim, measuring it.
fn controller(p: &Raw) -> (Raw, Vec<u32>, Vec<u32>) {
    let names = ["V", "gamma", "h", "alpha", "q"];
    let from: Vec<u32> = names.iter().map(|n| Kind::Plant.vr(n)).collect();
    let to: Vec<u32> = names.iter().map(|n| Kind::Controller.vr(n)).collect();
    let (_, x) = p.get_reals(&from);
    let mut c = Raw::new(Kind::Controller, "controller").unwrap();
    c.initialise(|c| {
        assert_eq!(c.set_reals(&to, &x), Some(Status::Ok));
        let h_ref = Kind::Controller.vr("h_ref");
        assert_eq!(c.set_reals(&[h_ref], &[x[2] + 3660.0]), Some(Status::Ok));
    });
    (c, from, to)
}

fn commands(c: &Raw) -> Vec<f64> {
    let vrs = ["throttle_cmd", "elevon_cmd"].map(|n| Kind::Controller.vr(n));
    let (s, x) = c.get_reals(&vrs);
    assert_eq!(s, Some(Status::Ok));
    x
}

#[test]
fn controller_refuses_nan_and_holds_its_command_on_absurd_measurements() {
    let p = plant(|_| {});
    let (mut c, from, to) = controller(&p);
    let (_, x) = p.get_reals(&from);
    let mut t = 0.0;
    for k in 0..20 {
        assert_eq!(c.do_step(t, STEP), Some(Status::Ok), "{:?}", c.sink.take());
        t = (k + 1) as f64 * STEP;
    }
    let held = commands(&c);
    // Absurd but finite: the command unchanged, and a warning naming the measurement on the
    // first step of each excursion; a fault of the same variable on the next step is the same
    // excursion, held without another line.
    for (i, bad, first) in [
        (0, -5.0, true),
        (2, -1.0e3, true),
        (3, 2.0, true),
        (3, -0.6, false),
        (0, 0.0, true),
    ] {
        let mut m = x.clone();
        m[i] = bad;
        assert_eq!(c.set_reals(&to, &m), Some(Status::Ok));
        let s = c.do_step(t, STEP);
        let expected = if first { Status::Warning } else { Status::Ok };
        assert_eq!(
            s,
            Some(expected),
            "measurement {i} = {bad}: {:?}",
            c.sink.take()
        );
        let lines = c.sink.take();
        assert_eq!(lines.len(), usize::from(first), "{lines:?}");
        if first {
            assert!(lines[0].message.contains("command held"), "{:?}", lines[0]);
        }
        assert_eq!(commands(&c), held, "measurement {i} = {bad}");
        t += STEP;
    }
    // Valid again: the controller runs on.
    assert_eq!(c.set_reals(&to, &x), Some(Status::Ok));
    assert_eq!(c.do_step(t, STEP), Some(Status::Ok), "{:?}", c.sink.take());
    let last = commands(&c);
    // Non-finite: refused at the door, naming variable and value; the command stays readable.
    for bad in [f64::NAN, f64::NEG_INFINITY] {
        let (mut c2, _, _) = controller(&p);
        let mut m = x.clone();
        m[2] = bad;
        assert_eq!(c2.set_reals(&to, &m), Some(Status::Error));
        let lines = c2.sink.take();
        assert!(
            lines[0].message.contains(&format!("value {bad} for h")),
            "{:?}",
            lines[0]
        );
        assert!(commands(&c2).iter().all(|v| v.is_finite()));
        assert_eq!(c2.do_step(0.0, STEP), Some(Status::Error), "sticky");
    }
    let mut m = x.clone();
    m[0] = f64::NAN;
    assert_eq!(c.set_reals(&to, &m), Some(Status::Error));
    assert_eq!(commands(&c), last);
}

/// Huge but finite measurements (a sensor fault, not a vehicle) are outside the controller's
/// flight envelope: the step warns and holds the command, never a non-finite output, and valid
/// measurements afterwards are flown on.
#[test]
fn controller_holds_its_command_on_huge_measurements() {
    let p = plant(|_| {});
    let (mut c, from, to) = controller(&p);
    let (_, x) = p.get_reals(&from);
    let mut t = 0.0;
    let mut held = commands(&c);
    for k in 0..60 {
        let mut m = x.clone();
        let faulty = (20..25).contains(&k);
        if faulty {
            m[k % 5] = 1e300;
        }
        assert_eq!(c.set_reals(&to, &m), Some(Status::Ok));
        let s = c.do_step(t, STEP);
        let lines = c.sink.take();
        if faulty {
            assert_eq!(s, Some(Status::Warning), "{lines:?}");
            assert!(
                lines.iter().any(|l| l.message.contains("command held")),
                "{lines:?}"
            );
            assert_eq!(commands(&c), held);
        } else {
            assert_eq!(s, Some(Status::Ok), "{lines:?}");
            held = commands(&c);
        }
        read_all(&c);
        t = (k + 1) as f64 * STEP;
    }
}
