//! Both packaged FMU binaries dlopened in one process, and each handed the other's objects:
//! the controller's instance to the plant's functions, the plant's FMU state to the
//! controller's fmi2SetFMUstate (and the reverse). Every such call returns fmi2Error and
//! changes nothing; the refusal is logged through the callbacks of the instance that the
//! header names (the controller's logger for its own instance passed to the plant), and
//! nothing reaches the other instance's logger. Memory that is not one of our objects is
//! refused silently.
//!
//! The FMUs are looked up in `$FSIC_FMU_DIR` (set by `cargo xtask test`), else in
//! `target/fmu/` of the workspace.

use std::ffi::{c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::{Arc, Mutex};

use fmi_import::ffi::{
    CallbackFunctions, Fmi2Component, Fmi2FmuState, Functions, FMI2_CO_SIMULATION,
};
use fmi_import::{LogLine, LogTap};
use libloading::Library;
use model_description::ModelDescription;

const OK: c_int = 0;
const ERROR: c_int = 3;

fn fmu_dir() -> PathBuf {
    std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
}

/// One FMU: its library (unpacked from the archive), its functions and its GUID.
struct Loaded {
    f: Functions,
    guid: CString,
    _library: Library,
}

fn load(id: &str, dir: &Path) -> Loaded {
    let path = fmu_dir().join(format!("{id}.fmu"));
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
    std::fs::write(&so, read(&format!("binaries/linux64/{id}.so"))).unwrap();
    let guid = CString::new(ModelDescription::from_xml(&xml).unwrap().guid).unwrap();
    // SAFETY: our own FMU library, whose initialisers have no side effects.
    let library = unsafe { Library::new(&so) }.unwrap();
    // SAFETY: an FMI 2.0 binary, whose symbols have the standard's signatures.
    let f = unsafe { Functions::resolve(&library) }.functions.unwrap();
    Loaded {
        f,
        guid,
        _library: library,
    }
}

/// Log lines received through the harness's logger, as `[instance] status category:
/// message`. The tap is the `componentEnvironment` the FMU keeps: it must outlive the
/// instances that log to it.
struct Capture {
    tap: LogTap,
    lines: Arc<Mutex<Vec<String>>>,
}

impl Capture {
    fn new() -> Box<Capture> {
        let lines: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = lines.clone();
        Box::new(Capture {
            tap: LogTap::new(
                0,
                Some(Arc::new(move |l: &LogLine| {
                    sink.lock().unwrap().push(l.to_string())
                })),
            ),
            lines,
        })
    }

    /// The callbacks an importer passes: the C shim as logger, this capture as environment.
    fn callbacks(&self) -> CallbackFunctions {
        self.tap.callbacks()
    }

    fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.lines.lock().unwrap())
    }
}

