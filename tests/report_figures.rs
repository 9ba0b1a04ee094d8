//! Report figures: files, sizes and real content (ellipses at the link tips, DRMSI curve on its data), the HTML's
//! links, and that a failed report leaves nothing behind.

#[path = "report_support.rs"]
mod support;

use posture_opt::manipulability::drm::DrmWorkspace;
use posture_opt::report::{self, draw, postures, stick, time_series, PanelMap};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Fixture {
    pb: posture_opt::problem::Problem,
    opt: support::Solved,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let pb = support::ladder();
        let opt = support::solve(&pb);
        Fixture { pb, opt }
    })
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// RGB pixels of a PNG: (width, height, rgb bytes).
fn read_png(p: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::fs::File::open(p).unwrap());
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        c => panic!("unexpected colour type {c:?}"),
    };
    let rgb = buf[..info.buffer_size()]
        .chunks(ch)
        .flat_map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, rgb)
}

fn px(img: &(u32, u32, Vec<u8>), x: i32, y: i32) -> Option<[u8; 3]> {
    let (w, h, d) = img;
    if x < 0 || y < 0 || x >= *w as i32 || y >= *h as i32 {
        return None;
    }
    let i = 3 * (y as usize * *w as usize + x as usize);
    Some([d[i], d[i + 1], d[i + 2]])
}

fn close(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol)
}

/// Whether a pixel of colour `c` (± tol) lies within `r` px of (x, y).
fn colour_near(img: &(u32, u32, Vec<u8>), x: i32, y: i32, r: i32, c: [u8; 3], tol: i32) -> bool {
    (-r..=r).any(|dy| (-r..=r).any(|dx| px(img, x + dx, y + dy).is_some_and(|p| close(p, c, tol))))
}

fn rgb(c: plotters::style::RGBColor) -> [u8; 3] {
    [c.0, c.1, c.2]
}

#[test]
fn every_figure_is_written_with_its_size_and_the_html_links_only_existing_files() {
    let f = fixture();
    let dir = tmp("all");
    std::fs::write(dir.join("walk.csv"), "t,drmsi\n0,1\n").unwrap();
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs.data_files = vec!["walk.csv".into(), "missing.csv".into()];
    let files = report::write_report(&dir, &inputs).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "postures.png",
        "drmsi_time.png",
        "drmsi_rises.png",
        "walk_detail.png",
        "snapshots.png",
        "contact_snapshots.png",
        "sweep.png",
        "convergence.png",
        "walk.gif",
        "report.html",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} not written: {names:?}");
        assert!(dir.join(want).is_file(), "{want} missing on disk");
    }
    for n in names.iter().filter(|n| n.ends_with(".png")) {
        let img = read_png(&dir.join(n));
        let want = match n.as_str() {
            "drmsi_time.png" | "drmsi_rises.png" => time_series::TALL,
            "contact_snapshots.png" => (img.0, img.1),
            _ => draw::FIG,
        };
        assert_eq!((img.0, img.1), want, "{n} size");
        // Real content: many non-white pixels, and some dark text/axis pixels.
        let ink = img.2.chunks(3).filter(|p| p.iter().any(|v| *v < 200)).count();
        assert!(ink > 5000, "{n}: only {ink} inked pixels");
    }
    let gif = std::fs::read(dir.join("walk.gif")).unwrap();
    assert_eq!(&gif[..3], b"GIF");
    let (gw, gh) = (
        u16::from_le_bytes([gif[6], gif[7]]),
        u16::from_le_bytes([gif[8], gif[9]]),
    );
    assert!(gw >= 640 && gh >= 400, "gif {gw}x{gh}");
    // Several frames: count image descriptors (0x2C after a graphic control block 0x21 0xF9).
    let frames = gif.windows(2).filter(|w| w == &[0x21, 0xF9]).count();
    assert!(frames >= 10, "gif has {frames} frames");

    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "network reference in report.html"
    );
    // Only the walk viewer's own two scripts (its data and its code), inline: nothing loaded from anywhere.
    assert_eq!(html.matches("<script").count(), 2, "the viewer's data and code only");
    assert!(!html.contains("<script src"), "no external script");
    let mut refs = Vec::new();
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            refs.push(part.split('"').next().unwrap().to_string());
        }
    }
    assert!(refs.iter().any(|r| r == "postures.png"));
    assert!(refs.iter().any(|r| r == "walk.csv"));
    assert!(
        !refs.iter().any(|r| r == "missing.csv"),
        "links a file that does not exist"
    );
    for r in refs.iter().filter(|r| !r.starts_with('#')) {
        assert!(
            dir.join(r).is_file(),
            "report.html references {r}, which does not exist"
        );
    }
    // Tables and the problem file echoed, escaped.
    assert!(html.contains("Posture comparison &lt;synthetic walks&gt;"));
    assert!(html.contains("&quot;ladder&quot;") || html.contains("\"ladder\""));
    assert!(html.contains("steps_up"));
    // No staging folder left behind.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(
        left.is_empty(),
        "temporary files left: {:?}",
        left.iter().map(|e| e.path()).collect::<Vec<_>>()
    );
}

