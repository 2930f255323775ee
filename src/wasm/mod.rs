//! WebAssembly bindings: the JavaScript face of the core, built by
//! `wasm-pack build --target web` into the npm package `mkt-gmm` (`pkg/`).
//!
//! This module only **converts**: typed arrays ⇄ core types, small option objects field by
//! field through serde-wasm-bindgen (`read_options!`), result objects through serde_json and
//! `JSON.parse` (`to_js`), core errors → `JsError` (a JS `Error` whose `message` is the
//! core's text). It holds no algorithm. It is the only place that imports wasm-bindgen and
//! compiles only for `wasm32`.
//!
//! Conventions shared by every binding:
//! - bulk data crosses as **row-major `Float64Array`**: an `n × D` array holds sample `i`,
//!   coordinate `d` at index `i·D + d`; an `n × D × D` array holds matrix `i`, entry `(r, c)`
//!   at `i·D² + r·D + c`. Every `///` doc states the shape (they become the `.d.ts` comments);
//! - lengths and shapes are checked here, before the core is touched, and so are the sizes of
//!   what a call would allocate ([`MAX_OUTPUT_VALUES`], [`MAX_FIT_CELLS`]): no input from JS,
//!   however bad, may trap the module; after an error the next valid call works;
//! - handles ([`demos::DemoSetHandle`] = JS `DemoSet`, [`model::ModelHandle`] = JS `Model`)
//!   keep their data in WASM memory; JS calls `.free()` when it drops or replaces one (a
//!   `FinalizationRegistry` frees forgotten ones eventually).
//!
//! Layout, one file per concept: [`demos`] (import, demo sets), [`model`] (fit, GMR, junction
//! times, model JSON), [`transfer`] (the interactive transfer handle, every method compared),
//! [`trajectory`] (trajectory CSV / JSON text), [`pick_place`] (the pick-and-place scene and
//! its transfer), [`ur5`] (UR5 / UR5e FK, IK, singularities, link frames), [`path`] (joint
//! paths and their export), [`import`] (the CSV and MAT readers).
//!
//! **Two modules.** The package ships two `.wasm` files split out of one build of this crate
//! (scripts/build-wasm.sh, scripts/split-wasm.mjs): the start module (every file above but
//! [`ur5`], [`path`], [`import`]) and the robot module (those three), which the page loads only
//! when it needs it (`loadRobot()` in the package's entry). They share one memory, one function
//! table and the code both need; the start module never calls robot code (its `importDemos`
//! reads JSON only: the entry hands CSV and MAT files to the robot module's reader), so the
//! features `wasm-core` and `wasm-robot` select the bindings of each, and a build of
//! `wasm-core` alone shows the splitter what the start module needs. The default features
//! build both (the package build and the `wasm-pack test` build).
#![cfg(target_arch = "wasm32")]
// Built with one feature, some shared helpers of this file serve only the other module.
#![cfg_attr(not(all(feature = "wasm-core", feature = "wasm-robot")), allow(dead_code, unused_imports))]

#[cfg(feature = "wasm-core")]
pub mod demos;
#[cfg(feature = "wasm-robot")]
pub mod import;
#[cfg(feature = "wasm-core")]
pub mod model;
#[cfg(feature = "wasm-robot")]
pub mod path;
#[cfg(feature = "wasm-core")]
pub mod pick_place;
#[cfg(feature = "wasm-core")]
pub mod trajectory;
#[cfg(feature = "wasm-core")]
pub mod transfer;
#[cfg(feature = "wasm-robot")]
pub mod ur5;

use wasm_bindgen::prelude::*;

/// Largest number of `f64` values a single result may hold (64 Mi values = 512 MiB).
pub const MAX_OUTPUT_VALUES: usize = 64 * 1024 * 1024;

/// Largest `samples per demo × demos × (largest K + 1 + D)` a fit may need (EM keeps one
/// responsibility per sample and component): 32 Mi values = 256 MiB.
pub const MAX_FIT_CELLS: usize = 32 * 1024 * 1024;

/// Installs `console_error_panic_hook` when the module is instantiated (`init`/`initSync`),
/// so that a bug that panics prints its Rust message on the console.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version, e.g. `"0.1.0"`.
#[cfg(feature = "wasm-core")]
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_owned()
}

/// The bindings' error (shadows wasm-bindgen's `JsError` in every binding file on purpose, so
/// that `Result<_, JsError>` and `?` keep their usual shape): it becomes a JS `Error` whose
/// `message` is the core's text and whose `code` is a stable word ([`error_code`]) that callers
/// may test instead of the message.
#[derive(Debug)]
pub struct JsError {
    code: &'static str,
    message: String,
}

/// The code of a [`JsError::thrown`]: the caller's own exception, kept in [`THROWN`].
const THROWN_CODE: &str = "";

