//! mosum-synth
