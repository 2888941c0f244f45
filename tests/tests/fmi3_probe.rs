//! A probe of the FMI 3.0 surface of the packaged binaries, as an importer sees it: each
//! `target/fmu/fmi3/<id>.fmu` unpacked and dlopened, its functions called through their
//! symbols with the signatures of `fmi3FunctionTypes.h` (the types of `fmi3_types`). Covers a
//! wrong token; NULL and empty instance names; a NULL logger; `eventModeUsed = true`; the
//! other interfaces and a model-exchange function on a co-simulation instance; DoStep before
//! initialisation; a bad value reference; `nValues` other than the number of value
//! references; NaN inputs; two instances; a state round trip; foreign states (of the other
//! model, and of the same model through FMI 2.0); Terminate, then DoStep; the functions of
//! undeclared capabilities; and `nm -D`, which must list exactly the 75 functions of
//! `fmi3Functions.h` among the `fmi3` symbols.
//!
//! The FMUs are looked up in `$FSIC_FMU_DIR/fmi3` (set by `cargo xtask test`), else in
//! `target/fmu/fmi3/` of the workspace.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi3_types::{
    Fmi3Boolean, Fmi3FmuState, Fmi3Instance, Fmi3String, Fmi3ValueReference,
    IntermediateUpdateCallback, LogMessageCallback, Status,
};
use libloading::Library;

fn fmu_dir() -> PathBuf {
    std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
}

type Instantiate = unsafe extern "C" fn(
    Fmi3String,
    Fmi3String,
    Fmi3String,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    Fmi3Boolean,
    *const Fmi3ValueReference,
    usize,
    *mut c_void,
    Option<LogMessageCallback>,
    Option<IntermediateUpdateCallback>,
) -> Fmi3Instance;
type InstantiateMe = unsafe extern "C" fn(
    Fmi3String,
    Fmi3String,
    Fmi3String,
    Fmi3Boolean,
    Fmi3Boolean,
    *mut c_void,
    Option<LogMessageCallback>,
) -> Fmi3Instance;
type Plain = unsafe extern "C" fn(Fmi3Instance) -> Status;
type EnterInit =
    unsafe extern "C" fn(Fmi3Instance, Fmi3Boolean, f64, f64, Fmi3Boolean, f64) -> Status;
type GetF64 = unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut f64, usize) -> Status;
type SetF64 = unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const f64, usize) -> Status;
type GetF32 = unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut f32, usize) -> Status;
type DoStep = unsafe extern "C" fn(
    Fmi3Instance,
    f64,
    f64,
    Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut Fmi3Boolean,
    *mut f64,
) -> Status;
type StatePtr = unsafe extern "C" fn(Fmi3Instance, *mut Fmi3FmuState) -> Status;
type SetState = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState) -> Status;
type StateSize = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Status;
type Serialize = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut u8, usize) -> Status;
type Deserialize =
    unsafe extern "C" fn(Fmi3Instance, *const u8, usize, *mut Fmi3FmuState) -> Status;
type FreeInstance = unsafe extern "C" fn(Fmi3Instance);

/// One packaged FMI 3.0 FMU, loaded: the functions the probe calls, its token, the value
/// references by name, and where its library was written.
struct Fmu {
    lib: Library,
    so: PathBuf,
    token: CString,
    vrs: Vec<(String, u32)>,
}

