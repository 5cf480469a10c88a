//! The stable codes of every diagnostic the parser emits.
//!
//! Golden files and users' scripts match on these codes, so a code never changes
//! meaning and a retired code is never reused.
//!
//! | code   | constant            | meaning                                                        |
//! |--------|---------------------|----------------------------------------------------------------|
//! | `P001` | [`SYNTAX`]          | the text does not follow the grammar ("expected …, found …")   |
//! | `P002` | [`UNTERMINATED_COMMENT`] | a `/*` comment has no closing `*/`                        |
//! | `P003` | [`UNTERMINATED_STRING`]  | a `"` string has no closing `"` on its line               |
//! | `P004` | [`NESTED_TOO_DEEPLY`]    | brackets, `if`s and prefix operators nest deeper than [`MAX_NESTING`] |
//! | `P005` | [`EXPR_TOO_DEEP`]   | one expression's operator tree is deeper than [`MAX_EXPR_DEPTH`] (a very long operator chain) |
//! | `P006` | [`NUMBER_OUT_OF_RANGE`]  | a number literal does not fit in a 64-bit float           |
//! | `P007` | [`UNIT_POWER_OUT_OF_RANGE`] | a unit power does not fit in a 32-bit integer          |
//! | `P008` | [`FILE_TOO_LARGE`]  | the file is larger than 4 GiB (spans are 32-bit offsets)       |

/// `P001`: a syntax error found by the grammar.
pub const SYNTAX: &str = "P001";
/// `P002`: a `/*` block comment never closed.
pub const UNTERMINATED_COMMENT: &str = "P002";
/// `P003`: a string literal never closed on its line.
pub const UNTERMINATED_STRING: &str = "P003";
/// `P004`: nesting beyond [`MAX_NESTING`] levels.
pub const NESTED_TOO_DEEPLY: &str = "P004";
/// `P005`: an expression tree deeper than [`MAX_EXPR_DEPTH`].
pub const EXPR_TOO_DEEP: &str = "P005";
/// `P006`: a number literal too large for `f64`.
pub const NUMBER_OUT_OF_RANGE: &str = "P006";
/// `P007`: a unit power too large for `i32`.
pub const UNIT_POWER_OUT_OF_RANGE: &str = "P007";
/// `P008`: a file too large for 32-bit spans.
pub const FILE_TOO_LARGE: &str = "P008";

/// How deeply brackets, `if … then … else` and prefix/right-associative operators may
/// nest. The parser recurses once per level, so this bounds its stack use; 256 is far
/// beyond hand-written models and safe on a 2 MB thread stack.
pub const MAX_NESTING: usize = 256;

/// How deep one expression's syntax tree may be. A chain `a + b + c + …` nests its
/// tree one level per operator without nesting the text, and later passes walk trees
/// recursively, so the chain length is bounded too.
pub const MAX_EXPR_DEPTH: usize = 1024;
