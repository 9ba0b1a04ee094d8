//! Figures that cannot mislead (issue 25): each test is named after a defect a reader met in the report and
//! asserts on what the drawing code decides (styles, legend entries, titles, axis ranges, marks), not on pixels.

#[path = "report_support.rs"]
mod support;

use posture_opt::report::time_plan::{rises_plan, time_plan};
use posture_opt::report::truth::{self, Health, Stroke};
use posture_opt::report::{contact_snapshots, WalkSeries};

const GAINS: [[f64; 3]; 3] = [[20.0, 290.0, 1000.0], [20.0, 290.0, 1050.0], [20.0, 290.0, 1100.0]];

/// A 4 s walk sampled at 100 Hz whose DRMSI is `level · (1 + 0.3 sin 2πt)`, in surface contact when sin > 0.
fn walk(posture: &str, gain: [f64; 3], level: f64) -> WalkSeries {
    let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.01).collect();
    let s = |t: f64| (2.0 * std::f64::consts::PI * t).sin();
    WalkSeries {
        label: format!("{posture} posture, {}", truth::gain_name(gain)),
        posture: posture.into(),
        gain,
        drmsi: t.iter().map(|&t| level * (1.0 + 0.3 * s(t))).collect(),
        surface_contact: t.iter().map(|&t| s(t) > 0.0).collect(),
        t,
        ..Default::default()
    }
}

#[test]
fn drmsi_time_top_panel_hid_two_of_three_coinciding_gain_sets() {
    // The defect: three identical optimal curves drawn alike, the last one covering the others.
    let mut walks: Vec<WalkSeries> = GAINS.iter().map(|&g| walk("nominal", g, 1000.0)).collect();
    walks[1].drmsi.iter_mut().for_each(|d| *d *= 1.10);
    walks[2].drmsi.iter_mut().for_each(|d| *d *= 1.25);
    walks.extend(GAINS.iter().map(|&g| walk("optimal", g, 3000.0)));
    let plan = time_plan(&walks);
    let top = &plan.panels[0];
    let opt: Vec<_> = top
        .curves
        .iter()
        .filter(|c| walks[c.walk].posture == "optimal")
        .collect();
    assert_eq!(opt.len(), 3);
    let widths: Vec<u32> = opt.iter().map(|c| c.width).collect();
    assert_eq!(widths, vec![9, 6, 3], "coinciding curves stacked widest first");
    let colours: std::collections::BTreeSet<_> = opt.iter().map(|c| c.colour).collect();
    assert_eq!(colours.len(), 3, "one colour per gain set");
    assert_eq!(top.notes.len(), 1, "{:?}", top.notes);
    assert!(
        top.notes[0].starts_with("the three optimal walks of different gain sets coincide within 0.01 %"),
        "{}",
        top.notes[0]
    );
    assert!(top.title.contains("coincide within 0.01 %"), "{}", top.title);
    // The nominal walks differ by 10 % and 25 %: told apart on the axis, not annotated, drawn at the plain width.
    let nom: Vec<u32> = top
        .curves
        .iter()
        .filter(|c| walks[c.walk].posture == "nominal")
        .map(|c| c.width)
        .collect();
    assert_eq!(nom, vec![truth::WIDTH; 3]);
}

