//! Which way the robot faces and stands: its forward and up axes in the URDF's root frame, from the feet.
//!
//! URDF's convention (ROS REP 103) is x forward, y left, z up; real files break it (iCub's root x points
//! backward, example-robot-data's `human.urdf` stands along +y). At the reference posture:
//!
//! * **Up** is the axis of the root frame along which two feet stand: for each of ±x, ±y, ±z, the lowest links
//!   along it (within 5 % of the robot's extent) must include two of different legs (neither an ancestor of the
//!   other) at least max(3 cm, 5 % of the extent) apart, with the base link and the link where their two chains
//!   branch at least a quarter of the extent above them. Where the names of the feet's chains tell legs (`leg`,
//!   `foot`, `ankle`, …, and no `arm`, `hand`, …) only those axes count; of the axes left, up is the one with the
//!   base highest above the feet, at least twice as high as along any other. An up other than +z is refused
//!   unless stated (`--up`): gravity along −z is the convention every URDF tool assumes.
//! * **Forward** is the horizontal axis across the line between the feet. Its sign comes from the feet's side
//!   names (`l_…`, `left…`, `L…` on the left foot's chain: left = up × forward) and from the soles (collision
//!   points and marker frames at the foot's bottom: a foot extends further ahead of its ankle, the toes, than
//!   behind it, so the sole's centre lies forward of the ankle), the latter when the offset is at least
//!   max(5 mm, 10 % of the sole length). The two must agree. Without either, forward is +x (the convention) where
//!   +x is horizontal, otherwise an error asks for `--forward`.
//!
//! The model is then the URDF turned so that forward is our +x and up our +z (left = up × forward = +y):
//! `import.forward` and `import.up` record the axes, and the Pinocchio cross-check applies the same rotation.

