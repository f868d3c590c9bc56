//! hydrogas-fmu: the hydro-gas unit of `hydrogas-core` as a co-simulation
//! Functional Mock-up Unit, FMI 3.0 ([`fmi3`]) and FMI 2.0 ([`fmi2`]) from
//! one shared library. The C functions are written here against the
//! standard's declarations; no function lets a panic cross into the host
//! (each entry runs under `catch_unwind` and answers Error instead).
//!
//! - [`variables`]: the value references and the parameter list.
//! - [`instance`]: one instance's parameters, inputs, state and steps.
//! - [`description`]: modelDescription.xml for either version.
//!
//! The unit comes from the FMU's `resources/unit.txt` (`key = value` lines,
//! SI), written by the Python package's `export_fmu`, which also asks this
//! library for the model description ([`hydrogas_fmu_model_description`]).

pub mod description;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod variables;

use std::ffi::{c_char, c_int, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The file of the resources folder that holds the unit.
pub const RESOURCE_FILE: &str = "unit.txt";

/// Runs `f`, turning a panic into `fallback` (and its message into `on_panic`'s argument).
pub(crate) fn guarded<R>(fallback: R, on_panic: impl FnOnce(&str), f: impl FnOnce() -> R) -> R {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| payload.downcast_ref::<String>().cloned()).unwrap_or_else(|| "unknown panic".into());
            let _ = catch_unwind(AssertUnwindSafe(|| on_panic(&format!("internal error (caught, not propagated): {msg}"))));
            fallback
        }
    }
}

/// A C string argument as text (`None` for NULL or bad UTF-8).
pub(crate) unsafe fn text<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// A message safe to pass as a C string (no interior NUL).
pub(crate) fn c_message(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("no NUL left")
}

/// The model description of FMI version `version` (2 or 3) for the unit of
/// resource text `resource`; a string that starts with "error: " where the
/// unit is not one. Free it with [`hydrogas_fmu_free_string`].
///
/// # Safety
/// `resource` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn hydrogas_fmu_model_description(version: c_int, resource: *const c_char) -> *mut c_char {
    let answer = guarded(Err("internal error".to_string()), |_| {}, || {
        let text = text(resource).ok_or("the resource text is not UTF-8")?;
        let config = instance::Config::parse(text)?;
        instance::Instance::new(config.clone(), false, Box::new(|_, _, _| {}))?;
        match version {
            3 => description::fmi3(&config),
            2 => description::fmi2(&config),
            v => Err(format!("FMI version {v} (known: 2, 3)")),
        }
    });
    let s = match answer {
        Ok(xml) => xml,
        Err(e) => format!("error: {e}"),
    };
    c_message(&s).into_raw()
}

/// Frees a string from [`hydrogas_fmu_model_description`].
///
/// # Safety
/// `s` came from this library and is freed once.
#[no_mangle]
pub unsafe extern "C" fn hydrogas_fmu_free_string(s: *mut c_char) {
    if !s.is_null() {
        drop(CString::from_raw(s));
    }
}

/// Reads the unit from a resources folder.
pub(crate) fn read_config(dir: &std::path::Path) -> Result<instance::Config, String> {
    let path = dir.join(RESOURCE_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    instance::Config::parse(&text)
}

/// A `file:` URI (FMI 2's resource location) as a path, percent-decoded.
pub(crate) fn uri_to_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file://localhost").or_else(|| uri.strip_prefix("file://")).or_else(|| uri.strip_prefix("file:"))?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(std::path::PathBuf::from(String::from_utf8(out).ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(uri_to_path("file:///tmp/a%20b/resources").unwrap(), std::path::PathBuf::from("/tmp/a b/resources"));
        assert_eq!(uri_to_path("file:/tmp/x").unwrap(), std::path::PathBuf::from("/tmp/x"));
        assert!(uri_to_path("http://x").is_none());
    }
}

#[cfg(test)]
mod guard_tests {
    use super::*;

    #[test]
    fn a_panic_becomes_the_fallback_and_a_message() {
        let mut said = String::new();
        let r = guarded(3, |m| said = m.to_string(), || -> i32 { panic!("boom") });
        assert_eq!(r, 3);
        assert!(said.contains("boom"), "{said}");
    }

    #[test]
    fn the_model_descriptions_name_every_parameter() {
        let text = "token = {x}\nname = bmr\nmodel = paper\n".to_string()
            + &hydrogas_core::params::PaperParameters::bmr().to_map().iter().map(|(k, v)| format!("{k} = {v:e}\n")).collect::<String>();
        let config = instance::Config::parse(&text).unwrap();
        for xml in [description::fmi3(&config).unwrap(), description::fmi2(&config).unwrap()] {
            for p in variables::parameters(&[]) {
                assert!(xml.contains(&format!("name=\"{}\"", p.key)), "{}", p.key);
            }
            assert!(xml.contains("{x}"));
        }
        let c = c_message(&text);
        let xml = unsafe { hydrogas_fmu_model_description(4, c.as_ptr()) };
        let s = unsafe { CStr::from_ptr(xml) }.to_str().unwrap().to_string();
        unsafe { hydrogas_fmu_free_string(xml) };
        assert!(s.starts_with("error: "), "{s}");
    }
}
