//! The master on bad FMUs (issue 6, item 6), beyond `simulate.rs` and `run.rs`: a corrupted
//! (not just truncated) archive, a file that is no zip at all, a binary that is no shared
//! library, a GUID the binary refuses, an fmi2Discard mid-run (rows so far kept) — each one
//! clear error line and a non-zero exit — and fuzzes of the modelDescription, input-table and
//! SSP readers, which must answer every input with a result or an error, never a panic. Also the
//! importer's own contract: an instance outliving its `Fmu`, the FMU's printf-style log
//! messages, a `modelIdentifier` that would leave the unpacked folder, a Model-Exchange-only
//! FMU, signals, and results that would overwrite an input.

use ghv_harness::csv::InputTable;
use ghv_harness::fmu::{Fmu, Instance, StepResult};
use ghv_harness::model_description::ModelDescription;
use ghv_harness::{info, pack, ssd, ssp};
use ghv_system_tests::{
    assert_one_error_line, build_chatty, build_hold, build_hold_failing, build_lag,
    build_lag_with_xml, info_of, read_csv, run_ghv, run_ghv_with, LagVariant, LAG_XML,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::io::Write;
use std::path::Path;

const GHV: &str = env!("CARGO_BIN_EXE_ghv-under-test");

fn simulate(fmu: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    simulate_with(&[], fmu, out, extra)
}

/// [`simulate`] with the temporary folder `tmp` of its own (TMPDIR), to see what it leaves.
fn simulate_in(tmp: &Path, fmu: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    simulate_with(&[("TMPDIR", tmp.as_os_str())], fmu, out, extra)
}

fn simulate_with(
    env: &[(&str, &std::ffi::OsStr)],
    fmu: &Path,
    out: &Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run_ghv_with(GHV, args, env)
}

#[test]
fn corrupted_archive_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let mut bytes = std::fs::read(&fmu).unwrap();
    // Damage the compressed library inside the archive, leaving its directory intact.
    let name = b"binaries/linux64/Lag.so";
    let at = bytes.windows(name.len()).position(|w| w == name).unwrap() + name.len();
    for b in &mut bytes[at + 64..at + 128] {
        *b ^= 0xa5;
    }
    std::fs::write(&fmu, &bytes).unwrap();
    let out = dir.path().join("o.csv");
    // The archive's fault, not the temporary folder's (the damage surfaces as I/O).
    let r = simulate(&fmu, &out, &[]);
    assert_one_error_line(&r, &["Lag.fmu is not a readable FMU (zip) archive"]);
    assert!(!String::from_utf8_lossy(&r.stderr).contains("cannot unpack"));
    assert!(!out.exists(), "nothing to write before the FMU is loaded");
}

#[test]
fn a_file_that_is_no_zip_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("Noise.fmu");
    std::fs::write(
        &fmu,
        (0..4096u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 24) as u8)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    assert_one_error_line(
        &simulate(&fmu, &dir.path().join("o.csv"), &[]),
        &["Noise.fmu", "zip"],
    );
    std::fs::write(&fmu, b"").unwrap();
    assert_one_error_line(
        &simulate(&fmu, &dir.path().join("o.csv"), &[]),
        &["Noise.fmu"],
    );
}

#[test]
fn an_archive_without_a_model_description_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("Bare.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    zip.start_file(
        "binaries/linux64/Bare.so",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.write_all(b"\x7fELF").unwrap();
    zip.finish().unwrap();
    let needles = ["Bare.fmu/modelDescription.xml", "not in the archive"];
    assert_one_error_line(&simulate(&fmu, &dir.path().join("o.csv"), &[]), &needles);
    assert_one_error_line(&run_ghv(GHV, ["info", fmu.to_str().unwrap()]), &needles);
}

/// A model description the archive holds but this reader cannot inflate (a compression
/// method it lacks, here PKWARE's "shrunk", method 1) is no missing one: the error says what
/// the zip reader found.
#[test]
fn a_model_description_stored_by_an_unknown_method_is_one_error_line_saying_so() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("Odd.fmu");
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", stored).unwrap();
    zip.write_all(LAG_XML.as_bytes()).unwrap();
    let mut bytes = zip.finish().unwrap().into_inner();
    // The method field of the local header (offset 8) and of the central directory's (10).
    for (signature, offset) in [(b"PK\x03\x04", 8), (b"PK\x01\x02", 10)] {
        let at = bytes.windows(4).position(|w| w == signature).unwrap();
        bytes[at + offset..at + offset + 2].copy_from_slice(&1u16.to_le_bytes());
    }
    std::fs::write(&fmu, bytes).unwrap();
    let needles = [
        "Odd.fmu",
        "not a readable FMU (zip) archive",
        "ompression method",
    ];
    assert_one_error_line(&simulate(&fmu, &dir.path().join("o.csv"), &[]), &needles);
    assert_one_error_line(&run_ghv(GHV, ["info", fmu.to_str().unwrap()]), &needles);
}

#[test]
fn an_ssp_archive_where_an_fmu_is_expected_is_one_error_line_naming_its_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = dir.path().join("System.ssp");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&ssp).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    for name in ["SystemStructure.ssd", "resources/A.fmu", "resources/B.fmu"] {
        zip.start_file(name, opts).unwrap();
        zip.write_all(b"-").unwrap();
    }
    zip.finish().unwrap();
    let needles = [
        "System.ssp is an SSP archive",
        "not an FMU",
        "(resources/A.fmu, resources/B.fmu)",
    ];
    assert_one_error_line(&simulate(&ssp, &dir.path().join("o.csv"), &[]), &needles);
    // ghv info describes an SSP archive, and says when its system structure is broken.
    assert_one_error_line(
        &run_ghv(GHV, ["info", ssp.to_str().unwrap()]),
        &["System.ssp/SystemStructure.ssd is malformed"],
    );
}

