//! Bounds checked on the URDF text before it is parsed into a tree: the number of `<link>` and `<joint>` elements
//! and the element nesting depth, so a hostile file (a chain of 10⁵ links, deeply nested elements) is refused in
//! one linear pass, before any allocation proportional to it or any recursion as deep as it.

use crate::error::{Error, Result};

/// Most `<link>` elements of a URDF.
pub const MAX_LINKS: usize = 4096;
/// Most `<joint>` elements of a URDF.
pub const MAX_JOINTS: usize = 4096;
/// Deepest element nesting of a URDF (a URDF nests about 5 deep).
pub const MAX_DEPTH: usize = 64;

/// Counts the elements named `link` and `joint` and tracks the nesting depth in one pass over the XML text
/// (comments, CDATA, processing instructions and declarations are skipped; quoted attribute values may hold `>`).
/// Exit 2 naming the limit when one is exceeded.
pub fn check_counts(file: &str, text: &str) -> Result<()> {
    let b = text.as_bytes();
    let (mut links, mut joints, mut depth) = (0usize, 0usize, 0usize);
    let mut i = 0;
    let over = |what: &str, n: usize, max: usize| {
        Error::invalid(
            file,
            "urdf",
            format!("has more than {max} {what} (at least {n}); a URDF may have at most {max}"),
        )
    };
    while let Some(k) = b[i..].iter().position(|&c| c == b'<') {
        i += k + 1;
        let rest = &b[i..];
        let skip_to = |end: &[u8]| rest.windows(end.len()).position(|w| w == end).map(|p| p + end.len());
        if rest.starts_with(b"!--") {
            i += skip_to(b"-->").unwrap_or(rest.len());
            continue;
        }
        if rest.starts_with(b"![CDATA[") {
            i += skip_to(b"]]>").unwrap_or(rest.len());
            continue;
        }
        if rest.starts_with(b"?") || rest.starts_with(b"!") {
            i += skip_to(b">").unwrap_or(rest.len());
            continue;
        }
        if rest.starts_with(b"/") {
            depth = depth.saturating_sub(1);
            i += skip_to(b">").unwrap_or(rest.len());
            continue;
        }
        // A start tag: its name, then to its `>` outside quotes.
        let name_len = rest
            .iter()
            .position(|c| c.is_ascii_whitespace() || *c == b'>' || *c == b'/')
            .unwrap_or(rest.len());
        match &rest[..name_len] {
            b"link" => links += 1,
            b"joint" => joints += 1,
            _ => {}
        }
        let mut quote = None;
        let mut end = rest.len();
        for (p, &c) in rest.iter().enumerate() {
            match (quote, c) {
                (None, b'"' | b'\'') => quote = Some(c),
                (Some(q), _) if c == q => quote = None,
                (None, b'>') => {
                    end = p;
                    break;
                }
                _ => {}
            }
        }
        if end == 0 || rest[end - 1] != b'/' {
            depth += 1;
        }
        i += end.min(rest.len());
        if links > MAX_LINKS {
            return Err(over("links", links, MAX_LINKS));
        }
        if joints > MAX_JOINTS {
            return Err(over("joints", joints, MAX_JOINTS));
        }
        if depth > MAX_DEPTH {
            return Err(over("nested elements", depth, MAX_DEPTH));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_links_and_joints_and_skips_comments() {
        let ok = "<?xml version='1.0'?><!-- <link> --><robot name='r'><link name='a'/><link name='b'>\
                  <inertial><mass value='1'/></inertial></link><joint name='j' type='fixed'>\
                  <parent link='a'/><child link='b'/></joint></robot>";
        assert!(check_counts("f", ok).is_ok());
        let many = format!("<robot>{}</robot>", "<link name=\"x>y\"/>".repeat(MAX_LINKS + 1));
        let e = check_counts("f", &many).unwrap_err().to_string();
        assert!(e.contains("more than 4096 links"), "{e}");
        let deep = format!("<robot>{}", "<a>".repeat(MAX_DEPTH + 1));
        let e = check_counts("f", &deep).unwrap_err().to_string();
        assert!(e.contains("more than 64 nested elements"), "{e}");
    }
}