#[test]
fn drmsi_time_top_panel_showed_only_green_where_the_gain_sets_differ_by_one_percent() {
    // The ladder's walks: the three gain sets' DRMSI differ by 0.2–1.5 % at most samples (a pixel on the log
    // axis) and by up to 54 % at a few contact changes; drawn alike, the last one hid the others.
    let mut walks: Vec<WalkSeries> = GAINS.iter().map(|&g| walk("optimal", g, 3000.0)).collect();
    walks[1].drmsi.iter_mut().for_each(|d| *d *= 1.005);
    walks[2].drmsi.iter_mut().for_each(|d| *d *= 1.012);
    // A jump 1 sample earlier in the third walk, at the peak (t = 0.25 s): 1 of 401 samples, the largest
    // difference 3900 − 0.5 · 1.012 · 3900 over the largest value 1.012 · 3900 = 0.488.
    walks[2].drmsi[25] *= 0.5;
    let typical = truth::typical_diff(&walks[0].drmsi, &walks[2].drmsi);
    assert!((typical - 0.012 / 1.012).abs() < 1e-12, "{typical}");
    assert!((truth::rel_diff(&walks[0].drmsi, &walks[2].drmsi) - 0.488_142).abs() < 1e-6);
    // The group's largest difference is walks 2 and 3 at the jump: (1.005 − 0.506) · 3900 / 3946.8 = 0.493.
    let plan = time_plan(&walks);
    let top = &plan.panels[0];
    let widths: Vec<u32> = top.curves.iter().map(|c| c.width).collect();
    assert_eq!(widths, vec![9, 6, 3], "stacked widest first");
    assert_eq!(
        top.notes,
        vec![
            "the three optimal walks of different gain sets lie within 1.2 % of each other at 90 % of the samples \
              (at most 50 %; drawn stacked, widest first)"
                .to_string()
        ]
    );
    assert!(top.title.ends_with(&top.notes[0]), "{}", top.title);
    // The legend draws each gain set at the width it is drawn with.
    let w: Vec<u32> = plan.legend.iter().take(3).map(|e| e.width).collect();
    assert_eq!(w, vec![9, 6, 3]);
}

#[test]
fn a_coincidence_of_one_percent_is_stated_with_its_size() {
    let a = [100.0, 200.0, 300.0];
    let b = [100.0, 200.0, 297.0];
    assert!((truth::rel_diff(&a, &b) - 0.01).abs() < 1e-12);
    assert_eq!(truth::coinciding(&[&a, &b], truth::COINCIDE), Vec::<Vec<usize>>::new());
    assert_eq!(truth::coinciding(&[&a, &b], 0.02), vec![vec![0, 1]]);
    assert_eq!(truth::percent_bound(0.01), "1 %");
    assert_eq!(truth::percent_bound(0.0123), "1.3 %");
    assert_eq!(truth::percent_bound(5e-5), "0.01 %");
    assert_eq!(
        truth::coincidence_note(2, "walks", 0.0),
        "both walks coincide within 0.01 % (drawn stacked, widest first)"
    );
}

#[test]
fn study_drmsi_time_legend_listed_an_optimal_line_that_was_not_plotted() {
    let nominal_only: Vec<WalkSeries> = GAINS.iter().map(|&g| walk("nominal", g, 1000.0 + g[2])).collect();
    let plan = time_plan(&nominal_only);
    let texts: Vec<&str> = plan.legend.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(
        texts,
        vec![
            "K_p = diag[20, 290, 1000] N/m",
            "K_p = diag[20, 290, 1050] N/m",
            "K_p = diag[20, 290, 1100] N/m",
            "nominal posture"
        ]
    );
    assert_eq!(plan.legend[3].stroke, Stroke::Dashed);
    assert!(plan.title.ends_with("nominal walks"), "{}", plan.title);
    // With both postures plotted, both are listed, the optimal one solid; a gain set with no walk is not.
    let both = vec![walk("nominal", GAINS[0], 1000.0), walk("optimal", GAINS[0], 3000.0)];
    let plan = time_plan(&both);
    let texts: Vec<&str> = plan.legend.iter().map(|e| e.text.as_str()).collect();
    assert_eq!(
        texts,
        vec!["K_p = diag[20, 290, 1000] N/m", "nominal posture", "optimal posture"]
    );
    assert_eq!(plan.legend[2].stroke, Stroke::Solid);
    assert_eq!(plan.title, "DRMSI during walking: nominal and optimal walks");
}