#[test]
fn a_binary_that_is_no_shared_library_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("Lag.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(LAG_XML.as_bytes()).unwrap();
    zip.start_file("binaries/linux64/Lag.so", opts).unwrap();
    zip.write_all(b"\x7fELF but not really").unwrap();
    zip.finish().unwrap();
    assert_one_error_line(
        &simulate(&fmu, &dir.path().join("o.csv"), &[]),
        &["cannot load", "Lag.fmu"],
    );
}

/// A symbolic link in the archive (here its binary, pointing at a real lag library outside
/// the folder it would be unpacked into) is refused before anything is unpacked or loaded.
#[test]
fn a_symbolic_link_in_the_archive_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    // The library beside the lag's archive, which building it leaves there.
    build_lag(dir.path(), &LagVariant::default());
    let outside = dir.path().join("Lag.so");
    assert!(outside.is_file());
    let fmu = dir.path().join("Linked.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", opts).unwrap();
    zip.write_all(LAG_XML.as_bytes()).unwrap();
    zip.add_symlink("binaries/linux64/Lag.so", outside.to_str().unwrap(), opts)
        .unwrap();
    zip.finish().unwrap();
    assert_one_error_line(
        &simulate(&fmu, &dir.path().join("o.csv"), &[]),
        &["Linked.fmu", "binaries/linux64/Lag.so is a symbolic link"],
    );
}

#[test]
fn a_guid_the_binary_refuses_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let guid = LAG_XML
        .split("guid=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap();
    let xml = LAG_XML.replace(guid, "{00000000-0000-0000-0000-000000000000}");
    let fmu = build_lag_with_xml(dir.path(), xml);
    assert_one_error_line(
        &simulate(&fmu, &dir.path().join("o.csv"), &[]),
        &["fmi2Instantiate"],
    );
}

#[test]
fn discard_mid_run_is_one_error_line_and_keeps_the_rows_before_it() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold(dir.path(), "Hold", -1.0, 0.5, &[("y", "output", 1.0)]);
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "1", "--step", "0.1"]);
    assert_one_error_line(&r, &["discarded", "t = 0.5", "discard_at reached"]);
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["time", "y"]);
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times, (0..=5).map(|k| k as f64 * 0.1).collect::<Vec<_>>());
}

/// A step answered `fmi2Warning` goes on (FMI 2.0 §2.1.3: the computation can continue); one
/// whose FMU logged nothing about it is told by ghv itself, once per instance, not lost.
#[test]
fn a_warning_without_a_message_is_told_once() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_failing(
        dir.path(),
        "Quiet",
        (0.2, "WARNING"),
        &[("u", "input", 2.0), ("y", "output", 1.0)],
        &[("u", "y")],
    );
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "0.5", "--step", "0.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let stderr = String::from_utf8_lossy(&r.stderr);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines,
        [
            "ghv: warning: Quiet at t = 0.2 s: fmi2DoStep returned fmi2Warning and logged no \
          warning (told once per instance)"
        ]
    );
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 6, "every step completed");
}

/// FMI 2.0 §2.1.3: after `fmi2Fatal` no function of the FMU may be called, `fmi2FreeInstance`
/// included. The hold FMU aborts the process on any such call, so `ghv simulate` ending with
/// one error line and exit 1 (not a signal) shows it called nothing more; the rows before stay.
#[test]
fn after_a_fatal_step_the_fmu_is_never_called_again() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_failing(
        dir.path(),
        "Fatal",
        (0.5, "FATAL"),
        &[("u", "input", 2.0), ("y", "output", 1.0)],
        &[("u", "y")],
    );
    let out = dir.path().join("o.csv");
    // TMPDIR of its own: the unpacked FMU goes even though its instance is leaked, not freed.
    let tmp = tempfile::tempdir().unwrap();
    let r = simulate_in(tmp.path(), &fmu, &out, &["--t-end", "1", "--step", "0.1"]);
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(
        &r,
        &[
            "fmi2DoStep at t = 0.5 s returned fmi2Fatal",
            "fail_at reached",
        ],
    );
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 6);
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left {left:?}");

    // Through the API: every later call, and a new instance, is refused before the FMU.
    let fmu = Fmu::open(&fmu).unwrap();
    let mut inst = fmu.instantiate("fatal").unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let e = inst.do_step(0.5, 0.1).unwrap_err();
    assert!(e.is_fatal(), "{e}");
    let mut y = [0.0];
    let e = inst.get_real(&[3], &mut y).unwrap_err();
    assert!(
        e.is_fatal() && e.to_string().contains("fmi2GetReal not called"),
        "{e}"
    );
    let e = fmu.instantiate("another").err().unwrap();
    assert!(
        e.is_fatal() && e.to_string().contains("fmi2Instantiate not called"),
        "{e}"
    );
    drop(inst);
}

/// FMI 2.0 §4.2.3: a step answered `fmi2Pending` is awaited through
/// `fmi2GetStatus(fmi2DoStepStatus)`, with no other call meanwhile (the hold FMU aborts on
/// one), and its result is what that answer delivers: the flight is the synchronous one's.
#[test]
fn a_pending_step_is_awaited_and_its_result_kept() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [("u", "input", 2.0), ("y", "output", 1.0)];
    let copies = [("u", "y")];
    let pending = build_hold_failing(dir.path(), "Pending", (0.3, "PENDING"), &vars, &copies);
    let plain = build_hold_failing(dir.path(), "Plain", (-1.0, "ERROR"), &vars, &copies);
    let input = dir.path().join("u.csv");
    std::fs::write(&input, "time,u\n0,2\n0.45,5\n").unwrap();
    let mut flights = Vec::new();
    for fmu in [&pending, &plain] {
        let out = dir.path().join("o.csv");
        let args = [
            "--t-end",
            "1",
            "--step",
            "0.1",
            "--input",
            input.to_str().unwrap(),
        ];
        let r = simulate(fmu, &out, &args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert_eq!(String::from_utf8_lossy(&r.stderr), "");
        flights.push(read_csv(&out).1);
    }
    assert_eq!(flights[0].len(), 11);
    assert_eq!(flights[0], flights[1]);
    assert_eq!(
        flights[0].last().unwrap()[1],
        5.0,
        "the pending steps were done"
    );
}