thread_local! {
    /// The exception of the last [`JsError::thrown`] (the module is single-threaded; kept
    /// here rather than in the error, so that no `JsError` carries a JS handle to drop).
    static THROWN: std::cell::RefCell<JsValue> = const { std::cell::RefCell::new(JsValue::UNDEFINED) };
}

impl JsError {
    /// An error with the generic code `"invalid_argument"` (as wasm-bindgen's `JsError::new`).
    pub fn new(message: &str) -> Self {
        Self::with_code("invalid_argument", message)
    }

    /// An error with the given stable `code`.
    pub fn with_code(code: &'static str, message: impl std::fmt::Display) -> Self {
        Self { code, message: message.to_string() }
    }

    /// The caller's own exception (thrown by a getter while an option was read), passed on as is.
    pub(crate) fn thrown(exception: JsValue) -> Self {
        THROWN.with(|t| *t.borrow_mut() = exception);
        Self { code: THROWN_CODE, message: String::new() }
    }

    /// The same error with another `code`.
    pub(crate) fn recoded(mut self, code: &'static str) -> Self {
        if self.code != THROWN_CODE {
            self.code = code;
        }
        self
    }

    /// The same error with the snake_case names of JS fields in its message written as JS
    /// spells them (`target_via[0]` → `targetVia[0]`); `fields` are the camelCase names.
    pub(crate) fn with_js_fields(mut self, fields: &[&str]) -> Self {
        // Longest first (ties in the given order), so that no name is rewritten inside a longer one.
        for field in crate::linalg::argsort_by_key(fields.len(), |i| -(fields[i].len() as f64)).into_iter().map(|i| fields[i]) {
            let snake = snake_case(field);
            if snake != *field {
                self.message = self.message.replace(&snake, field);
            }
        }
        self
    }
}

impl From<JsError> for JsValue {
    fn from(e: JsError) -> Self {
        if e.code == THROWN_CODE {
            return THROWN.with(|t| t.replace(JsValue::UNDEFINED));
        }
        let error = js_sys::Error::new(&e.message);
        // Setting a field on a fresh Error object cannot fail.
        let _ = js_sys::Reflect::set(&error, &"code".into(), &e.code.into());
        error.into()
    }
}

/// The stable `code` of a core error: the ONE place where codes are derived from the core's
/// error enums (the package README lists them).
pub fn error_code(e: &crate::Error) -> &'static str {
    use crate::gmm::FitError;
    use crate::import::ImportError;
    use crate::kinematics::KinematicsError;
    use crate::transfer::TransferError;
    use crate::Error;
    match e {
        Error::Import(ImportError::Demos { .. }) | Error::Demos(_) => "invalid_demos",
        Error::Import(ImportError::TooLarge { .. }) => "too_large",
        Error::Import(_) => "invalid_file",
        Error::Fit(FitError::InvalidMixture(_)) | Error::Model(_) => "invalid_model",
        Error::Fit(FitError::ZeroComponents | FitError::TooManyComponents { .. } | FitError::InvalidParameter { .. }) => "invalid_options",
        Error::Fit(_) => "fit_failed",
        Error::Transfer(e) | Error::Kinematics(KinematicsError::Transfer(e)) => match e {
            TransferError::EmptySegment { .. } => "empty_segment",
            TransferError::IndexOutOfRange { .. } | TransferError::BufferLength { .. } => "invalid_argument",
            TransferError::InvalidTarget(_) => "transfer_failed",
            TransferError::NeedsDemos { .. } => "needs_demos",
            TransferError::NoMixture { .. } => "no_mixture",
            _ => "invalid_task",
        },
        Error::Kinematics(KinematicsError::Unreachable { .. }) => "unreachable",
        Error::Kinematics(KinematicsError::OverLimit { .. }) => "over_limit",
        Error::Kinematics(KinematicsError::Unsafe { .. }) => "unsafe",
        Error::Kinematics(KinematicsError::InvalidPose { .. }) => "invalid_pose",
        Error::Kinematics(KinematicsError::InvalidTrajectory { .. }) => "invalid_trajectory",
        Error::Kinematics(_) => "invalid_options",
    }
}

/// The code of an infeasible stretch of a partial path ([`crate::kinematics::InfeasibleReason`]):
/// the one [`error_code`] gives the error `ur5Path` throws for it (no IK solution →
/// `"unreachable"`, a link too close → `"unsafe"`, a joint limit or speed → `"over_limit"`).
pub fn infeasible_code(reason: crate::kinematics::InfeasibleReason) -> &'static str {
    use crate::kinematics::InfeasibleReason;
    match reason {
        InfeasibleReason::Unreachable => "unreachable",
        InfeasibleReason::Clearance => "unsafe",
        InfeasibleReason::Limit | InfeasibleReason::Speed => "over_limit",
    }
}

