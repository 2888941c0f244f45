//! Mutated model descriptions (the mutations of the model_description crate's test) packed
//! into .fmu archives and read by the loader: whatever the bytes, `Fmu::describe` returns,
//! without panicking and within a bound of time.

#[path = "../../modelDescription/tests/support/mutate.rs"]
mod mutate;

use std::time::{Duration, Instant};

use fmi_import::{Fmu, LoadError};
use mutate::{mutate, Rng};

const CASES: u64 = 1000;
const SEED: u64 = 0xfeed_5eed;
const CASE_TIME: Duration = Duration::from_secs(5);

fn pack(path: &std::path::Path, xml: &[u8]) {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml).unwrap();
    zip.finish().unwrap();
}

#[test]
fn mutated_model_descriptions_in_an_fmu_never_panic_or_hang_the_loader() {
    let base = include_bytes!("../../modelDescription/tests/data/rich.xml");
    let dir = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let (mut described, mut refused_xml) = (0, 0);
    for case in 0..CASES {
        let seed = SEED.wrapping_add(case);
        let mut rng = Rng::new(seed);
        let (doc, mutations) = mutate(base, &mut rng);
        let path = dir.path().join(format!("case{case}.fmu"));
        pack(&path, &doc);
        let t = Instant::now();
        let result = std::panic::catch_unwind(|| Fmu::describe(&path));
        let describe = || format!("case {case} (seed {seed:#x}): {mutations:?}");
        assert!(t.elapsed() < CASE_TIME, "{} is slow", describe());
        match result {
            Ok(Ok(_)) => described += 1,
            Ok(Err(
                LoadError::ModelDescription { .. }
                | LoadError::ReadXml { .. }
                | LoadError::Invalid { .. },
            )) => refused_xml += 1,
            Ok(Err(e)) => panic!("{}: unexpected error {e}", describe()),
            Err(_) => panic!("{} panics (message above)", describe()),
        }
        std::fs::remove_file(&path).unwrap();
    }
    eprintln!(
        "{CASES} cases in {:.2?}: {described} described, {refused_xml} refused",
        started.elapsed()
    );
    assert!(described > 0 && refused_xml > 0);
}
