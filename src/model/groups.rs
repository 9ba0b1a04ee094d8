//! Joint groups of a biped, derived from the tree: which dofs are the base, the legs (and toes), the trunk, the
//! neck and the arms. The controller's gain sets (`simulation.control`) and the gait's IK use them.

use super::{Model, NONE};

/// The group of one dof.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointGroup {
    /// An unactuated dof (the floating base's `base_x`, `base_z`, `base_pitch`).
    Base,
    /// A toe joint (the joint of a foot's toe segment).
    Toe,
    /// An actuated ancestor of a foot (hip, knee, ankle of either leg).
    Leg,
    /// The head body's own joint.
    Neck,
    /// The other actuated ancestors of the head (between the base and the neck).
    Trunk,
    /// Every other actuated joint (arms, and anything else off the feet and head chains).
    Arm,
}

impl JointGroup {
    /// The group's name as written in problem files and outputs: `base`, `toe`, `leg`, `neck`, `trunk`, `arm`.
    pub fn name(self) -> &'static str {
        match self {
            JointGroup::Base => "base",
            JointGroup::Toe => "toe",
            JointGroup::Leg => "leg",
            JointGroup::Neck => "neck",
            JointGroup::Trunk => "trunk",
            JointGroup::Arm => "arm",
        }
    }
}

/// The group of every dof (nv entries, q order). Precedence: base, toe, leg, neck, trunk, arm (a dof on both
/// a foot's and the head's chain is a leg).
pub fn joint_groups(model: &Model) -> Vec<JointGroup> {
    let n = model.nv;
    let mut leg = vec![false; n];
    if let Some(feet) = model.feet {
        for f in feet {
            let mut b = f.foot;
            while b != NONE {
                leg[b] = true;
                b = model.parent[b];
            }
        }
    }
    let mut trunk = vec![false; n];
    let head = model.head.map(|h| h.0);
    if let Some(h) = head {
        let mut b = model.parent[h];
        while b != NONE {
            trunk[b] = true;
            b = model.parent[b];
        }
    }
    (0..n)
        .map(|i| {
            if !model.actuated[i] {
                JointGroup::Base
            } else if model
                .feet
                .is_some_and(|f| f.iter().any(|ft| ft.has_toe() && ft.toe == i))
            {
                JointGroup::Toe
            } else if leg[i] {
                JointGroup::Leg
            } else if Some(i) == head {
                JointGroup::Neck
            } else if trunk[i] {
                JointGroup::Trunk
            } else {
                JointGroup::Arm
            }
        })
        .collect()
}
