//! The FMI 2.0 co-simulation C API (the standard's `fmi2Functions.h`,
//! declared here by hand: `fmi2Boolean` is an `int`, `fmi2Status` an `int`,
//! value references `unsigned int`, the logger variadic). Model exchange is
//! not offered: instantiating for it returns NULL.

use crate::instance::{Instance, Status};
use crate::shared::{self, refs, with};
use crate::{c_message, guarded, read_config, text, uri_to_path};
use std::ffi::{c_char, c_int, c_void};

type Env = *mut c_void;
type Logger = Option<unsafe extern "C" fn(Env, *const c_char, c_int, *const c_char, *const c_char, ...)>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Logger,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    component_environment: Env,
}

/// What `fmi2Instantiate` hands out.
pub type Fmi2Instance = shared::Handle;

/// The value references of an array call, or its Error (FMI 2 wording).
unsafe fn arrays<'a>(i: &Instance, vr: *const u32, nvr: usize, values_null: bool) -> Result<&'a [u32], Status> {
    let Some(vrs) = refs(vr, nvr) else { return Err(i.fail(Status::Error, "NULL value references")) };
    if nvr > 0 && values_null {
        return Err(i.fail(Status::Error, "NULL values"));
    }
    Ok(vrs)
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// The standard's contract: valid strings and callbacks.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let (cb, env) = match functions.as_ref() {
        Some(f) => (f.logger, f.component_environment as usize),
        None => (None, 0),
    };
    let name = c_message(text(instance_name).unwrap_or("hydrogas"));
    let name_ptr = name.as_ptr() as usize;
    let logger = move |status: Status, category: &str, message: &str| {
        if let Some(cb) = cb {
            // The message is a printf format: its percent signs doubled.
            let (c, m) = (c_message(category), c_message(&message.replace('%', "%%")));
            let _keep = &name;
            unsafe { cb(env as Env, name_ptr as *const c_char, status as c_int, c.as_ptr(), m.as_ptr()) };
        }
    };
    let log_failure = logger.clone();
    guarded(std::ptr::null_mut(), |_| {}, || {
        let fail = |m: String| {
            log_failure(Status::Error, "logStatusError", &m);
            std::ptr::null_mut()
        };
        if fmu_type != 1 {
            return fail("this FMU offers co-simulation only, not model exchange".into());
        }
        let Some(uri) = text(resource_location) else { return fail("no resource location given".into()) };
        let Some(dir) = uri_to_path(uri) else { return fail(format!("resource location {uri} is not a file URI")) };
        let config = match read_config(&dir) {
            Ok(c) => c,
            Err(e) => return fail(e),
        };
        if let Some(g) = text(guid) {
            if g != config.token {
                return fail(format!("GUID {g} is not this FMU's ({})", config.token));
            }
        }
        match Instance::new(config, logging_on != 0, Box::new(logger)) {
            Ok(inner) => shared::into_raw(inner),
            Err(e) => fail(e),
        }
    })
}

/// # Safety
/// `p` came from [`fmi2Instantiate`] and is freed once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(p: *mut c_void) {
    shared::free(p)
}

#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(p: *mut c_void, logging_on: c_int, _n: usize, _categories: *const *const c_char) -> c_int {
    with(p, |i| {
        i.logging_on = logging_on != 0;
        Status::Ok
    })
}

