//! `report.html`: every figure, the summary tables, the problem file echoed and links to the data files. Self
//! contained: inline CSS, relative links only, no scripts, no network resources; opens from disk.

use super::ReportInputs;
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

const STYLE: &str = "body{font-family:sans-serif;max-width:1260px;margin:1em auto;padding:0 1em;color:#222}\
figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #ddd}figcaption{color:#444;margin-top:.3em}\
pre{background:#f6f6f6;border:1px solid #ddd;padding:.6em;overflow-x:auto;font-size:13px}\
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
nav a{margin-right:1em}";

/// Builds the page. `figures` are (file name, caption) of the files rendered alongside; `dir` is the report folder
/// (data files are linked only if they exist there).
pub fn page(inputs: &ReportInputs, figures: &[(String, String)], dir: &Path) -> String {
    let pb = inputs.problem;
    let mut h = String::new();
    let name = escape(&pb.spec.name);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>posture-opt report: {name}</title>\
         <style>{STYLE}</style></head><body>\n<h1>posture-opt report: {name}</h1>\n<p>{}</p>\n<p>Problem file: \
         <code>{}</code>{}</p>\n",
        escape(&pb.spec.description),
        escape(&pb.file),
        if pb.overrides.is_empty() {
            String::new()
        } else {
            format!(", overrides: <code>{}</code>", escape(&pb.overrides.join(" ")))
        }
    );
    h.push_str(
        "<nav><a href=\"#tables\">Tables</a><a href=\"#figures\">Figures</a><a href=\"#data\">Data files</a>\
                <a href=\"#problem\">Problem file</a></nav>\n",
    );
    h.push_str("<h2 id=\"tables\">Summary</h2>\n");
    if inputs.tables.is_empty() {
        h.push_str("<p>No tables.</p>\n");
    }
    for (title, table) in &inputs.tables {
        let _ = writeln!(h, "<h3>{}</h3>\n<pre>{}</pre>", escape(title), escape(table));
    }
    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    for (file, caption) in figures
        .iter()
        .filter(|(f, _)| f.ends_with(".png") || f.ends_with(".gif"))
    {
        let _ = writeln!(
            h,
            "<figure><img src=\"{}\" alt=\"{}\"><figcaption><b>{}</b>: {}</figcaption></figure>",
            href(file),
            escape(file),
            escape(file),
            escape(caption)
        );
    }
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
    h.push_str("<p><small>Written by posture-opt; self-contained, no network resources.</small></p>\n</body></html>\n");
    h
}
