//! The FMI 3.0 C API in process, as a master calls it (no Python): the paper's move stepped
//! at 1 ms equals the run driver's run of the scenario, a checkpoint (fmi3GetFMUState)
//! replays exactly, and a refused parameter is fmi3Error with the CLI's message through the
//! logger. tests/fmu.rs at the root has FMPy call the same functions from the FMU archive.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::{c_char, c_void, CStr, CString};

use hydropos_core::model::Params;
use hydropos_core::run::{on_sample, run_scenario};
use hydropos_core::scenario::builtin;
use hydropos_core::sim::SimConfig;
use hydropos_fmu::api::*;
use hydropos_fmu::package::PARAMS_RESOURCE;
use hydropos_fmu::variables::{by_name, token};

unsafe extern "C" fn logger(
    env: *mut c_void,
    status: Status,
    cat: *const c_char,
    msg: *const c_char,
) {
    let log = unsafe { &mut *(env as *mut Vec<(Status, String, String)>) };
    let s = |p| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.push((status, s(cat), s(msg)));
}

struct Master {
    _dir: tempfile::TempDir,
    inst: *mut c_void,
    // boxed: the logger's environment pointer must not move when the Master does
    #[allow(clippy::box_collection)]
    log: Box<Vec<(Status, String, String)>>,
}

fn instantiate(params: &Params) -> Master {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(PARAMS_RESOURCE), params.to_toml()).unwrap();
    let mut log = Box::new(Vec::new());
    let res = CString::new(format!("{}/", dir.path().display())).unwrap();
    let tok = CString::new(token()).unwrap();
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            c"test".as_ptr(),
            tok.as_ptr(),
            res.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &mut *log as *mut _ as *mut c_void,
            Some(logger),
            std::ptr::null_mut(),
        )
    };
    assert!(!inst.is_null(), "{log:?}");
    Master {
        _dir: dir,
        inst,
        log,
    }
}

fn vr(name: &str) -> u32 {
    by_name(name).unwrap().vr
}

fn set_bool(m: &Master, name: &str, v: bool) {
    assert_eq!(unsafe { fmi3SetBoolean(m.inst, &vr(name), 1, &v, 1) }, OK);
}

fn get(m: &Master, name: &str) -> f64 {
    let mut v = 0.0;
    assert_eq!(
        unsafe { fmi3GetFloat64(m.inst, &vr(name), 1, &mut v, 1) },
        OK
    );
    v
}

fn step(m: &Master, t: f64, h: f64) -> Status {
    let (mut a, mut b, mut c, mut d) = (false, false, false, 0.0);
    unsafe { fmi3DoStep(m.inst, t, h, true, &mut a, &mut b, &mut c, &mut d) }
}

#[test]
fn the_paper_move_stepped_at_1_ms_is_the_run_drivers_and_a_checkpoint_replays() {
    let params = Params::paper().unwrap();
    let m = instantiate(&params);
    set_bool(&m, "valve_1", true);
    set_bool(&m, "valve_2", false);
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(m.inst, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(m.inst), OK);
    }
    let sc = builtin("paper_no_damper.toml").unwrap();
    let mut z = Vec::new();
    run_scenario(
        &params,
        &sc,
        SimConfig::default(),
        Some(1e-3),
        &mut on_sample(|s| {
            z.push(s.state.z);
            Ok(())
        }),
    )
    .unwrap();
    let mut state: *mut c_void = std::ptr::null_mut();
    let mut at_200 = 0.0;
    for k in 0..300 {
        if k == 100 {
            assert_eq!(unsafe { fmi3GetFMUState(m.inst, &mut state) }, OK);
        }
        assert_eq!(step(&m, k as f64 * 1e-3, 1e-3), OK, "{:?}", m.log);
        assert!((get(&m, "z") - z[k + 1]).abs() < 1e-12, "t = {} ms", k + 1);
        if k == 199 {
            at_200 = get(&m, "z");
        }
    }
    // back to 0.1 s and on to 0.2 s in one step: the same state (the solver's steps do not
    // depend on the communication points)
    assert_eq!(unsafe { fmi3SetFMUState(m.inst, state) }, OK);
    assert_eq!(step(&m, 0.1, 0.1), OK);
    assert!((get(&m, "z") - at_200).abs() < 1e-12);
    let mut f = 7;
    assert_eq!(
        unsafe { fmi3GetInt32(m.inst, &vr("friction"), 1, &mut f, 1) },
        OK
    );
    assert!((-1..=1).contains(&f));
    // a step from a time the FMU has not reached is refused
    assert_eq!(step(&m, 0.5, 1e-3), ERROR);
    unsafe {
        assert_eq!(fmi3FreeFMUState(m.inst, &mut state), OK);
        fmi3FreeInstance(m.inst);
    }
}

#[test]
fn a_refused_parameter_is_an_error_with_the_cli_message() {
    let params = Params::paper().unwrap();
    let m = instantiate(&params);
    let bad = -5.0;
    unsafe {
        assert_eq!(fmi3SetFloat64(m.inst, &vr("F_c"), 1, &bad, 1), OK);
        assert_eq!(
            fmi3EnterInitializationMode(m.inst, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(m.inst), ERROR);
    }
    let cli = Params::from_toml_str(
        hydropos_core::model::params::PAPER_TOML,
        "x",
        &["F_c=-5".into()],
    )
    .unwrap_err();
    assert_eq!(
        m.log.last().map(|(s, c, t)| (*s, c.as_str(), t.as_str())),
        Some((ERROR, "logStatusError", cli.message.as_str()))
    );
    // a parameter set while stepping and a wrong type are refused too
    let m2 = instantiate(&params);
    let one = 1.0;
    assert_eq!(
        unsafe { fmi3SetFloat64(m2.inst, &vr("valve_1"), 1, &one, 1) },
        ERROR
    );
    unsafe {
        fmi3FreeInstance(m.inst);
        fmi3FreeInstance(m2.inst);
    }
}

#[test]
fn a_wrong_instantiation_token_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut log: Vec<(Status, String, String)> = Vec::new();
    let res = CString::new(format!("{}/", dir.path().display())).unwrap();
    let inst = unsafe {
        fmi3InstantiateCoSimulation(
            c"t".as_ptr(),
            c"{other}".as_ptr(),
            res.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &mut log as *mut _ as *mut c_void,
            Some(logger),
            std::ptr::null_mut(),
        )
    };
    assert!(inst.is_null());
    assert!(log[0].2.contains("instantiationToken"), "{log:?}");
}
