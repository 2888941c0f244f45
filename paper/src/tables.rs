//! The CSV files behind every table and figure.
//!
//! The files hold full precision (Rust's shortest round-trip formatting) so that any number in
//! the report can be recomputed from them; the report rounds for reading. Each file is one list
//! of column definitions (a header and how a row gives its cell) over one kind of row, so that a
//! column's name and its content are written side by side. The Bode curves' files are the one
//! exception: they have two columns per curve, named after the curve.

use std::path::{Path, PathBuf};

use fsic::analysis::StabilityRange;

use crate::analytic::{Bode, Pair};
use crate::cases::{algorithm_name, Config, ControllerCase};
use crate::checks::Check;
use crate::error::PaperError;
use crate::experiments::{ComplianceRun, StabilityRole, StabilityRun};
use crate::fit::wrap_deg;
use crate::multisine::{Line, Multisine};
use crate::results::{
    ComplianceRow, HinfTableRow, MapLine, MapPanel, MapPoint, MultisineRow, Results, StabilityRow,
    TrackingRow,
};

/// One column of a CSV file: its header, and its cell in a row of type `R`.
struct Column<R> {
    name: &'static str,
    cell: fn(&R) -> String,
}

/// A column; `cell` is a closure that captures nothing.
const fn col<R>(name: &'static str, cell: fn(&R) -> String) -> Column<R> {
    Column { name, cell }
}

/// An optional number: empty when absent.
fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// A CSV file being written.
struct Csv {
    path: PathBuf,
    writer: csv::Writer<std::fs::File>,
}

impl Csv {
    fn create(out: &Path, name: &str, header: &[&str]) -> Result<Csv, PaperError> {
        let path = out.join(name);
        let mut writer = csv::Writer::from_path(&path).map_err(|e| PaperError::csv(&path, e))?;
        writer
            .write_record(header)
            .map_err(|e| PaperError::csv(&path, e))?;
        Ok(Csv { path, writer })
    }

    fn row<I, S>(&mut self, cells: I) -> Result<(), PaperError>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        self.writer
            .write_record(cells)
            .map_err(|e| PaperError::csv(&self.path, e))
    }

    fn finish(mut self) -> Result<(), PaperError> {
        self.writer
            .flush()
            .map_err(|e| PaperError::io(&self.path, e))
    }
}

/// Writes `out/name` with `columns` over `rows`.
fn write<R>(
    out: &Path,
    name: &str,
    columns: &[Column<R>],
    rows: impl IntoIterator<Item = R>,
) -> Result<(), PaperError> {
    let header: Vec<&str> = columns.iter().map(|c| c.name).collect();
    let mut w = Csv::create(out, name, &header)?;
    for row in rows {
        w.row(columns.iter().map(|c| (c.cell)(&row)))?;
    }
    w.finish()
}

/// Table 1: one row per controller and frequency.
fn table1_compliance<'a>() -> [Column<&'a ComplianceRow>; 14] {
    [
        col("controller", |r| r.controller.key().to_string()),
        col("freq_hz", |r| r.freq.to_string()),
        col("analytic_continuous", |r| {
            r.analytic.continuous.mag.to_string()
        }),
        col("analytic_discrete", |r| r.analytic.discrete.mag.to_string()),
        col("cosim_rigid", |r| r.linear.compliance.to_string()),
        col("rel_diff_vs_discrete", |r| {
            r.rel_diff_discrete().to_string()
        }),
        col("rel_diff_vs_continuous", |r| {
            r.rel_diff_continuous().to_string()
        }),
        col("phase_analytic_discrete_deg", |r| {
            r.analytic.discrete.phase_deg.to_string()
        }),
        col("phase_cosim_rigid_deg", |r| {
            r.linear.theta.phase.to_degrees().to_string()
        }),
        col("two_inertia_theta", |r| {
            opt(r.nonlinear.as_ref().map(|n| n.compliance))
        }),
        col("two_inertia_theta_link", |r| {
            opt(r.nonlinear.as_ref().map(|n| n.compliance_link))
        }),
        col("two_inertia_theta_over_rigid", |r| {
            opt(r
                .nonlinear
                .as_ref()
                .map(|n| n.compliance / r.linear.compliance))
        }),
        col("two_inertia_theta_distortion", |r| {
            opt(r
                .nonlinear
                .as_ref()
                .map(|n| n.theta.residual_rms / n.theta.amplitude))
        }),
        col("saturated", |r| {
            (r.linear.saturated_at.is_some()
                || r.nonlinear
                    .as_ref()
                    .is_some_and(|n| n.saturated_at.is_some()))
            .to_string()
        }),
    ]
}

