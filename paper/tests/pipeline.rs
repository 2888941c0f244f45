//! The whole pipeline on a reduced grid, on the packaged FMUs, into a temporary directory: the
//! co-simulated numbers of tables 1 and 3 are checked against the analysis and against the
//! oracle values of FSIC-MATH section 4, which were computed independently of this code.
//!
//! The FMUs are looked up in `$FSIC_FMU_DIR` (set by `cargo xtask test`), else in
//! `<workspace>/target/fmu`.

use std::path::PathBuf;

use fsic::analysis::LoopDelay;
use fsic::QMode;
use paper::cases::{Config, MapGrid, PlantDefaults};
use paper::experiments::{StabilityRole, Verdict};
use paper::PaperError;

fn fmu_dir() -> PathBuf {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"));
    for name in ["fsic_controller.fmu", "joint_plant.fmu"] {
        assert!(
            dir.join(name).is_file(),
            "{} is missing: run `cargo xtask package` first (or `cargo xtask test`), or set \
             FSIC_FMU_DIR to the directory of the packaged FMUs",
            dir.join(name).display()
        );
    }
    dir
}

fn reduced() -> Config {
    Config {
        compliance_freqs: vec![0.4, 2.0],
        attribution: false,
        tracking_freqs: vec![0.4],
        map: MapGrid {
            j_range: (0.01, 100.0),
            j_cells: 8,
            b_range: (0.5, 2.0),
            b_cells: 2,
            b_lines: 2,
            cosim_ratios: vec![1.0],
            cosim_b_ratios: vec![1.0],
        },
        multisine: Config::paper()
            .multisine
            .map(|m| paper::cases::MultisineConfig {
                two_inertia: false,
                ..m
            }),
        progress: false,
        ..Config::paper()
    }
}

/// FSIC-MATH section 4, `|Y/D|` at 0.4 and 2 Hz.
const COMPLIANCE_ORACLE: [(QMode, f64, f64); 4] = [
    (QMode::None, 0.2516, 0.0744),
    (QMode::Conventional, 0.03325, 0.04125),
    (QMode::ImpedanceShaping, 0.3263, 0.1587),
    (QMode::Fspac, 0.4594, 0.0315),
];

/// FSIC-MATH section 4, the 1 kHz rows: (controller, Gauss-Seidel lower, upper, Jacobi lower,
/// upper), as printed there.
type OracleRow = (QMode, f64, Option<f64>, f64, Option<f64>);
const STABILITY_ORACLE: [OracleRow; 3] = [
    (QMode::None, 0.0514, None, 0.1294, None),
    (
        QMode::Conventional,
        0.0607,
        Some(54.77),
        0.1529,
        Some(53.72),
    ),
    (
        QMode::ImpedanceShaping,
        0.0383,
        Some(34.46),
        0.0972,
        Some(34.25),
    ),
];

fn close_printed(got: f64, printed: f64) -> bool {
    // Within half a unit of the last decimal printed.
    let text = format!("{printed}");
    let decimals = text.split('.').nth(1).map_or(0, str::len) as i32;
    (got - printed).abs() <= 0.5 * 10f64.powi(-decimals) * 1.0001
}

