//! Reading a URDF tolerantly: only what the reduction uses is handed to urdf-rs, and every parse error names the
//! line and the element.
//!
//! The import reads `<robot>`'s `<link>` (their `<inertial>` and `<collision>`) and `<joint>` elements. Everything
//! else — `<visual>` (with its `<material>` and `<texture>`), top-level `<material>`, `<gazebo>`, `<transmission>`,
//! `<ros2_control>`, vendor extensions — is blanked before urdf-rs parses the text (each skipped element replaced by
//! as many newlines as it spans, so line numbers stay those of the file). A malformed element we do not use (such
//! as example-robot-data's iCub `<texture/>` without a `filename`) therefore no longer fails the import.
//!
//! Errors: an XML syntax error gives the line of the offending markup (quick-xml's position); a `<link>` or
//! `<joint>` that urdf-rs cannot read is found by parsing each one alone, and the message names its line, the
//! element and its name, with urdf-rs's reason.

use crate::error::{Error, Result};
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// The elements of `<robot>` the import reads.
const ROBOT_CHILDREN: [&[u8]; 2] = [b"link", b"joint"];
/// The elements of `<link>` the import reads.
const LINK_CHILDREN: [&[u8]; 2] = [b"inertial", b"collision"];

/// One kept `<link>` or `<joint>`: where it is in the file.
struct Element {
    tag: String,
    name: String,
    line: usize,
    range: std::ops::Range<usize>,
}

/// The URDF parse error (exit 2) at `line`, naming `what` (e.g. `<joint name="knee">`).
fn parse_err(file: &str, line: usize, what: &str, msg: impl std::fmt::Display) -> Error {
    Error::Parse {
        file: file.to_string(),
        field: format!("urdf (line {line}, {what})"),
        message: msg.to_string(),
    }
}

/// 1-based line of byte `pos` in `text`.
fn line_of(text: &str, pos: usize) -> usize {
    text.as_bytes()[..pos.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The `name` attribute of a start tag, or "" without one.
fn name_attr(e: &BytesStart) -> String {
    e.try_get_attribute("name")
        .ok()
        .flatten()
        .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
        .unwrap_or_default()
}

/// Parses URDF text into urdf-rs's robot, reading only the elements the import uses (see the module docs).
pub(crate) fn read_robot(file: &str, text: &str) -> Result<urdf_rs::Robot> {
    let (kept, elements) = filter(file, text)?;
    match urdf_rs::read_from_string(&kept) {
        Ok(robot) => Ok(robot),
        Err(whole) => Err(locate(file, &kept, &elements)
            .unwrap_or_else(|| parse_err(file, 1, "<robot>", format!("not a readable URDF: {whole}")))),
    }
}

/// An element being read: its tag, where it starts, whether the import reads it, its `name` attribute.
struct Open {
    tag: Vec<u8>,
    start: usize,
    keep: bool,
    name: String,
}

/// The elements read so far: the open ones, the byte ranges to blank, the kept `<link>`/`<joint>` elements.
#[derive(Default)]
struct Scan {
    stack: Vec<Open>,
    blank: Vec<std::ops::Range<usize>>,
    elements: Vec<Element>,
    /// Root elements seen.
    roots: usize,
}

impl Scan {
    /// Opens an element `e` starting at byte `start`; the root must be the one `<robot>`.
    fn open(&mut self, file: &str, text: &str, e: &BytesStart, start: usize) -> Result<Open> {
        let tag = e.name().as_ref().to_vec();
        let keep = match self.stack.len() {
            0 => {
                self.roots += 1;
                if tag != b"robot" || self.roots > 1 {
                    let what = format!("<{}>", String::from_utf8_lossy(&tag));
                    return Err(parse_err(
                        file,
                        line_of(text, start),
                        &what,
                        "not a readable URDF: the root element must be the one <robot>",
                    ));
                }
                true
            }
            1 => ROBOT_CHILDREN.contains(&tag.as_slice()),
            2 if self.stack[1].tag == b"link" => LINK_CHILDREN.contains(&tag.as_slice()),
            _ => true,
        };
        Ok(Open {
            tag,
            start,
            keep,
            name: name_attr(e),
        })
    }

    /// Element `o` ends at byte `end`: blanked if not read (inside a read parent), recorded if a kept `<link>` or
    /// `<joint>`.
    fn close(&mut self, text: &str, o: Open, end: usize) {
        if !self.stack.iter().all(|s| s.keep) {
            return;
        }
        if !o.keep {
            self.blank.push(o.start..end);
        } else if self.stack.len() == 1 {
            self.elements.push(Element {
                tag: String::from_utf8_lossy(&o.tag).into_owned(),
                name: o.name,
                line: line_of(text, o.start),
                range: o.start..end,
            });
        }
    }
}

/// The text with every element the import does not read blanked (same length, newlines kept, so byte offsets
/// and lines stay the file's), and the kept `<link>`/`<joint>` elements.
fn filter(file: &str, text: &str) -> Result<(String, Vec<Element>)> {
    let mut reader = Reader::from_str(text);
    let mut scan = Scan::default();
    loop {
        let start = reader.buffer_position() as usize;
        let ev = reader.read_event().map_err(|e| {
            let pos = reader.error_position() as usize;
            parse_err(
                file,
                line_of(text, pos),
                "XML",
                format!("not a readable URDF (not well-formed XML): {e}"),
            )
        })?;
        let end = reader.buffer_position() as usize;
        match ev {
            Event::Start(e) => {
                let o = scan.open(file, text, &e, start)?;
                scan.stack.push(o);
            }
            Event::Empty(e) => {
                let o = scan.open(file, text, &e, start)?;
                scan.close(text, o, end);
            }
            Event::End(_) => {
                let o = scan.stack.pop().expect("quick-xml checks that end tags match");
                scan.close(text, o, end);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if scan.roots == 0 {
        return Err(parse_err(file, 1, "<robot>", "not a readable URDF: no <robot> element"));
    }
    let mut bytes = text.as_bytes().to_vec();
    for r in &scan.blank {
        for b in &mut bytes[r.clone()] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    }
    let kept = String::from_utf8(bytes).expect("whole elements replaced by ASCII spaces");
    Ok((kept, scan.elements))
}

/// The first kept element urdf-rs cannot read on its own, as an error naming its line, tag and name.
fn locate(file: &str, kept: &str, elements: &[Element]) -> Option<Error> {
    elements.iter().find_map(|el| {
        let alone = format!("<robot name=\"probe\">{}</robot>", &kept[el.range.clone()]);
        urdf_rs::read_from_string(&alone).err().map(|e| {
            let what = format!("<{} name=\"{}\">", el.tag, el.name);
            parse_err(file, el.line, &what, format!("not a readable URDF element: {e}"))
        })
    })
}