impl Fmu {
    fn load(id: &str, dir: &Path) -> Fmu {
        let path = fmu_dir().join("fmi3").join(format!("{id}.fmu"));
        assert!(
            path.is_file(),
            "{} is missing: run `cargo xtask package` first (or `cargo xtask test`)",
            path.display()
        );
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
        let mut read = |name: &str| {
            let mut data = Vec::new();
            zip.by_name(name).unwrap().read_to_end(&mut data).unwrap();
            data
        };
        let xml = String::from_utf8(read("modelDescription.xml")).unwrap();
        let so = dir.join(format!("{id}.so"));
        std::fs::write(&so, read(&format!("binaries/x86_64-linux/{id}.so"))).unwrap();
        let attribute = |text: &str, name: &str| {
            let start = text.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
            text[start..start + text[start..].find('"').unwrap()].to_string()
        };
        let token = CString::new(attribute(&xml, "instantiationToken")).unwrap();
        let vrs = xml
            .lines()
            .filter(|l| {
                ["<Float64 ", "<Int32 ", "<Boolean "]
                    .iter()
                    .any(|e| l.trim_start().starts_with(e))
            })
            .map(|l| {
                (
                    attribute(l, "name"),
                    attribute(l, "valueReference").parse().unwrap(),
                )
            })
            .collect();
        // SAFETY: our own FMU library, whose initialisers have no side effects.
        let lib = unsafe { Library::new(&so) }.unwrap();
        Fmu {
            lib,
            so,
            token,
            vrs,
        }
    }

    fn vr(&self, name: &str) -> u32 {
        self.vrs.iter().find(|v| v.0 == name).unwrap().1
    }

    /// The function `name`, as the type `T` (which must be its C signature).
    fn f<T: Copy>(&self, name: &str) -> T {
        // SAFETY: every caller names the header's signature of the symbol as `T`.
        unsafe { *self.lib.get::<T>(name.as_bytes()).unwrap() }
    }

    /// fmi3InstantiateCoSimulation as fmpy calls it (an empty, non-NULL array of required
    /// intermediate variables, no intermediate update), with these arguments.
    fn instantiate(
        &self,
        name: *const c_char,
        token: *const c_char,
        event_mode_used: bool,
        log: Option<&Log>,
    ) -> Fmi3Instance {
        let required: [u32; 0] = [];
        let (env, logger) = match log {
            Some(log) => (log.env(), Some(log_message as LogMessageCallback)),
            None => (null_mut(), None),
        };
        // SAFETY: valid strings or NULL; the log outlives the instance.
        unsafe {
            self.f::<Instantiate>("fmi3InstantiateCoSimulation")(
                name,
                token,
                c"/tmp/probe/resources/".as_ptr(),
                0,
                0,
                u8::from(event_mode_used),
                0,
                required.as_ptr(),
                0,
                env,
                logger,
                None,
            )
        }
    }

    /// An instance in step mode, logging to `log`.
    fn initialized(&self, log: &Log) -> Fmi3Instance {
        let c = self.instantiate(c"probe".as_ptr(), self.token.as_ptr(), false, Some(log));
        assert!(!c.is_null(), "{:?}", log.take());
        // SAFETY: a live instance.
        unsafe {
            assert_eq!(
                self.f::<EnterInit>("fmi3EnterInitializationMode")(c, 0, 0.0, 0.0, 0, 0.0),
                Status::Ok
            );
            assert_eq!(self.f::<Plain>("fmi3ExitInitializationMode")(c), Status::Ok);
        }
        c
    }

