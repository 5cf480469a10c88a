//! Unit tests of the DAG builder, differentiation and inversion.
