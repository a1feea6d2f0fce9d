//! What the explorer's left panel shows (a lesson's scene names it too).

/// What the left panel shows (on wide screens both show, beside the heatmap).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The probe at x = L/2 over time.
    Probe,
    /// Profiles over x at the cursor's time.
    Profiles,
}
