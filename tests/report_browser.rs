//! `report.html` in a real browser: headless Chromium opens the report `solve` writes and a probe script (added to
//! a copy of the page, next to it) records what the browser did: errors, each image's natural size, each table's
//! rendered size, the page width at a 390 px viewport. A full-page screenshot is kept under
//! `target/report-browser/` as the test's artifact. Without Chromium the test fails in CI (`CI=true`) and is
//! skipped with a message elsewhere.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Chromium binaries tried, in order (Debian's `chromium-headless-shell` and `chromium` packages).
const BROWSERS: [&str; 2] = ["chromium-headless-shell", "chromium"];

fn browser() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    BROWSERS
        .iter()
        .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
        .find(|p| p.is_file())
}

/// Runs Chromium headless on `url` with `extra` arguments; returns (stdout, stderr).
fn chromium(bin: &Path, profile: &Path, size: (u32, u32), extra: &[String], url: &str) -> (String, String) {
    let out = Command::new(bin)
        .args([
            "--no-sandbox",
            "--headless",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--virtual-time-budget=15000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={},{}", size.0, size.1))
        .args(extra)
        .arg(url)
        .output()
        .expect("run chromium");
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Records errors from the first moment, and after `load` writes the measurements into `<pre id="probe">`.
const PROBE: &str = r#"<script>
window.__errors = [];
window.addEventListener('error', function (e) {
  var t = e.target;
  window.__errors.push(e.message || ('failed to load ' + (t && (t.src || t.href))));
}, true);
var __ce = console.error;
console.error = function () { window.__errors.push([].join.call(arguments, ' ')); __ce.apply(console, arguments); };
window.addEventListener('load', function () {
  var r = {
    errors: window.__errors,
    viewport: window.innerWidth,
    scroll_width: document.documentElement.scrollWidth,
    height: document.documentElement.scrollHeight,
    images: [].map.call(document.images, function (i) {
      return {src: i.getAttribute('src'), alt: i.alt, complete: i.complete, w: i.naturalWidth, h: i.naturalHeight,
              shown: i.getBoundingClientRect().width};
    }),
    tables: [].map.call(document.querySelectorAll('table'), function (t) {
      var b = t.getBoundingClientRect();
      return {caption: t.caption ? t.caption.textContent : '', rows: t.rows.length, w: b.width, h: b.height,
              cells: t.querySelectorAll('td').length};
    }),
    pre: document.querySelectorAll('pre').length,
    viewer: (function () {
      var g = function (id) { var e = document.getElementById(id); return e ? e.textContent : null; };
      return {t: g('viewer-t'), frame: g('viewer-frame'), nominal: g('viewer-drmsi-nominal'),
              optimal: g('viewer-drmsi-optimal'), slider: (document.getElementById('viewer-slider') || {}).value,
              cursor: !!document.getElementById('viewer-plot-drmsi-cursor'),
              segments: document.querySelectorAll('#viewer-stick-0 line').length,
              ellipses: document.querySelectorAll('#viewer-stick-1 ellipse').length};
    })()
  };
  var p = document.createElement('pre');
  p.id = 'probe';
  p.textContent = JSON.stringify(r);
  document.body.appendChild(p);
});
</script>"#;

/// Width and height from a PNG's IHDR or a GIF's logical screen descriptor.
fn image_size(p: &Path) -> (u64, u64) {
    let b = std::fs::read(p).unwrap();
    if b.starts_with(b"\x89PNG") {
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]) as u64;
        (be(16), be(20))
    } else {
        assert!(b.starts_with(b"GIF8"), "{}: neither PNG nor GIF", p.display());
        let le = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]) as u64;
        (le(6), le(8))
    }
}

fn probe(dom: &str) -> serde_json::Value {
    let start = dom
        .find("<pre id=\"probe\">")
        .expect("probe output in the DOM (did the load event fire?)")
        + 16;
    let end = start + dom[start..].find("</pre>").unwrap();
    let json = dom[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("probe JSON: {e}: {json}"))
}

