//! Placeholder; the procedural demo motion is written by a helper.
