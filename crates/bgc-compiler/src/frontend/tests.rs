//! Unit tests of the front end: text in, printed graph or diagnostics out.