#[test]
fn fig10_window_titles_gave_all_sample_means_instead_of_the_surface_contact_means() {
    let walks = vec![walk("nominal", GAINS[0], 1000.0), walk("optimal", GAINS[0], 3000.0)];
    let plan = time_plan(&walks);
    assert_eq!(plan.panels.len(), 2);
    let w = &plan.panels[1];
    assert_eq!(w.span, (2.5, 3.5));
    // In surface contact (sin > 0) the samples lie above the level: the surface mean is level·(1 + 0.3·2/π).
    let want = 3000.0 * (1.0 + 0.3 * 2.0 / std::f64::consts::PI);
    let got = posture_opt::report::time_plan::window_mean(&walks[1], w.span, true).unwrap();
    assert!((got - want).abs() < 0.01 * want, "surface mean {got}, want ≈ {want}");
    let all = posture_opt::report::time_plan::window_mean(&walks[1], w.span, false).unwrap();
    assert!((all - 3000.0).abs() < 10.0, "all-sample mean {all}");
    assert!(w.title.contains(&format!("optimal {:.0}", got)), "{}", w.title);
    assert!(
        w.title
            .starts_with("K_p = diag[20, 290, 1000] N/m\nsurface-contact mean"),
        "{}",
        w.title
    );
    assert!(plan.shared_y);
    // With the walk metrics' window mean known (the study table's drmsi_window_surface_mean, 1604.448 for the
    // gain study's nominal diag[20, 290, 1000]), the title gives that number, so figure and table agree.
    let mut walks = walks;
    walks[0].window_surface_mean = Some(1_604.448_084_903);
    let plan = time_plan(&walks);
    assert!(
        plan.panels[1].title.contains("nominal 1604, optimal"),
        "{}",
        plan.panels[1].title
    );
}

#[test]
fn fig12_bar_axis_started_at_1_253e5_so_a_1_6_percent_difference_looked_threefold() {
    let mut rises: Vec<WalkSeries> = [125_300.0, 127_300.0]
        .iter()
        .enumerate()
        .map(|(k, &m)| {
            let mut w = walk("optimal", GAINS[1], m);
            w.rise = 0.02 * (k + 1) as f64;
            w.drmsi_mean = Some(m);
            w
        })
        .collect();
    rises[0].drmsi_noise = Some(400.0);
    let plan = rises_plan(&rises);
    let (y0, y1) = plan.bar_axis;
    assert_eq!(y0, 0.0, "bars start at zero");
    assert!(
        (y1 - 1.1 * plan.bars.iter().map(|b| b.surface).fold(0.0, f64::max)).abs() < 1e-6,
        "top {y1}"
    );
    // Bar lengths on the axis compare as the values do: 1.6 %, not threefold.
    let len = |v: f64| (v - y0) / (y1 - y0);
    let ratio = len(plan.bars[1].value) / len(plan.bars[0].value);
    assert!((ratio - 127_300.0 / 125_300.0).abs() < 1e-9, "ratio {ratio}");
    assert_eq!(plan.bars[0].label, "δh 0.02 m");
    assert_eq!(plan.bars[0].noise, 400.0);
    assert!(
        plan.bars[0].surface > plan.bars[0].value,
        "surface mean drawn beside the whole-walk mean"
    );
    assert_eq!(truth::bar_axis(&[]), (0.0, 1.0));
}

#[test]
fn fig12_drew_a_walk_with_6_of_8_steps_79_slips_and_a_0_225_m_head_error_as_ok() {
    let mut rises: Vec<WalkSeries> = (0..2)
        .map(|k| {
            let mut w = walk("optimal", GAINS[1], 1.0e5);
            w.rise = 0.02 * (k + 1) as f64;
            w
        })
        .collect();
    rises[0].health = Some(Health {
        steps_completed: 8,
        steps_planned: 8,
        fell: false,
        slips: 3,
        head_error_max: 0.004,
    });
    rises[1].health = Some(Health {
        steps_completed: 6,
        steps_planned: 8,
        fell: false,
        slips: 79,
        head_error_max: 0.225,
    });
    let plan = rises_plan(&rises);
    assert_eq!(plan.bars[0].degraded, None, "a walk as planned is not marked");
    assert_eq!(
        plan.bars[1].degraded.as_deref(),
        Some("DEGRADED (6/8 steps, 79 slips, head error 0.225 m)")
    );
    assert!(!plan.panels[0].title.contains("DEGRADED"));
    assert!(
        plan.panels[1].title.contains("DEGRADED (6/8 steps"),
        "{}",
        plan.panels[1].title
    );
    assert_eq!(plan.warnings.len(), 1);
    // A fall is named; the summary's JSON is read as written.
    let v = serde_json::json!({"steps_completed": 3, "steps_planned": 8, "fall_time": 2.1, "slip_events": 0,
                               "head_error_max": 0.01});
    let h = Health::from_summary(&v).unwrap();
    assert_eq!(h.problems(), vec!["fell".to_string(), "3/8 steps".into()]);
    // And in Fig. 10 the degraded walk is listed under the legend.
    let plan = time_plan(&rises);
    assert_eq!(plan.warnings.len(), 1);
    assert!(plan.warnings[0].contains("6/8 steps"), "{:?}", plan.warnings);
}