/// A pending step the slave cannot report on (`fmi2GetStatus` answers fmi2Discard) is
/// cancelled, the step is the error, and the instance is then only freed: the hold FMU
/// aborts on any other call after a cancel, so exit 1 shows none was made.
#[test]
fn a_pending_step_the_slave_cannot_report_is_cancelled() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [("y", "output", 1.0)];
    let fmu = build_hold_failing(dir.path(), "Stuck", (0.3, "STUCK"), &vars, &[]);
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &["--t-end", "1", "--step", "0.1"]);
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(
        &r,
        &["fmi2GetStatus(fmi2DoStepStatus) of the pending step at t = 0.3 s returned fmi2Discard"],
    );
    assert_eq!(read_csv(&out).1.len(), 4);
}

/// A pending step the slave can neither report on nor cancel may still be running in it: the
/// instance is never called again, not even freed (the hold FMU aborts on any call after the
/// failed cancel, `fmi2FreeInstance` included, so exit 1 shows none was made), and the run
/// ends as with a cancelled step. The unpacked FMU, whose code may still run, stays until the
/// process's last act, which removes it.
#[test]
fn a_pending_step_the_slave_cannot_cancel_is_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let vars = [("y", "output", 1.0)];
    let fmu = build_hold_failing(dir.path(), "Runaway", (0.3, "UNCANCELLABLE"), &vars, &[]);
    let out = dir.path().join("o.csv");
    let r = simulate_in(tmp.path(), &fmu, &out, &["--t-end", "1", "--step", "0.1"]);
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(
        &r,
        &["fmi2GetStatus(fmi2DoStepStatus) of the pending step at t = 0.3 s returned fmi2Discard"],
    );
    assert_eq!(read_csv(&out).1.len(), 4);
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left {left:?}");
}

/// An initialised instance of the hold FMU `fmu` (value reference 2: its input `u`).
fn initialised(fmu: &Fmu, name: &str) -> Instance {
    let mut inst = fmu.instantiate(name).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// A snapshot takes its instance back to where it was made, and serves no other: not even an
/// instance made after its own was freed at the same address, with its snapshot at the same
/// address too (the hold FMU's fixed addresses, as an allocator reusing memory gives them).
#[test]
fn a_snapshot_serves_its_own_instance_only_even_after_that_is_freed() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [("u", "input", 2.0)];
    let fixed = (-1.0, "FIXED_ADDRESSES");
    let path = build_hold_failing(dir.path(), "Snap", fixed, &vars, &[]);
    let fmu = Fmu::open(&path).unwrap();
    let u = |inst: &Instance| {
        let mut v = [0.0];
        inst.get_real(&[2], &mut v).unwrap();
        v[0]
    };
    let mut a = initialised(&fmu, "a");
    let stale = a.get_fmu_state().unwrap();
    drop(a);
    let mut b = initialised(&fmu, "b");
    let kept = b.get_fmu_state().unwrap();
    b.set_real(&[2], &[7.0]).unwrap();
    let e = b.set_fmu_state(&stale).unwrap_err();
    assert!(
        e.to_string()
            .contains("fmi2SetFMUstate was given a snapshot of instance a"),
        "{e}"
    );
    assert_eq!(u(&b), 7.0, "a refused snapshot changes nothing");
    b.set_fmu_state(&kept).unwrap();
    assert_eq!(u(&b), 2.0);
    b.free_fmu_state(kept).unwrap();
    assert!(b.free_fmu_state(stale).is_err());
}

/// FMI 2.0 §2.1.3 allows no call after `fmi2Fatal`: when freeing a snapshot on an instance's
/// drop answers it, neither the next snapshot nor the instance is freed (the hold FMU aborts
/// the process on either), and the FMU takes no new instance.
#[test]
fn a_fatal_free_of_a_snapshot_on_drop_is_the_last_call() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [("u", "input", 2.0)];
    let path = build_hold_failing(
        dir.path(),
        "FreeFatal",
        (-1.0, "FATAL_FREE_STATE"),
        &vars,
        &[],
    );
    let fmu = Fmu::open(&path).unwrap();
    let mut inst = initialised(&fmu, "fatal");
    for _ in 0..2 {
        drop(inst.get_fmu_state().unwrap());
    }
    drop(inst);
    let e = fmu.instantiate("next").err().unwrap();
    assert!(
        e.is_fatal() && e.to_string().contains("fmi2Instantiate not called"),
        "{e}"
    );
}

/// After a cancelled step only `fmi2FreeInstance` may be called (FMI 2.0 §4.2.3): the drop frees
/// no snapshot (the hold FMU aborts on `fmi2FreeFMUstate` then), and a new instance works.
#[test]
fn after_a_cancelled_step_the_drop_frees_the_instance_only() {
    let dir = tempfile::tempdir().unwrap();
    let vars = [("u", "input", 2.0)];
    let path = build_hold_failing(dir.path(), "Cancelled", (0.0, "STUCK"), &vars, &[]);
    let fmu = Fmu::open(&path).unwrap();
    let mut inst = initialised(&fmu, "cancelled");
    drop(inst.get_fmu_state().unwrap());
    let e = inst.do_step(0.0, 0.1).unwrap_err();
    assert!(e.to_string().contains("of the pending step"), "{e}");
    drop(inst);
    let next = initialised(&fmu, "next");
    let mut v = [0.0];
    next.get_real(&[2], &mut v).unwrap();
    assert_eq!(v, [2.0]);
}

