//! Feasibility checking (work in progress).
