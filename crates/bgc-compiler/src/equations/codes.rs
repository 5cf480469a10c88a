//! The stable diagnostic codes of the equations stage (`E…`). Golden files and users'
//! scripts match on them, so a code is never reused for another meaning.

/// A junction, TF or GY whose strokes do not give one consistent causal form.
pub const INVALID_CAUSALITY: &str = "E001";
/// A source (Se/Sf) or detector (De/Df) in the causality it cannot have.
pub const SOURCE_CAUSALITY: &str = "E002";
/// An element without the law its causality needs.
pub const MISSING_LAW: &str = "E003";
/// An R law that is not symbolically invertible: solved by Newton iteration at run time.
pub const NUMERIC_INVERSION: &str = "E004";
/// An algebraic loop solved symbolically (it is affine in its tearing variables).
pub const LOOP_SOLVED: &str = "E005";
/// An algebraic loop solved by Newton iteration at run time.
pub const LOOP_NEWTON: &str = "E006";
/// A storage element in differential causality, eliminated.
pub const DIFFERENTIAL_CAUSALITY: &str = "E007";
/// A storage element in differential causality whose law cannot be inverted.
pub const DIFFERENTIAL_NOT_INVERTIBLE: &str = "E008";
/// An algebraic loop with no solution (its Jacobian is structurally zero).
pub const SINGULAR_LOOP: &str = "E009";
/// A quantity read where the graph does not define it (e.g. `x.p` of an R).
pub const UNDEFINED_QUANTITY: &str = "E010";
/// An R law given in one form only, used inverted (symbolically) because causality
/// needs the other form.
pub const SYMBOLIC_INVERSION: &str = "E011";
/// An initial state given to a storage element in differential causality: its state
/// follows from the others', so the value is not used (warning).
pub const DEPENDENT_INITIAL_STATE: &str = "E012";
