//! Reference conventions for frame quantities (Pinocchio's `ReferenceFrame`), with `oMf = (R, p)`
//! the frame's world placement and `(v, ω)` a spatial vector:
//!
//! * `LOCAL`: at the frame origin, in the frame's axes: `(Rᵀ ṗ, Rᵀ ω)`.
//! * `WORLD`: at the world origin, in world axes: `(ṗ − ω × p, ω)` — the body's velocity field
//!   evaluated at the world origin (`oMf · v_local`).
//! * `LOCAL_WORLD_ALIGNED`: at the frame origin, in world axes: `(ṗ, ω)`.
use crate::error::{RbdError, Result};

/// Where a frame Jacobian, velocity or acceleration is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceFrame {
    Local,
    World,
    LocalWorldAligned,
}

impl std::str::FromStr for ReferenceFrame {
    type Err = RbdError;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "local" => Ok(ReferenceFrame::Local),
            "world" => Ok(ReferenceFrame::World),
            "local_world_aligned" | "lwa" => Ok(ReferenceFrame::LocalWorldAligned),
            _ => Err(RbdError::InvalidArgument(format!(
                "unknown reference frame '{s}' (expected 'local', 'world' or 'local_world_aligned')"
            ))),
        }
    }
}