#[test]
fn an_instance_keeps_the_unpacked_fmu_after_the_fmu_is_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&build_chatty(dir.path(), "2.5")).unwrap();
    let mut inst = fmu.instantiate("chatty").unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    drop(fmu);
    // The step reads resources/gain.txt: the folder must still be there.
    assert_eq!(inst.do_step(0.0, 0.1).unwrap(), StepResult::Completed);
    let mut gain = [0.0];
    inst.get_real(&[0], &mut gain).unwrap();
    assert_eq!(gain, [2.5]);
}

/// `ghv simulate` of the chatty FMU with its messages shown; its stderr.
fn chatty_messages(extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_chatty(dir.path(), "0.125");
    let out = dir.path().join("o.csv");
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(["--t-end", "0.2", "--step", "0.1"]);
    args.extend(extra);
    let r = std::process::Command::new(GHV)
        .args(args)
        .env("RUST_LOG", "fmu=info")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(r.status.success(), "{stderr}");
    stderr
}

/// An FMU's warning reaches the user without `RUST_LOG`, once, as a `ghv: warning:` line with
/// the instance and the time (the chatty FMU warns in fmi2ExitInitializationMode, at the
/// start time), its control characters escaped; its information messages do not.
#[test]
fn fmu_warnings_are_shown_by_default_with_instance_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_chatty(dir.path(), "0.125");
    let out = dir.path().join("o.csv");
    let r = simulate(
        &fmu,
        &out,
        &[
            "--set",
            "pad=3",
            "--start-time",
            "0.5",
            "--t-end",
            "0.7",
            "--step",
            "0.1",
        ],
    );
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    assert_eq!(
        stderr.lines().collect::<Vec<_>>(),
        ["ghv: warning: Chatty at t = 0.5 s: pad [007]\\u{1b}[2K"]
    );
}

#[test]
fn fmu_log_messages_are_formatted_with_their_arguments_and_references_named() {
    let stderr = chatty_messages(&[]);
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines,
        [
            "fmu: info: Chatty [logAll] step 1 from t = 0 s: gain 0.125 (resources/gain.txt) 100% #1",
            "fmu: info: Chatty [logAll] step 2 from t = 0.1 s: gain 0.125 (resources/gain.txt) 100% #1",
        ]
    );
    // A message longer than the logger keeps is cut, and says so.
    let stderr = chatty_messages(&["--set", "pad=10000"]);
    let line = stderr.lines().find(|l| l.contains("pad [")).unwrap();
    let prefix = "fmu: warning: Chatty [logAll] pad [";
    assert!(line.starts_with(&format!("{prefix}0000")), "{line}");
    assert!(line.ends_with(" [... truncated]"), "{line}");
    assert_eq!(
        line.len(),
        prefix.len() - "pad [".len() + 4095,
        "4 KiB kept"
    );
}

#[test]
fn a_model_identifier_that_is_no_c_identifier_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace("modelIdentifier=\"Lag\"", "modelIdentifier=\"../../x\"");
    let fmu = build_lag_with_xml(dir.path(), xml);
    let out = dir.path().join("o.csv");
    let r = simulate(&fmu, &out, &[]);
    assert_one_error_line(&r, &["modelIdentifier=\"../../x\" is not a C identifier"]);
    let r = run_ghv(GHV, ["info", fmu.to_str().unwrap()]);
    assert_one_error_line(&r, &["not a C identifier"]);
}

