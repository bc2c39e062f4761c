//! What the report concludes from the records, apart from how a page shows it: given these pass
//! records, these rows. Every function here reads the typed records ([`PassRecordData`], its
//! [`Fallback`]s) and no sentence of theirs; the views ([`super::views`]) lay the results out.
//! So far the port-change section; the verdict's fallback cells use [`fallbacks_of`].

use super::data::PassRecordData;
use crate::passes::port::{Cause, Fallback, PortChange};
use crate::passes::PassId;
use crate::profile::ProfileKind;
use crate::scene::AoMethod;
use std::collections::BTreeSet;

/// A part of the frame: the passes every method shares (`None`) or one AO method's.
pub type Section = Option<AoMethod>;

/// The records of one profile compared with gl4 in one run, section by section.
pub struct ProfileRecords<'a> {
    pub profile: ProfileKind,
    /// Its tier's name ("—" where it has none).
    pub tier: &'a str,
    pub sections: Vec<(Section, &'a [PassRecordData])>,
}

/// One row of the port-change table: a change one pass made under one profile, and what
/// forced it (each cause once, in the record's order).
#[derive(Debug, Clone, PartialEq)]
pub struct ChangeRow<'a> {
    pub change: PortChange,
    pub profile: ProfileKind,
    pub pass: PassId,
    pub section: Section,
    pub tier: &'a str,
    pub causes: Vec<&'a Cause>,
}

/// The changes one profile made anywhere in the run.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileChanges<'a> {
    pub profile: ProfileKind,
    pub tier: &'a str,
    pub used: BTreeSet<PortChange>,
}

impl ProfileChanges<'_> {
    /// The changes this profile did not need, in [`PortChange::ALL`]'s order.
    pub fn not_needed(&self) -> Vec<PortChange> {
        PortChange::ALL
            .into_iter()
            .filter(|c| !self.used.contains(c))
            .collect()
    }
}

/// How the changes of the first profile compared fare under a later one.
#[derive(Debug, Clone, PartialEq)]
pub struct Carried {
    pub from: ProfileKind,
    pub to: ProfileKind,
    /// The first profile's changes the later one does not need.
    pub vanish: Vec<PortChange>,
    /// Those it needs too.
    pub remain: Vec<PortChange>,
}

/// The port-change section of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunChanges<'a> {
    /// Record by record (profile, section, pass order as recorded), each record's changes in
    /// [`PortChange::ALL`]'s order.
    pub rows: Vec<ChangeRow<'a>>,
    pub profiles: Vec<ProfileChanges<'a>>,
    /// The first profile's changes (webgl1's, where it ran) under each later profile.
    pub carried: Vec<Carried>,
}

/// The port changes of one run's profiles compared with gl4, in the order given.
pub fn port_changes<'a>(profiles: &[ProfileRecords<'a>]) -> RunChanges<'a> {
    let mut rows = Vec::new();
    let mut summaries = Vec::new();
    for p in profiles {
        let mut used = BTreeSet::new();
        for (section, records) in &p.sections {
            for rec in records.iter() {
                let kinds: BTreeSet<PortChange> = rec.fallbacks.iter().map(|f| f.kind).collect();
                for change in kinds {
                    let mut causes: Vec<&Cause> = Vec::new();
                    for f in rec.fallbacks.iter().filter(|f| f.kind == change) {
                        if !causes.contains(&&f.cause) {
                            causes.push(&f.cause);
                        }
                    }
                    used.insert(change);
                    rows.push(ChangeRow {
                        change,
                        profile: p.profile,
                        pass: rec.pass,
                        section: *section,
                        tier: p.tier,
                        causes,
                    });
                }
            }
        }
        summaries.push(ProfileChanges {
            profile: p.profile,
            tier: p.tier,
            used,
        });
    }
    let carried = match summaries.split_first() {
        Some((first, later)) => later
            .iter()
            .map(|l| Carried {
                from: first.profile,
                to: l.profile,
                vanish: first.used.difference(&l.used).copied().collect(),
                remain: first.used.intersection(&l.used).copied().collect(),
            })
            .collect(),
        None => Vec::new(),
    };
    RunChanges {
        rows,
        profiles: summaries,
        carried,
    }
}