/// A two-inertia compliance run (the full plant or one with a nonlinearity taken out) and the
/// table 1 row it belongs to.
type AttributionCells<'a> = (&'a ComplianceRow, &'a ComplianceRun);

/// The two-inertia runs of table 1, against the rigid plant.
fn table1_attribution<'a>() -> [Column<AttributionCells<'a>>; 7] {
    [
        col("controller", |(r, _)| r.controller.key().to_string()),
        col("freq_hz", |(r, _)| r.freq.to_string()),
        col("plant", |(_, run)| run.spec.plant.key().to_string()),
        col("theta", |(_, run)| run.compliance.to_string()),
        col("theta_link", |(_, run)| run.compliance_link.to_string()),
        col("theta_over_rigid", |(r, run)| {
            (run.compliance / r.linear.compliance).to_string()
        }),
        col("theta_distortion", |(_, run)| {
            (run.theta.residual_rms / run.theta.amplitude).to_string()
        }),
    ]
}

/// A tracking row and the reference amplitude its RMS errors are computed for.
type TrackingCells<'a> = (&'a TrackingRow, f64);

/// Table 2: one row per inertia, feedforward and frequency.
fn table2_tracking<'a>() -> [Column<TrackingCells<'a>>; 17] {
    [
        col("j_ratio", |(r, _)| r.run.spec.j_ratio.to_string()),
        col("feedforward", |(r, _)| r.run.spec.feedforward.to_string()),
        col("freq_hz", |(r, _)| r.run.spec.freq.to_string()),
        col("ratio_analytic_continuous", |(r, _)| {
            r.analytic.tracking.continuous.mag.to_string()
        }),
        col("ratio_analytic_discrete", |(r, _)| {
            r.analytic.tracking.discrete.mag.to_string()
        }),
        col("ratio_cosim", |(r, _)| r.run.ratio.to_string()),
        col("ratio_abs_diff", |(r, _)| {
            (r.run.ratio - r.analytic.tracking.discrete.mag)
                .abs()
                .to_string()
        }),
        col("phase_analytic_continuous_deg", |(r, _)| {
            r.analytic.tracking.continuous.phase_deg.to_string()
        }),
        col("phase_analytic_discrete_deg", |(r, _)| {
            r.analytic.tracking.discrete.phase_deg.to_string()
        }),
        col("phase_cosim_deg", |(r, _)| r.run.phase_deg.to_string()),
        col("phase_abs_diff_deg", |(r, _)| {
            wrap_deg(r.run.phase_deg - r.analytic.tracking.discrete.phase_deg)
                .abs()
                .to_string()
        }),
        col("rms_error_analytic_continuous", |&(r, a)| {
            r.analytic_rms(a, false).to_string()
        }),
        col("rms_error_analytic_discrete", |&(r, a)| {
            r.analytic_rms(a, true).to_string()
        }),
        col("rms_error_cosim", |(r, _)| r.run.rms_error.to_string()),
        col("rms_error_abs_diff", |&(r, a)| {
            (r.run.rms_error - r.analytic_rms(a, true))
                .abs()
                .to_string()
        }),
        col("e_over_r_analytic_continuous", |(r, _)| {
            r.analytic.error.continuous.mag.to_string()
        }),
        col("saturated", |(r, _)| {
            r.run.saturated_at.is_some().to_string()
        }),
    ]
}

