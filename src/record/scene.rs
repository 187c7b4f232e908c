//! Entity paths of the 3D scene in a recording.

/// Root of the 3D view.
pub const ROOT: &str = "scene";
/// The piston (and rod): translated by z along the axis.
pub const PISTON: &str = "scene/piston";
/// The sleeve with the target openings: rotated by the sleeve angle about the axis.
pub const SLEEVE: &str = "scene/sleeve";
/// The damper's spool: translated by y along the axis.
pub const SPOOL: &str = "scene/spool";
