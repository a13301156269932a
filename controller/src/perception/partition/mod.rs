//! Partitioning of the margin polygon into convex sub-regions (Section 4.4): the optimal
//! convex partition (primary) and the polar partition (fail-safe).

pub mod convex;
pub mod polar;

use serde::{Deserialize, Serialize};

/// Which partition produced a [`crate::perception::region::SafeRegion`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartitionKind {
    /// Optimal convex partition without Steiner points (Fig. 4.4b).
    Convex,
    /// Polar partition: sectors and triangles from the LIDAR (Fig. 4.4a).
    Polar,
}

impl PartitionKind {
    /// The other method (the fail-safe of Sec. 4.4).
    pub fn other(self) -> Self {
        match self {
            PartitionKind::Convex => PartitionKind::Polar,
            PartitionKind::Polar => PartitionKind::Convex,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            PartitionKind::Convex => "convex",
            PartitionKind::Polar => "polar",
        }
    }
}