/// Table 3: the analytic ranges of each controller under each master.
fn table3_bounds<'a>() -> [Column<&'a StabilityRow>; 10] {
    [
        col("controller", |r| r.controller.key().to_string()),
        col("algorithm", |r| algorithm_name(r.algorithm).to_string()),
        col("continuous_lower", |r| opt(r.ranges.continuous.lower)),
        col("continuous_upper", |r| opt(r.ranges.continuous.upper)),
        col("discrete_lower", |r| {
            opt(r.ranges.discrete(r.algorithm).lower)
        }),
        col("discrete_upper", |r| {
            opt(r.ranges.discrete(r.algorithm).upper)
        }),
        col("small_gain_lower", |r| opt(r.ranges.small_gain.lower)),
        col("small_gain_upper", |r| opt(r.ranges.small_gain.upper)),
        col("confirmations", |r| r.runs.len().to_string()),
        col("confirmations_agreeing", |r| {
            r.runs.iter().filter(|x| x.agrees()).count().to_string()
        }),
    ]
}

/// A row that holds a stability run: a confirmation, or a point of the map.
trait HasStabilityRun {
    fn stability_run(&self) -> &StabilityRun;
}

impl HasStabilityRun for &StabilityRun {
    fn stability_run(&self) -> &StabilityRun {
        self
    }
}

impl HasStabilityRun for &MapPoint {
    fn stability_run(&self) -> &StabilityRun {
        &self.run
    }
}

/// The boundary a run confirms, its analytic bound and its factor (empty for a map point).
fn role_cells(r: &StabilityRun) -> (String, String, String) {
    match r.spec.role {
        StabilityRole::Boundary {
            upper,
            bound,
            factor,
        } => (
            if upper { "upper" } else { "lower" }.to_string(),
            bound.to_string(),
            factor.to_string(),
        ),
        StabilityRole::Map => ("map".into(), String::new(), String::new()),
    }
}

/// The columns of a stability run, in a file of confirmations or of map points.
fn stability_run_columns<R: HasStabilityRun>() -> [Column<R>; 14] {
    [
        col("controller", |r| {
            r.stability_run().spec.controller.key().to_string()
        }),
        col("algorithm", |r| {
            algorithm_name(r.stability_run().spec.algorithm).to_string()
        }),
        col("boundary", |r| role_cells(r.stability_run()).0),
        col("analytic_bound_j_ratio", |r| {
            role_cells(r.stability_run()).1
        }),
        col("factor", |r| role_cells(r.stability_run()).2),
        col("j_ratio", |r| r.stability_run().spec.j_ratio.to_string()),
        col("analytic", |r| {
            r.stability_run().spec.expected_word().to_string()
        }),
        col("cosim", |r| r.stability_run().verdict.word().to_string()),
        col("agrees", |r| r.stability_run().agrees().to_string()),
        col("max_abs_theta", |r| r.stability_run().max_abs.to_string()),
        col("last_5s_envelope", |r| {
            r.stability_run().tail_envelope.to_string()
        }),
        col("saturated_at", |r| opt(r.stability_run().saturated_at)),
        col("end_time", |r| r.stability_run().end_time.to_string()),
        col("reason", |r| r.stability_run().reason.clone()),
    ]
}

/// The co-simulated map: a stability run's columns, then where the point lies.
fn map_run_columns<'a>() -> Vec<Column<&'a MapPoint>> {
    let mut columns = Vec::from(stability_run_columns());
    columns.extend([
        col("b_ratio", |p: &&MapPoint| p.run.spec.b_ratio.to_string()),
        col("boundary_distance", |p| opt(p.boundary_distance)),
        col("outcome", |p| p.outcome.word().to_string()),
    ]);
    columns
}

/// One excited line of a multisine run and the analysis at it.
type LineCells<'a> = (&'a MultisineRow, &'a Line, &'a Pair);

