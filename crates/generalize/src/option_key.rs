//! The keys of the policy's options, as `--set`, `--grid` and `tune`'s grid spell them: a
//! leaf module, so that the modules checking an option (`params`, `inputs`, `tune`) name its
//! key without importing each other.

use regress::{LwprKey, LwrKey};

/// A key of [`PolicyParams::set`](crate::PolicyParams::set), of `tune`'s grid ([`crate::TuneGrid`]) and of the
/// command line's `--set` and `--grid`. The method's keys are the learners' own
/// ([`regress::LwrKey`], [`regress::LwprKey`]), so each is spelled once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OptionKey {
    /// The coupling states of Eq. 14 (every method).
    Coupling,
    /// The units of Eq. 9's distance (every method).
    Nearest,
    /// LWR and DLWR: receptive fields M ([`LwrOptions::fields`](crate::LwrOptions::fields)).
    Fields,
    /// LWR and DLWR: the kernel bandwidth σ ([`LwrOptions::bandwidth`](crate::LwrOptions::bandwidth)).
    Bandwidth,
    /// LWR and DLWR: the relative ridge ([`LwrOptions::ridge`](crate::LwrOptions::ridge)).
    Ridge,
    /// LWPR: training epochs ([`LwprOptions::epochs`](crate::LwprOptions::epochs)).
    Epochs,
    /// LWPR: the prediction cutoff ([`LwprOptions::cutoff`](crate::LwprOptions::cutoff)).
    Cutoff,
    /// LWPR: the initial distance metric ([`LwprOptions::init_d`](crate::LwprOptions::init_d)).
    InitD,
}

impl OptionKey {
    /// Every key.
    pub const ALL: [OptionKey; 8] = [
        Self::Coupling,
        Self::Nearest,
        Self::Fields,
        Self::Bandwidth,
        Self::Ridge,
        Self::Epochs,
        Self::Cutoff,
        Self::InitD,
    ];

    /// The key as `--set` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Coupling => "coupling",
            Self::Nearest => "nearest",
            Self::Fields => LwrKey::fields.name(),
            Self::Bandwidth => LwrKey::bandwidth.name(),
            Self::Ridge => LwrKey::ridge.name(),
            Self::Epochs => regress::EPOCHS_PARAM,
            Self::Cutoff => LwprKey::cutoff.name(),
            Self::InitD => LwprKey::init_d.name(),
        }
    }

    /// The key spelled `name`, if there is one.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for OptionKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
