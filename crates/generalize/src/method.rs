//! The learning methods by name ([`Method`]): what a model file records and the command
//! line's `--method` reads.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A learning method for the task policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Linear regression on `{s_d, f_d}` (Eqs. 2–4); a reference row.
    Lr,
    /// Locally weighted regression on `{s_d, f_d}` (Eq. 6); the paper's LWR column.
    Lwr,
    /// Locally weighted projection regression on `{s_d, f_d}`; the paper's LWPR column.
    Lwpr,
    /// Generalization by weight differential learning (Section 4.1, Eqs. 7–10).
    Gwdl,
    /// Generalization by LWR of policy differences (Section 4.2, Eqs. 11–13).
    Dlwr,
}

impl Method {
    /// Every method, in the order of the CLI's list.
    pub const ALL: [Method; 5] =
        [Method::Gwdl, Method::Dlwr, Method::Lwr, Method::Lwpr, Method::Lr];

    /// The lower-case name (`gwdl`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Lr => "lr",
            Self::Lwr => "lwr",
            Self::Lwpr => "lwpr",
            Self::Gwdl => "gwdl",
            Self::Dlwr => "dlwr",
        }
    }

    /// Whether the method needs the nearest point `s_min` of Eq. 9 to predict.
    pub(crate) fn uses_nearest(self) -> bool {
        matches!(self, Self::Gwdl | Self::Dlwr)
    }

    /// The byte that identifies the method in a model file's header.
    pub(crate) fn tag(self) -> u8 {
        match self {
            Self::Lr => 1,
            Self::Lwr => 2,
            Self::Lwpr => 3,
            Self::Gwdl => 4,
            Self::Dlwr => 5,
        }
    }

    pub(crate) fn from_tag(t: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.tag() == t)
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| Error::InvalidParameter {
            name: "method",
            value: s.into(),
            reason: "expected one of gwdl, dlwr, lwr, lwpr, lr".into(),
        })
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
