//! The algorithm registry: the five PPO variants, their names and the paper's Table-3 row order. A leaf module, so
//! that the objectives and the configuration can both name an algorithm without importing each other.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{AgentError, Result};

/// The five PPO variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Algo {
    /// Clipped surrogate (Schulman et al. 2017, Eq. 7).
    #[serde(rename = "ppo-clip")]
    PpoClip,
    /// Surrogate − β·KL(π_old‖π) with adaptive β (the paper's Eq. KLso and its β rule).
    #[serde(rename = "ppo-kl")]
    PpoKl,
    /// Surrogate − α·CIM² (the paper's Eq. CIMe).
    #[serde(rename = "ppo-cim")]
    PpoCim,
    /// Surrogate − α·CIM-1² (first-order Taylor form, Eq. CIM1).
    #[serde(rename = "ppo-cim-1")]
    PpoCim1,
    /// Surrogate − α·CIM-2² (second-order Taylor form, Eq. CIM2).
    #[serde(rename = "ppo-cim-2")]
    PpoCim2,
}

impl Algo {
    /// Every algorithm, in the paper's table order.
    pub const ALL: &'static [Algo] = &[
        Algo::PpoClip,
        Algo::PpoKl,
        Algo::PpoCim,
        Algo::PpoCim1,
        Algo::PpoCim2,
    ];

    /// Every algorithm in the row order of the paper's Table 3 (PPO-KL first): the order grids, tables and figures
    /// print. A permutation of [`Algo::ALL`] (`tests/registry.rs` checks it).
    pub const TABLE3_ORDER: [Algo; 5] = [
        Algo::PpoKl,
        Algo::PpoClip,
        Algo::PpoCim,
        Algo::PpoCim1,
        Algo::PpoCim2,
    ];

    /// Every algorithm's name, comma-separated, for help texts and error messages.
    pub fn names() -> String {
        Algo::ALL
            .iter()
            .map(|a| a.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The lowercase name (`ppo-cim-1`, ...).
    pub const fn as_str(self) -> &'static str {
        match self {
            Algo::PpoClip => "ppo-clip",
            Algo::PpoKl => "ppo-kl",
            Algo::PpoCim => "ppo-cim",
            Algo::PpoCim1 => "ppo-cim-1",
            Algo::PpoCim2 => "ppo-cim-2",
        }
    }

    /// True for the three CIM variants (they record `alpha`).
    pub fn is_cim(self) -> bool {
        matches!(self, Algo::PpoCim | Algo::PpoCim1 | Algo::PpoCim2)
    }
}

impl fmt::Display for Algo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algo {
    type Err = AgentError;
    fn from_str(s: &str) -> Result<Self> {
        Algo::ALL
            .iter()
            .copied()
            .find(|a| a.as_str() == s)
            .ok_or_else(|| AgentError::UnknownAlgo { name: s.to_owned() })
    }
}
