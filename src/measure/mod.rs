//! What a run gives back: probes sampled after each step, the CSV series and ParaView
//! frames written to disk, and checkpoints to resume from.

pub mod checkpoint;
pub mod output;
pub mod probe;