#[test]
fn a_model_exchange_only_fmu_is_described_but_not_simulated() {
    let dir = tempfile::tempdir().unwrap();
    let xml = LAG_XML.replace(
        "<CoSimulation modelIdentifier=\"Lag\" canHandleVariableCommunicationStepSize=\"true\"\n      canNotUseMemoryManagementFunctions=\"false\"/>",
        "<ModelExchange modelIdentifier=\"Lag\"/>",
    );
    let fmu = build_lag_with_xml(dir.path(), xml);
    let text = info_of(GHV, &fmu);
    assert!(
        text.contains("FMI           2.0 Model Exchange only"),
        "{text}"
    );
    assert!(text.contains("Variables (6)"), "{text}");
    let r = simulate(&fmu, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(&r, &["not a Co-Simulation FMU", "ghv info describes it"]);
}

/// Starts `program` (ghv, or a command that execs it, keeping the pid, after any `NAME=VALUE`
/// environment settings for it, as `env` takes them) with `args`, TMPDIR
/// `tmpdir`, no stdin or stdout, stderr piped, and SIGINT, SIGTERM and SIGHUP at their default
/// disposition: ghv leaves ignored signals ignored, and these tests may run where they are (a
/// job in the background of a script ignores SIGINT).
fn spawn_with_default_signals(
    program: &[&str],
    args: &[&str],
    tmpdir: &Path,
) -> std::process::Child {
    std::process::Command::new("env")
        .arg("--default-signal=INT,TERM,HUP")
        .args(program)
        .args(args)
        .env("TMPDIR", tmpdir)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `signal` (a `kill` name) to `child` `times` times in one `kill`.
fn send(signal: &str, child: &std::process::Child, times: usize) {
    let status = std::process::Command::new("kill")
        .arg(format!("-{signal}"))
        .args(std::iter::repeat_n(child.id().to_string(), times))
        .status()
        .unwrap();
    assert!(status.success(), "kill -{signal}");
}

/// Waits until `file` has `lines` lines (ghv is stepping past them); fails if `child` exits
/// first (`env` without `--default-signal`, coreutils before 8.31, exits at once) or after
/// 60 s.
fn wait_for_lines(child: &mut std::process::Child, file: &Path, lines: usize) {
    let started = std::time::Instant::now();
    while std::fs::read_to_string(file).map_or(0, |t| t.lines().count()) < lines {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            if let Some(mut e) = child.stderr.take() {
                std::io::Read::read_to_string(&mut e, &mut stderr).unwrap();
            }
            panic!("ghv (or env) exited before stepping: {status}: {stderr}");
        }
        assert!(started.elapsed().as_secs() < 60, "ghv never got there");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Runs ghv with `args` and TMPDIR a folder of its own, sends it `signal` (a `kill` name)
/// `times` times in a row once `watched` has 10 lines (so that it is stepping), and checks
/// that it stopped with one error line and left nothing in TMPDIR.
fn interrupt(args: &[&str], watched: &Path, signal: &str, times: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let _ = std::fs::remove_file(watched); // An earlier run's.
    let mut child = spawn_with_default_signals(&[GHV], args, tmp.path());
    wait_for_lines(&mut child, watched, 10);
    assert!(
        std::fs::read_dir(tmp.path()).unwrap().count() > 0,
        "the unpacked FMUs are in TMPDIR"
    );
    send(signal, &child, times);
    let r = child.wait_with_output().unwrap();
    assert_one_error_line(&r, &["interrupted at t = "]);
    assert_eq!(r.status.code(), Some(1), "SIG{signal}: exit status");
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "SIG{signal} left {left:?}");
}

#[test]
fn a_signal_stops_the_run_and_removes_the_unpacked_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let (fmu, out_arg) = (fmu.to_str().unwrap(), out.to_str().unwrap());
    // SIGTERM twice at once is what `timeout` sends (to ghv, then to its process group): one
    // request to stop, not the second signal that exits at once.
    for (signal, times) in [("INT", 1), ("TERM", 1), ("TERM", 2)] {
        let args = [
            "simulate", fmu, "--out", out_arg, "--t-end", "1e6", "--step", "0.001",
        ];
        interrupt(&args, &out, signal, times);
    }
    // ghv run's flight loop too, on this build's FMUs.
    let results = dir.path().join("paper");
    let args = [
        "run", "--method", "m1", "--dv", "0", "--dh", "0", "--t-end", "1e5",
    ];
    let args: Vec<&str> = args
        .into_iter()
        .chain(["--out", results.to_str().unwrap()])
        .collect();
    interrupt(&args, &results.join("M1.csv"), "INT", 1);
}

/// The signal dispositions Linux reports for process `pid` (`/proc/<pid>/status`): whether
/// signal `n` is ignored (`SigIgn`) and whether it is caught (`SigCgt`).
#[cfg(target_os = "linux")]
fn disposition(pid: u32, n: u32) -> (bool, bool) {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let bit = |key: &str| {
        let mask = status
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .unwrap_or_else(|| panic!("no {key} in {status}"))
            .trim();
        u64::from_str_radix(&mask[mask.len() - 16..], 16).unwrap() >> (n - 1) & 1 == 1
    };
    (bit("SigIgn:"), bit("SigCgt:"))
}

/// A signal the parent ignores stays ignored: under `nohup` a hangup leaves the run going, and
/// SIGINT still stops it.
#[test]
#[cfg(target_os = "linux")]
fn a_hangup_under_nohup_leaves_the_run_going() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let out = dir.path().join("o.csv");
    let (fmu, out_arg) = (fmu.to_str().unwrap(), out.to_str().unwrap());
    let args = [
        "simulate", fmu, "--out", out_arg, "--t-end", "1e6", "--step", "0.001",
    ];
    // env and nohup exec ghv: the child's pid is ghv's.
    let mut child = spawn_with_default_signals(&["nohup", GHV], &args, dir.path());
    wait_for_lines(&mut child, &out, 10);
    // Stepping, ghv has set its handlers: SIGHUP (1) is still ignored, SIGINT (2) caught.
    // This holds however loaded the machine is, where the wait below may be too short to
    // see a hangup that ends the run.
    let (sighup, sigint) = (disposition(child.id(), 1), disposition(child.id(), 2));
    assert_eq!((sighup, sigint), ((true, false), (false, true)));
    send("HUP", &child, 1);
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "a hangup under nohup ended ghv"
    );
    send("INT", &child, 1);
    let r = child.wait_with_output().unwrap();
    assert_one_error_line(&r, &["interrupted at t = "]);
    assert_eq!(r.status.code(), Some(1));
}

/// `ghv simulate` of a hold FMU `identifier` whose step from t = 0.05 s ends in `status`
/// (`build_hold_failing`), once that step has begun (the FMU's mark file says so, not the
/// rows before it: ghv checks for a signal between writing a row and stepping); the folders
/// of the FMU and of the run's TMPDIR, which must outlive the child.
fn simulate_until_held(
    identifier: &str,
    status: &str,
) -> (std::process::Child, [tempfile::TempDir; 2]) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_hold_failing(
        dir.path(),
        identifier,
        (0.05, status),
        &[("y", "output", 0.0)],
        &[],
    );
    let out = dir.path().join("o.csv");
    let (fmu, out_arg) = (fmu.to_str().unwrap(), out.to_str().unwrap());
    let args = [
        "simulate", fmu, "--out", out_arg, "--t-end", "1", "--step", "0.01",
    ];
    let tmp = tempfile::tempdir().unwrap();
    let mark = format!("HOLD_MARK={}", dir.path().join("held").display());
    let mut child = spawn_with_default_signals(&[&mark, GHV], &args, tmp.path());
    wait_for_lines(&mut child, &dir.path().join("held"), 1);
    (child, [dir, tmp])
}