impl From<crate::Error> for JsError {
    fn from(e: crate::Error) -> Self {
        Self::with_code(error_code(&e), &e)
    }
}

/// `?` on every core error enum goes through [`crate::Error`] and [`error_code`].
macro_rules! from_core_error {
    ($($t:ty),*) => {$(
        impl From<$t> for JsError {
            fn from(e: $t) -> Self {
                crate::Error::from(e).into()
            }
        }
    )*};
}
from_core_error!(
    crate::demos::DemoError,
    crate::gmm::FitError,
    crate::import::ImportError,
    crate::kinematics::KinematicsError,
    crate::model::ModelError,
    crate::transfer::TransferError
);

/// `field` (camelCase) in snake_case.
fn snake_case(field: &str) -> String {
    let mut out = String::with_capacity(field.len() + 4);
    for c in field.chars() {
        if c.is_ascii_uppercase() {
            out.push('_');
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// `key` (snake_case) in camelCase.
fn camel_case(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut upper = false;
    for c in key.chars() {
        if c == '_' && !out.is_empty() {
            upper = true;
        } else if upper {
            out.push(c.to_ascii_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// A `JsError` with `message` (code `"invalid_argument"`).
pub(crate) fn js_error(message: impl std::fmt::Display) -> JsError {
    JsError::with_code("invalid_argument", message)
}

/// The current size of the package's WASM linear memory in bytes, which the start module and
/// the robot module share (it grows, never shrinks: the high-water mark of what the package
/// has needed). For leak checks and memory budgets.
#[wasm_bindgen(js_name = memoryBytes)]
pub fn memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}

#[wasm_bindgen]
extern "C" {
    /// `performance.now()`: milliseconds with sub-millisecond resolution (browsers, workers,
    /// Node ≥ 16).
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    pub(crate) fn performance_now() -> f64;
}

/// A count or index given from JS: a whole number ≥ 0 (not a string, not fractional, not
/// negative), else an error naming `what` (e.g. `"Transfer.setTarget: index"`).
pub(crate) fn whole_number(what: &str, value: &JsValue) -> Result<usize, JsError> {
    match value.as_f64() {
        Some(v) if v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64 => Ok(v as usize),
        Some(v) => Err(js_error(format!("{what} is {}; give a whole number ≥ 0", js_number(v)))),
        None => Err(js_error(format!("{what} is {}; give a whole number ≥ 0", describe(value)))),
    }
}

/// An output buffer given from JS: it must be a `Float64Array` (a plain array cannot be written).
pub(crate) fn output_buffer<'a>(what: &str, value: &'a JsValue) -> Result<&'a js_sys::Float64Array, JsError> {
    value.dyn_ref::<js_sys::Float64Array>().ok_or_else(|| {
        js_error(format!("{what} is {}; give a Float64Array (e.g. new Float64Array(n)), which the call fills in place", describe(value)))
    })
}

/// Checks that every value is finite; `cols` locates the bad one as (row, column).
pub(crate) fn check_finite(what: &str, values: &[f64], cols: usize) -> Result<(), JsError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(js_error(format!(
            "{what}: value {} at index {i} (row {}, column {}) is not a finite number; remove or replace NaN and ±Infinity",
            js_number(values[i]),
            i / cols.max(1),
            i % cols.max(1)
        ))),
    }
}

/// `v` as JavaScript would print it (`NaN`, `Infinity`, `1e+300` style for huge values).
pub(crate) fn js_number(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_owned()
    } else if v.is_infinite() {
        if v > 0.0 { "Infinity" } else { "-Infinity" }.to_owned()
    } else if v != 0.0 && !(1e-6..1e21).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// A point `[x, y, z]` (m) given as `name` to `what`: 3 finite numbers.
pub(crate) fn point3(what: &str, name: &str, p: &[f64]) -> Result<[f64; 3], JsError> {
    let got = match p {
        [x, y, z] if p.iter().all(|v| v.is_finite()) => return Ok([*x, *y, *z]),
        [_, _, _] => format!("{p:?}"),
        _ => format!("{} numbers", p.len()),
    };
    Err(JsError::with_code("invalid_argument", format!("{what}: {name} must be 3 finite numbers [x, y, z] (m), got {got}")))
}

/// Checks that a result of `count` values may be allocated.
pub(crate) fn check_output_size(what: &str, count: Option<usize>) -> Result<(), JsError> {
    match count {
        Some(c) if c <= MAX_OUTPUT_VALUES => Ok(()),
        _ => Err(js_error(format!("{what}: the result would hold more than {MAX_OUTPUT_VALUES} numbers; ask for fewer samples at a time"))),
    }
}

/// Reads a small options object into `$ty` (`undefined`/`null` → its `Default`; the checks
/// and the fields given are [`OptionReader::new`]'s), field by field: each field of `$ty`
/// named in the braces (its Rust name, the snake_case of a JS name in `fields`) is read by
/// serde-wasm-bindgen into its own type; of the bad ones, the first in the order of `fields`
/// is named (`what: \`field\`: serde's words`), with `code`. Read field by field rather than
/// by a derived `Deserialize` of `$ty`, whose one visitor per options type (14 KB for
/// `PathOptions`) held the code of every field's type again (docs/npm.md, Size): the same
/// values and the same messages, for one reader per field type.
macro_rules! read_options {
    ($code:expr, $what:expr, $value:expr, $fields:expr, $ty:ty { $($field:ident),* $(,)? }) => {
        (|| -> Result<$ty, $crate::wasm::JsError> {
            let mut reader = $crate::wasm::OptionReader::new($code, $what, $value, $fields)?;
            let mut options = <$ty>::default();
            $(reader.read(stringify!($field), &mut options.$field);)*
            reader.finish().map(|()| options)
        })()
    };
}
pub(crate) use read_options;

/// An options object as [`read_options!`] reads it: its given fields, one at a time.
pub(crate) struct OptionReader<'a> {
    code: &'static str,
    what: &'a str,
    /// The fields given, copied into a fresh plain object (no getter runs twice).
    given: JsValue,
    fields: &'a [&'a str],
    /// Bit i: `fields[i]` has a reader.
    asked: u64,
    /// The error of the first bad field in the order of `fields`: its index and the error.
    error: Option<(usize, JsError)>,
}