/// The fallbacks `records` hold for `pass` (none where the pass ran as designed or did not run).
pub fn fallbacks_of(records: &[PassRecordData], pass: PassId) -> &[Fallback] {
    records
        .iter()
        .find(|r| r.pass == pass)
        .map(|r| r.fallbacks.as_slice())
        .unwrap_or_default()
}

/// The distinct causes of `fallbacks`, in their order.
pub fn causes(fallbacks: &[Fallback]) -> Vec<&Cause> {
    let mut out: Vec<&Cause> = Vec::new();
    for f in fallbacks {
        if !out.contains(&&f.cause) {
            out.push(&f.cause);
        }
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::passes::port::Capability;
    use crate::profile::ProfileKind::{Webgl1, Webgl2, Webgpu};

    pub(crate) fn record(pass: PassId, fallbacks: &[(PortChange, Cause)]) -> PassRecordData {
        PassRecordData {
            pass,
            fallbacks: fallbacks
                .iter()
                .map(|(k, c)| Fallback::new(*k, c.clone(), format!("{k:?} under {c:?}")))
                .collect(),
            params: serde_json::Value::Null,
        }
    }

    fn texel() -> (PortChange, Cause) {
        (
            PortChange::TexelFetchToTexture2D,
            Cause::api(Capability::TexelFetch, "no-texel-fetch"),
        )
    }

    fn packed() -> (PortChange, Cause) {
        (
            PortChange::FloatTargetsToRgba8Packing,
            Cause::tier(Capability::FloatColourTargets),
        )
    }

    #[test]
    fn each_record_gives_a_row_per_change_and_the_rest_are_not_needed() {
        let shared = [
            record(PassId::Geometry, &[packed()]),
            record(PassId::Shade, &[]),
        ];
        let ssao = [record(PassId::Ssao, &[packed(), texel(), texel()])];
        let changes = port_changes(&[ProfileRecords {
            profile: Webgl1,
            tier: "min",
            sections: vec![(None, &shared), (Some(AoMethod::Ssao), &ssao)],
        }]);
        let rows: Vec<(PortChange, PassId, Section)> = changes
            .rows
            .iter()
            .map(|r| (r.change, r.pass, r.section))
            .collect();
        assert_eq!(
            rows,
            [
                (
                    PortChange::FloatTargetsToRgba8Packing,
                    PassId::Geometry,
                    None
                ),
                (
                    PortChange::TexelFetchToTexture2D,
                    PassId::Ssao,
                    Some(AoMethod::Ssao)
                ),
                (
                    PortChange::FloatTargetsToRgba8Packing,
                    PassId::Ssao,
                    Some(AoMethod::Ssao)
                ),
            ]
        );
        // A change listed twice in a record is one row with its cause once.
        assert_eq!(changes.rows[1].causes, [&texel().1]);
        let not_needed = changes.profiles[0].not_needed();
        assert_eq!(not_needed.len(), PortChange::ALL.len() - 2);
        assert!(!not_needed.contains(&PortChange::TexelFetchToTexture2D));
        assert!(changes.carried.is_empty());
    }

    #[test]
    fn the_first_profiles_changes_vanish_or_remain_under_each_later_one() {
        let w1 = [record(PassId::Ssao, &[packed(), texel()])];
        let w2 = [record(PassId::Ssao, &[texel()])];
        let none: [PassRecordData; 0] = [];
        let of = |profile, records| ProfileRecords {
            profile,
            tier: "t",
            sections: vec![(None, records)],
        };
        let changes = port_changes(&[of(Webgl1, &w1), of(Webgl2, &w2), of(Webgpu, &none)]);
        assert_eq!(
            changes.carried,
            [
                Carried {
                    from: Webgl1,
                    to: Webgl2,
                    vanish: vec![PortChange::FloatTargetsToRgba8Packing],
                    remain: vec![PortChange::TexelFetchToTexture2D],
                },
                Carried {
                    from: Webgl1,
                    to: Webgpu,
                    vanish: vec![
                        PortChange::TexelFetchToTexture2D,
                        PortChange::FloatTargetsToRgba8Packing
                    ],
                    remain: vec![],
                },
            ]
        );
    }
}