pub use super::axis::Axis;
use super::feet::Geometry;
use super::names;
use super::tree::Tree;
use super::ImportOptions;
use crate::error::{Error, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Lowest links: within this fraction of the robot's extent of the lowest point.
const FOOT_BAND: f64 = 0.05;
/// Two feet are at least this far apart (and this fraction of the extent), m.
const MIN_FEET_APART: f64 = 0.03;
/// The base stands at least this fraction of the extent above the feet.
const MIN_BASE_HEIGHT: f64 = 0.25;
/// Smallest sole-centre offset from the ankle taken as evidence of forward, m (and fraction of the sole length).
const MIN_TOE_OFFSET: f64 = 0.005;
const MIN_TOE_FRACTION: f64 = 0.1;

/// The robot's forward and up axes in the root frame, the rotation that turns them into our +x and +z, and how
/// they were found.
pub(crate) struct Orientation {
    pub forward: Axis,
    pub up: Axis,
    /// World ← URDF root frame.
    pub rotation: Rotation3<f64>,
    pub report: String,
}

/// Two feet standing along a direction: how high the base is above them, their separation (root frame).
struct Stance {
    base_height: f64,
    feet: [usize; 2],
}

/// Every posed link's points in the root frame: its origin and its collision points.
fn link_points(tree: &Tree, geo: &Geometry) -> Vec<Vec<Vector3<f64>>> {
    (0..tree.robot.links.len())
        .map(|l| match tree.pose[l] {
            Some(p) => std::iter::once(p.translation.vector)
                .chain(geo.points[l].iter().copied())
                .collect(),
            None => Vec::new(),
        })
        .collect()
}

/// The parent link of every link (`None` for the root).
fn parent_links(tree: &Tree) -> Vec<Option<usize>> {
    let mut parent = vec![None; tree.robot.links.len()];
    for j in &tree.robot.joints {
        parent[tree.link_index[j.child.link.as_str()]] = Some(tree.link_index[j.parent.link.as_str()]);
    }
    parent
}

/// The lowest common ancestor link of `a` and `b`.
fn common_ancestor(parent: &[Option<usize>], a: usize, mut b: usize) -> usize {
    while !is_ancestor(parent, b, a) {
        b = parent[b].expect("one root");
    }
    b
}

fn is_ancestor(parent: &[Option<usize>], a: usize, mut b: usize) -> bool {
    loop {
        if a == b {
            return true;
        }
        match parent[b] {
            Some(p) => b = p,
            None => return false,
        }
    }
}

/// Two feet standing along `d` (see the module docs), or `None`.
fn stance(pts: &[Vec<Vector3<f64>>], parent: &[Option<usize>], base: Vector3<f64>, d: Vector3<f64>) -> Option<Stance> {
    let lows: Vec<Option<f64>> = pts
        .iter()
        .map(|p| p.iter().map(|x| x.dot(&d)).reduce(f64::min))
        .collect();
    let low = lows.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    let high = pts
        .iter()
        .flatten()
        .map(|x| x.dot(&d))
        .fold(f64::NEG_INFINITY, f64::max);
    let extent = high - low;
    if extent.is_nan() || extent <= 0.0 {
        return None;
    }
    let cands: Vec<usize> = (0..pts.len())
        .filter(|&l| lows[l].is_some_and(|h| h <= low + FOOT_BAND * extent))
        .collect();
    let a = *cands
        .iter()
        .min_by(|&&x, &&y| lows[x].unwrap().total_cmp(&lows[y].unwrap()))?;
    let flat = |l: usize| {
        let p = pts[l][0];
        p - d * p.dot(&d)
    };
    let b = cands
        .iter()
        .copied()
        .filter(|&l| !is_ancestor(parent, a, l) && !is_ancestor(parent, l, a))
        .max_by(|&x, &y| (flat(x) - flat(a)).norm().total_cmp(&(flat(y) - flat(a)).norm()))?;
    let apart = (flat(b) - flat(a)).norm();
    let base_height = base.dot(&d) - low;
    // Two legs branch high above the feet (two fingers of a hand do not).
    let branch = pts[common_ancestor(parent, a, b)][0].dot(&d) - low;
    let tall = |h: f64| h >= MIN_BASE_HEIGHT * extent;
    (apart >= MIN_FEET_APART.max(FOOT_BAND * extent) && tall(base_height) && tall(branch)).then_some(Stance {
        base_height,
        feet: [a, b],
    })
}

/// Whether the chains from the two feet up to where they branch are named as legs (a leg word, no arm word).
fn on_legs(tree: &Tree, parent: &[Option<usize>], feet: [usize; 2]) -> bool {
    let top = common_ancestor(parent, feet[0], feet[1]);
    let mut names: Vec<&str> = Vec::new();
    for foot in feet {
        let mut l = foot;
        while l != top {
            names.push(tree.link_name(l));
            if let Some(j) = tree
                .robot
                .joints
                .iter()
                .find(|j| j.child.link == tree.robot.links[l].name)
            {
                names.push(&j.name);
            }
            let Some(p) = parent[l] else { break };
            l = p;
        }
    }
    names.iter().any(|n| names::is_leg(n)) && !names.iter().any(|n| names::is_arm(n))
}

/// The six signed axes.
fn axes() -> impl Iterator<Item = Axis> {
    (0..3).flat_map(|index| [1.0, -1.0].map(|sign| Axis { index, sign }))
}

/// Detects (or takes from the options) the forward and up axes; errors name the axis and the option to state it.
pub(crate) fn orientation(file: &str, tree: &Tree, geo: &Geometry, opts: &ImportOptions) -> Result<Orientation> {
    let pts = link_points(tree, geo);
    let parent = parent_links(tree);
    let base = tree.pose[tree.base].expect("the base is posed").translation.vector;
    let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
    let mut stances: Vec<(Axis, Stance)> = axes()
        .filter_map(|a| stance(&pts, &parent, base, a.vector()).map(|s| (a, s)))
        .collect();
    stances.sort_by(|x, y| y.1.base_height.total_cmp(&x.1.base_height));
    // Feet on legs, not hands: where the names tell, only those stances count.
    if stances.iter().any(|s| on_legs(tree, &parent, s.1.feet)) {
        stances.retain(|s| on_legs(tree, &parent, s.1.feet));
    }
    let (up, feet, up_why) = match opts.up {
        Some(u) => {
            let feet = stances.iter().find(|s| s.0 == u).map(|s| s.1.feet);
            (u, feet, "stated by --up".to_string())
        }
        None => {
            let Some((u, s)) = stances.first() else {
                return Err(bad(
                    "--up",
                    "cannot tell which way the robot stands: along no axis of the URDF's root frame are two feet its lowest links with the base above them; state it with --up AXIS (e.g. --up z) and --forward AXIS".into(),
                ));
            };
            if stances.get(1).is_some_and(|t| t.1.base_height * 2.0 > s.base_height) {
                return Err(bad(
                    "--up",
                    format!(
                        "cannot tell which way the robot stands: the base is {:.3} m above two feet along {u} and {:.3} m along {}; state it with --up AXIS",
                        s.base_height, stances[1].1.base_height, stances[1].0
                    ),
                ));
            }
            let why = format!(
                "detected: links {} and {} are the lowest along {u}, the base {:.3} m above them",
                tree.link_name(s.feet[0]),
                tree.link_name(s.feet[1]),
                s.base_height
            );
            (*u, Some(s.feet), why)
        }
    };
    let (forward, fwd_why) = forward_axis(file, tree, &pts, &parent, up, feet, opts)?;
    if opts.up.is_none() && up != Axis::Z {
        return Err(bad(
            "--up",
            format!(
                "the robot stands along {up} of the URDF's root frame, not +z as URDF's convention has it ({up_why}); if that is right, import it with --up {up} --forward {forward} (forward {fwd_why})"
            ),
        ));
    }
    let (f, u) = (forward.vector(), up.vector());
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_rows(&[
        f.transpose(),
        u.cross(&f).transpose(),
        u.transpose(),
    ]));
    let report = format!(
        "orientation: forward {forward} ({fwd_why}), up {up} ({up_why}) of the URDF's root frame{}",
        if forward == Axis::X && up == Axis::Z {
            String::new()
        } else {
            "; the model is the URDF turned so that they are our +x and +z".into()
        }
    );
    Ok(Orientation {
        forward,
        up,
        rotation,
        report,
    })
}

