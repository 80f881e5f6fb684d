//! Typed access to OSC message arguments under VMC's rules: too few arguments or a wrong
//! type is malformed; extra arguments are ignored.

use glam::{Quat, Vec3};
use rosc::OscType;

use super::malformed::MalformedError;

/// The arguments of a VMC pose message (`Root/Pos`, `Bone/Pos`, `Hmd/Pos`, …): the name,
/// the position `x y z` and the rotation `x y z w`, in Unity's frame.
pub(crate) fn pose_args(name: &str, position: Vec3, rotation: Quat) -> Vec<OscType> {
    vec![
        OscType::String(name.to_owned()),
        position.x.into(),
        position.y.into(),
        position.z.into(),
        rotation.x.into(),
        rotation.y.into(),
        rotation.z.into(),
        rotation.w.into(),
    ]
}

/// Typed access to a message's arguments with VMC's error rules.
pub(crate) struct Args<'a> {
    pub(crate) address: &'a str,
    pub(crate) values: &'a [OscType],
}

impl Args<'_> {
    pub(crate) fn at_least(&self, expected: usize) -> Result<(), MalformedError> {
        if self.values.len() < expected {
            return Err(MalformedError::TooFewArguments {
                address: self.address.to_owned(),
                expected,
                got: self.values.len(),
            });
        }
        Ok(())
    }

    pub(crate) fn wrong(&self, index: usize, expected: &'static str) -> MalformedError {
        MalformedError::WrongType {
            address: self.address.to_owned(),
            index,
            expected,
        }
    }

    /// A float argument; OSC doubles are accepted too, ints are not (VMC types floats).
    /// Non-finite values are refused: they would poison every pose downstream.
    pub(crate) fn float(&self, index: usize) -> Result<f32, MalformedError> {
        let value = match self.values.get(index) {
            Some(OscType::Float(v)) => *v,
            Some(OscType::Double(v)) => *v as f32,
            _ => return Err(self.wrong(index, "float")),
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.wrong(index, "finite float"))
        }
    }

    pub(crate) fn int(&self, index: usize) -> Result<i32, MalformedError> {
        match self.values.get(index) {
            Some(OscType::Int(v)) => Ok(*v),
            _ => Err(self.wrong(index, "int")),
        }
    }

    pub(crate) fn optional_int(&self, index: usize) -> Result<Option<i32>, MalformedError> {
        if index < self.values.len() {
            self.int(index).map(Some)
        } else {
            Ok(None)
        }
    }

    pub(crate) fn string(&self, index: usize) -> Result<String, MalformedError> {
        match self.values.get(index) {
            Some(OscType::String(s)) => Ok(s.clone()),
            _ => Err(self.wrong(index, "string")),
        }
    }

    pub(crate) fn vec3(&self, first: usize) -> Result<Vec3, MalformedError> {
        Ok(Vec3::new(
            self.float(first)?,
            self.float(first + 1)?,
            self.float(first + 2)?,
        ))
    }

    /// A rotation `x y z w`; normalized, since senders round. A zero quaternion is refused.
    pub(crate) fn quat(&self, first: usize) -> Result<Quat, MalformedError> {
        let q = Quat::from_xyzw(
            self.float(first)?,
            self.float(first + 1)?,
            self.float(first + 2)?,
            self.float(first + 3)?,
        );
        let length = q.length();
        if !(length.is_finite() && length > 1e-6) {
            return Err(self.wrong(first, "non-zero quaternion"));
        }
        Ok(q / length)
    }
}
