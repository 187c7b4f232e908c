//! The FMI 3.0 C API (fmi3Functions.h), by hand.
//!
//! Why by hand and not rust-fmi's `fmi-export`: that crate derives an FMU from a struct whose
//! fields are the variables (its `FmuModel` derive macro), so the variables would be listed a
//! second time beside the project's tables, where a macro cannot read them; it steps the
//! model's equations with its own integration, where this FMU must drive the project's run
//! driver (Radau IIA with the stick/slip, hole and stop events, [`hydropos_core::run`]); and it
//! packs the FMU with its own cargo subcommand, where `hydropos fmu` writes it. The C API of a
//! co-simulation FMU is a few dozen small functions over one [`Instance`]; the ones a
//! co-simulation FMU without event mode or clocks does not offer answer fmi3Error with a log
//! line saying so.
//!
//! Every function catches a panic (an unwind must not cross the C boundary): it is reported
//! as fmi3Fatal.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use hydropos_core::model::Params;

use crate::instance::Instance;
use crate::variables::{self, Kind, Value};

pub type Status = i32;
pub const OK: Status = 0;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

pub type LogCallback =
    Option<unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char)>;

/// What the master hands the FMU, and the instance.
pub struct Fmu {
    env: *mut c_void,
    logger: LogCallback,
    logging_on: bool,
    pub instance: Instance,
    /// The strings last returned by fmi3GetString (valid until the next call).
    strings: Vec<CString>,
}

impl Fmu {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(cb) = self.logger else { return };
        let (Ok(cat), Ok(msg)) = (
            CString::new(category),
            CString::new(message.replace('\0', " ")),
        ) else {
            return;
        };
        // SAFETY: the callback and its environment are the master's, given at instantiation.
        unsafe { cb(self.env, status, cat.as_ptr(), msg.as_ptr()) };
    }

    /// Errors go to the logger whether or not debug logging is on: a refused parameter must
    /// reach the user.
    fn error(&self, message: &str) -> Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }

    fn events(&self, events: &[hydropos_core::run::ModelEvent]) {
        if self.logging_on {
            for e in events {
                self.log(OK, "logEvents", &format!("t = {:.6} s: {}", e.t, e.text));
            }
        }
    }
}

fn guard(f: impl FnOnce() -> Status) -> Status {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(FATAL)
}

unsafe fn fmu<'a>(instance: *mut c_void) -> Option<&'a mut Fmu> {
    // SAFETY: the pointer is one fmi3InstantiateCoSimulation returned (or null).
    unsafe { (instance as *mut Fmu).as_mut() }
}

unsafe fn text(s: *const c_char) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: a NUL-terminated string from the master.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