    /// fmi3DoStep; its status and `lastSuccessfulTime`.
    fn step(&self, c: Fmi3Instance, t: f64, h: f64) -> (Status, f64) {
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        // SAFETY: `c` is a live instance (or one of the pointers refused by the test); the
        // out-arguments are locals.
        let s = unsafe {
            self.f::<DoStep>("fmi3DoStep")(
                c,
                t,
                h,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (s, last)
    }

    fn get(&self, c: Fmi3Instance, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: a live instance; arrays of the lengths passed.
        let s = unsafe {
            self.f::<GetF64>("fmi3GetFloat64")(
                c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, Status::Ok);
        out
    }

    fn set(&self, c: Fmi3Instance, name: &str, x: f64) -> Status {
        // SAFETY: a live instance; arrays of length 1.
        unsafe { self.f::<SetF64>("fmi3SetFloat64")(c, &self.vr(name), 1, &x, 1) }
    }

    fn free(&self, c: Fmi3Instance) {
        // SAFETY: a live instance, freed once.
        unsafe { self.f::<FreeInstance>("fmi3FreeInstance")(c) }
    }
}

/// The messages logged to one environment, as `status category: message`.
#[derive(Default)]
struct Log(Mutex<Vec<String>>);

impl Log {
    fn env(&self) -> *mut c_void {
        self as *const Log as *mut c_void
    }
    fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
    /// Exactly one line, an fmi3Error that says `what`.
    fn one_error(&self, what: &str) {
        let lines = self.take();
        assert!(
            lines.len() == 1
                && lines[0].starts_with("3 logStatusError: ")
                && lines[0].contains(what),
            "{what}: {lines:?}"
        );
    }
}

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the environment is a live `Log`; the strings are the FMU's NUL-terminated ones.
    unsafe {
        let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        (*(env as *const Log)).0.lock().unwrap().push(format!(
            "{status} {}: {}",
            text(category),
            text(message)
        ));
    }
}

fn both() -> (tempfile::TempDir, Fmu, Fmu) {
    let dir = tempfile::tempdir().unwrap();
    let ctl = Fmu::load("fsic_controller", dir.path());
    let plant = Fmu::load("joint_plant", dir.path());
    (dir, ctl, plant)
}

#[test]
fn instantiation_refuses_a_wrong_token_names_and_event_mode_and_takes_a_null_logger() {
    let (_dir, ctl, _) = both();
    let log = Log::default();
    // SAFETY: static strings.
    assert_eq!(
        unsafe {
            CStr::from_ptr(ctl
                .f::<unsafe extern "C" fn() -> *const c_char>("fmi3GetVersion")(
            ))
        }
        .to_str(),
        Ok("3.0")
    );
    assert!(ctl
        .instantiate(c"i".as_ptr(), c"{wrong}".as_ptr(), false, Some(&log))
        .is_null());
    log.one_error(
        "instantiationToken \"{wrong}\" does not match this binary's instantiation token",
    );
    assert!(ctl
        .instantiate(c"i".as_ptr(), null(), false, Some(&log))
        .is_null());
    log.one_error("instantiationToken is NULL");
    assert!(ctl
        .instantiate(null(), ctl.token.as_ptr(), false, Some(&log))
        .is_null());
    log.one_error("fmi3InstantiateCoSimulation: instanceName is NULL");
    for blank in [c"", c" \t"] {
        assert!(ctl
            .instantiate(blank.as_ptr(), ctl.token.as_ptr(), false, Some(&log))
            .is_null());
        log.one_error("white space");
    }
    assert!(ctl
        .instantiate(c"i".as_ptr(), ctl.token.as_ptr(), true, Some(&log))
        .is_null());
    log.one_error("eventModeUsed = true, but fsic_controller has no event mode");
    // The other interfaces: NULL, logged.
    type InstantiateSe = unsafe extern "C" fn(
        Fmi3String,
        Fmi3String,
        Fmi3String,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut c_void,
        Option<LogMessageCallback>,
        Option<unsafe extern "C" fn(*mut c_void)>,
        Option<unsafe extern "C" fn()>,
        Option<unsafe extern "C" fn()>,
    ) -> Fmi3Instance;
    let (name, token) = (c"other".as_ptr(), ctl.token.as_ptr());
    // SAFETY: valid strings; the log outlives the calls; no other callback is given.
    let (me, se) = unsafe {
        (
            ctl.f::<InstantiateMe>("fmi3InstantiateModelExchange")(
                name,
                token,
                null(),
                0,
                0,
                log.env(),
                Some(log_message),
            ),
            ctl.f::<InstantiateSe>("fmi3InstantiateScheduledExecution")(
                name,
                token,
                null(),
                0,
                0,
                log.env(),
                Some(log_message),
                None,
                None,
                None,
            ),
        )
    };
    assert!(me.is_null() && se.is_null());
    let lines = log.take();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].contains("fmi3InstantiateModelExchange: fsic_controller supports co-simulation only; model exchange was requested"), "{lines:?}");
    assert!(lines[1].contains("fmi3InstantiateScheduledExecution: fsic_controller supports co-simulation only; scheduled execution"), "{lines:?}");
    // A NULL logger (and environment): refusals have nowhere to go, an instance works.
    assert!(ctl
        .instantiate(c"i".as_ptr(), c"{wrong}".as_ptr(), false, None)
        .is_null());
    let c = ctl.instantiate(c"quiet".as_ptr(), ctl.token.as_ptr(), false, None);
    assert!(!c.is_null());
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(
            ctl.f::<EnterInit>("fmi3EnterInitializationMode")(c, 0, 0.0, 0.0, 0, 0.0),
            Status::Ok
        );
        assert_eq!(ctl.f::<Plain>("fmi3ExitInitializationMode")(c), Status::Ok);
    }
    assert_eq!(ctl.step(c, 0.0, 2e-3), (Status::Ok, 2e-3), "a step of 2 Ts");
    assert_eq!(
        ctl.step(c, 2e-3, 1.5e-3).0,
        Status::Error,
        "refused, logged nowhere"
    );
    ctl.free(c);
    assert!(log.take().is_empty());
}

