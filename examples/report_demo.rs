//! Writes a demonstration report: `cargo run --release --example report_demo -- OUT_DIR [PROBLEM]`.
//! Optimises the problem (default problems/ladder.json) for real; the walks are synthetic (DRMSI evaluated along a
//! posture path oscillating about the nominal / optimal posture) until the simulator feeds real ones.

#[path = "../tests/report_support.rs"]
mod support;

use posture_opt::problem::Problem;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().ok_or("usage: report_demo OUT_DIR [PROBLEM]")?);
    let pb = match args.next() {
        Some(p) => Problem::load(Path::new(&p))?,
        None => support::ladder(),
    };
    let t0 = std::time::Instant::now();
    let opt = support::solve(&pb);
    println!(
        "optimised in {:.2} s: nominal DRMSI {:.1}, optimal DRMSI {:.1}",
        t0.elapsed().as_secs_f64(),
        opt.nominal.drmsi,
        opt.optimal.drmsi
    );
    std::fs::create_dir_all(&out)?;
    let csv = out.join("demo_walk.csv");
    let inputs = support::inputs(&pb, &opt);
    let w = &inputs.walks[1];
    let mut text = String::from("t,drmsi,head_z\n");
    for i in 0..w.t.len() {
        text.push_str(&format!("{},{},{}\n", w.t[i], w.drmsi[i], w.head_z[i]));
    }
    std::fs::write(&csv, text)?;
    let mut inputs = inputs;
    inputs.data_files = vec!["demo_walk.csv".into()];
    let files = posture_opt::report::write_report(&out, &inputs)?;
    for f in &files {
        println!("wrote {}", f.display());
    }
    println!("report in {:.2} s total", t0.elapsed().as_secs_f64());
    // A still of the animation, for a quick look without a GIF viewer.
    let n = posture_opt::report::gif::frame_png(&out.join("walk_frame.png"), &inputs, 10)?;
    println!("wrote {} (frame 10 of {n})", out.join("walk_frame.png").display());
    Ok(())
}