#[test]
fn postures_have_equal_axes_and_the_ellipse_colour_at_every_link_tip() {
    let f = fixture();
    let dir = tmp("postures");
    let inputs = support::inputs(&f.pb, &f.opt);
    let path = dir.join("postures.png");
    let layout = postures::render(&path, &inputs).unwrap();
    let img = read_png(&path);
    assert_eq!(layout.panels.len(), 2);
    let red = rgb(draw::ELLIPSE);
    for (k, (panel, posture)) in layout.panels.iter().zip(&inputs.postures).enumerate() {
        // Equal axes: pixels per metre the same in x and z.
        let sx = (panel.px.1 - panel.px.0) as f64 / (panel.x.1 - panel.x.0);
        let sz = (panel.py.1 - panel.py.0) as f64 / (panel.y.1 - panel.y.0);
        assert!((sx / sz - 1.0).abs() < 0.01, "panel {k}: {sx} px/m in x vs {sz} in z");
        // Tips recomputed independently of the figure code.
        let mut ws = DrmWorkspace::new(&f.pb.model, &f.pb.spec.index, &posture.contacts, &f.pb.file).unwrap();
        let d = ws.evaluate(&f.pb.model, &posture.q).unwrap();
        assert!(
            (d - posture.drmsi).abs() <= 1e-6 * d.abs().max(1.0),
            "posture {k}: {d} vs {}",
            posture.drmsi
        );
        assert!(ws.links.len() >= 3);
        let fig = &layout.figures[k];
        assert_eq!(fig.ellipses.len(), ws.links.len(), "one DRME per index link");
        for (j, l) in ws.links.iter().enumerate() {
            let (x, y) = panel.to_pixel(l.tip);
            assert!(
                colour_near(&img, x, y, 3, red, 40),
                "panel {k} link {j}: no ellipse colour near tip pixel ({x},{y})"
            );
            if l.rank == 0 {
                continue; // the head: fully taken by the prior task, a tip marker only
            }
            // Drawn as σ × scale × magnification, with a major axis a reader can see.
            let e = fig.ellipses[j];
            let m = fig.magnify[j];
            assert!(m == 1.0 || m >= 10.0, "magnification {m}");
            assert!((e.semi_axes[0] - l.sigma[0] * layout.scale * m).abs() <= 1e-9 * e.semi_axes[0]);
            let major_px = 2.0 * e.semi_axes[0] * sx;
            assert!(major_px >= 4.0, "panel {k} link {j}: major axis drawn {major_px:.2} px");
            // Only what the linear scale would draw under the minimum is magnified, by the least power of ten.
            assert_eq!(m > 1.0, major_px / m < stick::MIN_MAJOR_PX, "panel {k} link {j}");
            assert!(m == 1.0 || major_px / 10.0 < stick::MIN_MAJOR_PX);
            // The outline points carry the colour.
            for p in e.outline(12) {
                let (x, y) = panel.to_pixel(p);
                assert!(
                    colour_near(&img, x, y, 3, red, 40),
                    "panel {k} link {j}: outline point ({x},{y}) not red"
                );
            }
        }
    }
    // The largest DRME's major axis is the stated fraction of the body height.
    let largest = layout
        .figures
        .iter()
        .flat_map(|f| f.sigma1.iter())
        .fold(0.0f64, |a, s| a.max(*s))
        * layout.scale;
    assert!(
        (2.0 * largest - postures::BODY_FRACTION * layout.body_height).abs() < 1e-9,
        "largest semi-axis {largest}, body {}",
        layout.body_height
    );
    assert!(layout.body_height > 1.0 && layout.body_height < 2.5);
    // And far from every tip and ellipse there is no ellipse colour: sample the panel corners.
    let p0 = layout.panels[0];
    assert!(!colour_near(&img, p0.px.0 + 5, p0.py.0 + 5, 3, red, 40));
}