#[test]
fn calls_out_of_place_and_bad_arguments_are_refused_and_change_nothing() {
    let (_dir, ctl, plant) = both();
    let log = Log::default();
    let c = ctl.instantiate(c"early".as_ptr(), ctl.token.as_ptr(), false, Some(&log));
    assert_eq!(ctl.step(c, 0.0, 1e-3), (Status::Error, 0.0));
    log.one_error("fmi3DoStep: not allowed in state instantiated");
    ctl.free(c);

    let p = plant.initialized(&log);
    let get = plant.f::<GetF64>("fmi3GetFloat64");
    let mut out = [f64::NAN; 2];
    // SAFETY: `p` is a live instance; every array has at least the length passed.
    unsafe {
        assert_eq!(
            get(p, [9999].as_ptr(), 1, out.as_mut_ptr(), 1),
            Status::Error
        );
        log.one_error("unknown value reference 9999 (joint_plant has 35 variables, 0 to 34)");
        let theta = plant.vr("theta");
        assert_eq!(
            get(p, [theta].as_ptr(), 1, out.as_mut_ptr(), 2),
            Status::Error
        );
        log.one_error("nValues = 2, but the 1 value references name 1 values");
        assert!(out[0].is_nan(), "nothing written");
        assert_eq!(plant.set(p, "tau", f64::NAN), Status::Error);
        log.one_error("variable \"tau\" (value reference 0): NaN is not a finite value");
        assert_eq!(plant.get(p, &["tau"]), [0.0], "nothing stored");
        // A Float32 of a variable that is a Float64, and the FMU's time.
        let f32 = plant.f::<GetF32>("fmi3GetFloat32");
        assert_eq!(
            f32(p, [theta].as_ptr(), 1, [0f32].as_mut_ptr(), 1),
            Status::Error
        );
        log.one_error("fmi3GetFloat32: variable \"theta\" (value reference 2) is of type Float64");
        assert_eq!(plant.step(p, 0.0, 0.25), (Status::Ok, 0.25));
        assert_eq!(plant.get(p, &["time"]), [0.25]);
        assert_eq!(plant.set(p, "time", 1.0), Status::Error);
        log.one_error("variable \"time\" (value reference 34) has causality Independent");
        // A model-exchange function on this co-simulation instance.
        let set_time = plant.f::<unsafe extern "C" fn(Fmi3Instance, f64) -> Status>("fmi3SetTime");
        assert_eq!(set_time(p, 1.0), Status::Error);
        log.one_error("fmi3SetTime: not supported: the model description declares no <ModelExchange> interface");
        assert_eq!(plant.get(p, &["time"]), [0.25], "time unchanged");
        // fmi3SetDebugLogging takes the categories: with logEvents on, Terminate says so.
        let debug = plant.f::<unsafe extern "C" fn(
            Fmi3Instance,
            Fmi3Boolean,
            usize,
            *const Fmi3String,
        ) -> Status>("fmi3SetDebugLogging");
        assert_eq!(
            debug(p, 1, 1, [c"logNothing".as_ptr()].as_ptr()),
            Status::Error
        );
        log.one_error("unknown log category \"logNothing\"");
        assert_eq!(debug(p, 1, 1, [c"logEvents".as_ptr()].as_ptr()), Status::Ok);
        // Terminate, then DoStep.
        assert_eq!(plant.f::<Plain>("fmi3Terminate")(p), Status::Ok);
        assert_eq!(log.take(), ["0 logEvents: fmi3Terminate at t = 0.25"]);
        assert_eq!(plant.step(p, 0.25, 0.25), (Status::Error, 0.25));
        log.one_error("fmi3DoStep: not allowed in state terminated");
        assert_eq!(plant.get(p, &["time"]), [0.25], "Get stays legal");
        // fmi3Reset works as fmi2Reset does: back to instantiated, start values.
        assert_eq!(plant.f::<Plain>("fmi3Reset")(p), Status::Ok);
        assert_eq!(
            log.take(),
            ["0 logEvents: fmi3Reset"],
            "the switches are kept"
        );
        assert_eq!(plant.step(p, 0.0, 0.25).0, Status::Error);
        log.one_error("not allowed in state instantiated");
    }
    plant.free(p);
}