impl<'a> OptionReader<'a> {
    /// Checks an options object (`undefined`/`null`: none given; else a plain object, no Map,
    /// whose own keys are all in `fields`, the JS field names: serde-wasm-bindgen would
    /// otherwise ignore a misspelt option silently) and reads each of its `fields` once by
    /// [`option_field`]: inherited fields and getters count, `undefined` and `null` are not
    /// given, an exception a getter throws propagates as thrown. Every mistake has `code`
    /// (`"invalid_options"`, `"invalid_task"` for a transfer task).
    #[inline(never)]
    pub(crate) fn new(code: &'static str, what: &'a str, value: JsValue, fields: &'a [&'a str]) -> Result<Self, JsError> {
        let given = js_sys::Object::new();
        let reader = |given: js_sys::Object| Ok(Self { code, what, given: given.into(), fields, asked: 0, error: None });
        if value.is_undefined() || value.is_null() {
            return reader(given);
        }
        if !value.is_object() || js_sys::Array::is_array(&value) {
            return Err(JsError::with_code(code, format!("{what}: expected an object, got {}", describe(&value))));
        }
        if value.is_instance_of::<js_sys::Map>() {
            return Err(JsError::with_code(code, format!("{what}: expected a plain object, got a Map; give {{ field: value, … }}")));
        }
        let object: &js_sys::Object = value.unchecked_ref();
        for key in js_sys::Object::keys(object).iter() {
            let name = key.as_string().unwrap_or_default();
            if !fields.contains(&name.as_str()) {
                return Err(JsError::with_code(code, format!("{what}: unknown field `{name}`; the fields are {}", fields.join(", "))));
            }
        }
        for name in fields {
            if let Some(field) = option_field(&value, name)? {
                // Setting a field on a fresh plain object cannot fail.
                let _ = js_sys::Reflect::set(&given, &JsValue::from_str(name), &field);
            }
        }
        reader(given)
    }

    /// Reads the field `field` (its Rust name) into `slot` when it is given (by
    /// serde-wasm-bindgen, as the derived `Deserialize` of the whole object read it). The
    /// package's entry (npm/mkt_gmm_wrap.js, `jsMessage`) puts serde's words into
    /// JavaScript's and finds the index in the field's value: done there, it costs the .wasm
    /// nothing. Not inlined: one reader per field type, not one per field.
    #[inline(never)]
    pub(crate) fn read<T: serde::de::DeserializeOwned>(&mut self, field: &str, slot: &mut T) {
        if let Some((index, value)) = self.given(field) {
            match serde_wasm_bindgen::from_value(value) {
                Ok(v) => *slot = v,
                Err(e) => self.failed(index, e),
            }
        }
    }

    /// As [`Self::read`], by `read` instead of serde-wasm-bindgen (for a field type whose
    /// derived `Deserialize` would cost the start module much code).
    #[inline(never)]
    pub(crate) fn read_with<T>(&mut self, field: &str, slot: &mut Option<T>, read: fn(JsValue) -> Result<T, serde_wasm_bindgen::Error>) {
        if let Some((index, value)) = self.given(field) {
            match read(value) {
                Ok(v) => *slot = Some(v),
                Err(e) => self.failed(index, e),
            }
        }
    }

    /// The index in `fields` and the value of the field `field` (its Rust name), when given.
    fn given(&mut self, field: &str) -> Option<(usize, JsValue)> {
        let index = self.fields.iter().position(|name| is_snake_case_of(field, name))?;
        if index < 64 {
            self.asked |= 1 << index;
        }
        let value = js_sys::Reflect::get(&self.given, &JsValue::from_str(self.fields[index])).ok()?;
        Some((index, value)).filter(|(_, v)| !v.is_undefined())
    }

    fn failed(&mut self, index: usize, e: serde_wasm_bindgen::Error) {
        if self.error.as_ref().is_none_or(|(first, _)| index < *first) {
            let message = format!("{}: `{}`: {}", self.what, self.fields[index], serde_message(e));
            self.error = Some((index, JsError::with_code(self.code, message)));
        }
    }

    /// The first bad field's error, if any; an error with code `"internal"` when a field of
    /// `fields` has no reader (a bug of the bindings, which every call would show).
    pub(crate) fn finish(self) -> Result<(), JsError> {
        let unread = (0..self.fields.len()).find(|&i| i >= 64 || self.asked & (1 << i) == 0);
        if let Some(i) = unread {
            return Err(JsError::with_code("internal", format!("{}: the bindings do not read the option `{}`", self.what, self.fields[i])));
        }
        self.error.map_or(Ok(()), |(_, e)| Err(e))
    }
}