/// A step that does not return (an FMU stuck in a call) never lets the loop see a request to
/// stop: a second signal half a second or more after the first exits at once (status 130),
/// while two sent together, as `timeout` sends them, stay one request.
#[test]
fn a_second_signal_exits_a_run_stuck_in_a_step() {
    let (mut child, [_dir, tmp]) = simulate_until_held("Stuck", "BLOCK");
    send("INT", &child, 2);
    // Taken once the signals are sent: ghv's clock for the first starts later still.
    let first = std::time::Instant::now();
    std::thread::sleep(std::time::Duration::from_millis(200));
    assert!(
        child.try_wait().unwrap().is_none(),
        "ghv exited on signals sent together"
    );
    std::thread::sleep(std::time::Duration::from_millis(1000).saturating_sub(first.elapsed()));
    // Sent again every 0.6 s until ghv exits: one of them is half a second after ghv noted the
    // first however late its signal thread ran, so a loaded machine cannot make it fail.
    let waited = std::time::Instant::now();
    let mut sent = None::<std::time::Instant>;
    while child.try_wait().unwrap().is_none() {
        assert!(
            waited.elapsed().as_secs() < 10,
            "a second signal did not end ghv"
        );
        if sent.is_none_or(|at| at.elapsed().as_millis() >= 600) {
            send("INT", &child, 1);
            sent = Some(std::time::Instant::now());
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let r = child.wait_with_output().unwrap();
    assert_eq!(r.status.code(), Some(130));
    assert_one_error_line(&r, &["interrupted twice: exiting now"]);
    // Removed, though the stuck step was still running in the binary loaded from it.
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left {left:?}");
}

/// A signal while a step is pending (`fmi2Pending`, the slave still computing) cancels the
/// step (`fmi2CancelStep`) and ends the run: one error line, exit 1, the unpacked FMU removed.
/// The hold FMU aborts on any call but `fmi2FreeInstance` after the cancel, so the clean exit
/// shows ghv called nothing else.
#[test]
fn a_signal_cancels_a_pending_step() {
    let (child, [_, tmp]) = simulate_until_held("Waiting", "WAITING");
    send("INT", &child, 1);
    let r = child.wait_with_output().unwrap();
    assert_one_error_line(
        &r,
        &["Waiting: interrupted while its step at t = 0.05 s was pending; the step is cancelled"],
    );
    assert_eq!(r.status.code(), Some(1));
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "left {left:?}");
}

#[test]
fn a_result_path_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let before = std::fs::read(&fmu).unwrap();
    // The same file by another path.
    let other_path = dir.path().join(".").join("Lag.fmu");
    let r = simulate(&fmu, &other_path, &[]);
    assert_one_error_line(&r, &["is the FMU", "would destroy it"]);
    assert_eq!(std::fs::read(&fmu).unwrap(), before);
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,u\n0,1\n").unwrap();
    let r = simulate(&fmu, &input, &["--input", input.to_str().unwrap()]);
    assert_one_error_line(&r, &["is the input file"]);
    assert_eq!(std::fs::read_to_string(&input).unwrap(), "time,u\n0,1\n");
    // A hard link has a canonical path of its own, yet it is the same file.
    let linked = dir.path().join("linked.csv");
    std::fs::hard_link(&fmu, &linked).unwrap();
    let r = simulate(&fmu, &linked, &[]);
    assert_one_error_line(&r, &["is the FMU", "would destroy it"]);
    assert_eq!(std::fs::read(&fmu).unwrap(), before);
}

/// A named pipe `rows` made in `dir`.
fn named_pipe(dir: &Path) -> std::path::PathBuf {
    let pipe = dir.join("rows");
    let made = std::process::Command::new("mkfifo")
        .arg(&pipe)
        .status()
        .unwrap();
    assert!(made.success());
    pipe
}