/// The forward axis: stated, or the horizontal axis across the feet's line, its sign from the feet's side names
/// (left = up × forward) and from the soles (see the module docs), with why; an error when neither tells or they
/// disagree.
fn forward_axis(
    file: &str,
    tree: &Tree,
    pts: &[Vec<Vector3<f64>>],
    parent: &[Option<usize>],
    up: Axis,
    feet: Option<[usize; 2]>,
    opts: &ImportOptions,
) -> Result<(Axis, String)> {
    let bad = |msg: String| Error::invalid(file, "--forward", msg);
    if let Some(f) = opts.forward {
        if f.index == up.index {
            return Err(bad(format!(
                "forward {f} is along up {up}; give two perpendicular axes"
            )));
        }
        return Ok((f, "stated by --forward".into()));
    }
    let Some(feet) = feet else {
        return Ok((Axis::X, "URDF convention".into()));
    };
    // The feet's line is lateral; forward is the other horizontal axis.
    let horizontal: Vec<usize> = (0..3).filter(|&i| i != up.index).collect();
    let sep = pts[feet[1]][0] - pts[feet[0]][0];
    let lateral = *horizontal
        .iter()
        .max_by(|&&a, &&b| sep[a].abs().total_cmp(&sep[b].abs()))
        .unwrap();
    let index = *horizontal.iter().find(|&&i| i != lateral).unwrap();
    let by_names = forward_by_names(tree, pts, parent, up, lateral, feet);
    let (offset, length) = sole_offset(tree, pts, parent, up, index, feet);
    let by_soles = (length > 0.0 && offset.abs() >= MIN_TOE_OFFSET.max(MIN_TOE_FRACTION * length)).then(|| {
        let f = Axis {
            index,
            sign: offset.signum(),
        };
        (
            f,
            format!("the soles are centred {:.3} m along {f} of the ankles", offset.abs()),
        )
    });
    match (by_names, by_soles) {
        (Some(n), Some(s)) if n.0 != s.0 => Err(bad(format!(
            "the feet's names say the robot faces {} ({}) but {}; state it with --forward AXIS",
            n.0, n.1, s.1
        ))),
        (Some(n), Some(s)) => Ok((n.0, format!("detected: {}; {}", n.1, s.1))),
        (Some((f, why)), None) | (None, Some((f, why))) => Ok((f, format!("detected: {why}"))),
        (None, None) if index == 0 => Ok((Axis::X, "URDF convention; the feet do not show it".into())),
        (None, None) => {
            let [l, f] = [lateral, index].map(|i| ["x", "y", "z"][i]);
            Err(bad(format!(
                "the feet stand side by side along {l}, so the robot faces +{f} or -{f}, and neither their names nor their soles tell which; state it with --forward +{f} or --forward -{f}"
            )))
        }
    }
}