#[test]
fn reduced_pipeline_reproduces_tables_1_and_3() {
    let out = tempfile::TempDir::new().unwrap();
    let config = reduced();
    let results = paper::run(&config, &fmu_dir(), out.path()).unwrap();

    // Table 1: every controller at both frequencies, rigid and two-inertia.
    assert_eq!(results.compliance.len(), 8);
    for r in &results.compliance {
        let (d, c) = (r.rel_diff_discrete(), r.rel_diff_continuous());
        assert!(
            d.abs() < 0.02 && c.abs() < 0.02,
            "{:?} {} Hz: {d} {c}",
            r.controller,
            r.freq
        );
        // The sampled analysis is what the co-simulation computes: only the fit separates them.
        assert!(d.abs() < 1e-3, "{:?} {} Hz: {d}", r.controller, r.freq);
        let (_, at04, at2) = COMPLIANCE_ORACLE
            .iter()
            .find(|o| o.0 == r.controller)
            .copied()
            .unwrap();
        let oracle = if r.freq == 0.4 { at04 } else { at2 };
        let rel = r.linear.compliance / oracle - 1.0;
        assert!(
            rel.abs() < 0.02,
            "{:?} {} Hz: {} vs oracle {oracle}",
            r.controller,
            r.freq,
            r.linear.compliance
        );
        assert!(r.linear.saturated_at.is_none());
        let n = r.nonlinear.as_ref().expect("two-inertia run");
        assert!(n.compliance.is_finite() && n.compliance > 0.0);
        assert!(n.compliance_link.is_finite() && n.compliance_link > 0.0);
        // Friction and backlash move the two-inertia plant away from the linear one, but by
        // less than a factor of two at these frequencies.
        let ratio = n.compliance / r.linear.compliance;
        assert!(
            (0.5..2.0).contains(&ratio),
            "{:?} {}: {ratio}",
            r.controller,
            r.freq
        );
        assert!(r.attribution.is_empty());
    }

    // Table 3: the analytic boundaries are the oracle's, and each 0.9x/1.1x co-simulation
    // lands on the side the analysis puts it.
    assert_eq!(results.stability.len(), 6);
    for row in &results.stability {
        let (_, gl, gu, jl, ju) = STABILITY_ORACLE
            .iter()
            .find(|o| o.0 == row.controller)
            .copied()
            .unwrap();
        let (want_lower, want_upper) = match row.algorithm {
            LoopDelay::GaussSeidel => (gl, gu),
            LoopDelay::Jacobi => (jl, ju),
        };
        let range = row.ranges.discrete(row.algorithm);
        let lower = range.lower.expect("a lower boundary");
        assert!(close_printed(lower, want_lower), "{row:?}");
        match (range.upper, want_upper) {
            (Some(u), Some(w)) => assert!(close_printed(u, w), "{row:?}"),
            (None, None) => {}
            other => panic!("{:?} {:?}: upper {other:?}", row.controller, row.algorithm),
        }
        let bounds = 1 + usize::from(want_upper.is_some());
        assert_eq!(row.runs.len(), 2 * bounds, "{row:?}");
        for run in &row.runs {
            let StabilityRole::Boundary { upper, factor, .. } = run.spec.role else {
                panic!("not a boundary run: {run:?}");
            };
            // Below a lower boundary and above an upper one: unstable.
            let should_be_stable = (factor > 1.0) != upper;
            assert_eq!(run.spec.expected_stable, should_be_stable, "{run:?}");
            assert!(
                run.agrees(),
                "{:?} {:?} {}x: {} ({})",
                run.spec.controller,
                run.spec.algorithm,
                factor,
                run.verdict.word(),
                run.reason
            );
            assert_ne!(run.verdict, Verdict::Undecided);
        }
    }
    for p in &results.map_runs {
        assert!(p.run.agrees() && p.run.verdict == Verdict::Stable, "{p:?}");
    }

    // The multisine identifies the rigid loop as the sampled analysis describes it, and
    // every check passes.
    let m = results.multisine.as_ref().expect("the multisine ran");
    assert_eq!(m.rows.len(), 4);
    for row in &m.rows {
        let (dm, dp) = row.worst_vs_sampled();
        assert!(dm < 1e-4 && dp < 0.01, "{:?}: {dm} {dp}", row.run.spec);
    }
    assert!(m.crest_sampled < m.design.crest_schroeder, "{:?}", m.design);
    let failed = paper::checks::failed(&results.checks);
    assert!(failed.is_empty(), "{failed:?}: {:?}", results.checks);
    assert!(results.checks.len() >= 8, "{:?}", results.checks);

    // Table 2 on the reduced grid: co-simulated next to the sampled analysis.
    assert_eq!(results.tracking.len(), 4);
    for r in &results.tracking {
        let a = &r.analytic.tracking.discrete;
        assert!((r.run.ratio - a.mag).abs() < 1e-4, "{r:?}");
        assert!(
            paper::fit::wrap_deg(r.run.phase_deg - a.phase_deg).abs() < 0.05,
            "{r:?}"
        );
        let rms = r.analytic_rms(config.tracking_amplitude, true);
        assert!((r.run.rms_error - rms).abs() < 1e-5, "{r:?}");
    }

    // The files: every one listed exists, the report names the tables, the SVGs are SVG.
    assert!(results.files.iter().any(|f| f.as_os_str() == "report.md"));
    for f in &results.files {
        let path = out.path().join(f);
        let meta = std::fs::metadata(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(meta.len() > 0, "{} is empty", path.display());
        if f.extension().is_some_and(|e| e == "svg") {
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                text.contains("<svg") && text.trim_end().ends_with("</svg>"),
                "{}",
                path.display()
            );
        }
    }
    let report = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    for heading in [
        "## Table 1",
        "## Table 2",
        "## Table 3",
        "## Table 4",
        "## Where the nonlinear plant departs",
    ] {
        assert!(report.contains(heading), "report.md lacks {heading}");
    }
    let table1 = std::fs::read_to_string(out.path().join("table1_compliance.csv")).unwrap();
    assert_eq!(table1.lines().count(), 1 + 8);
    // One scenario file per co-simulation, rerunnable with the harness.
    let scenarios = std::fs::read_dir(out.path().join("scenarios"))
        .unwrap()
        .count();
    assert_eq!(scenarios, results.timings.runs);
    // Each FMU was unpacked and loaded once for all of them.
    assert!(results.timings.runs > 2);
    assert_eq!(results.timings.fmu_loads, 2);

    // The numbers are the harness metrics' on the in-memory recordings, unchanged from the
    // earlier measurements up to rounding: the compliance was the fitted output over the
    // stimulus's known amplitude (the metric fits the recorded input instead), the phase the
    // fitted phase of theta.
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    for r in &results.compliance {
        let before = r.linear.theta.amplitude / config.compliance_amplitude;
        assert!(rel(r.linear.compliance, before) < 1e-12, "{r:?}");
        let n = r.nonlinear.as_ref().unwrap();
        let before = n.theta_link.amplitude / config.compliance_amplitude;
        assert!(rel(n.compliance_link, before) < 1e-12, "{n:?}");
    }
    for r in &results.tracking {
        let before = r.run.theta.amplitude / config.tracking_amplitude;
        assert!(rel(r.run.ratio, before) < 1e-12, "{r:?}");
        assert!(
            (r.run.phase_deg - r.run.theta.phase.to_degrees()).abs() < 1e-9,
            "{r:?}"
        );
    }

    // A system file of scenarios/ reruns its case: the same recording, the same verdict.
    let run = &results.map_runs[0].run;
    let case = paper::experiments::stability_case(&config, &run.spec);
    let file = out
        .path()
        .join("scenarios")
        .join(format!("{}.toml", case.id));
    let cache = cosim::runtime::FmuCache::new();
    let (system, _) =
        cosim::runtime::load_system_file(&file, &cosim::scenario::Overrides::default(), &cache)
            .unwrap();
    let recording = cosim::runtime::Simulation::new(system, &cache)
        .unwrap()
        .run_in_memory(&cosim::runtime::RunOptions::default())
        .unwrap();
    let again = paper::experiments::judge_stability(&config, &run.spec, &case, &recording).unwrap();
    assert_eq!(again.verdict, run.verdict);
    assert_eq!(again.max_abs.to_bits(), run.max_abs.to_bits());
    assert_eq!(again.tail_envelope.to_bits(), run.tail_envelope.to_bits());
}