/// Whether `snake` is the snake_case of the camelCase `camel` (`max_iterations`, `maxIterations`).
fn is_snake_case_of(snake: &str, camel: &str) -> bool {
    let mut s = snake.bytes();
    for c in camel.bytes() {
        let same =
            if c.is_ascii_uppercase() { s.next() == Some(b'_') && s.next() == Some(c.to_ascii_lowercase()) } else { s.next() == Some(c) };
        if !same {
            return false;
        }
    }
    s.next().is_none()
}

/// The field `name` of an options object as [`OptionReader::new`] reads it: as JS reads
/// `options.name` (own, inherited or a getter), `None` when it is not given (`undefined` or
/// `null`: `{ rate: flags.rate }`) or `options` is not an object. A getter's exception
/// propagates ([`JsError::thrown`]).
pub(crate) fn option_field(options: &JsValue, name: &str) -> Result<Option<JsValue>, JsError> {
    if !options.is_object() {
        return Ok(None);
    }
    let value = js_sys::Reflect::get(options, &JsValue::from_str(name)).map_err(JsError::thrown)?;
    Ok(Some(value).filter(|v| !v.is_undefined() && !v.is_null()))
}

/// The text of a serde-wasm-bindgen error (its `Display` adds a JS `Error: ` prefix).
fn serde_message(e: serde_wasm_bindgen::Error) -> String {
    let value = JsValue::from(e);
    match value.dyn_ref::<js_sys::Error>() {
        Some(error) => error.message().into(),
        None => value.as_string().unwrap_or_else(|| "invalid value".to_owned()),
    }
}

/// A short description of a JS value for error messages.
fn describe(value: &JsValue) -> String {
    if js_sys::Array::is_array(value) {
        return "an array".to_owned();
    }
    match value.js_typeof().as_string().as_deref() {
        Some("object") if value.is_null() => "null".to_owned(),
        Some("object") => "an object".to_owned(),
        Some(kind) => kind.to_owned(),
        None => "a value".to_owned(),
    }
}

/// Serialises a small result to a plain JS object, its field names in camelCase
/// ([`camel_case_keys`]). Through JSON text (serde_json, then `JSON.parse`): the documents
/// (`result.json`, the model's fit report) are serde_json's already, so each type has one
/// serialiser in the package rather than a second one for serde-wasm-bindgen (docs/npm.md,
/// Size). The values are the same: every number is finite (no result holds NaN or ±Infinity)
/// and written in its shortest round-trip form, which `JSON.parse` reads back exactly; an absent
/// optional member is left out (`skip_serializing_if`) in both.
pub(crate) fn to_js<T: serde::Serialize + ?Sized>(value: &T) -> Result<JsValue, JsError> {
    let text = serde_json::to_string(value).map_err(js_error)?;
    let value = js_sys::JSON::parse(&text).map_err(|_| js_error("a result could not be converted to a JS object"))?;
    camel_case_keys(&value);
    Ok(value)
}

