//! `robots/<robot>/motions.toml`: every motion parameter with value, unit, min and max.
//!
//! Each section (`[stance]`, `[front]`, …) holds one entry per parameter:
//! `key = { value = …, unit = "…", min = …, max = … }`. Loading reports every problem at once
//! (unknown or missing keys, wrong units, `min ≥ max`, bounds outside the hard limits, values
//! outside `[min, max]`). [`MotionConfig::set`] applies an override (from the optimizer) with the
//! same checks; [`MotionConfig::params`] turns the entries into the `Copy` structs the engine uses.
//!
//! RT contract: setup only.

use std::path::Path;

use toml::Table;

use super::params::{
    Back, Descend, Front, ParamSet, ParamSpec, Rise, Side, Stabilizer, Stance, Walkready,
};
use crate::problems::{Problems, Reader, join};

/// Every section in file order, with its declarations.
pub const SECTIONS: [(&str, &[ParamSpec]); 8] = [
    (Stance::SECTION, Stance::SPECS),
    (Front::SECTION, Front::SPECS),
    (Back::SECTION, Back::SPECS),
    (Side::SECTION, Side::SPECS),
    (Rise::SECTION, Rise::SPECS),
    (Descend::SECTION, Descend::SPECS),
    (Walkready::SECTION, Walkready::SPECS),
    (Stabilizer::SECTION, Stabilizer::SPECS),
];

/// One parameter as loaded (file units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Section name.
    pub section: &'static str,
    /// Declaration.
    pub spec: ParamSpec,
    /// Current value.
    pub value: f64,
    /// Search-space lower bound.
    pub min: f64,
    /// Search-space upper bound.
    pub max: f64,
}

/// All motion parameters of one robot, resolved into typed structs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionParams {
    /// Standing pose and shared geometry.
    pub stance: Stance,
    /// Front stand-up.
    pub front: Front,
    /// Back stand-up.
    pub back: Back,
    /// Side roll-over.
    pub side: Side,
    /// Final rise.
    pub rise: Rise,
    /// Sit-down.
    pub descend: Descend,
    /// Move to standing.
    pub walkready: Walkready,
    /// Stabilizer gains.
    pub stabilizer: Stabilizer,
}

/// The parameters of one robot as loaded from its `motions.toml`.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionConfig {
    entries: Vec<Entry>,
}

/// An override that was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// No such section or key.
    #[error("unknown parameter {0}")]
    Unknown(String),
    /// Value outside the parameter's search space.
    #[error("{name} = {value} is outside [{min}, {max}] {unit}")]
    OutOfRange {
        /// `section.key`.
        name: String,
        /// Requested value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// Unit symbol.
        unit: &'static str,
    },
}

impl MotionConfig {
    /// Loads and validates `path`.
    pub fn load(path: &Path) -> Result<MotionConfig, Problems> {
        let mut rd = Reader::new(path);
        let Some(root) = rd.parse_file() else {
            return Err(Problems(rd.take()));
        };
        Self::from_table(&mut rd, &root)
    }

    /// Parses and validates `text` as if read from `path` (for messages).
    pub fn parse(path: &Path, text: &str) -> Result<MotionConfig, Problems> {
        let mut rd = Reader::new(path);
        let Some(root) = rd.parse_str(text) else {
            return Err(Problems(rd.take()));
        };
        Self::from_table(&mut rd, &root)
    }

    fn from_table(rd: &mut Reader, root: &Table) -> Result<MotionConfig, Problems> {
        let names: Vec<&str> = SECTIONS.iter().map(|(s, _)| *s).collect();
        rd.unknown_keys(root, "", &names);
        let mut entries = Vec::new();
        for (section, specs) in SECTIONS {
            let Some(table) = rd.table(root, "", section) else {
                continue;
            };
            let keys: Vec<&str> = specs.iter().map(|s| s.key).collect();
            rd.unknown_keys(table, section, &keys);
            for spec in specs {
                if let Some(e) = read_entry(rd, table, section, spec) {
                    entries.push(e);
                }
            }
        }
        if rd.is_clean() {
            Ok(MotionConfig { entries })
        } else {
            Err(Problems(rd.take()))
        }
    }

    /// Every parameter, in file order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entries of one section.
    pub fn section(&self, section: &str) -> impl Iterator<Item = &Entry> {
        self.entries.iter().filter(move |e| e.section == section)
    }

    /// Sets `section.key` to `value` (file units), within its `[min, max]`.
    pub fn set(&mut self, section: &str, key: &str, value: f64) -> Result<(), OverrideError> {
        let name = format!("{section}.{key}");
        let e = self
            .entries
            .iter_mut()
            .find(|e| e.section == section && e.spec.key == key)
            .ok_or_else(|| OverrideError::Unknown(name.clone()))?;
        if !(value.is_finite() && value >= e.min && value <= e.max) {
            return Err(OverrideError::OutOfRange {
                name,
                value,
                min: e.min,
                max: e.max,
                unit: e.spec.unit.symbol(),
            });
        }
        e.value = value;
        Ok(())
    }

    /// The typed parameter structs (SI units).
    pub fn params(&self) -> MotionParams {
        MotionParams {
            stance: self.typed(),
            front: self.typed(),
            back: self.typed(),
            side: self.typed(),
            rise: self.typed(),
            descend: self.typed(),
            walkready: self.typed(),
            stabilizer: self.typed(),
        }
    }

    fn typed<P: ParamSet>(&self) -> P {
        let si: Vec<f64> = self
            .section(P::SECTION)
            .map(|e| e.spec.unit.to_si(e.value))
            .collect();
        P::from_si(&si)
    }
}

fn read_entry(
    rd: &mut Reader,
    table: &Table,
    section: &'static str,
    spec: &ParamSpec,
) -> Option<Entry> {
    let path = join(section, spec.key);
    let t = rd.table(table, section, spec.key)?;
    rd.unknown_keys(t, &path, &["value", "unit", "min", "max"]);
    let unit = rd.string(t, &path, "unit");
    let (value, min, max) = (
        rd.number(t, &path, "value"),
        rd.number(t, &path, "min"),
        rd.number(t, &path, "max"),
    );
    if let Some(u) = &unit
        && u != spec.unit.symbol()
    {
        rd.report(
            &join(&path, "unit"),
            u,
            format!("wrong unit: expected \"{}\"", spec.unit.symbol()),
        );
    }
    let (value, min, max) = (value?, min?, max?);
    let mut ok = true;
    if min >= max {
        rd.report(
            &path,
            format!("min {min}, max {max}"),
            "min must be below max",
        );
        ok = false;
    }
    if min < spec.hard_min || max > spec.hard_max {
        rd.report(
            &path,
            format!("min {min}, max {max}"),
            format!(
                "bounds must lie within [{}, {}] {}",
                spec.hard_min,
                spec.hard_max,
                spec.unit.symbol()
            ),
        );
        ok = false;
    }
    if !(min..=max).contains(&value) {
        rd.report(
            &join(&path, "value"),
            value,
            format!("outside its own range [{min}, {max}]"),
        );
        ok = false;
    }
    (ok && unit.is_some()).then_some(Entry {
        section,
        spec: *spec,
        value,
        min,
        max,
    })
}
