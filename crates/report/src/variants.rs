//! How the report presents each registered PPO variant: its label, its colour and its family. The registry itself is
//! `agents`' (`agents::objective::VARIANTS`, one `VariantSpec` per variant); the report does not link `agents` (it
//! would link the simulator), so it holds this copy of the presentation fields, and xtask, which links both, tests
//! that the two lists are equal entry for entry. A name missing here is still reported, under its own name and a
//! colour derived from it.

/// What kind of trust region a variant keeps (`agents::objective::Family`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// A clipped ratio.
    Clip,
    /// A KL penalty.
    Kl,
    /// A CIM penalty: the proposed variants.
    Cim,
}

/// One variant as the report shows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// The run-folder name.
    pub name: &'static str,
    /// The name tables and figures print.
    pub label: &'static str,
    /// The colour of its lines (8-bit RGB).
    pub colour: (u8, u8, u8),
    /// Its family.
    pub family: Family,
}

/// Every registered variant, in the registry's order.
pub const VARIANTS: &[Style] = &[
    Style {
        name: "ppo-clip",
        label: "PPO-Clip",
        colour: (31, 119, 180),
        family: Family::Clip,
    },
    Style {
        name: "ppo-kl",
        label: "PPO-KL",
        colour: (214, 39, 40),
        family: Family::Kl,
    },
    Style {
        name: "ppo-cim",
        label: "PPO-CIM",
        colour: (44, 160, 44),
        family: Family::Cim,
    },
    Style {
        name: "ppo-cim-1",
        label: "PPO-CIM-1",
        colour: (255, 127, 14),
        family: Family::Cim,
    },
    Style {
        name: "ppo-cim-2",
        label: "PPO-CIM-2",
        colour: (148, 103, 189),
        family: Family::Cim,
    },
];

/// The presentation of `name`, if it is registered.
pub fn style(name: &str) -> Option<&'static Style> {
    VARIANTS.iter().find(|s| s.name == name)
}

/// How many registered variants are of one of `families`.
pub const fn count(families: &[Family]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < VARIANTS.len() {
        if of(VARIANTS[i].family, families) {
            n += 1;
        }
        i += 1;
    }
    n
}

/// The names of the registered variants of one of `families`, family by family in the order given, each in
/// registry order; `N` is [`count`]`(families)` (a smaller `N` fails to compile: the index leaves the array).
pub const fn names<const N: usize>(families: &[Family]) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut k, mut j) = (0, 0);
    while k < families.len() {
        let mut i = 0;
        while i < VARIANTS.len() {
            if VARIANTS[i].family as u8 == families[k] as u8 {
                out[j] = VARIANTS[i].name;
                j += 1;
            }
            i += 1;
        }
        k += 1;
    }
    out
}

const fn of(family: Family, families: &[Family]) -> bool {
    let mut k = 0;
    while k < families.len() {
        if families[k] as u8 == family as u8 {
            return true;
        }
        k += 1;
    }
    false
}