/// An instance of `fmu` in stepComplete, logging to `capture`.
fn initialized(fmu: &Loaded, name: &CStr, capture: &Capture) -> Fmi2Component {
    let f = &fmu.f;
    // SAFETY: valid strings and callbacks; the capture outlives the instance.
    unsafe {
        let c = (f.instantiate)(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            fmu.guid.as_ptr(),
            null(),
            &capture.callbacks(),
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!((f.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((f.enter_initialization_mode)(c), OK);
        assert_eq!((f.exit_initialization_mode)(c), OK);
        c
    }
}

/// Exactly one line, an fmi2Error from `function` about another FMU, for instance `name`.
fn assert_refused(lines: &[String], name: &str, function: &str, what: &str) {
    assert_eq!(lines.len(), 1, "{function}: {lines:?}");
    let prefix = format!("[{name}] fmi2Error logStatusError: {function}: ");
    assert!(
        lines[0].starts_with(&prefix) && lines[0].contains(what),
        "{function}: {lines:?}"
    );
}

#[test]
fn objects_of_the_other_fmu_are_refused_and_logged_through_their_own_instance() {
    let dir = tempfile::tempdir().unwrap();
    let ctl = load("fsic_controller", dir.path());
    let plant = load("joint_plant", dir.path());
    let ctl_log = Capture::new();
    let plant_log = Capture::new();
    let c = initialized(&ctl, c"ctl", &ctl_log);
    let p = initialized(&plant, c"plant", &plant_log);
    let (cf, pf) = (&ctl.f, &plant.f);
    let zeros = [0u64; 16];
    let garbage = zeros.as_ptr() as *mut c_void;
    let mut out = [f64::NAN];
    const OTHER_INSTANCE: &str = "the component is an instance of another FMU, not of";

    // SAFETY: `c` and `p` are live instances and the states live states of their FMUs; every
    // array has the length passed; `garbage` points to 128 readable bytes.
    unsafe {
        // The controller's instance given to the plant's functions.
        assert_eq!((pf.do_step)(c, 0.0, 1e-3, 1), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2DoStep", OTHER_INSTANCE);
        assert!(ctl_log.take().is_empty());
        assert_eq!((pf.get_real)(c, [0].as_ptr(), 1, out.as_mut_ptr()), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2GetReal", "joint_plant");
        assert!(out[0].is_nan(), "nothing written");
        assert_eq!((pf.set_real)(c, [0].as_ptr(), 1, [1.0].as_ptr()), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2SetReal", OTHER_INSTANCE);
        assert_eq!((pf.reset)(c), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2Reset", OTHER_INSTANCE);
        (pf.free_instance)(c);
        assert_refused(&ctl_log.take(), "ctl", "fmi2FreeInstance", OTHER_INSTANCE);
        // ...and the plant's instance given to the controller's.
        assert_eq!((cf.do_step)(p, 0.0, 1e-3, 1), ERROR);
        assert_refused(
            &plant_log.take(),
            "plant",
            "fmi2DoStep",
            "another FMU, not of fsic_controller",
        );
        (cf.free_instance)(p);
        assert_refused(
            &plant_log.take(),
            "plant",
            "fmi2FreeInstance",
            OTHER_INSTANCE,
        );

        // Both instances are untouched (not freed, not reset, still in stepComplete).
        assert_eq!((cf.do_step)(c, 0.0, 1e-3, 1), OK);
        assert_eq!((pf.do_step)(p, 0.0, 1e-3, 1), OK);
        assert_eq!((cf.get_real)(c, [0].as_ptr(), 1, out.as_mut_ptr()), OK);

        // FMU states of the other FMU.
        let get_state = cf.get_fmu_state.unwrap();
        let mut sc: Fmi2FmuState = null_mut();
        let mut sp: Fmi2FmuState = null_mut();
        assert_eq!(get_state(c, &mut sc), OK);
        assert_eq!((pf.get_fmu_state.unwrap())(p, &mut sp), OK);
        assert!(!sc.is_null() && !sp.is_null());
        ctl_log.take();
        plant_log.take();
        const OTHER_STATE: &str = "FMUstate is a state of another FMU, not of";
        assert_eq!((cf.set_fmu_state.unwrap())(c, sp), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2SetFMUstate", OTHER_STATE);
        assert_eq!((pf.set_fmu_state.unwrap())(p, sc), ERROR);
        assert_refused(&plant_log.take(), "plant", "fmi2SetFMUstate", OTHER_STATE);
        let mut size = 0usize;
        assert_eq!(
            (cf.serialized_fmu_state_size.unwrap())(c, sp, &mut size),
            ERROR
        );
        assert_refused(
            &ctl_log.take(),
            "ctl",
            "fmi2SerializedFMUstateSize",
            OTHER_STATE,
        );
        assert_eq!(size, 0);
        let mut other = sp;
        assert_eq!((cf.free_fmu_state.unwrap())(c, &mut other), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2FreeFMUstate", OTHER_STATE);
        assert_eq!(other, sp, "the plant's state was not freed");
        let mut other = sp;
        assert_eq!(
            get_state(c, &mut other),
            ERROR,
            "no update of a foreign state"
        );
        assert_refused(&ctl_log.take(), "ctl", "fmi2GetFMUstate", OTHER_STATE);
        // An instance of the other FMU as the state: refused through the caller's logger.
        assert_eq!((cf.set_fmu_state.unwrap())(c, p), ERROR);
        assert_refused(&ctl_log.take(), "ctl", "fmi2SetFMUstate", "is an instance");
        // A state as the component, and memory that is not ours: refused, silently.
        assert_eq!((pf.do_step)(sc, 0.0, 1e-3, 1), ERROR);
        assert_eq!((cf.do_step)(garbage, 0.0, 1e-3, 1), ERROR);
        assert_eq!(
            (pf.get_real)(garbage, [0].as_ptr(), 1, out.as_mut_ptr()),
            ERROR
        );
        (pf.free_instance)(garbage);
        assert!(ctl_log.take().is_empty() && plant_log.take().is_empty());
        assert_eq!(zeros, [0; 16]);

        // The states still work where they belong, and are freed by their own FMU.
        assert_eq!((cf.set_fmu_state.unwrap())(c, sc), OK);
        assert_eq!((pf.set_fmu_state.unwrap())(p, sp), OK);
        assert_eq!((cf.free_fmu_state.unwrap())(c, &mut sc), OK);
        assert_eq!((pf.free_fmu_state.unwrap())(p, &mut sp), OK);
        assert!(sc.is_null() && sp.is_null());
        (cf.free_instance)(c);
        (pf.free_instance)(p);
    }
    assert!(ctl_log.take().iter().all(|l| !l.contains("fmi2Error")));
    assert!(plant_log.take().iter().all(|l| !l.contains("fmi2Error")));
}