#[test]
fn snapshot_titles_showed_the_raw_id_kp_20_290_1000() {
    assert_eq!(truth::gain_name([20.0, 290.0, 1050.0]), "K_p = diag[20, 290, 1050] N/m");
    assert_eq!(truth::gain_name([0.5, 1e7, 0.0]), "K_p = diag[0.5, 1e7, 0] N/m");
    assert!(!walk("optimal", GAINS[0], 1.0).label.contains("kp_"));
}

#[test]
fn the_report_printed_minus_zero_as_minus_0_000000000() {
    assert_eq!(truth::num(-0.0), "0");
    assert_eq!(truth::num(-2.0785e-20), "0");
    assert_eq!(truth::num(0.8031234567), "0.803123");
    assert_eq!(truth::num(-12.5), "-12.5");
    assert_eq!(truth::num(125_300.0), "125300");
    assert_eq!(truth::num(2.5e-7), "2.5e-7");
    assert_eq!(truth::num(f64::NAN), "n/a");
    // The posture table's fixed decimals: `-0.0000` and `+0.0000` (report.html's toe and head rows) are `0.0000`.
    assert_eq!(truth::fixed(-0.000_01, 4, false), "0.0000");
    assert_eq!(truth::fixed(0.000_01, 4, true), "0.0000");
    assert_eq!(truth::fixed(-0.000_07, 4, true), "-0.0001");
    assert_eq!(truth::fixed(0.0998, 4, true), "+0.0998");
}

#[test]
fn the_studys_contact_snapshots_were_titled_optimal_while_showing_nominal_walks() {
    let pb = support::ladder();
    let opt = support::solve(&pb);
    let mut inputs = support::inputs(&pb, &opt);
    assert!(
        contact_snapshots::title(&inputs).starts_with("Optimal walks"),
        "{}",
        contact_snapshots::title(&inputs)
    );
    inputs.walks.retain(|w| w.posture == "nominal");
    assert!(!inputs.walks.is_empty());
    assert_eq!(
        contact_snapshots::title(&inputs),
        "Nominal walks at their surface-contact instants, with DRMEs"
    );
}

#[test]
fn walk_csv_wrote_values_like_minus_0_00000000000000000020785_at_17_digits() {
    use posture_opt::simulate::output::Sig9;
    assert_eq!(Sig9::text(-2.078_512_345_678_9e-20), "-2.07851235e-20");
    assert_eq!(
        Sig9::text(0.1 + 0.2),
        "0.3",
        "9 digits drop the binary noise of 0.30000000000000004"
    );
    assert_eq!(Sig9::text(1_234.567_890_12), "1234.56789");
    assert_eq!(Sig9::text(-0.0), "0");
    assert_eq!(Sig9::text(f64::NAN), "");
    assert_eq!(Sig9::text(3.0e9), "3e9");
    // Read back, a 9-digit value is within half a unit of its ninth digit.
    for v in [std::f64::consts::PI, -9.876_543_21e-7, 64.2 * 9.81] {
        let back: f64 = Sig9::text(v).parse().unwrap();
        assert!((back - v).abs() <= 5e-9 * v.abs(), "{v} → {back}");
    }
}

#[test]
fn walk_detail_hid_the_nominal_head_height_under_the_optimal_without_a_word() {
    // Head heights 0.84 mm apart at 90 % of the samples on an axis spanning 180 mm: hidden, and said so with the
    // gap rounded up to two digits.
    let a: Vec<f64> = (0..100).map(|i| 1.6 + 1e-3 * i as f64).collect();
    let mut b: Vec<f64> = a.iter().map(|v| v + 0.000_842_381).collect();
    b[99] += 0.05; // one sample in a hundred far off: above the 90 % quantile
    assert!((truth::typical_gap(&a, &b) - 0.000_842_381).abs() < 1e-12);
    assert_eq!(
        truth::hidden_note("optimal", truth::typical_gap(&a, &b) * 1e3, 180.0, "mm").as_deref(),
        Some(" (coincides with the optimal: within 0.85 mm at 90 % of the samples)")
    );
    // 2 mm apart on a 180 mm axis (1.1 %) is told apart: no note.
    assert_eq!(truth::hidden_note("optimal", 2.0, 180.0, "mm"), None);
    assert_eq!(truth::up2(0.842_381), 0.85);
    assert_eq!(truth::up2(36.2), 37.0);
}