static VERSION: &CStr = c"3.0";

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// The parameter set shipped in the FMU's resources.
fn shipped_params(resource_path: Option<String>) -> Result<Params, String> {
    let dir = resource_path
        .ok_or("the master gave no resourcePath: the FMU's parameter set (resources/params.toml) cannot be found")?;
    // FMI 3.0 passes a native path; a file URI is accepted too (older masters).
    let dir = dir.strip_prefix("file://").unwrap_or(&dir).to_string();
    let path = PathBuf::from(dir).join(crate::package::PARAMS_RESOURCE);
    Params::load(&path, &[]).map_err(|e| e.to_string())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: LogCallback,
    _intermediate_update: *mut c_void,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        let mut fmu = Fmu {
            env: instance_environment,
            logger: log_message,
            logging_on,
            instance: Instance::new(Params::paper().map_err(|e| e.to_string()).ok()?),
            strings: Vec::new(),
        };
        // SAFETY: strings from the master.
        let token = unsafe { text(instantiation_token) }.unwrap_or_default();
        if token != variables::token() {
            fmu.error(&format!(
                "instantiationToken {token} is not this library's {}: the binary was built \
                 from other sources than the modelDescription.xml it is shipped with; write \
                 the FMU again with `hydropos fmu`",
                variables::token()
            ));
            return None;
        }
        if event_mode_used {
            fmu.error("event mode is not supported by this FMU (hasEventMode = false)");
            return None;
        }
        match shipped_params(unsafe { text(resource_path) }) {
            Ok(p) => fmu.instance = Instance::new(p),
            Err(e) => {
                fmu.error(&e);
                return None;
            }
        }
        Some(Box::into_raw(Box::new(fmu)) as *mut c_void)
    }));
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if instance.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        // SAFETY: made by Box::into_raw in fmi3InstantiateCoSimulation, freed once.
        drop(unsafe { Box::from_raw(instance as *mut Fmu) });
    });
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    guard(|| match unsafe { fmu(instance) } {
        Some(f) => {
            f.logging_on = logging_on;
            OK
        }
        None => ERROR,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    tolerance_defined: bool,
    tolerance: f64,
    _start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        match f
            .instance
            .enter_initialization(tolerance_defined.then_some(tolerance))
        {
            Ok(()) => OK,
            Err(e) => f.error(&e),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        match f.instance.exit_initialization() {
            Ok(ev) => {
                f.events(&ev);
                OK
            }
            Err(e) => f.error(&e),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        let status = match f
            .instance
            .do_step(current_communication_point, communication_step_size)
        {
            Ok(ev) => {
                f.events(&ev);
                OK
            }
            Err(e) => f.error(&e),
        };
        // SAFETY: out-pointers from the master (each may be null).
        unsafe {
            if let Some(p) = event_handling_needed.as_mut() {
                *p = false;
            }
            if let Some(p) = terminate_simulation.as_mut() {
                *p = false;
            }
            if let Some(p) = early_return.as_mut() {
                *p = false;
            }
            if let Some(p) = last_successful_time.as_mut() {
                *p = f.instance.time();
            }
        }
        status
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> Status {
    guard(|| match unsafe { fmu(instance) } {
        Some(f) => {
            f.instance.terminate();
            OK
        }
        None => ERROR,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: *mut c_void) -> Status {
    guard(|| match unsafe { fmu(instance) } {
        Some(f) => {
            f.instance.reset();
            OK
        }
        None => ERROR,
    })
}

/// Getters and setters of one FMI type over [`Instance::get`] and [`Instance::set`].
macro_rules! access {
    ($get:ident, $set:ident, $t:ty, $kind:expr, $wrap:expr, $unwrap:pat => $out:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            instance: *mut c_void,
            vrs: *const u32,
            n_vrs: usize,
            values: *mut $t,
            n_values: usize,
        ) -> Status {
            guard(|| {
                let Some(f) = (unsafe { fmu(instance) }) else {
                    return ERROR;
                };
                if n_vrs == 0 {
                    return OK;
                }
                if vrs.is_null() || values.is_null() || n_values < n_vrs {
                    return f.error(concat!(
                        stringify!($get),
                        ": null arrays or nValues < nValueReferences"
                    ));
                }
                // SAFETY: arrays of the lengths the master gives.
                let vrs = unsafe { std::slice::from_raw_parts(vrs, n_vrs) };
                let values = unsafe { std::slice::from_raw_parts_mut(values, n_values) };
                for (vr, slot) in vrs.iter().zip(values.iter_mut()) {
                    match f.instance.get(*vr, $kind) {
                        Ok($unwrap) => *slot = $out,
                        Ok(_) => {}
                        Err(e) => return f.error(&e),
                    }
                }
                OK
            })
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            instance: *mut c_void,
            vrs: *const u32,
            n_vrs: usize,
            values: *const $t,
            n_values: usize,
        ) -> Status {
            guard(|| {
                let Some(f) = (unsafe { fmu(instance) }) else {
                    return ERROR;
                };
                if n_vrs == 0 {
                    return OK;
                }
                if vrs.is_null() || values.is_null() || n_values < n_vrs {
                    return f.error(concat!(
                        stringify!($set),
                        ": null arrays or nValues < nValueReferences"
                    ));
                }
                // SAFETY: arrays of the lengths the master gives.
                let vrs = unsafe { std::slice::from_raw_parts(vrs, n_vrs) };
                let values = unsafe { std::slice::from_raw_parts(values, n_values) };
                for (vr, v) in vrs.iter().zip(values.iter()) {
                    if let Err(e) = f.instance.set(*vr, $wrap(*v)) {
                        return f.error(&e);
                    }
                }
                OK
            })
        }
    };
}

access!(fmi3GetFloat64, fmi3SetFloat64, f64, Kind::Float64, Value::F, Value::F(x) => x);
access!(fmi3GetInt32, fmi3SetInt32, i32, Kind::Int32, Value::I, Value::I(x) => x);
access!(fmi3GetBoolean, fmi3SetBoolean, bool, Kind::Boolean, Value::B, Value::B(x) => x);

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: *mut c_void,
    vrs: *const u32,
    n_vrs: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        if n_vrs == 0 {
            return OK;
        }
        if vrs.is_null() || values.is_null() || n_values < n_vrs {
            return f.error("fmi3GetString: null arrays or nValues < nValueReferences");
        }
        // SAFETY: arrays of the lengths the master gives.
        let vrs = unsafe { std::slice::from_raw_parts(vrs, n_vrs) };
        let values = unsafe { std::slice::from_raw_parts_mut(values, n_values) };
        f.strings.clear();
        for vr in vrs {
            match f.instance.get(*vr, Kind::String) {
                Ok(Value::S(s)) => f.strings.push(CString::new(s).unwrap_or_default()),
                Ok(_) => f.strings.push(CString::default()),
                Err(e) => return f.error(&e),
            }
        }
        for (slot, s) in values.iter_mut().zip(&f.strings) {
            *slot = s.as_ptr();
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: *mut c_void,
    vrs: *const u32,
    n_vrs: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        if n_vrs == 0 {
            return OK;
        }
        if vrs.is_null() || values.is_null() || n_values < n_vrs {
            return f.error("fmi3SetString: null arrays or nValues < nValueReferences");
        }
        // SAFETY: arrays of the lengths the master gives.
        let vrs = unsafe { std::slice::from_raw_parts(vrs, n_vrs) };
        let values = unsafe { std::slice::from_raw_parts(values, n_values) };
        for (vr, v) in vrs.iter().zip(values) {
            let s = unsafe { text(*v) }.unwrap_or_default();
            if let Err(e) = f.instance.set(*vr, Value::S(s)) {
                return f.error(&e);
            }
        }
        OK
    })
}

/// fmi3GetFMUState: a copy of the instance (the run driver is an exact checkpoint).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: *mut c_void, state: *mut *mut c_void) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        if state.is_null() {
            return f.error("fmi3GetFMUState: FMUState is null");
        }
        // SAFETY: the master's out-pointer; a state it passes back was made here.
        unsafe {
            if let Some(old) = ((*state) as *mut Instance).as_mut() {
                *old = f.instance.clone();
            } else {
                *state = Box::into_raw(Box::new(f.instance.clone())) as *mut c_void;
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: *mut c_void, state: *mut c_void) -> Status {
    guard(|| {
        let Some(f) = (unsafe { fmu(instance) }) else {
            return ERROR;
        };
        // SAFETY: a state made by fmi3GetFMUState.
        match unsafe { (state as *const Instance).as_ref() } {
            Some(s) => {
                f.instance = s.clone();
                OK
            }
            None => f.error("fmi3SetFMUState: FMUState is null"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    _instance: *mut c_void,
    state: *mut *mut c_void,
) -> Status {
    guard(|| {
        if state.is_null() {
            return OK;
        }
        // SAFETY: a state made by fmi3GetFMUState, freed once (the pointer is nulled).
        unsafe {
            if !(*state).is_null() {
                drop(Box::from_raw((*state) as *mut Instance));
            }
            *state = std::ptr::null_mut();
        }
        OK
    })
}

/// The functions a co-simulation FMU without event mode, clocks, directional derivatives or
/// serialised states does not offer: fmi3Error and a log line naming the function.
macro_rules! unsupported {
    ($($name:ident ( $($arg:ident : $t:ty),* );)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(instance: *mut c_void $(, $arg: $t)*) -> Status {
                $( let _ = $arg; )*
                guard(|| match unsafe { fmu(instance) } {
                    Some(f) => f.error(concat!(
                        stringify!($name),
                        " is not supported by this FMU (co-simulation without event mode, \
                         clocks, directional derivatives or serialised states)"
                    )),
                    None => ERROR,
                })
            }
        )*
    };
}

unsupported! {
    fmi3EnterEventMode();
    fmi3GetFloat32(a: *const u32, b: usize, c: *mut f32, d: usize);
    fmi3GetInt8(a: *const u32, b: usize, c: *mut i8, d: usize);
    fmi3GetUInt8(a: *const u32, b: usize, c: *mut u8, d: usize);
    fmi3GetInt16(a: *const u32, b: usize, c: *mut i16, d: usize);
    fmi3GetUInt16(a: *const u32, b: usize, c: *mut u16, d: usize);
    fmi3GetUInt32(a: *const u32, b: usize, c: *mut u32, d: usize);
    fmi3GetInt64(a: *const u32, b: usize, c: *mut i64, d: usize);
    fmi3GetUInt64(a: *const u32, b: usize, c: *mut u64, d: usize);
    fmi3GetBinary(a: *const u32, b: usize, c: *mut usize, d: *mut *const u8, e: usize);
    fmi3GetClock(a: *const u32, b: usize, c: *mut bool);
    fmi3SetFloat32(a: *const u32, b: usize, c: *const f32, d: usize);
    fmi3SetInt8(a: *const u32, b: usize, c: *const i8, d: usize);
    fmi3SetUInt8(a: *const u32, b: usize, c: *const u8, d: usize);
    fmi3SetInt16(a: *const u32, b: usize, c: *const i16, d: usize);
    fmi3SetUInt16(a: *const u32, b: usize, c: *const u16, d: usize);
    fmi3SetUInt32(a: *const u32, b: usize, c: *const u32, d: usize);
    fmi3SetInt64(a: *const u32, b: usize, c: *const i64, d: usize);
    fmi3SetUInt64(a: *const u32, b: usize, c: *const u64, d: usize);
    fmi3SetBinary(a: *const u32, b: usize, c: *const usize, d: *const *const u8, e: usize);
    fmi3SetClock(a: *const u32, b: usize, c: *const bool);
    fmi3GetNumberOfVariableDependencies(a: u32, b: *mut usize);
    fmi3GetVariableDependencies(a: u32, b: *mut usize, c: *mut u32, d: *mut usize, e: *mut i32, f: usize);
    fmi3SerializedFMUStateSize(a: *mut c_void, b: *mut usize);
    fmi3SerializeFMUState(a: *mut c_void, b: *mut u8, c: usize);
    fmi3DeserializeFMUState(a: *const u8, b: usize, c: *mut *mut c_void);
    fmi3GetDirectionalDerivative(a: *const u32, b: usize, c: *const u32, d: usize, e: *const f64, f: usize, g: *mut f64, h: usize);
    fmi3GetAdjointDerivative(a: *const u32, b: usize, c: *const u32, d: usize, e: *const f64, f: usize, g: *mut f64, h: usize);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
    fmi3GetIntervalDecimal(a: *const u32, b: usize, c: *mut f64, d: *mut i32);
    fmi3GetIntervalFraction(a: *const u32, b: usize, c: *mut u64, d: *mut u64, e: *mut i32);
    fmi3GetShiftDecimal(a: *const u32, b: usize, c: *mut f64);
    fmi3GetShiftFraction(a: *const u32, b: usize, c: *mut u64, d: *mut u64);
    fmi3SetIntervalDecimal(a: *const u32, b: usize, c: *const f64);
    fmi3SetIntervalFraction(a: *const u32, b: usize, c: *const u64, d: *const u64);
    fmi3SetShiftDecimal(a: *const u32, b: usize, c: *const f64);
    fmi3SetShiftFraction(a: *const u32, b: usize, c: *const u64, d: *const u64);
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(a: *mut bool, b: *mut bool, c: *mut bool, d: *mut bool, e: *mut bool, f: *mut f64);
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(a: bool, b: *mut bool, c: *mut bool);
    fmi3SetTime(a: f64);
    fmi3SetContinuousStates(a: *const f64, b: usize);
    fmi3GetContinuousStateDerivatives(a: *mut f64, b: usize);
    fmi3GetEventIndicators(a: *mut f64, b: usize);
    fmi3GetContinuousStates(a: *mut f64, b: usize);
    fmi3GetNominalsOfContinuousStates(a: *mut f64, b: usize);
    fmi3GetNumberOfEventIndicators(a: *mut usize);
    fmi3GetNumberOfContinuousStates(a: *mut usize);
    fmi3EnterStepMode();
    fmi3GetOutputDerivatives(a: *const u32, b: usize, c: *const i32, d: *const f64, e: usize);
    fmi3ActivateModelPartition(a: u32, b: f64);
}

/// Model exchange and scheduled execution are not offered: these answer null.
#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange(
    _a: *const c_char,
    _b: *const c_char,
    _c: *const c_char,
    _d: bool,
    _e: bool,
    _f: *mut c_void,
    _g: LogCallback,
) -> *mut c_void {
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _a: *const c_char,
    _b: *const c_char,
    _c: *const c_char,
    _d: bool,
    _e: bool,
    _f: *mut c_void,
    _g: LogCallback,
    _h: *mut c_void,
    _i: *mut c_void,
    _j: *mut c_void,
) -> *mut c_void {
    std::ptr::null_mut()
}