#[test]
fn plant_defaults_come_from_the_packaged_plant() {
    let d = PlantDefaults::read(&fmu_dir().join("joint_plant.fmu")).unwrap();
    // FSIC-MATH section 5.
    assert_eq!((d.fc_m, d.fc_l, d.fs_ratio, d.v_s), (0.02, 0.08, 1.5, 0.05));
    assert_eq!((d.backlash, d.k_belt, d.eps), (1e-3, 2000.0, 1e-3));
}

#[test]
fn controller_defaults_come_from_the_packaged_controller() {
    let d = paper::cases::ControllerDefaults::read(&fmu_dir().join("fsic_controller.fmu")).unwrap();
    assert_eq!(
        (d.params.jn, d.params.bn, d.params.kp, d.params.kd),
        (0.00892, 0.0625, 3.0, 1.0)
    );
    assert!(d.mismatches().is_empty(), "{:?}", d.mismatches());
}

#[test]
fn a_missing_fmu_directory_is_named() {
    let out = tempfile::TempDir::new().unwrap();
    let missing = out.path().join("no-fmus");
    let e = paper::run(&reduced(), &missing, out.path()).unwrap_err();
    assert!(matches!(e, PaperError::MissingFmu { .. }), "{e}");
    assert!(e.to_string().contains("fsic_controller.fmu"), "{e}");
    let mut bad = reduced();
    bad.tracking_freqs = vec![0.0];
    let e = paper::run(&bad, &fmu_dir(), out.path()).unwrap_err();
    assert!(matches!(e, PaperError::Config(_)), "{e}");
}

/// The packaged FMUs carry the build ids of the maths crates' sources (the controller's as
/// linked, the plant's as computed by the paper's build script); an `.fmu` whose
/// `generationTool` names another build is refused with a message naming it and both ids.
#[test]
fn fmus_of_another_maths_build_are_refused() {
    use std::io::{Read, Write};
    let dir = fmu_dir();
    paper::cases::Fmus::in_dir(&dir).expect("the packaged FMUs are this build");

    let tmp = tempfile::tempdir().unwrap();
    for name in ["fsic_controller.fmu", "joint_plant.fmu"] {
        let mut archive =
            zip::ZipArchive::new(std::fs::File::open(dir.join(name)).unwrap()).unwrap();
        let out = std::fs::File::create(tmp.path().join(name)).unwrap();
        let mut writer = zip::ZipWriter::new(out);
        for i in 0..archive.len() {
            let mut entry = archive.by_index(i).unwrap();
            let entry_name = entry.name().unwrap().to_string();
            let mut bytes = Vec::new();
            entry.read_to_end(&mut bytes).unwrap();
            if entry_name == "modelDescription.xml" && name == "joint_plant.fmu" {
                let xml = String::from_utf8(bytes).unwrap();
                let edited = xml.replace(paper::cases::PLANT_BUILD_ID, "0.0.0+ffffffffffffffff");
                assert_ne!(edited, xml, "the plant states its build id");
                bytes = edited.into_bytes();
            }
            writer
                .start_file(entry_name, zip::write::SimpleFileOptions::default())
                .unwrap();
            writer.write_all(&bytes).unwrap();
        }
        writer.finish().unwrap();
    }
    let err = paper::cases::Fmus::in_dir(tmp.path()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, PaperError::BuildMismatch { .. }), "{msg}");
    assert!(msg.contains("joint_plant.fmu"), "{msg}");
    assert!(msg.contains("0.0.0+ffffffffffffffff"), "{msg}");
    assert!(msg.contains(paper::cases::PLANT_BUILD_ID), "{msg}");
}
