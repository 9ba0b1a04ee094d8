//! `report.html`: every figure, the summary tables, the problem file echoed and links to the data files. The
//! report is the folder holding `report.html` (inline CSS, relative links to the figures and data files beside
//! it, no scripts, no network resources); with `embed_images` the figures are data URIs instead, and the page
//! alone carries every figure (the data files stay links).

use super::{ReportInputs, Table};
use std::fmt::Write;
use std::path::Path;

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A relative link target: percent-encodes what a file name may hold that a URL may not.
fn href(name: &str) -> String {
    let mut o = String::new();
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-_./".contains(&b) {
            o.push(b as char);
        } else {
            let _ = write!(o, "%{b:02X}");
        }
    }
    o
}

/// Base64 (standard alphabet, padded) for data URIs.
fn base64(b: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(b.len().div_ceil(3) * 4);
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                o.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                o.push('=');
            }
        }
    }
    o
}

/// A summary table as HTML: caption, header row, body, notes below; wrapped so that a wide table scrolls
/// inside its box instead of widening the page.
fn table_html(t: &Table) -> String {
    let mut h = String::new();
    for l in &t.intro {
        let _ = writeln!(h, "<p class=\"intro\">{}</p>", escape(l));
    }
    let _ = write!(
        h,
        "<div class=\"scroll\"><table><caption>{}</caption>",
        escape(&t.title)
    );
    if !t.header.is_empty() {
        h.push_str("<thead><tr>");
        for c in &t.header {
            let _ = write!(h, "<th scope=\"col\">{}</th>", escape(c));
        }
        h.push_str("</tr></thead>");
    }
    h.push_str("<tbody>\n");
    for r in &t.rows {
        h.push_str("<tr>");
        for (k, c) in r.iter().enumerate() {
            let tag = if k == 0 { "th scope=\"row\"" } else { "td" };
            let _ = write!(h, "<{tag}>{}</{}>", escape(c), &tag[..2]);
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table></div>\n");
    for l in &t.notes {
        let _ = writeln!(h, "<p class=\"note\">{}</p>", escape(l));
    }
    h
}

/// Descriptive alt text of a figure: its caption's first sentence (a full stop before a capital letter, not the
/// one of "cf." or "Fig."), without parenthetical asides.
fn alt_text(caption: &str) -> String {
    let b = caption.as_bytes();
    let end = (0..b.len().saturating_sub(2))
        .find(|&i| {
            // `i` is a char boundary once b[i] is the ASCII full stop.
            b[i] == b'.' && b[i + 1] == b' ' && b[i + 2].is_ascii_uppercase() && {
                let before = caption[..i].rsplit(|c: char| !c.is_alphanumeric()).next().unwrap_or("");
                !["cf", "Fig", "e.g", "i.e"].contains(&before)
            }
        })
        .unwrap_or(caption.len());
    let mut out = String::new();
    let mut depth = 0;
    for c in caption[..end].chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            c if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .trim_end_matches(['.', ',', ';', ' '])
        .replace(" ,", ",")
        .replace(" ;", ";")
        .replace(" :", ":")
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1260px;margin:1em auto;padding:0 1em;color:#222}\
figure{margin:1.5em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{color:#444;margin-top:.3em}\
pre{background:#f6f6f6;border:1px solid #ddd;padding:.6em;overflow-x:auto;font-size:13px}\
.scroll{overflow-x:auto;max-width:100%}table{border-collapse:collapse;font-size:14px;margin:.4em 0}\
caption{text-align:left;font-weight:bold;padding:.3em 0}th,td{border:1px solid #ccc;padding:.2em .5em}\
td{text-align:right;font-variant-numeric:tabular-nums}thead th{background:#f0f0f0}tbody th{text-align:left;\
font-weight:normal;white-space:nowrap}p.intro,p.note{margin:.2em 0;font-size:14px;overflow-wrap:anywhere}\
code{overflow-wrap:anywhere}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
nav a{margin-right:1em}\
.viewer-row{display:flex;flex-wrap:wrap;gap:4px}.viewer-stick{flex:1 1 300px;max-width:100%;height:auto;\
aspect-ratio:1;border:1px solid #ddd}.viewer-plot{display:block;width:100%;max-width:900px;height:auto}\
.viewer-controls{font-size:14px}#viewer-slider{width:min(100%,600px)}";

/// Builds the page. `figures` are (file name, caption) of the files rendered alongside; `dir` is the report folder
/// (data files are linked only if they exist there).
/// `stage` holds the rendered figures (read for data URIs when `inputs.embed_images`).
pub fn page(inputs: &ReportInputs, figures: &[(String, String)], dir: &Path, stage: &Path) -> String {
    let pb = &inputs.problem;
    let mut h = String::new();
    let name = escape(pb.name);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>posture-opt report: {name}</title>\
         <style>{STYLE}</style></head><body>\n<h1>posture-opt report: {name}</h1>\n<p>{}</p>\n<p>Problem file: \
         <code>{}</code>{}</p>\n",
        escape(pb.description),
        escape(pb.file),
        if pb.overrides.is_empty() {
            String::new()
        } else {
            format!(", overrides: <code>{}</code>", escape(&pb.overrides.join(" ")))
        }
    );
    h.push_str(
        "<nav><a href=\"#tables\">Tables</a><a href=\"#figures\">Figures</a><a href=\"#viewer-h2\">Walk viewer</a>\
         <a href=\"#data\">Data files</a><a href=\"#problem\">Problem file</a></nav>\n",
    );
    h.push_str("<h2 id=\"tables\">Summary</h2>\n");
    if inputs.tables.is_empty() {
        h.push_str("<p>No tables.</p>\n");
    }
    for t in &inputs.tables {
        h.push_str(&table_html(t));
    }
    for n in &inputs.notes {
        let _ = writeln!(h, "<p>{}</p>", escape(n));
    }
    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    for (file, caption) in figures
        .iter()
        .filter(|(f, _)| f.ends_with(".png") || f.ends_with(".gif"))
    {
        let src = match (inputs.embed_images, std::fs::read(stage.join(file))) {
            (true, Ok(bytes)) => {
                let mime = if file.ends_with(".gif") {
                    "image/gif"
                } else {
                    "image/png"
                };
                format!("data:{mime};base64,{}", base64(&bytes))
            }
            _ => href(file),
        };
        let svg = super::draw::svg_path(Path::new(file)).display().to_string();
        let svg_link = if file.ends_with(".png") && stage.join(&svg).is_file() {
            format!(" (<a href=\"{}\">SVG</a>)", href(&svg))
        } else {
            String::new()
        };
        let _ = writeln!(
            h,
            "<figure><a href=\"{src}\"><img src=\"{src}\" alt=\"{}\"></a><figcaption><b>{}</b>{svg_link}: {}\
             </figcaption></figure>",
            escape(&alt_text(caption)),
            escape(file),
            escape(caption)
        );
    }
    h.push_str(&super::viewer::section(inputs));
    h.push_str("<h2 id=\"data\">Data files</h2>\n<ul>\n");
    let mut any = false;
    for f in &inputs.data_files {
        // Only relative names of files that exist in the folder: a link must not dangle or leave the folder.
        let rel = Path::new(f);
        let inside = rel.is_relative() && !rel.components().any(|c| matches!(c, std::path::Component::ParentDir));
        if inside && dir.join(rel).is_file() {
            let _ = writeln!(h, "<li><a href=\"{}\">{}</a></li>", href(f), escape(f));
            any = true;
        }
    }
    if !any {
        h.push_str("<li>none</li>\n");
    }
    h.push_str("</ul>\n<h2 id=\"problem\">Problem file as run</h2>\n");
    let json = serde_json::to_string_pretty(&inputs.problem_json).unwrap_or_else(|e| format!("(not printable: {e})"));
    let _ = writeln!(h, "<pre>{}</pre>", escape(&json));
    let what = if inputs.embed_images {
        "the figures are embedded in this page; the data files are links to files in its folder"
    } else {
        "this page is one file of a folder: the figures and data files are the files beside it, keep them together"
    };
    let _ = writeln!(
        h,
        "<p><small>Written by posture-opt; {what}; one script of its own (the walk viewer), no network \
         resources.</small></p>\n</body></html>"
    );
    h
}