/// A named pipe as the result: the check that it is no input must not open it (a second
/// reader would wait for a writer for ever); the rows go to whoever reads the pipe.
#[test]
fn a_named_pipe_as_the_result_is_written_not_waited_on() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let pipe = named_pipe(dir.path());
    let reader = {
        let pipe = pipe.clone();
        std::thread::spawn(move || std::fs::read_to_string(pipe).unwrap())
    };
    let r = simulate(&fmu, &pipe, &["--t-end", "0.05"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rows = reader.join().unwrap();
    assert!(
        rows.starts_with("time,") && rows.lines().count() > 2,
        "{rows}"
    );
}

/// A result pipe whose reader quits early is a result not written: an error (stdout's reader
/// quitting, `ghv trim | head -1`, is none).
#[test]
fn a_result_pipe_whose_reader_quits_is_an_error() {
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let pipe = named_pipe(dir.path());
    let reader = {
        let pipe = pipe.clone();
        std::thread::spawn(move || {
            let mut first = String::new();
            std::io::BufReader::new(std::fs::File::open(pipe).unwrap())
                .read_line(&mut first)
                .unwrap();
            first
        })
    };
    let r = simulate(&fmu, &pipe, &["--t-end", "100", "--step", "0.001"]);
    assert!(reader.join().unwrap().starts_with("time,"));
    assert_eq!(r.status.code(), Some(1), "{r:?}");
    assert_one_error_line(&r, &["rows", "Broken pipe"]);
}

#[test]
fn messages_say_what_is_wrong_in_their_own_words() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    std::fs::write(&file, "").unwrap();
    for command in ["pack", "run"] {
        let r = run_ghv(GHV, [command, "--out", file.to_str().unwrap()]);
        assert_one_error_line(&r, &["afile is a file, not a folder"]);
    }
    // A wrong-platform FMU says what it has.
    let no_binary = build_lag(
        dir.path(),
        &LagVariant {
            omit_binary: true,
            ..Default::default()
        },
    );
    let r = simulate(&no_binary, &dir.path().join("o.csv"), &[]);
    assert_one_error_line(
        &r,
        &["no binary binaries/linux64/Lag.so", "its binaries: none"],
    );
    // Warnings are lines like the errors.
    let fmu = build_lag(dir.path(), &LagVariant::default());
    let r = simulate(&fmu, &dir.path().join("o.csv"), &["--set", "end_at=0.5"]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{stderr}");
    // The slave's own word on why it ended comes first, once, then the master's.
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert_eq!(
        lines[0], "ghv: warning: Lag at t = 0.49 s: end_at reached",
        "{stderr}"
    );
    assert!(
        lines[1].starts_with("ghv: warning: Lag ended the simulation at t = 0.5 s"),
        "{stderr}"
    );
    // Usage errors are clap's, with its status 2: a missing argument, and a malformed one.
    let r = run_ghv(GHV, ["simulate"]);
    assert_eq!(r.status.code(), Some(2));
    let fmu = fmu.to_str().unwrap();
    for args in [
        vec!["simulate", fmu, "--set", "tau"],
        vec!["run", "--set", "=1"],
        vec!["run", "--set-plant", "C_Pde"],
    ] {
        let r = run_ghv(GHV, &args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {r:?}");
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert!(stderr.contains("expected NAME=VALUE"), "{stderr}");
    }
}

/// The model descriptions the reader must survive damaged versions of.
fn corpus() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription");
    let mut texts: Vec<String> = ["ElasticGHV.xml", "AdaptivePIF.xml"]
        .iter()
        .map(|f| std::fs::read_to_string(root.join(f)).unwrap())
        .collect();
    texts.push(LAG_XML.to_string());
    texts
}

/// A change to a document: at a position (taken modulo its length) delete, duplicate or
/// insert a fragment, or truncate.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, &'static str),
    Truncate(usize),
    Byte(usize, u8),
}

const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</ScalarVariable>",
    "<ScalarVariable name=\"x\" valueReference=\"1\">",
    "<Real/>",
    "<Integer start=\"9999999999999\"/>",
    "<Real start=\"nan\"/>",
    "\"",
    "=",
    " valueReference=\"-1\"",
    " causality=\"bogus\"",
    " variability=\"\"",
    "&amp;",
    "&bogus;",
    "<![CDATA[x]]>",
    "<!-- c -->",
    "<?pi?>",
    "<Vendor><Tool x=\"1\"/></Vendor>",
    "\u{0}",
    "é",
    "<fmiModelDescription fmiVersion=\"2.0\">",
    "<ModelVariables>",
    "</ModelVariables>",
    "<CoSimulation modelIdentifier=\"\"/>",
    " modelIdentifier=\"../../x\"",
];

/// Edits that insert one of `fragments`.
fn edit(fragments: &'static [&'static str]) -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1..64usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 1..256usize).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        (any::<usize>(), prop::sample::select(fragments)).prop_map(|(a, f)| Edit::Insert(a, f)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Byte(a, b)),
    ]
}

