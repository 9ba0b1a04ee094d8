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

/// The 1-based line of the element `<tag … name="name"` in `text` (the first line holding both), for messages.
fn line_of(text: &str, tag: &str, name: &str) -> usize {
    let (open, q2, q1) = (format!("<{tag}"), format!("\"{name}\""), format!("'{name}'"));
    let mut pending = false;
    for (k, l) in text.lines().enumerate() {
        pending |= l.contains(&open);
        if pending && (l.contains(&q2) || l.contains(&q1)) {
            return k + 1;
        }
        pending &= !l.contains('>');
    }
    0
}

/// Checks the URDF's numbers before they are reduced (exit 2 naming the element, its attribute and its line):
/// every origin, axis and inertia finite, joint limits finite with lower ≤ upper, masses ≥ 0, and each link's
/// inertia tensor positive semi-definite (a non-physical tensor, such as ixy = 100 with unit diagonal, would
/// otherwise reach the reduction as a negative I_yy).
pub fn check_values(file: &str, text: &str, robot: &urdf_rs::Robot) -> Result<()> {
    let bad = |tag: &str, name: &str, what: String| {
        Error::invalid(
            file,
            format!("urdf <{tag} name=\"{name}\"> (line {})", line_of(text, tag, name)),
            what,
        )
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let pose_ok = |p: &urdf_rs::Pose| finite(&p.xyz.0) && finite(&p.rpy.0);
    for j in &robot.joints {
        let n = j.name.as_str();
        if !pose_ok(&j.origin) {
            return Err(bad(
                "joint",
                n,
                format!(
                    "<origin> must be finite (xyz {:?}, rpy {:?})",
                    j.origin.xyz.0, j.origin.rpy.0
                ),
            ));
        }
        let moves = !matches!(
            j.joint_type,
            urdf_rs::JointType::Fixed | urdf_rs::JointType::Floating | urdf_rs::JointType::Planar
        );
        if !finite(&j.axis.xyz.0) || (moves && j.axis.xyz.0.iter().all(|x| *x == 0.0)) {
            return Err(bad(
                "joint",
                n,
                format!("<axis xyz> must be finite and non-zero (got {:?})", j.axis.xyz.0),
            ));
        }
        let l = &j.limit;
        if !finite(&[l.lower, l.upper, l.effort, l.velocity]) || l.lower > l.upper {
            return Err(bad(
                "joint",
                n,
                format!(
                    "<limit> needs finite lower ≤ upper, effort and velocity (got lower {}, upper {}, effort {}, velocity {})",
                    l.lower, l.upper, l.effort, l.velocity
                ),
            ));
        }
    }
    for link in &robot.links {
        let (n, inr) = (link.name.as_str(), &link.inertial);
        let i = &inr.inertia;
        let t = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if !(pose_ok(&inr.origin) && finite(&t) && inr.mass.value.is_finite() && inr.mass.value >= 0.0) {
            return Err(bad(
                "link",
                n,
                format!(
                    "<inertial> needs a finite <origin>, a mass ≥ 0 and a finite <inertia> (mass {}, inertia {t:?})",
                    inr.mass.value
                ),
            ));
        }
        let m = nalgebra::Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
        let scale = t.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let lowest = m.symmetric_eigenvalues().min();
        // Relative to the tensor's size, but never tighter than the point-mass round-off the import accepts
        // (entries of 1e-20 kg·m² from a CAD export are a point mass, not a non-physical tensor).
        if lowest < -(1e-9 * scale).max(1e-12) {
            return Err(bad(
                "link",
                n,
                format!(
                    "<inertia> is not positive semi-definite (smallest eigenvalue {lowest:.3e} kg·m²; ixx {}, ixy {}, \
                     ixz {}, iyy {}, iyz {}, izz {})",
                    i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz
                ),
            ));
        }
        for c in &link.collision {
            if !pose_ok(&c.origin) {
                return Err(bad("link", n, "<collision><origin> must be finite".into()));
            }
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
