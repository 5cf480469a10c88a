//! Data-driven end-to-end tests for bgc.