/// Nearest row of colour `c` in column `x` to row `y` (distance in px).
fn nearest_in_column(img: &(u32, u32, Vec<u8>), panel: &PanelMap, x: i32, y: i32, c: [u8; 3]) -> Option<i32> {
    (panel.py.0..panel.py.1)
        .filter(|&r| (-1..=1).any(|dx| px(img, x + dx, r).is_some_and(|p| close(p, c, 30))))
        .map(|r| (r - y).abs())
        .min()
}

#[test]
fn drmsi_curve_pixels_follow_the_data() {
    let f = fixture();
    let dir = tmp("time");
    let inputs = support::inputs(&f.pb, &f.opt);
    let path = dir.join("drmsi_time.png");
    let walks = &inputs.walks;
    let layout = time_series::render_time(&path, walks).unwrap();
    // Whole walk, then one window panel per gain set.
    assert_eq!(layout.panels.len(), 3);
    // The paper's window if the walks cover it, else the walk's middle second (these synthetic walks last 3.2 s).
    let end = walks.iter().map(|w| *w.t.last().unwrap()).fold(0.0, f64::max);
    let want = if end >= time_series::WINDOW.1 {
        time_series::WINDOW
    } else {
        (0.5 * end - 0.5, 0.5 * end + 0.5)
    };
    let got = layout.panels[1].map.x;
    assert!(
        (got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-9,
        "window {got:?}, want {want:?}"
    );
    let layout = layout.panels[0];
    assert!(
        layout.log,
        "nominal and optimal differ by more than 20×: log axis expected"
    );
    let img = read_png(&path);
    // The optimal run of the first gain set: a solid line in the first palette colour.
    let k = walks.iter().position(|w| w.posture == "optimal").unwrap();
    let w = &walks[k];
    let c = rgb(time_series::series_color(walks, k));
    let (mut ok, mut wrong_ok, mut n) = (0, 0, 0);
    for i in (3..w.t.len() - 3).step_by(7) {
        let (x, y) = layout.to_pixel(w.t[i], w.drmsi[i]);
        n += 1;
        if nearest_in_column(&img, &layout.map, x, y, c).is_some_and(|d| d <= 4) {
            ok += 1;
        }
        // Control: the same samples scaled by 1.6 must not match (the test can fail).
        let (x2, y2) = layout.to_pixel(w.t[i], 1.6 * w.drmsi[i]);
        if nearest_in_column(&img, &layout.map, x2, y2, c).is_some_and(|d| d <= 4) {
            wrong_ok += 1;
        }
    }
    assert!(ok as f64 >= 0.9 * n as f64, "{ok}/{n} samples on the line");
    assert!(
        (wrong_ok as f64) < 0.3 * n as f64,
        "{wrong_ok}/{n} scaled samples also matched"
    );
}

#[test]
fn a_failed_report_leaves_no_files() {
    let f = fixture();
    let dir = tmp("fail");
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs.walks[0].drmsi.pop(); // one sample short
    let e = report::write_report(&dir, &inputs).unwrap_err();
    assert!(e.to_string().contains("drmsi"), "{e}");
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs.postures[0].q.truncate(3);
    assert!(report::write_report(&dir, &inputs).is_err());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "files left after a failed report"
    );
}

