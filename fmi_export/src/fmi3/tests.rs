//! In-process tests of what the FMI 3.0 surface adds to the core, with the core's test model
//! (an integrator with a fixed ranged offset, a tunable gain, a ranged Integer mode and a
//! Boolean output): the description written from the same declaration as FMI 2.0's, the
//! independent variable `time`, `nValues`, the interfaces and `eventModeUsed`, the resource
//! path, DoStep's out-arguments, and the key that keeps FMI 3.0 objects apart from FMI 2.0 ones.

#![forbid(unsafe_code)]

use model_description::fmi3::VariableType;
use model_description::{Causality, Initial};

use super::instance::resource_dir;
use super::value::{Boolean, Float64, Int32};
use super::{describe, Instance, InstantiateArgs, Interface};
use crate::instance::tests::{initialized, pvr, vr, TestModel, TEST_VARIABLES};
use crate::machine::Call;
use crate::{State, Status};

fn token() -> String {
    describe::<TestModel>(None).unwrap().instantiation_token
}

fn args<'a>(token: &'a str, interface: Interface) -> InstantiateArgs<'a> {
    InstantiateArgs {
        instance_name: "t3",
        interface,
        token: Some(token),
        expected_token: Ok(token),
        resource_path: Some("/tmp/x y/resources/"),
        logger: None,
        visible: false,
        logging_on: false,
    }
}

const CS: Interface = Interface::CoSimulation {
    event_mode_used: false,
};

