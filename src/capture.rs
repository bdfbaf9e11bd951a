//! Frames of a running simulation: [`FrameCapture`] records the traces at every control tick
//! and renders every n-th tick through a [`FrameRecorder`], joining the core's view (`&Sim` ->
//! `Frame`) to the renderer (`Frame` -> pixels), which know nothing of each other.

use proxemic_core::sim::Sim;
use proxemic_core::view::{Traces, build_frame};
use proxemic_frame::Layers;
use proxemic_render::{FrameRecorder, RenderError};

/// Renders a run's frames: PNGs and/or an animation, one frame every `every_ticks` ticks.
pub struct FrameCapture {
    /// Where the frames go.
    pub recorder: FrameRecorder,
    /// Which layers the frames show.
    pub layers: Layers,
    traces: Traces,
    every_ticks: u64,
    ticks: u64,
}

impl FrameCapture {
    /// A capture that renders every `every_ticks` ticks (at least 1), the first included.
    pub fn new(recorder: FrameRecorder, every_ticks: u64) -> FrameCapture {
        FrameCapture {
            recorder,
            layers: Layers::default(),
            traces: Traces::default(),
            every_ticks: every_ticks.max(1),
            ticks: 0,
        }
    }

    /// Records the traces and, when due, renders and writes a frame.
    pub fn tick(&mut self, sim: &Sim) -> Result<(), RenderError> {
        self.traces.record(sim);
        let due = self.ticks.is_multiple_of(self.every_ticks);
        self.ticks += 1;
        if !due {
            return Ok(());
        }
        let frame = build_frame(sim, &self.layers, Some(&self.traces));
        self.recorder.write(&frame)
    }

    /// Finishes the outputs and returns the number of frames written.
    pub fn finish(self) -> Result<u64, RenderError> {
        self.recorder.finish()
    }
}

/// A capture renders at every control tick it is due.
impl proxemic_core::runner::Observer for FrameCapture {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), proxemic_core::runner::ObserverError> {
        Ok(self.tick(sim)?)
    }
}