#[test]
fn convergence_plotted_the_winning_start_without_saying_which() {
    assert_eq!(
        posture_opt::report::convergence_title("start \"random 4\", the best of 8"),
        "Optimiser convergence from start \"random 4\", the best of 8"
    );
    assert_eq!(
        posture_opt::report::convergence_title(""),
        "Optimiser convergence of the best start"
    );
}

/// The gain study's three nominal rows (study.csv of `study problems/gain-study.json`, 2026-12-22).
const GAIN_STUDY_CSV: &str = "index,posture,k_x,k_y,k_z,rise,status,steps_completed,steps_planned,fell,drmsi_mean,drmsi_mean_noise,drmsi_surface_mean,drmsi_surface_mean_noise,drmsi_window_surface_mean,drmsi_window_surface_mean_noise,head_sag_surface_mean_m,head_sag_surface_mean_m_noise,waist_height_surface_mean_m,waist_height_surface_mean_m_noise,head_error_rms_m,head_error_rms_m_noise,zmp_margin_min_m,zmp_margin_min_m_noise,posture_drmsi
0,nominal,20,290,1000,,ok,8,8,false,1408.406092892,1.973e0,1536.428081902,8.030e-1,1604.448084903,1.317e0,0.002175800,2.727e-5,0.737281745,2.451e-5,0.002400988,2.504e-5,0.096746038,3.959e-5,1154.956349
1,nominal,20,290,1050,,ok,8,8,false,1062.914023502,1.381e-1,1173.197587183,1.769e0,1197.522799266,1.599e0,0.000234783,2.883e-5,0.738944732,2.608e-5,0.001279379,8.634e-6,0.095668346,4.500e-5,1154.956349
2,nominal,20,290,1100,,ok,8,8,false,1127.196552970,2.122e0,1217.971472132,2.541e0,1240.882438259,1.725e0,-0.001666310,3.007e-5,0.740585809,2.733e-5,0.003842291,2.297e-5,0.094613448,4.976e-5,1154.956349
";

#[test]
fn the_study_report_showed_raw_csv_columns_at_9_decimals_and_no_verdict() {
    use posture_opt::scenario::study_table;
    let t = study_table::claims_table(GAIN_STUDY_CSV).unwrap();
    assert_eq!(t.header[2], "verdict");
    let verdicts: Vec<&str> = t.rows.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(
        verdicts,
        [
            "does not hold: k_z = 1000 is larger",
            "does not hold: k_z = 1000 is larger",
            "holds"
        ],
        "Fig. 10 window, Fig. 10 whole walk, Sec. 5 waist heights (no optimal rows: no conclusion)"
    );
    assert!(t.rows[2][1].contains("k_z = 1050: 738.94 ± 2.6e-2"), "{}", t.rows[2][1]);
    // A value at the precision its noise allows, the noise in two digits: 1408.406092892 ± 1.973 → 1408 ± 2.
    assert_eq!(study_table::pm(1_408.406_092_892, 1.973, 1.0, 0), "1408 ± 2");
    assert_eq!(study_table::pm(0.737_281_745, 2.451e-5, 1e3, 2), "737.28 ± 0.025");
    assert_eq!(study_table::pm(-0.000_001, 0.0, 1e3, 2), "0.00");
    assert_eq!(study_table::pm(f64::NAN, 1.0, 1.0, 0), "n/a");
}

#[test]
fn contact_snapshots_left_two_empty_slots_for_six_panels() {
    use posture_opt::report::contact_snapshots::cols;
    // 3 gain sets × 2 instants: 3 × 2, no empty cell (was 4 + 2).
    assert_eq!(cols(6), 3);
    assert_eq!(cols(8), 4);
    assert_eq!(cols(3), 3);
    assert_eq!(cols(5), 3, "one empty cell, not three");
    assert_eq!(cols(1), 1);
}
