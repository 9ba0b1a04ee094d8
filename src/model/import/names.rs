//! What URDF names say about a link: its side (`l_`, `left`, `LLEG`, `LAnklePitch`, …) and whether it belongs to a
//! leg or an arm. Used as evidence by the orientation check (`orient`), never alone.

/// Left (+1) or right (−1) by the name's side marker, `None` without one.
pub(crate) fn side(name: &str) -> Option<f64> {
    let lower = name.to_lowercase();
    let tokens: Vec<&str> = lower.split(|c: char| !c.is_ascii_alphanumeric()).collect();
    let has = |word: &str, letter: &str| tokens.iter().any(|t| *t == letter || t.starts_with(word));
    // CamelCase prefix: `LAnklePitch`, `LLEG_LINK5` (an upper-case side letter before another capital).
    let camel = |letter: char| {
        let mut c = name.chars();
        c.next() == Some(letter) && c.next().is_some_and(|x| x.is_ascii_uppercase())
    };
    let left = has("left", "l") || camel('L');
    let right = has("right", "r") || camel('R');
    match (left, right) {
        (true, false) => Some(1.0),
        (false, true) => Some(-1.0),
        _ => None,
    }
}

/// Words of leg links and joints.
const LEG_WORDS: [&str; 12] = [
    "leg", "foot", "feet", "ankle", "knee", "sole", "toe", "hip", "thigh", "shin", "tibia", "femur",
];
/// Words of arm links and joints.
const ARM_WORDS: [&str; 9] = [
    "arm", "hand", "wrist", "elbow", "shoulder", "gripper", "finger", "palm", "thumb",
];

/// Whether the name contains a leg word.
pub(crate) fn is_leg(name: &str) -> bool {
    let l = name.to_lowercase();
    LEG_WORDS.iter().any(|w| l.contains(w))
}

/// Whether the name contains an arm word.
pub(crate) fn is_arm(name: &str) -> bool {
    let l = name.to_lowercase();
    ARM_WORDS.iter().any(|w| l.contains(w))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_from_common_conventions() {
        for n in [
            "l_ankle",
            "leg_left_6_link",
            "left_ankle_roll_link",
            "LAnklePitch",
            "LLEG_LINK5",
            "l_sole_skin_3",
        ] {
            assert_eq!(side(n), Some(1.0), "{n}");
        }
        for n in [
            "r_foot",
            "leg_right_sole_fix_joint",
            "RLEG_LINK5",
            "right_foot",
            "RAnkleRoll",
        ] {
            assert_eq!(side(n), Some(-1.0), "{n}");
        }
        for n in ["lower_leg", "Link5", "base_link", "head", "torso_l_r"] {
            assert_eq!(side(n), None, "{n}");
        }
    }
}