#[test]
fn the_functions_of_undeclared_capabilities_say_why_they_refuse() {
    let (_dir, ctl, _) = both();
    let log = Log::default();
    let c = ctl.initialized(&log);
    let vr = [ctl.vr("tau")];
    let (mut b, mut x, mut n) = ([0u8; 6], [0.0f64; 4], 0usize);
    // SAFETY: a live instance; every pointer is valid for what the standard lets the callee
    // write.
    unsafe {
        let cases: [(&str, Status, &str); 12] = [
            (
                "fmi3EnterEventMode",
                ctl.f::<Plain>("fmi3EnterEventMode")(c),
                "hasEventMode=\"false\"",
            ),
            (
                "fmi3EnterStepMode",
                ctl.f::<Plain>("fmi3EnterStepMode")(c),
                "no event mode to leave",
            ),
            (
                "fmi3EvaluateDiscreteStates",
                ctl.f::<Plain>("fmi3EvaluateDiscreteStates")(c),
                "hasEventMode",
            ),
            (
                "fmi3UpdateDiscreteStates",
                ctl.f::<unsafe extern "C" fn(
                    Fmi3Instance,
                    *mut u8,
                    *mut u8,
                    *mut u8,
                    *mut u8,
                    *mut u8,
                    *mut f64,
                ) -> Status>("fmi3UpdateDiscreteStates")(
                    c, &mut b[0], &mut b[1], &mut b[2], &mut b[3], &mut b[4], &mut x[0],
                ),
                "hasEventMode",
            ),
            (
                "fmi3EnterConfigurationMode",
                ctl.f::<Plain>("fmi3EnterConfigurationMode")(c),
                "configuration mode",
            ),
            (
                "fmi3GetClock",
                ctl.f::<unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut u8) -> Status>(
                    "fmi3GetClock",
                )(c, vr.as_ptr(), 1, b.as_mut_ptr()),
                "no Clock variables",
            ),
            (
                "fmi3GetIntervalDecimal",
                ctl.f::<unsafe extern "C" fn(
                    Fmi3Instance,
                    *const u32,
                    usize,
                    *mut f64,
                    *mut c_int,
                ) -> Status>("fmi3GetIntervalDecimal")(
                    c, vr.as_ptr(), 1, x.as_mut_ptr(), &mut 0
                ),
                "no Clock variables",
            ),
            (
                "fmi3GetBinary",
                ctl.f::<unsafe extern "C" fn(
                    Fmi3Instance,
                    *const u32,
                    usize,
                    *mut usize,
                    *mut *const u8,
                    usize,
                ) -> Status>("fmi3GetBinary")(
                    c, vr.as_ptr(), 1, &mut n, &mut null(), 1
                ),
                "no Binary variables",
            ),
            (
                "fmi3GetNumberOfVariableDependencies",
                ctl.f::<unsafe extern "C" fn(Fmi3Instance, u32, *mut usize) -> Status>(
                    "fmi3GetNumberOfVariableDependencies",
                )(c, vr[0], &mut n),
                "dependencies in ModelStructure",
            ),
            (
                "fmi3GetOutputDerivatives",
                ctl.f::<unsafe extern "C" fn(
                    Fmi3Instance,
                    *const u32,
                    usize,
                    *const i32,
                    *mut f64,
                    usize,
                ) -> Status>("fmi3GetOutputDerivatives")(
                    c,
                    vr.as_ptr(),
                    1,
                    [1].as_ptr(),
                    x.as_mut_ptr(),
                    1,
                ),
                "maxOutputDerivativeOrder=\"0\"",
            ),
            (
                "fmi3GetAdjointDerivative",
                ctl.f::<unsafe extern "C" fn(
                    Fmi3Instance,
                    *const u32,
                    usize,
                    *const u32,
                    usize,
                    *const f64,
                    usize,
                    *mut f64,
                    usize,
                ) -> Status>("fmi3GetAdjointDerivative")(
                    c,
                    vr.as_ptr(),
                    1,
                    vr.as_ptr(),
                    1,
                    x.as_ptr(),
                    1,
                    x.as_mut_ptr(),
                    1,
                ),
                "providesAdjointDerivatives=\"false\"",
            ),
            (
                "fmi3ActivateModelPartition",
                ctl.f::<unsafe extern "C" fn(Fmi3Instance, u32, f64) -> Status>(
                    "fmi3ActivateModelPartition",
                )(c, 0, 0.0),
                "no <ScheduledExecution> interface",
            ),
        ];
        let lines = log.take();
        assert_eq!(lines.len(), cases.len(), "{lines:?}");
        for ((f, status, why), line) in cases.iter().zip(&lines) {
            assert_eq!(*status, Status::Error, "{f}");
            let said =
                format!("3 logStatusError: {f}: not supported: the model description declares");
            assert!(line.starts_with(&said) && line.contains(why), "{f}: {line}");
        }
    }
    assert_eq!(
        ctl.step(c, 0.0, 1e-3).0,
        Status::Ok,
        "the instance is unharmed"
    );
    ctl.free(c);
}