#[test]
fn a_report_without_walks_writes_what_it_can() {
    let f = fixture();
    let dir = tmp("partial");
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs.walks.clear();
    inputs.rises.clear();
    inputs.sweep = None;
    let files = report::write_report(&dir, &inputs).unwrap();
    let names: Vec<_> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "postures.png",
            "postures.svg",
            "convergence.png",
            "convergence.svg",
            "report.html"
        ]
    );
}

#[test]
fn titles_render_as_text() {
    // DejaVu Sans through ab_glyph: the title band of every figure holds dark glyph pixels, and a figure drawn
    // with no system fonts at all still gets them (this process never touches fontconfig).
    let f = fixture();
    let dir = tmp("text");
    let inputs = support::inputs(&f.pb, &f.opt);
    report::write_report(&dir, &inputs).unwrap();
    for n in [
        "postures.png",
        "drmsi_time.png",
        "convergence.png",
        "sweep.png",
        "walk_detail.png",
        "snapshots.png",
        "contact_snapshots.png",
        "drmsi_rises.png",
    ] {
        let img = read_png(&dir.join(n));
        let dark = (0..36)
            .flat_map(|y| (0..img.0 as i32).map(move |x| (x, y)))
            .filter(|&(x, y)| px(&img, x, y).is_some_and(|p| p.iter().all(|v| *v < 90)))
            .count();
        assert!(dark > 300, "{n}: title band has only {dark} dark pixels");
    }
}

#[test]
fn gif_frames_show_the_ellipses_at_the_tips() {
    let f = fixture();
    let dir = tmp("gif");
    let inputs = support::inputs(&f.pb, &f.opt);
    let p = dir.join("frame.png");
    let n = report::gif::frame_png(&p, &inputs, 0).unwrap();
    // Real time at the GIF's frame rate (≥ 15 fps) over the animated walks' snapshots.
    assert!(report::gif::FPS >= 15.0 && (1000.0 / report::gif::DELAY_MS as f64 - report::gif::FPS).abs() < 1e-9);
    let walks = report::gif::animated(&inputs);
    assert_eq!(
        walks.iter().map(|w| w.posture.as_str()).collect::<Vec<_>>(),
        ["nominal", "optimal"]
    );
    let t1 = walks[0].snapshots.last().unwrap().0;
    assert_eq!(n, (t1 * report::gif::FPS).floor() as usize + 1);
    let img = read_png(&p);
    assert_eq!((img.0, img.1), report::gif::GIF_SIZE);
    // Side by side: DRME colour in both halves.
    let red = rgb(draw::ELLIPSE);
    let half = img.0 as i32 / 2;
    for (lo, hi) in [(0, half), (half, img.0 as i32)] {
        let reds = (0..img.1 as i32)
            .flat_map(|y| (lo..hi).map(move |x| (x, y)))
            .filter(|&(x, y)| px(&img, x, y).is_some_and(|c| close(c, red, 40)))
            .count();
        assert!(reds > 100, "only {reds} ellipse-coloured pixels in x {lo}..{hi}");
    }
}

#[test]
fn odd_inputs_give_errors_or_reports_never_panics() {
    let f = fixture();
    let dir = tmp("odd");
    let mut inputs = support::inputs(&f.pb, &f.opt);
    // NaN samples, a one-point sweep, a posture without contacts, a walk without snapshots or contact series.
    for d in inputs.walks[0].drmsi.iter_mut().step_by(5) {
        *d = f64::NAN;
    }
    inputs.walks[1].head_z.iter_mut().for_each(|z| *z = f64::NAN);
    inputs.walks[2].contact_left.clear();
    inputs.walks[2].snapshots.clear();
    inputs.sweep = Some(report::SweepCurve {
        var: "waist_height".into(),
        values: vec![0.8],
        drmsi: vec![1.0],
        optimum: None,
    });
    inputs.postures[0].contacts.clear();
    inputs.history.truncate(1);
    let files = report::write_report(&dir, &inputs).unwrap();
    assert!(files.iter().any(|p| p.ends_with("postures.png")));
    // All-NaN DRMSI: the figure is still drawn (empty), no panic.
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs
        .walks
        .iter_mut()
        .for_each(|w| w.drmsi.iter_mut().for_each(|d| *d = f64::NAN));
    inputs.rises.clear();
    report::write_report(&tmp("nan"), &inputs).unwrap();
    // Wrong q length in a snapshot: a typed error.
    let mut inputs = support::inputs(&f.pb, &f.opt);
    inputs.walks[3].snapshots[0].1.pop();
    let e = report::write_report(&tmp("badq"), &inputs).unwrap_err();
    assert!(e.to_string().contains("snapshots"), "{e}");
}