/// Renames, in place and recursively, every snake_case field of a plain JS object (or of the
/// objects inside arrays) to camelCase: the ONE place where the core's snake_case names
/// (`via_error_max`, `pseudo_via`) become the JS convention. Typed arrays are left alone.
pub(crate) fn camel_case_keys(value: &JsValue) {
    if js_sys::Array::is_array(value) {
        let array: &js_sys::Array = value.unchecked_ref();
        array.iter().for_each(|item| camel_case_keys(&item));
    } else if value.is_object() && !js_sys::ArrayBuffer::is_view(value) {
        let object: &js_sys::Object = value.unchecked_ref();
        for key in js_sys::Object::keys(object).iter() {
            let Ok(item) = js_sys::Reflect::get(object, &key) else { continue };
            camel_case_keys(&item);
            let name = key.as_string().unwrap_or_default();
            if name.contains('_') {
                let camel = camel_case(&name);
                // Plain objects (built by serde-wasm-bindgen or JSON.parse): set and delete cannot fail.
                let _ = js_sys::Reflect::set(object, &camel.into(), &item);
                let _ = js_sys::Reflect::delete_property(object, &key);
            }
        }
    }
}

#[cfg(feature = "wasm-core")]
#[wasm_bindgen(typescript_custom_section)]
const TYPES: &'static str = r#"
/** Number of components: a whole number ≥ 1, `"auto"` (BIC over 2..=15) or a BIC range. */
export type KOption = number | "auto" | { min: number; max: number };

/** Options of {@link fit}; every field is optional (defaults as the CLI's `mkt fit`). */
export interface FitOptions {
  /** Number of components K (default `"auto"`: the least BIC over K = 2..=15). */
  k?: KOption;
  /** EM initialisation: `"time"` (K equal time bins, default) or `"kmeans"` (k-means++). */
  init?: "time" | "kmeans";
  /** Seed of the k-means++ initialisation (default 0). */
  seed?: number;
  /** Samples per demo after alignment, 2..=1000000 (default 200). */
  samples?: number;
  /** Warp every demo onto a reference by DTW before resampling (default false). */
  dtw?: boolean;
  /** The DTW reference demo (0-based); default: the demo of median duration. */
  reference?: number;
  /** Relative log-likelihood change that stops EM (default 1e-8). */
  tolerance?: number;
  /** Most EM iterations, 1..=100000 (default 500). */
  maxIterations?: number;
  /** Covariance regulariser: ε_d = value·Var(ξ_d) (`"relative"`, default 1e-4) or ε_d = value. */
  regularization?: { kind: "relative" | "absolute"; value: number };
}

/** The BIC of one K tried. */
export interface KScore {
  /** The number of components tried. */
  k: number;
  /** −2 ln L + P ln N (lower is better). */
  bic: number;
  /** Total log-likelihood ln L of the fit with this K. */
  logLikelihood: number;
  /**
   * The BIC with the effective sample count (N over the demos' autocorrelation), the criterion
   * `k: "auto"` minimises: the chosen K has the least `effectiveBic`, not always the least `bic`.
   */
  effectiveBic: number;
}

/** How a model was fitted. */
export interface FitReport {
  /** The K chosen. */
  k: number;
  /** EM iterations run for that K. */
  iterations: number;
  /** Whether EM met its tolerance. */
  converged: boolean;
  /** Final total log-likelihood. */
  logLikelihood: number;
  /** The BIC of every K tried, by increasing K (one entry for a fixed K). */
  bic: KScore[];
  /** The EM settings it was fitted with. */
  em: { init: "time" | "kmeans"; seed: number; tolerance: number; maxIterations: number; regularization: { kind: "relative" | "absolute"; value: number } };
  /** The effective sample count N_eff that `k: "auto"` used, when it chose K. */
  effectiveSamples?: number;
}

/** A model's data (`Model.toJSON()`, so `JSON.stringify(model)`), as `Model.fromJSON` takes it back (`Model.fromArrays` its mixture). */
export interface ModelData {
  /** Spatial dimension D. */
  dim: 2 | 3;
  /** `[t0, T]`. */
  timeRange: [number, number];
  /** π_k, K values summing to 1. */
  priors: number[];
  /** μ_k over (t, x, y[, z]): K rows of 1 + D. */
  means: number[][];
  /** Σ_k: K matrices (1 + D) × (1 + D). */
  covariances: number[][][];
  /** How the demos were aligned (`toJSON()` always gives it; default: 200 samples, no DTW). */
  alignment?: { samples: number; dtw: boolean; reference?: number };
  /** How it was fitted; absent for a model not made by `fit`. */
  fitReport?: FitReport;
}

/** A demonstration set's data (`DemoSet.toJSON()`): the demonstration-set JSON document. */
export interface DemoSetData {
  /** The set's name. */
  name: string;
  /** Sampling period (s), when known. */
  dt?: number;
  /** Where the data come from, when the file says. */
  source?: string;
  /** The data's licence, when the file says. */
  license?: string;
  /** The demos: times `t` (n) and points `x` (n rows of D). */
  demos: { t: number[]; x: number[][] }[];
}

/**
 * A GMR reproduction at n times, D spatial dimensions (2 or 3), K components.
 * All arrays are row-major.
 */