/// Forward from the feet's side names: the left foot (named `l_…`, `left…`, `L…`; on its chain up to where the two
/// legs branch) lies along up × forward of the right one.
fn forward_by_names(
    tree: &Tree,
    pts: &[Vec<Vector3<f64>>],
    parent: &[Option<usize>],
    up: Axis,
    lateral: usize,
    feet: [usize; 2],
) -> Option<(Axis, String)> {
    let top = common_ancestor(parent, feet[0], feet[1]);
    let side_of = |foot: usize| {
        let mut l = foot;
        while l != top {
            let joint = tree
                .robot
                .joints
                .iter()
                .find(|j| j.child.link == tree.robot.links[l].name);
            if let Some(s) = names::side(tree.link_name(l)).or_else(|| joint.and_then(|j| names::side(&j.name))) {
                return Some((s, l));
            }
            l = parent[l]?;
        }
        None
    };
    let ((s0, n0), (s1, n1)) = (side_of(feet[0])?, side_of(feet[1])?);
    if s0 == s1 {
        return None;
    }
    let (left, right) = if s0 > 0.0 {
        (feet[0], feet[1])
    } else {
        (feet[1], feet[0])
    };
    let left_axis = Axis {
        index: lateral,
        sign: (pts[left][0] - pts[right][0])[lateral].signum(),
    };
    let f = left_axis.vector().cross(&up.vector());
    let index = (0..3).find(|&i| f[i].abs() > 0.5)?;
    let forward = Axis {
        index,
        sign: f[index].signum(),
    };
    let (ln, rn) = if s0 > 0.0 { (n0, n1) } else { (n1, n0) };
    Some((
        forward,
        format!(
            "left foot {} is on the {left_axis} side of right foot {}",
            tree.link_name(ln),
            tree.link_name(rn)
        ),
    ))
}

/// Mean over the two feet of the sole's centre along axis `index` relative to the ankle, and the mean sole length.
/// A foot's ankle is the lowest joint above it (its child link's origin at least 1 cm above the sole); its sole
/// the points of the links below the ankle within 5 mm of their lowest.
fn sole_offset(
    tree: &Tree,
    pts: &[Vec<Vector3<f64>>],
    parent: &[Option<usize>],
    up: Axis,
    index: usize,
    feet: [usize; 2],
) -> (f64, f64) {
    let u = up.vector();
    let (mut offset, mut length) = (0.0, 0.0);
    for foot in feet {
        let sole_z = pts[foot].iter().map(|p| p.dot(&u)).fold(f64::INFINITY, f64::min);
        // Walk up to the ankle: the first link whose origin is 1 cm above the sole and whose parent joint moves.
        let mut ankle = foot;
        while let Some(p) = parent[ankle] {
            let moves = tree
                .robot
                .joints
                .iter()
                .any(|j| j.child.link == tree.robot.links[ankle].name && j.joint_type != urdf_rs::JointType::Fixed);
            if moves && pts[ankle][0].dot(&u) > sole_z + 0.01 {
                break;
            }
            ankle = p;
        }
        let below: Vec<Vector3<f64>> = (0..pts.len())
            .filter(|&l| !pts[l].is_empty() && is_ancestor(parent, ankle, l))
            .flat_map(|l| pts[l].iter().copied())
            .filter(|p| p.dot(&u) <= sole_z + 0.005)
            .collect();
        let lo = below.iter().map(|p| p[index]).fold(f64::INFINITY, f64::min);
        let hi = below.iter().map(|p| p[index]).fold(f64::NEG_INFINITY, f64::max);
        offset += 0.5 * ((lo + hi) / 2.0 - pts[ankle][0][index]);
        length += 0.5 * (hi - lo);
    }
    (offset, length)
}