/// Every line of every multisine run.
fn multisine_lines<'a>() -> [Column<LineCells<'a>>; 11] {
    [
        col("plant", |(row, _, _)| row.run.spec.plant.key().to_string()),
        col("controller", |(row, _, _)| {
            row.run.spec.controller.key().to_string()
        }),
        col("freq_hz", |(_, l, _)| l.freq.to_string()),
        col("cosim_mag", |(_, l, _)| l.mag.to_string()),
        col("cosim_phase_deg", |(_, l, _)| l.phase_deg.to_string()),
        col("analytic_continuous_mag", |(_, _, a)| {
            a.continuous.mag.to_string()
        }),
        col("analytic_continuous_phase_deg", |(_, _, a)| {
            a.continuous.phase_deg.to_string()
        }),
        col("analytic_discrete_mag", |(_, _, a)| {
            a.discrete.mag.to_string()
        }),
        col("analytic_discrete_phase_deg", |(_, _, a)| {
            a.discrete.phase_deg.to_string()
        }),
        col("rel_diff_mag_vs_discrete", |(_, l, a)| {
            (l.mag / a.discrete.mag - 1.0).to_string()
        }),
        col("diff_phase_vs_discrete_deg", |(_, l, a)| {
            wrap_deg(l.phase_deg - a.discrete.phase_deg).to_string()
        }),
    ]
}

/// One excited harmonic of the multisine: the design, the harmonic and its phase.
type HarmonicCells<'a> = (&'a Multisine, usize, f64);

/// The multisine's design.
fn multisine_design<'a>() -> [Column<HarmonicCells<'a>>; 4] {
    [
        col("harmonic_k", |(_, k, _)| k.to_string()),
        col("freq_hz", |&(d, k, _)| (k as f64 / d.period).to_string()),
        col("amplitude", |(d, _, _)| d.amplitude.to_string()),
        col("phase_rad", |(_, _, phi)| phi.to_string()),
    ]
}

/// The checks.
fn checks<'a>() -> [Column<&'a Check>; 3] {
    [
        col("check", |c| c.name.clone()),
        col("passed", |c| c.passed.to_string()),
        col("detail", |c| c.detail.clone()),
    ]
}

/// One cell of the analytic map: its centre and the verdict under each master.
struct MapCell<'a> {
    panel: &'a MapPanel,
    j: f64,
    b: f64,
    gauss_seidel: bool,
    jacobi: bool,
}

/// The analytic map's cells.
fn map_cells<'a>() -> [Column<MapCell<'a>>; 5] {
    [
        col("controller", |c| c.panel.controller.key().to_string()),
        col("j_ratio", |c| c.j.to_string()),
        col("b_ratio", |c| c.b.to_string()),
        col("stable_gauss_seidel", |c| c.gauss_seidel.to_string()),
        col("stable_jacobi", |c| c.jacobi.to_string()),
    ]
}

fn lower(r: Option<StabilityRange>) -> String {
    opt(r.and_then(|r| r.lower))
}

fn upper(r: Option<StabilityRange>) -> String {
    opt(r.and_then(|r| r.upper))
}

/// The analytic map's boundary lines.
fn map_lines<'a>() -> [Column<(&'a MapPanel, &'a MapLine)>; 8] {
    [
        col("controller", |(p, _)| p.controller.key().to_string()),
        col("b_ratio", |(_, l)| l.b_ratio.to_string()),
        col("gauss_seidel_lower", |(_, l)| lower(l.gauss_seidel)),
        col("gauss_seidel_upper", |(_, l)| upper(l.gauss_seidel)),
        col("jacobi_lower", |(_, l)| lower(l.jacobi)),
        col("jacobi_upper", |(_, l)| upper(l.jacobi)),
        col("small_gain_lower", |(_, l)| lower(l.small_gain)),
        col("small_gain_upper", |(_, l)| upper(l.small_gain)),
    ]
}

/// Table 4.
fn table4_hinf<'a>() -> [Column<&'a HinfTableRow>; 9] {
    [
        col("controller", |r| r.controller.key().to_string()),
        col("s_continuous", |r| r.norms.s_continuous.value.to_string()),
        col("s_continuous_freq_hz", |r| {
            r.norms.s_continuous.freq_hz.to_string()
        }),
        col("t_continuous", |r| r.norms.t_continuous.value.to_string()),
        col("t_continuous_freq_hz", |r| {
            r.norms.t_continuous.freq_hz.to_string()
        }),
        col("s_discrete", |r| r.norms.s_discrete.value.to_string()),
        col("s_discrete_freq_hz", |r| {
            r.norms.s_discrete.freq_hz.to_string()
        }),
        col("t_discrete", |r| r.norms.t_discrete.value.to_string()),
        col("t_discrete_freq_hz", |r| {
            r.norms.t_discrete.freq_hz.to_string()
        }),
    ]
}