export interface Trajectory {
  /** Query times, length n. */
  t: Float64Array;
  /** Mean ξ̂(t), n × D: `mean[i*D + d]`. */
  mean: Float64Array;
  /** Covariance Σ̂(t), n × D × D: `covariance[i*D*D + r*D + c]`. */
  covariance: Float64Array;
  /** Activations β_k(t), n × K: `beta[i*K + k]`; each row sums to 1. */
  beta: Float64Array;
  /** Number of times n. */
  n: number;
  /** Spatial dimension D (2 or 3). */
  dim: 2 | 3;
  /** Number of components K. */
  k: number;
  /** The same with plain arrays (`JSON.stringify(trajectory)` calls it). */
  toJSON(): TrajectoryData;
}

/** A {@link Trajectory} as `toJSON()` gives it: the typed arrays as plain arrays. */
export interface TrajectoryData {
  t: number[];
  mean: number[];
  covariance: number[];
  beta: number[];
  n: number;
  dim: 2 | 3;
  k: number;
}

/** A method a `Transfer` runs from the model alone: the paper's `"mkt"`, its similarity variant, `"auto"`, or a baseline. */
export type TransferMethod = "auto" | "mkt" | "mkt-similarity" | "direct" | "affine";

/** A transfer method: a `TransferMethod`, or a baseline that gives a trajectory, not a mixture: `"kmp"`, kernelized movement primitives on the source GMR (`compareMethods`, `planPickPlace`), or `"promp"`, the ProMP baseline, which learns from the demonstrations (`compareMethodsWithDemos`, `planPickPlace`). */
export type Method = TransferMethod | "kmp" | "promp";

/** A transfer task for `new Transfer(model, task)`; points are plain arrays `[x, y(, z)]`. */
export interface TransferTask {
  /** M ≥ 2 via-points on the source motion (start, end, and any in between), in time order. */
  sourceVia: readonly (readonly number[])[];
  /** Where each of them should go: M points. */
  targetVia: readonly (readonly number[])[];
  /** Their times (M, increasing); default: by closest approach along the source reproduction. */
  sourceViaTimes?: readonly number[];
  /** `"auto"` (default: per segment the diagonal A_k or the similarity), `"mkt"` (the paper), `"mkt-similarity"`, or the baselines `"direct"` and `"affine"` (the trajectory baselines `"kmp"` and `"promp"` only in `compareMethods`, `compareMethodsWithDemos` and `planPickPlace`). */
  method?: TransferMethod;
  /** Output samples over the model's time range (default 200). */
  samples?: number;
  /** New times for the target via-points (M, strictly increasing): re-times the target piecewise linearly. */
  targetViaTimes?: readonly number[];
  /** `"none"` (default) or `"arc-length"`: each segment's duration scaled by its target/source path-length ratio. */
  retime?: "none" | "arc-length";
  /** Exact via-points: the target passes through every via-point (default: true except for `"direct"`). */
  exact?: boolean;
  /** Case-2 scale energy: `"lncosh"` (the paper's) or `"log-square"` (default: auto's choice for `"auto"`, else `"lncosh"`). */
  scaleEnergy?: "lncosh" | "log-square";
}

/** A degenerate case met and handled by a transfer. */
export interface TransferWarning {
  /** Which case (see the repository README's transfer section). */
  kind:
    | "degenerate_axis"
    | "coincident_via_points"
    | "infeasible_axis"
    | "no_junction_root"
    | "component_split"
    | "component_refined"
    | "mode_switched"
    | "via_points_missed"
    | "large_correction"
    | "spread_inflated";
  /** What happened and what was done. */
  message: string;
  /** The segment (0-based), when the case concerns one. */
  segment?: number;
  /** The spatial axis (0 = x), when the case concerns one. */
  axis?: number;
  /** The first of the via-points concerned (0-based). */
  first?: number;
  /** Whether the source (true) or the target (false) via-points are concerned. */
  source?: boolean;
  /** The component (0-based), when the case concerns one. */
  component?: number;
  /** The time concerned. */
  time?: number;
  /** `component_split`: the pieces the component became (5 quadrature pieces, or 2 halves);
   * `component_refined`: the narrower pieces of the resolution split. */
  pieces?: number;
  /** `via_points_missed`: the largest miss, over the size. */
  error?: number;
  /** `large_correction`: the largest mean or slope shift, over the size. */
  correction?: number;
  /** `spread_inflated`: the target's spread ratio (its spread over the source's, each relative to its size). */
  ratio?: number;
  /** `mode_switched`: why `auto` used the similarity for the segment. */
  reason?: { kind: "axis_aligned" | "sign_flip" | "scale_ratio"; axis?: number; fraction?: number; gamma?: number; ratio?: number };
}