#[test]
fn every_png_has_an_svg_twin_that_parses_as_xml() {
    let f = fixture();
    let dir = tmp("svg");
    let inputs = support::inputs(&f.pb, &f.opt);
    report::write_report(&dir, &inputs).unwrap();
    let names: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let stems = |ext: &str| -> BTreeSet<String> {
        names
            .iter()
            .filter_map(|n| n.strip_suffix(ext).map(String::from))
            .collect()
    };
    assert_eq!(stems(".png"), stems(".svg"), "PNG and SVG sets differ: {names:?}");
    assert!(stems(".svg").len() >= 8, "{names:?}");
    for s in stems(".svg") {
        let path = dir.join(format!("{s}.svg"));
        let text = std::fs::read_to_string(&path).unwrap();
        let mut r = quick_xml::Reader::from_str(&text);
        let (mut depth, mut elements, mut texts, mut root) = (0i32, 0usize, 0usize, None);
        loop {
            match r.read_event() {
                Ok(quick_xml::events::Event::Start(e)) => {
                    root.get_or_insert_with(|| String::from_utf8_lossy(e.name().as_ref()).into_owned());
                    depth += 1;
                    elements += 1;
                }
                Ok(quick_xml::events::Event::Empty(_)) => elements += 1,
                Ok(quick_xml::events::Event::End(_)) => depth -= 1,
                Ok(quick_xml::events::Event::Text(_)) => texts += 1,
                Ok(quick_xml::events::Event::Eof) => break,
                Ok(_) => {}
                Err(e) => panic!("{s}.svg is not XML at {}: {e}", r.buffer_position()),
            }
        }
        assert_eq!(depth, 0, "{s}.svg: unclosed elements");
        assert_eq!(root.as_deref(), Some("svg"), "{s}.svg root");
        // Same drawing code as the PNG: many elements and the title text.
        assert!(
            elements > 50 && texts > 5,
            "{s}.svg: {elements} elements, {texts} texts"
        );
    }
}

#[test]
fn the_rise_bars_draw_the_noise_when_given() {
    let f = fixture();
    let dir = tmp("noise");
    let mut inputs = support::inputs(&f.pb, &f.opt);
    let plain = dir.join("plain.png");
    report::rises::render_rises(&plain, &inputs.rises).unwrap();
    for w in &mut inputs.rises {
        w.drmsi_noise = Some(0.05 * w.mean_drmsi().unwrap());
    }
    let noisy = dir.join("noisy.png");
    let layout = report::rises::render_rises(&noisy, &inputs.rises).unwrap();
    assert_eq!(layout.panels.len(), inputs.rises.len(), "one time panel per rise");
    // Error bars: more black pixels right of the time panels, and the label says ± noise.
    let black = |p: &Path| {
        let img = read_png(p);
        let x0 = (img.0 * 62 / 100) as i32;
        (0..img.1 as i32)
            .flat_map(|y| (x0..img.0 as i32).map(move |x| (x, y)))
            .filter(|&(x, y)| px(&img, x, y).is_some_and(|c| c.iter().all(|v| *v < 40)))
            .count()
    };
    let (a, b) = (black(&plain), black(&noisy));
    assert!(b > a + 100, "black pixels without noise {a}, with {b}");
    let svg = std::fs::read_to_string(dir.join("noisy.svg")).unwrap();
    assert!(svg.contains("±"), "noise value not labelled");
}