#[test]
fn report_html_renders_in_headless_chromium() {
    let Some(bin) = browser() else {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true but no Chromium found (tried {BROWSERS:?} on PATH); .ci/run installs it");
        }
        eprintln!("SKIPPED report_html_renders_in_headless_chromium: no Chromium ({BROWSERS:?}) on PATH");
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let work = std::env::temp_dir().join(format!("posture-opt-browser-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    let out = work.join("report");
    let solve = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .current_dir(root)
        .args(["solve", "problems/ladder.json", "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(solve.status.success(), "{}", String::from_utf8_lossy(&solve.stderr));
    // The probe goes into a copy beside the report, so that every relative link resolves as in the report.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let checked = html.replacen("<head>", &format!("<head>{PROBE}"), 1);
    assert_ne!(checked, html, "report.html has no <head>");
    let page = out.join("probe.html");
    std::fs::write(&page, checked).unwrap();
    let url = format!("file://{}", page.display());

    let (dom, log) = chromium(
        &bin,
        &work.join("profile-390"),
        (390, 844),
        &["--dump-dom".into()],
        &url,
    );
    let r = probe(&dom);
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console output: {console:#?}");
    assert_eq!(r["errors"], serde_json::json!([]), "errors in the page");
    assert_eq!(r["viewport"], 390);
    assert!(
        r["scroll_width"].as_u64().unwrap() <= 390,
        "horizontal overflow at 390 px: the page is {} px wide",
        r["scroll_width"]
    );
    // Every image loaded at the size of the file it names, shown within the viewport, with descriptive alt text.
    let images = r["images"].as_array().unwrap();
    let figures = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            let n = n.to_string_lossy();
            n.ends_with(".png") || n.ends_with(".gif")
        })
        .count();
    assert_eq!(images.len(), figures, "one <img> per PNG/GIF in the folder");
    for i in images {
        let src = i["src"].as_str().unwrap();
        let (w, h) = image_size(&out.join(src));
        assert_eq!(i["complete"], true, "{src} not loaded");
        assert_eq!(
            (i["w"].as_u64().unwrap(), i["h"].as_u64().unwrap()),
            (w, h),
            "{src}: natural size"
        );
        let shown = i["shown"].as_f64().unwrap();
        assert!(shown > 100.0 && shown <= 390.0, "{src} shown {shown} px wide");
        let alt = i["alt"].as_str().unwrap();
        assert!(
            alt.split_whitespace().count() >= 5 && !alt.contains(src),
            "{src}: alt text {alt:?}"
        );
    }
    // Real tables, each once, each rendered with cells.
    let tables = r["tables"].as_array().unwrap();
    assert_eq!(tables.len(), 2, "posture and walk tables: {tables:#?}");
    let captions: Vec<&str> = tables.iter().map(|t| t["caption"].as_str().unwrap()).collect();
    assert_ne!(captions[0], captions[1]);
    for t in tables {
        assert!(t["rows"].as_u64().unwrap() >= 4, "{t}");
        assert!(t["cells"].as_u64().unwrap() >= 9, "{t}");
        assert!(
            t["w"].as_f64().unwrap() > 50.0 && t["h"].as_f64().unwrap() > 50.0,
            "not rendered: {t}"
        );
    }
    assert_eq!(r["pre"], 1, "only the problem file is preformatted");

    check_viewer(&bin, &work, &out, &url);

    // The artifact: the whole page at a desktop width.
    let (dom, _) = chromium(
        &bin,
        &work.join("profile-1280"),
        (1280, 900),
        &["--dump-dom".into()],
        &url,
    );
    let height = probe(&dom)["height"].as_u64().unwrap().clamp(900, 30000) as u32;
    let shots = root.join("target").join("report-browser");
    std::fs::create_dir_all(&shots).unwrap();
    let shot = shots.join("report.png");
    let _ = std::fs::remove_file(&shot);
    chromium(
        &bin,
        &work.join("profile-shot"),
        (1280, height),
        &[format!("--screenshot={}", shot.display())],
        &url,
    );
    assert_eq!(image_size(&shot), (1280, height as u64), "screenshot of the full page");
    let _ = std::fs::remove_dir_all(&work);
}

/// The DRMSI at time `t` (s) in a walk CSV of the report folder.
fn csv_drmsi(path: &Path, t: f64) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = head.iter().position(|c| *c == "drmsi").unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap_or(f64::NAN)).collect())
        .collect();
    let row = rows
        .iter()
        .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
        .unwrap();
    row[col]
}

/// The walk viewer: the page opened at `#t=0.5` and `#t=3.0` (the hash sets the slider and fires its `input`
/// event, the path a drag takes) shows another frame, its time, and each walk's DRMSI at that instant, which is
/// the walk CSV's at that time (within the 9 significant digits the CSV's q carries); screenshots kept.
fn check_viewer(bin: &Path, work: &Path, out: &Path, url: &str) {
    let shots = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("report-browser");
    std::fs::create_dir_all(&shots).unwrap();
    let mut seen = Vec::new();
    for t in [0.5, 3.0] {
        let at = format!("{url}#t={t}");
        let (dom, _) = chromium(
            bin,
            &work.join("profile-viewer"),
            (390, 844),
            &["--dump-dom".into()],
            &at,
        );
        let r = probe(&dom);
        assert_eq!(r["errors"], serde_json::json!([]), "errors in the page at {at}");
        let v = &r["viewer"];
        let shown: f64 = v["t"].as_str().unwrap().parse().unwrap();
        assert!((shown - t).abs() <= 0.031, "#t={t} shows t = {shown}");
        assert!(v["cursor"].as_bool().unwrap(), "no cursor on DRMSI(t) at {t}");
        assert!(
            v["segments"].as_u64().unwrap() >= 10 && v["ellipses"].as_u64().unwrap() >= 3,
            "{v}"
        );
        let gain = "kp_20_290_1000";
        for posture in ["nominal", "optimal"] {
            let read: f64 = v[posture].as_str().unwrap().replace(',', "").parse().unwrap();
            let csv = csv_drmsi(&out.join(format!("timeseries_{posture}_{gain}.csv")), shown);
            assert!(
                ((read - csv) / csv).abs() < 1e-2,
                "{posture} at {shown} s: viewer {read}, CSV {csv}"
            );
        }
        seen.push((v["frame"].clone(), v["slider"].clone(), v["optimal"].clone()));
        // The artifact: the viewer alone (a copy of the page without the tables and figures above it).
        let page = std::fs::read_to_string(out.join("probe.html")).unwrap();
        let (a, b) = (
            page.find("<h2 id=\"tables\">").unwrap(),
            page.find("<h2 id=\"viewer-h2\">").unwrap(),
        );
        let alone = out.join("viewer_alone.html");
        std::fs::write(&alone, format!("{}{}", &page[..a], &page[b..])).unwrap();
        let shot = shots.join(format!("viewer_t{t}.png"));
        let at_alone = format!("file://{}#t={t}", alone.display());
        chromium(
            bin,
            &work.join("profile-viewer-shot"),
            (1000, 1400),
            &[format!("--screenshot={}", shot.display())],
            &at_alone,
        );
        assert_eq!(image_size(&shot), (1000, 1400));
    }
    assert_ne!(seen[0].0, seen[1].0, "the frame did not change: {seen:?}");
    assert_ne!(seen[0].1, seen[1].1, "the slider did not move: {seen:?}");
    assert_ne!(seen[0].2, seen[1].2, "the DRMSI readout did not change: {seen:?}");
}