/// Tolerance and start time go to initialisation mode, which FMI 2 enters next.
#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(p: *mut c_void, tolerance_defined: c_int, tolerance: f64, start_time: f64, _stop_defined: c_int, _stop: f64) -> c_int {
    with(p, |i| {
        if i.mode() != crate::instance::Mode::Instantiated {
            return i.fail(Status::Error, "fmi2SetupExperiment: only after instantiation");
        }
        let st = i.enter_initialisation((tolerance_defined != 0).then_some(tolerance), start_time);
        if st == Status::Ok {
            // FMI 2 sets parameters between setup and initialisation: stay "instantiated" until then.
            i.dynamic.mode = crate::instance::Mode::Instantiated;
        }
        st
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(p: *mut c_void) -> c_int {
    with(p, |i| {
        if i.mode() != crate::instance::Mode::Instantiated {
            return i.fail(Status::Error, "fmi2EnterInitializationMode: only after instantiation");
        }
        i.dynamic.mode = crate::instance::Mode::Initialization;
        Status::Ok
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(p: *mut c_void) -> c_int {
    with(p, |i| i.exit_initialisation())
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(p: *mut c_void) -> c_int {
    with(p, |i| i.terminate())
}

#[no_mangle]
pub extern "C" fn fmi2Reset(p: *mut c_void) -> c_int {
    with(p, |i| i.reset())
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(p: *mut c_void, vr: *const u32, nvr: usize, values: *mut f64) -> c_int {
    with(p, |i| {
        let vrs = match arrays(i, vr, nvr, values.is_null()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        shared::get_each(i, vrs, values, |i, r| i.get_real(r))
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(p: *mut c_void, vr: *const u32, nvr: usize, values: *const f64) -> c_int {
    with(p, |i| {
        let vrs = match arrays(i, vr, nvr, values.is_null()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        shared::set_each(i, vrs, values, |i, r, v| i.set_real(r, v))
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(p: *mut c_void, vr: *const u32, nvr: usize, values: *mut c_int) -> c_int {
    with(p, |i| {
        let vrs = match arrays(i, vr, nvr, values.is_null()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        shared::get_each(i, vrs, values, |i, r| i.get_bool(r).map(|v| v as c_int))
    })
}

thread_local! {
    static STRINGS: std::cell::RefCell<Vec<std::ffi::CString>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(p: *mut c_void, vr: *const u32, nvr: usize, values: *mut *const c_char) -> c_int {
    with(p, |i| {
        let vrs = match arrays(i, vr, nvr, values.is_null()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        shared::get_strings(i, vrs, values, &STRINGS)
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(p: *mut c_void, vr: *const u32, nvr: usize, values: *const *const c_char) -> c_int {
    with(p, |i| {
        let vrs = match arrays(i, vr, nvr, values.is_null()) {
            Ok(v) => v,
            Err(s) => return s,
        };
        shared::set_strings(i, vrs, values)
    })
}

macro_rules! no_variables_of {
    ($($name:ident: $what:literal),* $(,)?) => {$(
        /// # Safety
        /// The standard's contract.
        #[no_mangle]
        pub unsafe extern "C" fn $name(p: *mut c_void, vr: *const u32, nvr: usize) -> c_int {
            with(p, |i| {
                if nvr == 0 {
                    return Status::Ok;
                }
                let r = refs(vr, nvr).and_then(|v| v.first().copied()).unwrap_or(u32::MAX);
                i.fail(Status::Error, &format!("value reference {r}: no {} variable can be accessed so", $what))
            })
        }
    )*};
}

no_variables_of!(fmi2GetInteger: "Integer", fmi2SetInteger: "Integer", fmi2SetBoolean: "settable Boolean");

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(p: *mut c_void, vr: *const u32, nvr: usize, order: *const c_int, values: *const f64) -> c_int {
    with(p, |i| {
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && (values.is_null() || order.is_null()) {
            return i.fail(Status::Error, "NULL orders or values");
        }
        for (k, r) in vrs.iter().enumerate() {
            let st = i.set_input_derivative(*r, *order.add(k), *values.add(k));
            if st != Status::Ok {
                return st;
            }
        }
        Status::Ok
    })
}

/// # Safety
/// The standard's contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(p: *mut c_void, current: f64, step: f64, _no_set_prior: c_int) -> c_int {
    with(p, |i| i.do_step(current, step))
}

macro_rules! not_offered {
    ($($name:ident),* $(,)?) => {$(
        #[no_mangle]
        pub extern "C" fn $name(p: *mut c_void) -> c_int {
            with(p, |i| i.fail(Status::Error, concat!(stringify!($name), ": not offered by this FMU (co-simulation, no asynchronous steps)")))
        }
    )*};
}

not_offered!(
    fmi2GetRealOutputDerivatives, fmi2CancelStep, fmi2GetDirectionalDerivative, fmi2GetStatus, fmi2GetIntegerStatus,
    fmi2GetStringStatus, fmi2EnterEventMode, fmi2NewDiscreteStates, fmi2EnterContinuousTimeMode,
    fmi2CompletedIntegratorStep, fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
    fmi2GetContinuousStates, fmi2GetNominalsOfContinuousStates,
);

/// `fmi2LastSuccessfulTime` (kind 2): the instance's time.
///
/// # Safety
/// `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(p: *mut c_void, kind: c_int, value: *mut f64) -> c_int {
    with(p, |i| {
        if kind != 2 || value.is_null() {
            return i.fail(Status::Discard, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is known");
        }
        *value = i.dynamic.t;
        Status::Ok
    })
}

/// `fmi2Terminated` (kind 3): never asked for by this FMU.
///
/// # Safety
/// `value` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(p: *mut c_void, kind: c_int, value: *mut c_int) -> c_int {
    with(p, |i| {
        if kind != 3 || value.is_null() {
            return i.fail(Status::Discard, "fmi2GetBooleanStatus: only fmi2Terminated is known");
        }
        *value = 0;
        Status::Ok
    })
}

/// # Safety
/// `state` a state slot.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(p: *mut c_void, state: *mut *mut c_void) -> c_int {
    with(p, |i| shared::get_state(i, state, "fmi2GetFMUstate"))
}

/// # Safety
/// `state` came from this library.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(p: *mut c_void, state: *mut c_void) -> c_int {
    with(p, |i| shared::set_state(i, state, "fmi2SetFMUstate"))
}

/// # Safety
/// `state` came from this library and is freed once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(p: *mut c_void, state: *mut *mut c_void) -> c_int {
    with(p, |_| shared::free_state(state))
}

/// # Safety
/// `state` from this library; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(p: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    with(p, |i| shared::serialized_size(i, state, size, "fmi2SerializedFMUstateSize"))
}

/// # Safety
/// `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(p: *mut c_void, state: *mut c_void, bytes: *mut u8, size: usize) -> c_int {
    with(p, |i| shared::serialize_state(i, state, bytes, size, "fmi2SerializeFMUstate"))
}

/// # Safety
/// `bytes` holds `size` bytes; `state` a state slot.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(p: *mut c_void, bytes: *const u8, size: usize, state: *mut *mut c_void) -> c_int {
    with(p, |i| shared::deserialize_state(i, bytes, size, state, "fmi2DeSerializeFMUstate"))
}
