//! Printers of the equation IR: readable text (`bgc compile --emit equations`) and a
//! stable JSON document (`--emit json`).

mod expr;
mod json;
mod text;

pub use expr::expression;
pub use json::json;
pub use text::text;
