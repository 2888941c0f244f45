//! Error against cost of the two integrators of the two-inertia plant, as a table and as the
//! figure `docs/integrators.svg` of the README.
//!
//! Workload: the accuracy test's chirp (`tau = 0.5 sin(2 pi (0.2 t + 0.8 t^2))` N m, a 0.3 N m
//! `tau_ext` pulse from 1.0 to 1.3 s, 1 ms steps, 3 s). Error: the largest `|theta_link|`
//! difference against the fixed-step RK4 at 625 ns (1/16 of its default substep; at 1/8,
//! 1/16 and 1/32 it agrees with itself to 5e-9 and 8e-10 rad, see `tests/accuracy.rs`). Cost:
//! CPU time of this thread per 1 ms step, `Plant::step` plus `Plant::outputs`, best of 5 runs
//! (no FMI: the `fmi_step` bench of crate `joint_plant` adds the C layer, about 0.1 us).
//!
//! Series: the fixed-step RK4 over `h_max` (its default is 10 us) and the adaptive integrator
//! (Dormand-Prince 5(4) where the joint moves, RODAS4 where friction holds it) over `tol` (the
//! default is 1e-8).
//!
//! `cargo bench -p joint --bench integrators` (rewrites the SVG).

use std::f64::consts::PI;
use std::hint::black_box;
use std::path::Path;

use joint::{Integrator, Plant, PlantModel, PlantParams, DEFAULT_H_MAX, DEFAULT_TOL};
use plotters::prelude::*;

const H: f64 = 1e-3;
const STEPS: u64 = 3000;
const RUNS: usize = 5;

fn input(k: u64) -> (f64, f64) {
    let t = k as f64 * H;
    let tau = 0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin();
    let tau_ext = if (1000..1300).contains(&k) { 0.3 } else { 0.0 };
    (tau, tau_ext)
}

/// CPU time of this thread, ns.
fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write into.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

/// `theta_link` after every step.
fn trajectory(p: &PlantParams) -> Vec<f64> {
    let mut plant = Plant::new(p).expect("bench parameters are valid");
    (0..STEPS)
        .map(|k| {
            let (tau, tau_ext) = input(k);
            plant.step(H, tau, tau_ext).expect("step accepted");
            plant.outputs().theta_link
        })
        .collect()
}

/// Least CPU time per step over `RUNS` runs, us.
fn us_per_step(p: &PlantParams) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..RUNS {
        let mut plant = Plant::new(p).expect("bench parameters are valid");
        let start = cpu_ns();
        for k in 0..STEPS {
            let (tau, tau_ext) = input(k);
            black_box(
                plant
                    .step(black_box(H), tau, tau_ext)
                    .expect("step accepted"),
            );
            black_box(plant.outputs());
        }
        best = best.min((cpu_ns() - start) / STEPS as f64 / 1e3);
    }
    best
}

/// One point of a series: the setting, its cost (us per step) and its error (rad).
struct Point {
    setting: f64,
    cost: f64,
    error: f64,
}

fn series(base: &PlantParams, settings: &[f64], set: fn(&mut PlantParams, f64)) -> Vec<Point> {
    let reference = trajectory(&PlantParams {
        integrator: Integrator::FixedRk4,
        h_max: DEFAULT_H_MAX / 16.0,
        ..*base
    });
    settings
        .iter()
        .map(|&setting| {
            let mut p = *base;
            set(&mut p, setting);
            let error = trajectory(&p)
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            Point {
                setting,
                cost: us_per_step(&p),
                error,
            }
        })
        .collect()
}

fn draw(path: &Path, rk4: &[Point], adaptive: &[Point]) -> Result<(), String> {
    let root = SVGBackend::new(path, (820, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Two-inertia plant: error against cost (accuracy chirp, 3 s)",
            ("sans-serif", 20),
        )
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((0.3f64..100.0).log_scale(), (1e-10f64..1e-3).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("CPU time per 1 ms step [us]")
        .y_desc("largest |theta_link error| [rad]")
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .x_label_formatter(&|x| format!("{x}"))
        .draw()
        .map_err(|e| e.to_string())?;
    // The 1e-6 rad target.
    chart
        .draw_series(LineSeries::new(
            [(0.3, 1e-6), (100.0, 1e-6)],
            ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1),
        ))
        .map_err(|e| e.to_string())?
        .label("target 1e-6 rad")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RGBColor(120, 120, 120)));
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    // The adaptive points sit one above the other: label every other one, on the left.
    for (points, colour, label, unit, scale, every, left) in [
        (rk4, blue, "fixed-step RK4 over h_max", "us", 1e6, 1, false),
        (
            adaptive,
            red,
            "adaptive (default) over tol",
            "",
            1.0,
            2,
            true,
        ),
    ] {
        let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.cost, p.error)).collect();
        chart
            .draw_series(LineSeries::new(xy.clone(), colour.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart
            .draw_series(
                xy.iter()
                    .map(|&(x, y)| Circle::new((x, y), 4, colour.filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(points.iter().step_by(every).map(|p| {
                let text = if unit.is_empty() {
                    format!("tol {:.0e}", p.setting * scale)
                } else {
                    format!("{} {unit}", p.setting * scale)
                };
                let x = if left { p.cost / 1.75 } else { p.cost * 1.06 };
                Text::new(
                    text,
                    (x, p.error * 1.25),
                    ("sans-serif", 12).into_font().color(&colour),
                )
            }))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn main() {
    let two = PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    };
    let rk4 = series(
        &PlantParams {
            integrator: Integrator::FixedRk4,
            ..two
        },
        &[4e-5, 3.125e-5, 2.5e-5, 2e-5, 1e-5, 5e-6, 2.5e-6],
        |p, h| p.h_max = h,
    );
    let adaptive = series(
        &two,
        &[1e-6, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 1e-10],
        |p, tol| p.tol = tol,
    );
    println!("accuracy chirp, 3 s: largest |theta_link error| against RK4 at 625 ns, CPU time");
    println!("per 1 ms step (best of {RUNS} runs); defaults: h_max {DEFAULT_H_MAX:e} s, tol {DEFAULT_TOL:e}");
    println!(
        "{:<16} {:>12} {:>12} {:>12}",
        "integrator", "setting", "us/step", "error [rad]"
    );
    for p in &rk4 {
        println!(
            "{:<16} {:>9.3} us {:>12.2} {:>12.2e}",
            "fixed RK4",
            p.setting * 1e6,
            p.cost,
            p.error
        );
    }
    for p in &adaptive {
        println!(
            "{:<16} {:>12.0e} {:>12.2} {:>12.2e}",
            "adaptive", p.setting, p.cost, p.error
        );
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/integrators.svg");
    match draw(&path, &rk4, &adaptive) {
        Ok(()) => println!("wrote {}", path.display()),
        Err(e) => eprintln!("could not write {}: {e}", path.display()),
    }
}
