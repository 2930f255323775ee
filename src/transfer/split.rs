//! Splitting a component so that a segment without one can be adapted (beyond the paper).
