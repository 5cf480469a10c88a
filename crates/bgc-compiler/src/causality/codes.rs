//! The stable diagnostic codes of the causality stage (golden files and users' scripts
//! match on them; never renumber, only append).

/// Two bonds both fix the one shared variable of a junction: the effort of a 0-junction
/// or the flow of a 1-junction (two effort sources on a 0-junction, two flow sources on
/// a 1-junction, or the same reached through chains of junctions, TF and GY).
pub const OVERDETERMINED_JUNCTION: &str = "C001";

/// Nothing fixes the shared variable of a junction: every bond on a 0-junction imposes
/// flow on it (or every bond on a 1-junction imposes effort), so the junction's common
/// effort (flow) is undetermined while its flows (efforts) are over-constrained.
pub const UNDERDETERMINED_JUNCTION: &str = "C002";

/// A TF or GY receives causality on its two ports that it cannot pass through: a TF
/// with effort imposed on both ports (or on neither), a GY imposing effort on one port
/// while receiving it on the other.
pub const TWO_PORT_CONFLICT: &str = "C003";

/// Both ends of one bond have a fixed causality and they clash: two effort sources
/// bonded to each other, a flow source bonded straight to an effort detector (De), …
pub const DOUBLY_FIXED_BOND: &str = "C004";