/** The motion knowledge of one component (the paper's Tables 3–5). */
export interface Knowledge {
  /** The component k (0-based, by time mean). */
  component: number;
  /** The segment between two via-points it belongs to (0-based). */
  segment: number;
  /** Case 1 (its segment holds one component) or Case 2 (several: pseudo via-points). */
  case: 1 | 2;
  /** Its time mean μ_t,k. */
  timeMean: number;
  /** Correlations η: [xy] in 2D, [xy, xz, yz] in 3D. */
  eta: number[];
  /** Forward factors λ^f per axis. */
  lambdaF: number[];
  /** Backward factors λ^b per axis. */
  lambdaB: number[];
  /** Signs κ per axis. */
  kappa: number[];
  /** A_k, (1 + D) × (1 + D) over (t, x, y[, z]). */
  a: number[][];
  /** How its segment was mapped (`auto` chooses per segment). */
  mode: "diagonal" | "similarity" | "shear";
}

/** `auto`'s global alignment: the least-squares similarity from the source via-points to the target ones. */
export interface GlobalAlignment {
  /** Planar scale s (1 in 3D, where the alignment is rigid). */
  scale: number;
  /** Planar rotation in degrees (of the mirrored source when `reflected`). */
  angleDeg: number;
  /** Whether the plane is mirrored. */
  reflected: boolean;
}

/** Metrics of a transfer. */
export interface TransferMetrics {
  /** Mean distance of the target reproduction from the target via-points. */
  viaErrorMean: number;
  /** Largest such distance. */
  viaErrorMax: number;
  /** Procrustes disparity of the target reproduction to the source reproduction. */
  shapeDistance: number;
  /** Normalised integrated squared jerk of the target reproduction. */
  jerk: number;
  /** Exact refinement: max ‖Δμ_k‖ / size (0 without `exact`). */
  correction: number;
  /** Exact refinement: max σ_t,k ‖Δb_k‖ / size (0 without `exact`). */
  correctionSlope: number;
  /** Milliseconds taken (performance.now()); 0 in `Transfer.result()`: measure it in JS. */
  timeMs: number;
}

/** A mixture as nested arrays, over (t, x, y[, z]). */
export interface GmmJson {
  /** π_k. */
  priors: number[];
  /** μ_k, K rows of 1 + D. */
  means: number[][];
  /** Σ_k, K matrices (1 + D) × (1 + D). */
  covariances: number[][][];
}

/** Times and points, as nested arrays. */
export interface PointsJson {
  /** Times, length n. */
  t: number[];
  /** Points, n rows of D. */
  x: number[][];
}

/** The `mkt transfer` result.json document as a JS object (its field names in camelCase). */
export interface TransferResult {
  /** The method used. */
  method: Method;
  /** Number of components K. */
  k: number;
  /** The source side. */
  source: {
    /** The source mixture. */
    gmm: GmmJson;
    /** The via-point times t_m. */
    viaTimes: number[];
    /** The source reproduction. */
    trajectory: PointsJson;
    /** The source pseudo via-points (Case 2). */
    pseudoVia: PointsJson;
  };
  /** The target side. */
  target: {
    /** The target mixture. */
    gmm: GmmJson;
    /** The target reproduction, with its covariance (n matrices D × D). */
    trajectory: PointsJson & { covariance: number[][][] };
    /** The target pseudo via-points (Case 2). */
    pseudoVia: PointsJson;
    /** The times at which the target passes its via-points: `source.viaTimes`, or the new times with re-timing (`targetViaTimes`, or chosen by `retime: "arc-length"`). */
    viaTimes: number[];
    /** With re-timing: the largest distance of `gmm`'s GMR mean from `trajectory` over its samples, / size (a mixture follows a re-timing only approximately; docs/retime.md). */
    modelDeviation?: number;
    /** The motion knowledge of every component. */
    knowledge: Knowledge[];
    /** `auto`'s global alignment; absent when none applied (other methods, or a guard). */
    alignment?: GlobalAlignment;
  };
  /** Via-point error, shape distance, jerk, time. */
  metrics: TransferMetrics;
  /** Degenerate cases handled. */
  warnings: TransferWarning[];
}
"#;

#[cfg(feature = "wasm-core")]
#[wasm_bindgen]
extern "C" {
    /// `FitOptions` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "FitOptions")]
    pub type FitOptionsJs;
    /// `FitReport | undefined` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "FitReport | undefined")]
    pub type FitReportJs;
    /// `Trajectory` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "Trajectory")]
    pub type TrajectoryJs;
    /// `TransferWarning[]` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferWarning[]")]
    pub type TransferWarningsJs;
    /// `TransferResult` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferResult")]
    pub type TransferResultJs;
    /// `TransferTask` in the `.d.ts`.
    #[wasm_bindgen(typescript_type = "TransferTask")]
    pub type TransferTaskJs;
}
