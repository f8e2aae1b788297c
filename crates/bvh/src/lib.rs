//! mosum-bvh
