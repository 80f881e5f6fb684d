//! Avatar metadata and licence (VRM 0.x `VRM.meta`, VRM 1.0 `VRMC_vrm.meta`), and the
//! licence warnings the app shows before a user streams with an avatar.

use serde::Deserialize;

use crate::warning::{LoadWarning, VrmPart, parse_or_warn};

/// Avatar metadata and licence, from either VRM version (fields the version lacks are `None`).
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize)]
pub struct Meta {
    /// The avatar's name (VRM 1.0 `name`, VRM 0.x `title`).
    pub name: String,
    /// Authors (VRM 0.x has one `author`).
    pub authors: Vec<String>,
    /// Model version.
    pub version: Option<String>,
    /// Copyright line (VRM 1.0).
    pub copyright_information: Option<String>,
    /// Contact information.
    pub contact_information: Option<String>,
    /// Reference URLs or notes.
    pub references: Vec<String>,
    /// Licence URL (VRM 1.0 `licenseUrl`; VRM 0.x `otherLicenseUrl`).
    pub license_url: Option<String>,
    /// Who may perform as the avatar: `onlyAuthor`, `onlySeparatelyLicensedPerson`,
    /// `everyone` (VRM 1.0 `avatarPermission`; VRM 0.x `allowedUserName` mapped: OnlyAuthor,
    /// ExplicitlyLicensedPerson, Everyone).
    pub avatar_permission: Option<String>,
    /// VRM 1.0 `commercialUsage`: `personalNonProfit`, `personalProfit`, `corporation`
    /// (VRM 0.x `commercialUssageName` Allow → corporation, Disallow → personalNonProfit).
    pub commercial_usage: Option<String>,
    /// Excessively violent usage allowed (VRM 0.x `violentUssageName`).
    pub allow_excessively_violent_usage: Option<bool>,
    /// Excessively sexual usage allowed (VRM 0.x `sexualUssageName`).
    pub allow_excessively_sexual_usage: Option<bool>,
    /// Political or religious usage allowed (VRM 1.0).
    pub allow_political_or_religious_usage: Option<bool>,
    /// Antisocial or hate usage allowed (VRM 1.0).
    pub allow_antisocial_or_hate_usage: Option<bool>,
    /// Credit notation: `required` or `unnecessary` (VRM 1.0).
    pub credit_notation: Option<String>,
    /// Redistribution allowed (VRM 1.0).
    pub allow_redistribution: Option<bool>,
    /// `prohibited`, `allowModification`, `allowModificationRedistribution` (VRM 1.0).
    pub modification: Option<String>,
    /// Other licence terms URL (VRM 1.0 `otherLicenseUrl`).
    pub other_license_url: Option<String>,
    /// VRM 0.x `licenseName` (`CC0`, `CC_BY`, `Redistribution_Prohibited`, `Other` ...).
    pub vrm0_license_name: Option<String>,
    /// VRM 0.x `otherPermissionUrl`.
    pub vrm0_other_permission_url: Option<String>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm1Meta {
    name: Option<String>,
    version: Option<String>,
    authors: Vec<String>,
    copyright_information: Option<String>,
    contact_information: Option<String>,
    references: Vec<String>,
    license_url: Option<String>,
    avatar_permission: Option<String>,
    commercial_usage: Option<String>,
    allow_excessively_violent_usage: Option<bool>,
    allow_excessively_sexual_usage: Option<bool>,
    allow_political_or_religious_usage: Option<bool>,
    allow_antisocial_or_hate_usage: Option<bool>,
    credit_notation: Option<String>,
    allow_redistribution: Option<bool>,
    modification: Option<String>,
    other_license_url: Option<String>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm0Meta {
    title: Option<String>,
    version: Option<String>,
    author: Option<String>,
    contact_information: Option<String>,
    reference: Option<String>,
    allowed_user_name: Option<String>,
    violent_ussage_name: Option<String>,
    sexual_ussage_name: Option<String>,
    commercial_ussage_name: Option<String>,
    other_permission_url: Option<String>,
    license_name: Option<String>,
    other_license_url: Option<String>,
}

fn non_empty(s: Option<String>) -> Option<String> {
    s.filter(|s| !s.trim().is_empty())
}

/// Parses `VRMC_vrm.meta`; malformed meta becomes empty meta and a warning.
pub(crate) fn from_vrm1(
    value: Option<&serde_json::Value>,
    warnings: &mut Vec<LoadWarning>,
) -> Meta {
    let m: Vrm1Meta = parse_or_warn(value, VrmPart::Vrm1Meta, warnings).unwrap_or_default();
    Meta {
        name: m.name.unwrap_or_default(),
        authors: m.authors,
        version: non_empty(m.version),
        copyright_information: non_empty(m.copyright_information),
        contact_information: non_empty(m.contact_information),
        references: m.references,
        license_url: non_empty(m.license_url),
        // The spec's defaults apply when a field is absent.
        avatar_permission: Some(m.avatar_permission.unwrap_or_else(|| "onlyAuthor".into())),
        commercial_usage: Some(
            m.commercial_usage
                .unwrap_or_else(|| "personalNonProfit".into()),
        ),
        allow_excessively_violent_usage: Some(m.allow_excessively_violent_usage.unwrap_or(false)),
        allow_excessively_sexual_usage: Some(m.allow_excessively_sexual_usage.unwrap_or(false)),
        allow_political_or_religious_usage: Some(
            m.allow_political_or_religious_usage.unwrap_or(false),
        ),
        allow_antisocial_or_hate_usage: Some(m.allow_antisocial_or_hate_usage.unwrap_or(false)),
        credit_notation: Some(m.credit_notation.unwrap_or_else(|| "required".into())),
        allow_redistribution: Some(m.allow_redistribution.unwrap_or(false)),
        modification: Some(m.modification.unwrap_or_else(|| "prohibited".into())),
        other_license_url: non_empty(m.other_license_url),
        vrm0_license_name: None,
        vrm0_other_permission_url: None,
    }
}

/// Parses `VRM.meta` (VRM 0.x) and maps its enums to the VRM 1.0 fields where they exist.
pub(crate) fn from_vrm0(
    value: Option<&serde_json::Value>,
    warnings: &mut Vec<LoadWarning>,
) -> Meta {
    let m: Vrm0Meta = parse_or_warn(value, VrmPart::Vrm0Meta, warnings).unwrap_or_default();
    let allow = |v: &Option<String>| v.as_deref().map(|v| v.eq_ignore_ascii_case("allow"));
    Meta {
        name: m.title.unwrap_or_default(),
        authors: non_empty(m.author).into_iter().collect(),
        version: non_empty(m.version),
        copyright_information: None,
        contact_information: non_empty(m.contact_information),
        references: non_empty(m.reference).into_iter().collect(),
        license_url: non_empty(m.other_license_url.clone()),
        avatar_permission: m.allowed_user_name.as_deref().map(|u| {
            match u {
                "Everyone" => "everyone",
                "ExplicitlyLicensedPerson" => "onlySeparatelyLicensedPerson",
                _ => "onlyAuthor",
            }
            .to_string()
        }),
        commercial_usage: allow(&m.commercial_ussage_name).map(|a| {
            if a {
                "corporation"
            } else {
                "personalNonProfit"
            }
            .to_string()
        }),
        allow_excessively_violent_usage: allow(&m.violent_ussage_name),
        allow_excessively_sexual_usage: allow(&m.sexual_ussage_name),
        allow_political_or_religious_usage: None,
        allow_antisocial_or_hate_usage: None,
        credit_notation: match m.license_name.as_deref() {
            Some("CC0") => Some("unnecessary".into()),
            Some(l) if l.starts_with("CC_BY") => Some("required".into()),
            _ => None,
        },
        allow_redistribution: m
            .license_name
            .as_deref()
            .map(|l| l != "Redistribution_Prohibited"),
        modification: match m.license_name.as_deref() {
            Some(l) if l.contains("_ND") => Some("prohibited".into()),
            _ => None,
        },
        other_license_url: None,
        vrm0_license_name: non_empty(m.license_name),
        vrm0_other_permission_url: non_empty(m.other_permission_url),
    }
}

impl Meta {
    /// Human-readable restrictions a streamer must know about ("commercial use not allowed").
    /// Empty when the licence is permissive or says nothing restrictive.
    pub fn license_warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        match self.avatar_permission.as_deref() {
            Some("onlyAuthor") => w.push("only the author may perform as this avatar".to_string()),
            Some("onlySeparatelyLicensedPerson") => {
                w.push("only separately licensed people may perform as this avatar".to_string());
            }
            _ => {}
        }
        match self.commercial_usage.as_deref() {
            Some("personalNonProfit") => w.push("commercial use not allowed".to_string()),
            Some("personalProfit") => w.push("corporate commercial use not allowed".to_string()),
            _ => {}
        }
        if self.credit_notation.as_deref() == Some("required") {
            w.push(match self.authors.first() {
                Some(a) => format!("credit required ({a})"),
                None => "credit required".to_string(),
            });
        }
        if self.allow_redistribution == Some(false) {
            w.push("redistribution not allowed".to_string());
        }
        if self.modification.as_deref() == Some("prohibited") {
            w.push("modification not allowed".to_string());
        }
        if self.allow_excessively_violent_usage == Some(false) {
            w.push("excessively violent use not allowed".to_string());
        }
        if self.allow_excessively_sexual_usage == Some(false) {
            w.push("excessively sexual use not allowed".to_string());
        }
        if self.allow_political_or_religious_usage == Some(false) {
            w.push("political or religious use not allowed".to_string());
        }
        if self.allow_antisocial_or_hate_usage == Some(false) {
            w.push("antisocial or hateful use not allowed".to_string());
        }
        if let Some(url) = &self.other_license_url {
            w.push(format!("further licence terms: {url}"));
        }
        match self.vrm0_license_name.as_deref() {
            Some("Redistribution_Prohibited") => {
                w.push("licence: redistribution prohibited".to_string());
            }
            Some("Other") => w.push(match &self.license_url {
                Some(url) => format!("custom licence, read it before use: {url}"),
                None => "custom licence (no URL given)".to_string(),
            }),
            _ => {}
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vrm1_defaults_are_restrictive_and_warned() {
        let meta = from_vrm1(
            Some(&serde_json::json!({ "name": "x", "authors": ["A"] })),
            &mut Vec::new(),
        );
        let warnings = meta.license_warnings();
        assert!(
            warnings.contains(&"commercial use not allowed".to_string()),
            "{warnings:?}"
        );
        assert!(
            warnings.contains(&"credit required (A)".to_string()),
            "{warnings:?}"
        );
        assert!(warnings.contains(&"only the author may perform as this avatar".to_string()));
        assert_eq!(warnings.len(), 9, "{warnings:?}");
    }

    #[test]
    fn vrm0_enums_map_to_vrm1_fields() {
        let json = serde_json::json!({ "title": "T", "author": "B", "allowedUserName": "Everyone",
            "commercialUssageName": "Disallow", "violentUssageName": "Allow", "sexualUssageName": "Disallow",
            "licenseName": "CC_BY_ND" });
        let meta = from_vrm0(Some(&json), &mut Vec::new());
        assert_eq!(meta.name, "T");
        assert_eq!(meta.avatar_permission.as_deref(), Some("everyone"));
        assert_eq!(
            meta.license_warnings(),
            vec![
                "commercial use not allowed",
                "credit required (B)",
                "modification not allowed",
                "excessively sexual use not allowed"
            ]
        );
    }
}
