//! `posture_opt.report` (the CLI's `solve`: optimise, walk, sweep, write the report) and `posture_opt.study`
//! (the CLI's `study`), writing the same files as the command line.

use crate::convert::json_to_py;
use crate::errors::IntoPy;
use crate::solution::parse_method;
use posture_opt::problem::Problem;
use posture_opt::study as grid;
use posture_opt::study::shard::RunRecord;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

fn load(path: &Path, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<(Problem, Vec<String>)> {
    let o = crate::problem::overrides_of(overrides)?;
    Ok((Problem::load_with(path, &o).py_err()?, o))
}

/// `posture-opt solve PATH [--set …] [--method …] --out OUT`: optimises, walks the nominal and optimal postures
/// for every gain set, sweeps the waist height and writes summary.json, the walk CSVs and the report (HTML and
/// figures) as the output set `out` (default `out/<problem name>/solve`, as the CLI). Returns {"out", "files", "text" (the CLI's printout),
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
    let out = out.unwrap_or_else(|| Path::new("out").join(&pb.spec.name).join("solve"));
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
        let results = grid::run_all(&runs, threads, &|| {}, &|ov, which| {
            posture_opt::problem::Problem::study_point(&path, &set, ov, which)
        })
        .py_err()?;
        cancel.check()?;
        write_study(&pb, &runs, &results, csv_only, &out2)
    })?;
    let d = PyDict::new(py);
    d.set_item("out", out)?;
    d.set_item("csv", csv)?;
    d.set_item("runs", json_to_py(py, &serde_json::Value::Array(bodies))?)?;
    Ok(d)
}

/// The files of `posture-opt study`, written by the library function the command line uses; returns the CSV and
/// each run's JSON body.
fn write_study(
    pb: &Problem,
    runs: &[grid::Run],
    results: &[grid::RunResult],
    csv_only: bool,
    out: &Path,
) -> PyResult<(String, Vec<serde_json::Value>)> {
    let records: Vec<RunRecord> = results.iter().map(RunRecord::of).collect();
    let csv = posture_opt::scenario::study::write_outputs(pb, runs, &records, out, csv_only).py_err()?;
    let bodies = records
        .iter()
        .map(|r| serde_json::from_str(&r.run_json).unwrap_or(serde_json::Value::Null))
        .collect();
    Ok((csv, bodies))
}