/// One recorded sample of a compliance run (down-sampled), with its row of table 1.
struct ComplianceSample<'a> {
    row: &'a ComplianceRow,
    run: &'a ComplianceRun,
    time: f64,
    tau_ext: f64,
    theta: f64,
    theta_link: f64,
}

/// Fig. 9: the time series of the compliance runs.
fn fig9_compliance_time<'a>() -> [Column<ComplianceSample<'a>>; 7] {
    [
        col("plant", |s| s.run.spec.plant.key().to_string()),
        col("controller", |s| s.row.controller.key().to_string()),
        col("freq_hz", |s| s.row.freq.to_string()),
        col("time", |s| s.time.to_string()),
        col("tau_ext", |s| s.tau_ext.to_string()),
        col("theta", |s| s.theta.to_string()),
        col("theta_link", |s| s.theta_link.to_string()),
    ]
}

/// One recorded sample of a tracking run (down-sampled).
struct TrackingSample<'a> {
    row: &'a TrackingRow,
    time: f64,
    theta_ref: f64,
    theta: f64,
    error: f64,
}

/// Fig. 10: the time series of the tracking runs.
fn fig10_tracking_time<'a>() -> [Column<TrackingSample<'a>>; 7] {
    [
        col("j_ratio", |s| s.row.run.spec.j_ratio.to_string()),
        col("feedforward", |s| s.row.run.spec.feedforward.to_string()),
        col("freq_hz", |s| s.row.run.spec.freq.to_string()),
        col("time", |s| s.time.to_string()),
        col("theta_ref", |s| s.theta_ref.to_string()),
        col("theta", |s| s.theta.to_string()),
        col("error", |s| s.error.to_string()),
    ]
}

/// A file of Bode curves: the frequency, then magnitude and phase of each curve.
fn bode_csv(out: &Path, name: &str, curves: &[Bode]) -> Result<(), PaperError> {
    let mut header = vec!["freq_hz".to_string()];
    for c in curves {
        header.push(format!("{} |H|", c.name));
        header.push(format!("{} phase_deg", c.name));
    }
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut w = Csv::create(out, name, &header_refs)?;
    let n = curves.first().map(|c| c.freq.len()).unwrap_or(0);
    for i in 0..n {
        let mut row = vec![curves[0].freq[i].to_string()];
        for c in curves {
            row.push(c.mag[i].to_string());
            row.push(c.phase_deg[i].to_string());
        }
        w.row(&row)?;
    }
    w.finish()
}

/// The compliance runs' samples, the rigid plant's run first and the two-inertia one after it.
fn compliance_samples(results: &Results) -> impl Iterator<Item = ComplianceSample<'_>> {
    results.compliance.iter().flat_map(|row| {
        std::iter::once(&row.linear)
            .chain(row.nonlinear.as_ref())
            .flat_map(move |run| {
                let s = &run.series;
                let columns = (
                    s.column("tau_ext"),
                    s.column("theta"),
                    s.column("theta_link"),
                );
                let (Some(tau), Some(theta), Some(link)) = columns else {
                    return Vec::new();
                };
                (0..s.time.len())
                    .map(|i| ComplianceSample {
                        row,
                        run,
                        time: s.time[i],
                        tau_ext: tau[i],
                        theta: theta[i],
                        theta_link: link[i],
                    })
                    .collect()
            })
    })
}

/// The tracking runs' samples.
fn tracking_samples(results: &Results) -> impl Iterator<Item = TrackingSample<'_>> {
    results.tracking.iter().flat_map(|row| {
        let s = &row.run.series;
        let (Some(rf), Some(th), Some(er)) =
            (s.column("theta_ref"), s.column("theta"), s.column("error"))
        else {
            return Vec::new();
        };
        (0..s.time.len())
            .map(|i| TrackingSample {
                row,
                time: s.time[i],
                theta_ref: rf[i],
                theta: th[i],
                error: er[i],
            })
            .collect()
    })
}