#[test]
fn two_instances_and_states_are_kept_apart() {
    let (_dir, ctl, plant) = both();
    let (log_a, log_b) = (Log::default(), Log::default());
    let (a, b) = (plant.initialized(&log_a), plant.initialized(&log_b));
    assert_eq!(plant.set(a, "tau", 0.5), Status::Ok);
    assert_eq!(plant.set(b, "tau", -0.5), Status::Ok);
    for k in 0..10 {
        let t = f64::from(k) * 1e-3;
        assert_eq!(plant.step(a, t, 1e-3).0, Status::Ok);
        assert_eq!(plant.step(b, t, 1e-3).0, Status::Ok);
    }
    let (ya, yb) = (plant.get(a, &["theta"])[0], plant.get(b, &["theta"])[0]);
    assert!(ya > 0.0 && yb == -ya, "{ya} {yb}");

    // A state round trip: saved, stepped, restored, stepped again gives the same bits;
    // serialised and deserialised likewise.
    let get_state = plant.f::<StatePtr>("fmi3GetFMUState");
    let set_state = plant.f::<SetState>("fmi3SetFMUState");
    let free_state = plant.f::<StatePtr>("fmi3FreeFMUState");
    // SAFETY: live instances and states; buffers of the lengths passed.
    unsafe {
        let mut s = null_mut();
        assert_eq!(get_state(a, &mut s), Status::Ok);
        assert_eq!(plant.step(a, 0.01, 1e-3).0, Status::Ok);
        let after = plant.get(a, &["theta", "omega"]);
        assert_eq!(set_state(a, s), Status::Ok);
        assert_eq!(plant.step(a, 0.01, 1e-3).0, Status::Ok);
        assert_eq!(plant.get(a, &["theta", "omega"]), after);
        let mut size = 0;
        assert_eq!(
            plant.f::<StateSize>("fmi3SerializedFMUStateSize")(a, s, &mut size),
            Status::Ok
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            plant.f::<Serialize>("fmi3SerializeFMUState")(a, s, bytes.as_mut_ptr(), size),
            Status::Ok
        );
        let mut back = null_mut();
        assert_eq!(
            plant.f::<Deserialize>("fmi3DeserializeFMUState")(b, bytes.as_ptr(), size, &mut back),
            Status::Ok
        );
        assert_eq!(
            set_state(b, back),
            Status::Ok,
            "a state moves between instances"
        );
        assert_eq!(plant.step(b, 0.01, 1e-3).0, Status::Ok);
        assert_eq!(plant.get(b, &["theta", "omega"]), after);

        // A state of the other model, an instance of the other model, and both of the same
        // model made through FMI 2.0.
        let log_c = Log::default();
        let c = ctl.initialized(&log_c);
        let mut sc = null_mut();
        assert_eq!(ctl.f::<StatePtr>("fmi3GetFMUState")(c, &mut sc), Status::Ok);
        assert_eq!(set_state(a, sc), Status::Error);
        log_a.one_error("fmi3SetFMUState: FMUState is a state of another FMU, not of joint_plant through FMI 3.0");
        assert_eq!(plant.step(c, 0.0, 1e-3).0, Status::Error);
        log_c.one_error("fmi3DoStep: the component is an instance of another FMU, not of joint_plant through FMI 3.0");
        let two = fmi2_side(&plant.so);
        let (c2, s2, bytes2) = two.instance_and_state();
        assert_eq!(set_state(a, s2), Status::Error);
        log_a.one_error("is a state of another FMU, not of joint_plant through FMI 3.0");
        assert_eq!(
            plant.step(c2, 0.0, 1e-3).0,
            Status::Error,
            "an FMI 2.0 instance"
        );
        let mut none = null_mut();
        assert_eq!(
            plant.f::<Deserialize>("fmi3DeserializeFMUState")(
                a,
                bytes2.as_ptr(),
                bytes2.len(),
                &mut none
            ),
            Status::Error
        );
        log_a.one_error("the state belongs to another model or another version of joint_plant");
        assert!(none.is_null());
        two.free(c2, s2);
        assert_eq!(
            ctl.f::<StatePtr>("fmi3FreeFMUState")(c, &mut sc),
            Status::Ok
        );
        ctl.free(c);
        for mut state in [s, back] {
            assert_eq!(free_state(a, &mut state), Status::Ok);
            assert!(state.is_null());
        }
    }
    assert_eq!(plant.get(a, &["theta"]), plant.get(b, &["theta"]));
    plant.free(a);
    plant.free(b);
    assert!(log_a.take().is_empty() && log_b.take().is_empty());
}

