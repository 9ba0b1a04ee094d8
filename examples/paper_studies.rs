//! The paper's two studies through the library API (copy this to script your own): the gain study on even
//! ground (Figs. 9–10) and the ladder study (Figs. 11–12). Prints both CSVs and the README's "What the paper
//! found and what we find" table, with each claim's verdict over the free parameter (the leg servo stiffness
//! k_s × 0.5, × 1, × 2, `study::SERVO_SWEEP`); `--write-readme` puts the table into README.md between its
//! markers.
//!
//!     cargo run --release --example paper_studies [-- --write-readme]

use posture_opt::problem::Problem;
use posture_opt::study;
use std::path::Path;

fn run(file: &str, set: &[String]) -> String {
    let path = Path::new(file);
    let pb = Problem::load_with(path, set).unwrap_or_else(|e| panic!("{e}"));
    let runs = study::expand(&pb.spec.study, &pb.spec.simulation.gains);
    let results = study::run_all(&runs, 0, &|| {}, &|ov, which| {
        Problem::study_point(path, set, ov, which)
    })
    .unwrap_or_else(|e| panic!("{e}"));
    study::csv(&results)
}

fn main() {
    // The defaults' CSVs are printed as they are computed; the sweep's are only tabulated.
    let table = study::paper_table_from(&|file, set| {
        let csv = run(file, set);
        if set.is_empty() {
            println!("{csv}");
        }
        csv
    });
    println!("{table}");
    if std::env::args().any(|a| a == "--write-readme") {
        let readme = std::fs::read_to_string("README.md").expect("README.md");
        let updated = study::replace_marked(&readme, &table).expect("README.md has the paper-table markers");
        std::fs::write("README.md", updated).expect("write README.md");
        println!("README.md updated");
    }
}
