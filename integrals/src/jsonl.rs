//! The `integrals eval` engine (JSON lines in, JSON lines out).