/// Writes the CSV files; returns their names.
pub fn write_all(
    config: &Config,
    results: &Results,
    out: &Path,
) -> Result<Vec<PathBuf>, PaperError> {
    let mut files = Vec::new();
    let mut name = |n: &str| {
        files.push(PathBuf::from(n));
        n.to_string()
    };

    let table1 = name("table1_compliance.csv");
    write(out, &table1, &table1_compliance(), &results.compliance)?;
    if results.compliance.iter().any(|r| r.nonlinear.is_some()) {
        let rows = results.compliance.iter().flat_map(|r| {
            r.nonlinear
                .iter()
                .chain(&r.attribution)
                .map(move |run| (r, run))
        });
        write(
            out,
            &name("table1_two_inertia_attribution.csv"),
            &table1_attribution(),
            rows,
        )?;
    }
    let a = config.tracking_amplitude;
    let rows = results.tracking.iter().map(|r| (r, a));
    write(out, &name("table2_tracking.csv"), &table2_tracking(), rows)?;
    let table3 = name("table3_stability_bounds.csv");
    write(out, &table3, &table3_bounds(), &results.stability)?;
    let runs = results.stability.iter().flat_map(|r| r.runs.iter());
    let table3_runs = name("table3_stability_runs.csv");
    write(out, &table3_runs, &stability_run_columns(), runs)?;
    let map_runs = name("stability_map_runs.csv");
    write(out, &map_runs, &map_run_columns(), &results.map_runs)?;
    if let Some(m) = &results.multisine {
        let lines = m.rows.iter().flat_map(|row| {
            row.run
                .estimate
                .lines
                .iter()
                .zip(&row.analytic)
                .map(move |(l, a)| (row, l, a))
        });
        write(out, &name("multisine_lines.csv"), &multisine_lines(), lines)?;
        let d = &m.design;
        let harmonics = d
            .harmonics
            .iter()
            .zip(&d.phases)
            .map(|(&k, &phi)| (d, k, phi));
        let design = name("multisine_design.csv");
        write(out, &design, &multisine_design(), harmonics)?;
    }
    write(out, &name("checks.csv"), &checks(), &results.checks)?;
    let cells = results.map.iter().flat_map(|panel| {
        panel.cells.iter().enumerate().flat_map(move |(bi, row)| {
            let b = (panel.b_edges[bi] * panel.b_edges[bi + 1]).sqrt();
            row.iter()
                .enumerate()
                .map(move |(ji, &(gauss_seidel, jacobi))| MapCell {
                    panel,
                    j: (panel.j_edges[ji] * panel.j_edges[ji + 1]).sqrt(),
                    b,
                    gauss_seidel,
                    jacobi,
                })
        })
    });
    write(out, &name("stability_map_cells.csv"), &map_cells(), cells)?;
    let lines = results
        .map
        .iter()
        .flat_map(|p| p.lines.iter().map(move |l| (p, l)));
    write(out, &name("stability_map_lines.csv"), &map_lines(), lines)?;
    write(out, &name("table4_hinf.csv"), &table4_hinf(), &results.hinf)?;

    bode_csv(out, &name("fig4_q_filters.csv"), &results.q_filters)?;
    bode_csv(out, &name("fig5_sensitivity.csv"), &results.sensitivities)?;
    bode_csv(out, &name("fig7_complementary.csv"), &results.complementary)?;
    bode_csv(
        out,
        &name("compliance_curves.csv"),
        &results.compliance_curves,
    )?;
    let fig9 = name("fig9_compliance_time.csv");
    write(
        out,
        &fig9,
        &fig9_compliance_time(),
        compliance_samples(results),
    )?;
    let fig10 = name("fig10_tracking_time.csv");
    write(
        out,
        &fig10,
        &fig10_tracking_time(),
        tracking_samples(results),
    )?;
    Ok(files)
}