/// The FMI 2.0 side of the same library, through the importer.
struct Fmi2Side {
    f: fmi_import::ffi::Functions,
    guid: CString,
    _lib: Library,
}

fn fmi2_side(so: &Path) -> Fmi2Side {
    let path = fmu_dir().join("joint_plant.fmu");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let guid = CString::new(
        model_description::ModelDescription::from_xml(&xml)
            .unwrap()
            .guid,
    )
    .unwrap();
    // SAFETY: the same library, loaded a second time (a reference count).
    let lib = unsafe { Library::new(so) }.unwrap();
    // SAFETY: an FMI 2.0 binary, whose symbols have the standard's signatures.
    let f = unsafe { fmi_import::ffi::Functions::resolve(&lib) }
        .functions
        .unwrap();
    Fmi2Side { f, guid, _lib: lib }
}

impl Fmi2Side {
    /// An FMI 2.0 instance in stepComplete, a state of it and that state serialised.
    fn instance_and_state(&self) -> (*mut c_void, *mut c_void, Vec<u8>) {
        // SAFETY: valid strings and callbacks; arrays of the lengths passed.
        unsafe {
            let c = (self.f.instantiate)(
                c"two".as_ptr(),
                fmi_import::ffi::FMI2_CO_SIMULATION,
                self.guid.as_ptr(),
                null(),
                &fmi_import::ffi::silent_callbacks(),
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!((self.f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!((self.f.enter_initialization_mode)(c), 0);
            assert_eq!((self.f.exit_initialization_mode)(c), 0);
            let mut s = null_mut();
            assert_eq!((self.f.get_fmu_state.unwrap())(c, &mut s), 0);
            let mut size = 0;
            assert_eq!(
                (self.f.serialized_fmu_state_size.unwrap())(c, s, &mut size),
                0
            );
            let mut bytes = vec![0u8; size];
            assert_eq!(
                (self.f.serialize_fmu_state.unwrap())(c, s, bytes.as_mut_ptr(), size),
                0
            );
            (c, s, bytes)
        }
    }

    fn free(&self, c: *mut c_void, mut s: *mut c_void) {
        // SAFETY: a live instance and its state, each freed once.
        unsafe {
            assert_eq!((self.f.free_fmu_state.unwrap())(c, &mut s), 0);
            (self.f.free_instance)(c);
        }
    }
}

#[test]
fn nm_lists_the_75_functions_of_the_header_and_the_fmi2_ones() {
    let dir = tempfile::tempdir().unwrap();
    for id in ["fsic_controller", "joint_plant"] {
        let fmu = Fmu::load(id, dir.path());
        let out = std::process::Command::new("nm")
            .args(["-D", "--defined-only"])
            .arg(&fmu.so)
            .output()
            .expect("nm (binutils) runs");
        assert!(out.status.success());
        let mut symbols: Vec<String> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .filter_map(|l| l.split_whitespace().nth(2).map(str::to_string))
            .collect();
        symbols.sort();
        let fmi3: Vec<&str> = symbols
            .iter()
            .map(String::as_str)
            .filter(|s| {
                s.strip_prefix("fmi3")
                    .is_some_and(|r| r.starts_with(char::is_uppercase))
            })
            .collect();
        let mut header = fmi3_types::FUNCTIONS.to_vec();
        header.sort();
        assert_eq!(fmi3, header, "{id}: the fmi3 functions are the header's 75");
        let rest: Vec<&str> = symbols
            .iter()
            .map(String::as_str)
            .filter(|s| !fmi3.contains(s) && !s.starts_with("fmi2") || s.starts_with("fmi2rs_"))
            .collect();
        assert_eq!(
            rest,
            [
                "fmi2rs_documentation",
                "fmi2rs_model_description",
                "fmi3rs_documentation",
                "fmi3rs_model_description"
            ],
            "{id}: nothing else is exported"
        );
        assert_eq!(
            symbols
                .iter()
                .filter(|s| s.starts_with("fmi2") && !s.starts_with("fmi2rs_"))
                .count(),
            34
        );
    }
}