fn apply(doc: &str, edits: &[Edit]) -> String {
    let mut b = doc.as_bytes().to_vec();
    for e in edits {
        let at = |a: usize| if b.is_empty() { 0 } else { a % b.len() };
        match *e {
            Edit::Delete(a, n) => {
                let a = at(a);
                b.drain(a..(a + n).min(b.len()));
            }
            Edit::Duplicate(a, n) => {
                let a = at(a);
                let piece = b[a..(a + n).min(b.len())].to_vec();
                b.splice(a..a, piece);
            }
            Edit::Insert(a, f) => {
                let a = at(a);
                b.splice(a..a, f.bytes());
            }
            Edit::Truncate(a) => b.truncate(at(a)),
            Edit::Byte(a, x) => {
                if !b.is_empty() {
                    let a = at(a);
                    b[a] = x;
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Runs `read` on `docs` damaged by 1 to `max_edits` edits inserting `fragments` (fixed seed;
/// the number of cases from `cases_var`, else 3000). `read` says whether the damaged text was
/// accepted; a panic in it fails the case, and proptest shrinks it to a minimal edit list.
/// Both outcomes must occur, so that the edits neither always break nor never touch the
/// documents. Returns the number of damaged texts accepted.
fn fuzz_reader(
    cases_var: &str,
    seed: u8,
    docs: &[String],
    fragments: &'static [&'static str],
    max_edits: usize,
    read: impl Fn(&str) -> Result<bool, TestCaseError>,
) -> u32 {
    let cases = std::env::var(cases_var).map_or(3000, |s| s.parse().unwrap());
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let accepted = std::cell::Cell::new(0u32);
    let strategy = (
        0..docs.len(),
        prop::collection::vec(edit(fragments), 1..max_edits + 1),
    );
    runner
        .run(&strategy, |(d, edits)| {
            if read(&apply(&docs[d], &edits))? {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    assert!(
        accepted.get() > 0 && accepted.get() < cases,
        "{} of {cases} accepted",
        accepted.get()
    );
    for doc in docs {
        assert!(read(doc).unwrap(), "the undamaged documents are accepted");
    }
    accepted.get()
}

#[test]
fn model_description_reader_never_panics_on_damaged_xml() {
    fuzz_reader("GHV_XML_FUZZ_CASES", 7, &corpus(), FRAGMENTS, 5, |text| {
        Ok(ModelDescription::parse(text).is_ok())
    });
}

/// Pieces of CSV that input tables get wrong: separators, quotes, line ends, words and
/// numbers a reader must refuse or read right.
const CSV_FRAGMENTS: &[&str] = &[
    ",", "\"", "\n", "\r\n", "\n\n", " ", "time", "true", "FALSE", "NaN", "-inf", "1e309", "-0",
    "\"a,b\"", "\"\"", "0.5", "\u{0}", "é", "\u{feff}",
];

#[test]
fn input_table_reader_never_panics_on_damaged_csv() {
    let docs = [
        "time,u\n0,1\n0.5,2\n",
        "time,\"a[1,2]\",b\n0,1.5,true\n1,-2,false\n2,3,1\n",
        "time,x\r\n0,0.25\r\n\r\n0.3,-1e-7\r\n",
    ]
    .map(String::from);
    fuzz_reader("GHV_CSV_FUZZ_CASES", 11, &docs, CSV_FRAGMENTS, 3, |text| {
        let Ok(table) = InputTable::parse(text, Path::new("in.csv")) else {
            return Ok(false);
        };
        // Every time reads a full row, before, inside and after the table.
        for t in [-10.0, 0.0, 0.3, 0.7, 1e9] {
            prop_assert_eq!(table.at(t).len(), table.names.len());
        }
        Ok(true)
    });
}

/// Pieces of SSD that a system description gets wrong: its namespaces, elements a reader must
/// find or skip, references to elements, connectors and files that are not there, and values
/// that are no numbers.
const SSD_FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "\"",
    "=",
    "</ssd:Connection>",
    "<ssd:Connection startElement=\"X\" startConnector=\"V\" endElement=\"AdaptivePIF\" endConnector=\"q\"/>",
    "<ssd:Connection startConnector=\"V\" endConnector=\"V\"/>",
    "<ssd:Component name=\"C\" source=\"resources/none.fmu\"/>",
    "<ssd:Component name=\"D\" source=\"resources/ElasticGHV.fmu\"><ssd:Connectors><ssd:Connector name=\"nope\" kind=\"input\"/></ssd:Connectors></ssd:Component>",
    "<ssd:System name=\"inner\"/>",
    "<ssd:ParameterBinding source=\"values.ssv\"/>",
    "<ssv:Parameter name=\"V_ref\"><ssv:Real value=\"nan\"/></ssv:Parameter>",
    "<ssv:Parameter name=\"x\"/>",
    " source=\"\"",
    " source=\"../../etc/passwd\"",
    " kind=\"output\"",
    " kind=\"bogus\"",
    " startTime=\"x\"",
    " stopTime=\"-1e309\"",
    " xmlns:ssd=\"bogus\"",
    "<ssc:Annotation type=\"org.openmodelica\"><oms:Annotations><oms:SimulationInformation><oms:FixedStepMaster stepSize=\"x\"/></oms:SimulationInformation></oms:Annotations></ssc:Annotation>",
    "<ssc:Annotation type=\"com.opensimulationplatform\"><osp:Algorithm/></ssc:Annotation>",
    "<osp:FixedStepAlgorithm/>",
    " baseStepSize=\"nan\"",
    " type=\"\"",
    "&amp;",
    "&bogus;",
    "<![CDATA[x]]>",
    "<!-- c -->",
    "\u{0}",
    "é",
];

/// The SSP archive `ghv pack` writes, with the system description damaged: `ghv info`'s reader
/// and report answer each with a report or an error. The archive holds both FMUs as archives
/// of their model descriptions only, so that the report's checks against them run.
#[test]
fn ssp_reader_and_report_never_panic_on_a_damaged_system_description() {
    let plant = pack::PLANT.description().unwrap();
    let controller = pack::CONTROLLER.description().unwrap();
    let ssd_text = ssp::PaperCase::new(&plant, &controller)
        .unwrap()
        .system_structure()
        .unwrap();
    let fmu_of = |xml: &str| {
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        zip.start_file(
            "modelDescription.xml",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        zip.write_all(xml.as_bytes()).unwrap();
        zip.finish().unwrap().into_inner()
    };
    let fmus = [
        ("resources/ElasticGHV.fmu", fmu_of(pack::PLANT.xml)),
        ("resources/AdaptivePIF.fmu", fmu_of(pack::CONTROLLER.xml)),
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("PaperCase.ssp");
    let with_problems = std::cell::Cell::new(0u32);
    let accepted = fuzz_reader(
        "GHV_SSD_FUZZ_CASES",
        13,
        &[ssd_text],
        SSD_FRAGMENTS,
        4,
        |text| {
            let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
            zip.start_file(
                "SystemStructure.ssd",
                zip::write::SimpleFileOptions::default(),
            )
            .unwrap();
            zip.write_all(text.as_bytes()).unwrap();
            for (name, bytes) in &fmus {
                zip.start_file(*name, zip::write::SimpleFileOptions::default())
                    .unwrap();
                zip.write_all(bytes).unwrap();
            }
            zip.finish().unwrap();
            match ssd::read(&path) {
                Ok(system) => {
                    let report = info::system_report(&system);
                    prop_assert!(report.contains(&system.name), "{}", report);
                    if !report.contains("Problems (0)") {
                        with_problems.set(with_problems.get() + 1);
                    }
                    Ok(true)
                }
                Err(e) => {
                    let message = e.to_string();
                    prop_assert!(message.contains("PaperCase.ssp"), "{}", message);
                    Ok(false)
                }
            }
        },
    );
    // The damage reaches the report's checks as well as the reader: some systems it reads
    // have problems to report, and some have none.
    assert!(
        with_problems.get() > 0 && with_problems.get() < accepted,
        "{} of {accepted} read systems with problems",
        with_problems.get()
    );
}
