//! mosum-features
