//! MJCF export (MuJoCo).
use super::Model;

pub fn to_mjcf(_model: &Model) -> String {
    String::new()
}