fn initialized3() -> Instance<TestModel> {
    let t = token();
    let mut i = Instance::<TestModel>::instantiate(args(&t, CS)).unwrap();
    assert_eq!(
        i.enter_initialization_mode_at(None, 0.0, Some(1.0)),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

/// The value reference of `time`: the one after the table's last.
const TIME: u32 = TEST_VARIABLES.len() as u32;

#[test]
fn the_description_is_the_fmi2_one_in_fmi3_shape() {
    let md3 = describe::<TestModel>(Some("2026-01-01T00:00:00Z")).unwrap();
    let md2 = crate::fmi2::describe::<TestModel>(None).unwrap();
    assert_eq!(md3.model_variables.len(), md2.model_variables.len() + 1);
    for (v3, v2) in md3.model_variables.iter().zip(&md2.model_variables) {
        assert_eq!(
            (&v3.name, v3.value_reference, &v3.description),
            (&v2.name, v2.value_reference, &v2.description)
        );
        assert_eq!(
            (v3.causality, v3.variability, v3.initial),
            (v2.causality, v2.variability, v2.initial)
        );
        let same = match (&v3.ty, &v2.ty) {
            (
                VariableType::Float64 {
                    unit,
                    min,
                    max,
                    start,
                },
                model_description::VariableType::Real {
                    unit: u2,
                    min: lo,
                    max: hi,
                    start: s,
                    ..
                },
            ) => (unit, min, max, start) == (u2, lo, hi, s),
            (
                VariableType::Int32 { min, max, start },
                model_description::VariableType::Integer {
                    min: lo,
                    max: hi,
                    start: s,
                    ..
                },
            ) => (min, max, start) == (lo, hi, s),
            (
                VariableType::Boolean { start },
                model_description::VariableType::Boolean { start: s, .. },
            ) => start == s,
            _ => false,
        };
        assert!(same, "{}: {:?} against {:?}", v3.name, v3.ty, v2.ty);
    }
    let time = md3.model_variables.last().unwrap();
    assert_eq!(
        (time.name.as_str(), time.value_reference, time.causality),
        ("time", TIME, Causality::Independent)
    );
    assert!(matches!(time.ty, VariableType::Float64 { start: None, .. }));
    // The units of FMI 2.0 in their order, and the second of time where no variable had it.
    let n = md2.unit_definitions.len();
    assert_eq!(md3.unit_definitions[..n], md2.unit_definitions[..]);
    let added: Vec<&str> = md3.unit_definitions[n..]
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    assert_eq!(added, ["s"]);
    assert_eq!(md3.default_experiment, md2.default_experiment);
    assert_eq!(
        md3.log_categories[1].description.as_deref(),
        Some("Messages that accompany fmi3Warning")
    );
    // Outputs by value reference; the initial unknown x depends on the parameter offset.
    let outputs: Vec<u32> = md3
        .model_structure
        .outputs
        .iter()
        .map(|u| u.value_reference)
        .collect();
    assert_eq!(outputs, [vr::X.get(), vr::POSITIVE.get()]);
    assert!(md3
        .model_structure
        .outputs
        .iter()
        .all(|u| u.dependencies == Some(vec![])));
    assert_eq!(
        md3.model_structure.initial_unknowns[0].dependencies,
        Some(vec![pvr::OFFSET])
    );
    assert!(md3
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .all(|v| v.initial == Some(Initial::Calculated)));
    // The token: content-derived, blind to the date, and not the FMI 2.0 GUID.
    assert_eq!(md3.instantiation_token, md3.content_token());
    assert_eq!(md3.instantiation_token, token());
    assert_ne!(md3.instantiation_token, md2.guid);
    let xml = md3.to_xml();
    assert!(!xml.contains("fixedInternalStepSize"), "{xml}");
    assert!(
        xml.contains(r#"<Int32 name="mode" valueReference="5" description="a mode" causality="parameter" variability="fixed" min="1" max="2" start="1"/>"#),
        "{xml}"
    );
    let html = super::documentation_html::<TestModel>().unwrap();
    assert!(
        html.contains(&md3.instantiation_token) && html.contains("<td>Float64</td>"),
        "{html}"
    );
    assert!(html.contains("FMI 3.0 co-simulation") && html.contains("<code>time</code>"));
}

#[test]
fn the_token_cell_derives_once_and_agrees_with_the_description() {
    let cell = super::ModelToken::<TestModel>::new();
    for _ in 0..3 {
        assert_eq!(cell.get(), Ok(token().as_str()));
    }
    assert_eq!(cell.derivations(), 1);
}

#[test]
fn time_reads_as_the_instance_time_and_cannot_be_set() {
    let mut i = initialized3();
    let mut out = [f64::NAN; 2];
    assert_eq!(
        i.get_scalars::<Float64>(&[TIME, vr::X.get()], &mut out),
        Status::Ok
    );
    assert_eq!(out[0], 0.0);
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    assert_eq!(i.get_scalars::<Float64>(&[TIME], &mut out[..1]), Status::Ok);
    assert_eq!(out[0], 0.25);
    assert_eq!(i.set_scalars::<Float64>(&[TIME], &[1.0]), Status::Error);
    assert_eq!(i.time(), 0.25, "time was not set");
    // Another type, and the value reference after time, are refused.
    assert_eq!(i.get_scalars::<Int32>(&[TIME], &mut [0]), Status::Error);
    assert_eq!(
        i.get_scalars::<Float64>(&[TIME + 1], &mut out[..1]),
        Status::Error
    );
    // FMI 2.0 declares no time: there the value reference is unknown.
    let two = initialized();
    assert_eq!(
        two.get::<crate::fmi2::value::Real>(&[TIME], &mut [0.0]),
        Status::Error
    );
}

#[test]
fn n_values_must_equal_the_number_of_value_references() {
    let mut i = initialized3();
    let mut out = [0.0; 3];
    assert_eq!(
        i.get_scalars::<Float64>(&[vr::X.get(), vr::U.get()], &mut out),
        Status::Error
    );
    assert_eq!(
        i.set_scalars::<Float64>(&[vr::U.get()], &[0.5, 0.5]),
        Status::Error
    );
    assert_eq!(i.values().real(vr::U), 0.0, "nothing stored");
    assert_eq!(i.set_scalars::<Float64>(&[vr::U.get()], &[0.5]), Status::Ok);
    assert_eq!(i.set_scalars::<Boolean>(&[], &[]), Status::Ok);
    let mut b = [7u8];
    assert_eq!(
        i.get_scalars::<Boolean>(&[vr::POSITIVE.get()], &mut b),
        Status::Ok
    );
    assert!(b[0] <= 1, "a Boolean is written as 0 or 1");
    assert_eq!(
        i.absent_type_access("fmi3GetFloat32", Call::GetValues, &[vr::U.get()]),
        Status::Error
    );
}

#[test]
fn only_co_simulation_without_event_mode_is_instantiated() {
    let t = token();
    for (interface, word) in [
        (
            Interface::CoSimulation {
                event_mode_used: true,
            },
            "eventModeUsed",
        ),
        (Interface::ModelExchange, "model exchange"),
        (Interface::ScheduledExecution, "scheduled execution"),
    ] {
        let e = Instance::<TestModel>::instantiate(args(&t, interface))
            .err()
            .unwrap();
        assert!(e.contains(word), "{e}");
    }
    let wrong = InstantiateArgs {
        token: Some("{wrong}"),
        ..args(&t, CS)
    };
    let e = Instance::<TestModel>::instantiate(wrong).err().unwrap();
    assert!(
        e.starts_with(
            "instantiationToken \"{wrong}\" does not match this binary's instantiation token"
        ),
        "{e}"
    );
    let i = Instance::<TestModel>::instantiate(args(&t, CS)).unwrap();
    assert_eq!(
        i.resources(),
        Some(std::path::Path::new("/tmp/x y/resources/"))
    );
}

#[test]
fn the_resource_path_is_an_absolute_directory_path() {
    assert!(resource_dir("/tmp/r/").is_ok());
    for (path, word) in [
        ("file:///tmp/r/", "URI"),
        ("relative/r/", "absolute"),
        ("/tmp/r", "separator"),
    ] {
        let e = resource_dir(path).unwrap_err();
        assert!(e.contains(word), "{path}: {e}");
    }
    // A path that is not understood is a warning: the FMUs carry no resources.
    let t = token();
    let odd = InstantiateArgs {
        resource_path: Some("file:///tmp/r/"),
        ..args(&t, CS)
    };
    assert_eq!(
        Instance::<TestModel>::instantiate(odd).unwrap().resources(),
        None
    );
}

#[test]
fn start_and_stop_arrive_with_initialization_mode() {
    let t = token();
    let mut i = Instance::<TestModel>::instantiate(args(&t, CS)).unwrap();
    assert_eq!(
        i.enter_initialization_mode_at(None, 1.0, Some(0.5)),
        Status::Error,
        "a stop before the start"
    );
    assert_eq!(i.state(), State::Instantiated, "nothing changed");
    assert_eq!(
        i.enter_initialization_mode_at(Some(1e-6), 1.0, Some(2.0)),
        Status::Ok
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.time(), 1.0);
    assert_eq!(i.do_step(1.0, 1.5), Status::Error, "past the stop time");
}

#[test]
fn do_step_reports_the_time_reached_and_whether_it_can_go_on() {
    let mut i = initialized3();
    let (s, r) = i.do_step_reporting(0.0, 0.25);
    assert_eq!(
        (s, r.terminate_simulation, r.last_successful_time),
        (Status::Ok, false, 0.25)
    );
    let (s, r) = i.do_step_reporting(0.0, 0.25);
    assert_eq!(
        (s, r.terminate_simulation, r.last_successful_time),
        (Status::Error, false, 0.25),
        "a refused step reports the time the FMU stands at"
    );
    assert_eq!(
        i.set_scalars::<Float64>(&[vr::U.get()], &[1e300]),
        Status::Ok
    );
    let (s, r) = i.do_step_reporting(0.25, 0.25);
    assert_eq!(
        (s, r.terminate_simulation, r.last_successful_time),
        (Status::Discard, true, 0.25)
    );
}

/// A model exported through both surfaces keeps them apart: the tag of each surface's
/// objects differs, and the serialised states of one are refused by the other. FMI 2.0's key
/// is empty, so its tag is the FNV-1a of the identifier alone, as it was with one surface.
#[test]
fn a_state_saved_through_one_surface_is_refused_by_the_other() {
    use super::Fmi3;
    use crate::fmi2::Fmi2;
    use crate::header::{fnv1a, model_tag, Header, Object, Seen};
    assert_eq!(model_tag::<TestModel, Fmi2>(), fnv1a(b"test_model"));
    assert_ne!(
        model_tag::<TestModel, Fmi3>(),
        model_tag::<TestModel, Fmi2>()
    );
    let fmi2_state = Header::new::<TestModel, Fmi2>(Object::State);
    assert_eq!(
        fmi2_state.seen::<TestModel, Fmi2>(Object::State),
        Seen::Ours
    );
    assert_eq!(
        fmi2_state.seen::<TestModel, Fmi3>(Object::State),
        Seen::OtherModel
    );
    assert_eq!(
        fmi2_state.seen::<TestModel, Fmi3>(Object::Instance),
        Seen::OtherKind
    );

    let fmi3_bytes = initialized3().get_fmu_state().unwrap().serialize();
    let fmi2_bytes = initialized().get_fmu_state().unwrap().serialize();
    assert_eq!(fmi3_bytes.len(), fmi2_bytes.len());
    for refused in [
        crate::fmi2::Snapshot::<TestModel>::deserialize(&fmi3_bytes).err(),
        super::Snapshot::<TestModel>::deserialize(&fmi2_bytes).err(),
    ] {
        let e = refused.expect("refused");
        assert!(e.contains("another model or another version"), "{e}");
    }
    assert!(super::Snapshot::<TestModel>::deserialize(&fmi3_bytes).is_ok());
    // The core's messages are in FMI 3.0's words.
    let t = token();
    let e = Instance::<TestModel>::instantiate(InstantiateArgs {
        instance_name: " ",
        ..args(&t, CS)
    })
    .err()
    .unwrap();
    assert!(e.ends_with("; FMI 3.0 requires a non-empty name"), "{e}");
    let e = Instance::<TestModel>::instantiate(InstantiateArgs {
        token: None,
        ..args(&t, CS)
    })
    .err()
    .unwrap();
    assert_eq!(e, "instantiationToken is NULL");
}
