//! `posture_opt.report` (the CLI's `solve`: optimise, walk, sweep, write the report) and `posture_opt.study`
//! (the CLI's `study`), writing the same files as the command line.

use crate::convert::json_to_py;
use crate::errors::IntoPy;
use crate::solution::parse_method;
use posture_opt::problem::Problem;
use posture_opt::report::{ReportInputs, SampleTable, WalkSeries};
use posture_opt::scenario::files::write_atomic;
use posture_opt::simulate::walk;
use posture_opt::study as grid;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

fn load(path: &Path, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<(Problem, Vec<String>)> {
    let o = crate::problem::overrides_of(overrides)?;
    Ok((Problem::load_with(path, &o).py_err()?, o))
}

/// `posture-opt solve PATH [--set …] [--method …] --out OUT`: optimises, walks the nominal and optimal postures
/// for every gain set, sweeps the waist height and writes summary.json, the walk CSVs and the report (HTML and
/// figures) into `out` (default `out/<problem name>`). Returns {"out", "files", "text" (the CLI's printout),
/// "summary" (summary.json as a dict)}. Raises InfeasibleError, ValueError, RuntimeError; releases the GIL.
#[pyfunction]
#[pyo3(signature = (path, out = None, overrides = None, method = None))]
pub fn report<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    overrides: Option<&Bound<'py, PyDict>>,
    method: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let (pb, _) = load(&path, overrides)?;
    let method = parse_method(method)?;
    let out = out.unwrap_or_else(|| Path::new("out").join(&pb.spec.name));
    let out2 = out.clone();
    let (solved, files) = crate::background::run(py, move |cancel| {
        let solved = posture_opt::scenario::solve::solve(&pb, method, &mut |_| {}).py_err()?;
        cancel.check()?;
        let files = solved.write(&pb, &out2).py_err()?;
        Ok((solved, files))
    })?;
    let d = PyDict::new(py);
    d.set_item("out", out)?;
    d.set_item("files", files)?;
    d.set_item("text", &solved.text)?;
    d.set_item("summary", json_to_py(py, &solved.summary)?)?;
    Ok(d)
}

/// `posture-opt study PATH [--set …] [--threads N] [--csv-only] --out OUT`: runs the file's `study` grid in
/// parallel and writes study.csv, one run_NNN.json per run and the report into `out` (default
/// `out/<problem name>/study`). Returns {"out", "csv" (the CSV text), "runs" (one dict per run: the run, its
/// metrics or its error)}. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (path, out = None, overrides = None, threads = 0, csv_only = false))]
pub fn study<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    overrides: Option<&Bound<'py, PyDict>>,
    threads: usize,
    csv_only: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (pb, set) = load(&path, overrides)?;
    let out = out.unwrap_or_else(|| Path::new("out").join(&pb.spec.name).join("study"));
    let out2 = out.clone();
    let (csv, bodies) = crate::background::run(py, move |cancel| {
        let runs = grid::expand(&pb.spec.study, &pb.spec.simulation.gains);
        let results = grid::run_all(&path, &set, &runs, threads, &|| {}).py_err()?;
        cancel.check()?;
        write_study(&pb, &results, csv_only, &out2)
    })?;
    let d = PyDict::new(py);
    d.set_item("out", out)?;
    d.set_item("csv", csv)?;
    d.set_item("runs", json_to_py(py, &serde_json::Value::Array(bodies))?)?;
    Ok(d)
}

/// The files of `posture-opt study` (mirrors the binary's `study` command, which is not in the library yet).
fn write_study(
    pb: &Problem,
    results: &[grid::RunResult],
    csv_only: bool,
    out: &Path,
) -> PyResult<(String, Vec<serde_json::Value>)> {
    let csv = grid::csv(results);
    write_atomic(&out.join("study.csv"), csv.as_bytes()).py_err()?;
    let mut bodies = Vec::new();
    let (mut walks, mut rises) = (Vec::new(), Vec::new());
    let mut data_files = vec!["study.csv".to_string()];
    for r in results {
        let body = match &r.outcome {
            Ok((m, w)) => {
                serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "metrics": m, "summary": w.summary})
            }
            Err(e) => serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "error": e}),
        };
        if !csv_only {
            let name = format!("run_{:03}.json", r.run.index);
            let text = serde_json::to_string_pretty(&body).unwrap_or_default();
            write_atomic(&out.join(&name), text.as_bytes()).py_err()?;
            data_files.push(name);
        }
        bodies.push(body);
        let Ok((_, w)) = &r.outcome else { continue };
        if csv_only {
            continue;
        }
        let feet: Vec<[u8; 2]> = w.meta.iter().map(|m| [m.states[0] as u8, m.states[1] as u8]).collect();
        let cts: Vec<Vec<_>> = w
            .meta
            .iter()
            .map(|m| m.contacts.iter().flatten().copied().collect())
            .collect();
        let table = SampleTable {
            columns: &w.columns,
            rows: &w.rows,
            feet: &feet,
            contacts: &cts,
            snapshot_dt: 0.0,
        };
        let rise = r.run.rise.unwrap_or(pb.spec.terrain.rise);
        let label = match r.run.rise {
            Some(h) => format!("{}, δh = {h} m, {}", r.run.posture, walk::gain_label(r.run.gain)),
            None => format!("{}, {}", r.run.posture, walk::gain_label(r.run.gain)),
        };
        if let Ok(s) = WalkSeries::from_table(&label, &r.run.posture, r.run.gain, rise, &pb.model, &table) {
            if r.run.rise.is_some() && pb.spec.study.rises.len() > 1 {
                rises.push(s);
            } else {
                walks.push(s);
            }
        }
    }
    if !csv_only {
        let inputs = ReportInputs {
            problem: pb,
            postures: Vec::new(),
            history: Vec::new(),
            walks,
            rises,
            sweep: None,
            tables: vec![("Study".into(), csv.clone())],
            problem_json: pb.json.clone(),
            data_files,
        };
        posture_opt::report::write_report(out, &inputs).py_err()?;
    }
    Ok((csv, bodies))
}
