//! The FMI 2.0 co-simulation C API (the standard's `fmi2Functions.h`,
//! declared here by hand: `fmi2Boolean` is an `int`, `fmi2Status` an `int`,
//! value references `unsigned int`, the logger variadic). Model exchange is
//! not offered: instantiating for it returns NULL.

use crate::instance::{deserialize, serialize, Dynamic, Instance, Status};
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

pub struct Fmi2Instance {
    inner: Instance,
}

fn with(p: *mut c_void, f: impl FnOnce(&mut Instance) -> Status) -> c_int {
    let Some(inst) = (unsafe { (p as *mut Fmi2Instance).as_mut() }) else { return Status::Error as c_int };
    let raw: *mut Fmi2Instance = inst;
    guarded(Status::Error, |m| unsafe { (*raw).inner.log(Status::Error, m) }, || f(&mut inst.inner)) as c_int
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
            Ok(inner) => Box::into_raw(Box::new(Fmi2Instance { inner })) as *mut c_void,
            Err(e) => fail(e),
        }
    })
}

/// # Safety
/// `p` came from [`fmi2Instantiate`] and is freed once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(p: *mut c_void) {
    if !p.is_null() {
        guarded((), |_| {}, || drop(Box::from_raw(p as *mut Fmi2Instance)));
    }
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

unsafe fn refs<'a>(vr: *const u32, n: usize) -> Option<&'a [u32]> {
    if n == 0 {
        Some(&[])
    } else if vr.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(vr, n))
    }
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(p: *mut c_void, vr: *const u32, nvr: usize, values: *mut f64) -> c_int {
    with(p, |i| {
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && values.is_null() {
            return i.fail(Status::Error, "NULL values");
        }
        for (k, r) in vrs.iter().enumerate() {
            match i.get_real(*r) {
                Ok(v) => *values.add(k) = v,
                Err(s) => return s,
            }
        }
        Status::Ok
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(p: *mut c_void, vr: *const u32, nvr: usize, values: *const f64) -> c_int {
    with(p, |i| {
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && values.is_null() {
            return i.fail(Status::Error, "NULL values");
        }
        for (k, r) in vrs.iter().enumerate() {
            let s = i.set_real(*r, *values.add(k));
            if s != Status::Ok {
                return s;
            }
        }
        Status::Ok
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(p: *mut c_void, vr: *const u32, nvr: usize, values: *mut c_int) -> c_int {
    with(p, |i| {
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && values.is_null() {
            return i.fail(Status::Error, "NULL values");
        }
        for (k, r) in vrs.iter().enumerate() {
            match i.get_bool(*r) {
                Ok(v) => *values.add(k) = v as c_int,
                Err(s) => return s,
            }
        }
        Status::Ok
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
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && values.is_null() {
            return i.fail(Status::Error, "NULL values");
        }
        let mut out = Vec::new();
        for r in vrs {
            match i.get_string(*r) {
                Ok(s) => out.push(c_message(&s)),
                Err(s) => return s,
            }
        }
        for (k, s) in out.iter().enumerate() {
            *values.add(k) = s.as_ptr();
        }
        STRINGS.with(|keep| *keep.borrow_mut() = out);
        Status::Ok
    })
}

/// # Safety
/// Arrays of `nvr` values.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(p: *mut c_void, vr: *const u32, nvr: usize, values: *const *const c_char) -> c_int {
    with(p, |i| {
        let Some(vrs) = refs(vr, nvr) else { return i.fail(Status::Error, "NULL value references") };
        if nvr > 0 && values.is_null() {
            return i.fail(Status::Error, "NULL values");
        }
        for (k, r) in vrs.iter().enumerate() {
            let Some(s) = text(*values.add(k)) else { return i.fail(Status::Error, "NULL or non-UTF-8 string") };
            let st = i.set_string(*r, s);
            if st != Status::Ok {
                return st;
            }
        }
        Status::Ok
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
    with(p, |i| {
        if state.is_null() {
            return i.fail(Status::Error, "fmi2GetFMUstate: NULL state slot");
        }
        let d = match i.get_state() {
            Ok(d) => d,
            Err(s) => return s,
        };
        let slot = *state as *mut Dynamic;
        if slot.is_null() {
            *state = Box::into_raw(Box::new(d)) as *mut c_void;
        } else {
            *slot = d;
        }
        Status::Ok
    })
}

/// # Safety
/// `state` came from this library.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(p: *mut c_void, state: *mut c_void) -> c_int {
    with(p, |i| match (state as *const Dynamic).as_ref() {
        Some(d) => i.set_state(d),
        None => i.fail(Status::Error, "fmi2SetFMUstate: NULL state"),
    })
}

/// # Safety
/// `state` came from this library and is freed once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(p: *mut c_void, state: *mut *mut c_void) -> c_int {
    with(p, |_| {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut Dynamic));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    })
}

/// # Safety
/// `state` from this library; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(p: *mut c_void, state: *mut c_void, size: *mut usize) -> c_int {
    with(p, |i| match ((state as *const Dynamic).as_ref(), size.is_null()) {
        (Some(d), false) => {
            *size = serialize(d).len();
            Status::Ok
        }
        _ => i.fail(Status::Error, "fmi2SerializedFMUstateSize: NULL state or size"),
    })
}

/// # Safety
/// `bytes` holds `size` bytes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(p: *mut c_void, state: *mut c_void, bytes: *mut u8, size: usize) -> c_int {
    with(p, |i| {
        let Some(d) = (state as *const Dynamic).as_ref() else { return i.fail(Status::Error, "fmi2SerializeFMUstate: NULL state") };
        let b = serialize(d);
        if bytes.is_null() || size < b.len() {
            return i.fail(Status::Error, &format!("fmi2SerializeFMUstate: the buffer holds {size} bytes, the state needs {}", b.len()));
        }
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes, b.len());
        Status::Ok
    })
}

/// # Safety
/// `bytes` holds `size` bytes; `state` a state slot.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(p: *mut c_void, bytes: *const u8, size: usize, state: *mut *mut c_void) -> c_int {
    with(p, |i| {
        if bytes.is_null() || state.is_null() {
            return i.fail(Status::Error, "fmi2DeSerializeFMUstate: NULL bytes or state slot");
        }
        let Some(d) = deserialize(std::slice::from_raw_parts(bytes, size)) else {
            return i.fail(Status::Error, "fmi2DeSerializeFMUstate: not a serialised state of this FMU");
        };
        let slot = *state as *mut Dynamic;
        if slot.is_null() {
            *state = Box::into_raw(Box::new(d)) as *mut c_void;
        } else {
            *slot = d;
        }
        Status::Ok
    })
}
