//! The bgc command-line tool as a library: worlds, rendering, output.
