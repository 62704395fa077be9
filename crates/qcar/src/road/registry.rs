//! The registry of road kinds: for each kind its name, a one-line description and its
//! fields, each with its unit, its values, its default and a line of documentation.
//!
//! Each kind's entry lives in the kind's own file, beside its description struct, and
//! [`super::KINDS`] collects them. Everything that lists kinds or fields (the accepted
//! `type` names, a sweep's parameters, help texts, error messages) is derived from it;
//! tests check it against each kind's deserialiser, both ways, so the two cannot drift.

/// What values a field takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Domain {
    /// A number in the field's SI unit.
    Number,
    /// A whole number >= 0 (a seed).
    Integer,
    /// One of these names.
    Names(&'static [&'static str]),
    /// A file path.
    Path,
}

/// A field of a road kind, as written in a `[road]` table or the one-line form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RoadField {
    /// Name, as in the road's TOML table.
    pub name: &'static str,
    /// SI unit of a number (`m`, `rad/s`); empty for names, seeds and paths.
    pub unit: &'static str,
    /// Its values.
    pub domain: Domain,
    /// The value taken when the field is not given, as it would be written (`0.15`,
    /// `cosine`); [`NONE`] for a field that is simply absent then, [`REQUIRED`] for one
    /// that must be given.
    pub default: &'static str,
    /// What it is, in a few words.
    pub doc: &'static str,
}

/// [`RoadField::default`] of a field that is absent unless given.
pub const NONE: &str = "none";
/// [`RoadField::default`] of a field that must be given.
pub const REQUIRED: &str = "required";

/// A kind of road: the `type` of a `[road]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RoadKind {
    /// Name, as `type` takes it.
    pub name: &'static str,
    /// What the road is, in one line.
    pub description: &'static str,
    /// Its fields, in the order help texts list them.
    pub fields: &'static [RoadField],
}

impl RoadField {
    /// A numeric field.
    pub const fn number(
        name: &'static str,
        unit: &'static str,
        default: &'static str,
        doc: &'static str,
    ) -> Self {
        Self {
            name,
            unit,
            domain: Domain::Number,
            default,
            doc,
        }
    }

    /// A field taking one of `names`.
    pub const fn names(
        name: &'static str,
        names: &'static [&'static str],
        default: &'static str,
        doc: &'static str,
    ) -> Self {
        Self {
            name,
            unit: "",
            domain: Domain::Names(names),
            default,
            doc,
        }
    }

    /// `true` when the field must be given (it has no default).
    pub const fn is_required(&self) -> bool {
        same(self.default, REQUIRED)
    }
}

impl RoadKind {
    /// The field called `name`.
    pub fn field(&self, name: &str) -> Option<&'static RoadField> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// `true` when every field has a default: the kind can be built from its name alone
    /// (a measured profile needs its file).
    pub const fn has_defaults(&self) -> bool {
        let mut i = 0;
        while i < self.fields.len() {
            if self.fields[i].is_required() {
                return false;
            }
            i += 1;
        }
        true
    }

    /// The one-line form with every field that has a default value, at that value, as
    /// in `step:height=0.15,time=1` (a required field as `file=...`).
    pub fn example(&self) -> String {
        let fields: Vec<String> = self
            .fields
            .iter()
            .filter(|f| f.default != NONE)
            .map(|f| match f.default {
                REQUIRED => format!("{}=...", f.name),
                d => format!("{}={d}", f.name),
            })
            .collect();
        format!("{}:{}", self.name, fields.join(","))
    }
}

/// `a == b`, in constant contexts.
const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Number of the kinds in `kinds` that [`RoadKind::has_defaults`].
pub(super) const fn count_with_defaults(kinds: &[RoadKind]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < kinds.len() {
        if kinds[i].has_defaults() {
            n += 1;
        }
        i += 1;
    }
    n
}

/// The names of the first `N` kinds of `kinds`, or with `defaults_only` of the first `N`
/// that [`RoadKind::has_defaults`], in order.
pub(super) const fn names<const N: usize>(
    kinds: &[RoadKind],
    defaults_only: bool,
) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut n) = (0, 0);
    while i < kinds.len() && n < N {
        if !defaults_only || kinds[i].has_defaults() {
            out[n] = kinds[i].name;
            n += 1;
        }
        i += 1;
    }
    out
}

/// `kinds` with their fields, as a reference: for each kind a line with its name and
/// description, then one line per field with its unit, default and documentation (and
/// the names it takes).
pub(super) fn render(kinds: &[RoadKind]) -> String {
    let widest = |len: fn(&RoadField) -> usize| {
        kinds
            .iter()
            .flat_map(|k| k.fields)
            .map(len)
            .max()
            .unwrap_or(0)
    };
    let (width, unit_width) = (widest(|f| f.name.len()), widest(|f| f.unit.len()));
    let mut out = String::new();
    for k in kinds {
        out.push_str(&format!("{}: {}\n", k.name, k.description));
        for f in k.fields {
            let names = match f.domain {
                Domain::Names(n) => format!(" ({})", n.join(", ")),
                _ => String::new(),
            };
            let line = format!(
                "  {:width$}  {:unit_width$}  default {:8}  {}{names}",
                f.name, f.unit, f.default, f.doc
            );
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{Domain, RoadField, RoadKind, NONE};
    use crate::road::*;
    use serde::de::{self, DeserializeOwned, Visitor};

    /// A deserialiser that records the fields a struct's `Deserialize` accepts (serde
    /// hands them to `deserialize_struct`) and deserialises nothing.
    struct Fields(&'static [&'static str]);

    impl<'de> de::Deserializer<'de> for &mut Fields {
        type Error = de::value::Error;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("not a struct"))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Self::Error> {
            self.0 = fields;
            Err(de::Error::custom("recorded"))
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }

    fn accepted_by<T: DeserializeOwned>() -> &'static [&'static str] {
        let mut f = Fields(&[]);
        let _ = T::deserialize(&mut f);
        f.0
    }

    /// The fields the deserialiser of kind `kind` accepts.
    fn accepted(kind: &str) -> &'static [&'static str] {
        match kind {
            "sine" => accepted_by::<SineSpec>(),
            "step" => accepted_by::<StepSpec>(),
            "bump" => accepted_by::<BumpSpec>(),
            "pothole" => accepted_by::<PotholeSpec>(),
            "ramp" => accepted_by::<RampSpec>(),
            "chirp" => accepted_by::<ChirpSpec>(),
            "iso8608" => accepted_by::<Iso8608Spec>(),
            "profile" => accepted_by::<ProfileSpec>(),
            other => panic!("no deserialiser listed here for the kind {other}"),
        }
    }

    /// Values of a field's domain, as TOML.
    fn values(f: &RoadField) -> Vec<String> {
        match f.domain {
            Domain::Number => vec!["1.0".into(), "2".into()],
            Domain::Integer => vec!["3".into()],
            Domain::Names(names) => names.iter().map(|n| format!("{n:?}")).collect(),
            Domain::Path => vec!["\"x.csv\"".into()],
        }
    }

    /// A `[road]` table of `kind` with `extra` and its required fields not in `extra`.
    fn table(kind: &RoadKind, extra: &str) -> String {
        let mut t = format!("type = {:?}\n", kind.name);
        let given = |f: &RoadField| extra.starts_with(&format!("{} =", f.name));
        for f in kind.fields.iter().filter(|f| f.is_required() && !given(f)) {
            t.push_str(&format!("{} = {}\n", f.name, values(f)[0]));
        }
        t + extra
    }

    fn parse(text: &str) -> Result<RoadSpec, toml::de::Error> {
        toml::from_str(text)
    }

    #[test]
    fn the_registry_and_the_deserialisers_list_the_same_fields() {
        for kind in KINDS {
            let mut listed: Vec<&str> = kind.fields.iter().map(|f| f.name).collect();
            let mut taken = accepted(kind.name).to_vec();
            assert!(!taken.is_empty(), "{}: no fields recorded", kind.name);
            listed.sort_unstable();
            taken.sort_unstable();
            assert_eq!(listed, taken, "{}", kind.name);
            // Each field in a `[road]` table parses, with each of its names.
            for f in kind.fields {
                for v in values(f) {
                    let text = table(kind, &format!("{} = {v}\n", f.name));
                    let road = parse(&text).unwrap_or_else(|e| panic!("{text}: {e}"));
                    assert_eq!(road.kind(), kind.name);
                }
            }
            // And a field of no kind does not.
            assert!(parse(&table(kind, "bogus = 1.0\n")).is_err());
        }
        assert_eq!(
            RoadSpec::KINDS,
            KINDS.iter().map(|k| k.name).collect::<Vec<_>>()
        );
    }

    #[test]
    fn defaults_are_those_of_the_descriptions() {
        for kind in KINDS {
            let Some(road) = RoadSpec::default_of(kind.name) else {
                assert!(!kind.has_defaults(), "{}", kind.name);
                continue;
            };
            assert!(kind.has_defaults(), "{}", kind.name);
            assert_eq!(road.kind(), kind.name);
            assert!(RoadSpec::KINDS_WITH_DEFAULTS.contains(&kind.name));
            // A table naming only the type gives the same road.
            assert_eq!(parse(&table(kind, "")).expect("parses"), road);
            let toml::Value::Table(written) = toml::Value::try_from(&road).expect("serialises")
            else {
                panic!("{}: not a table", kind.name);
            };
            let built = road.build("road").expect("builds");
            for f in kind.fields {
                match written.get(f.name) {
                    Some(toml::Value::String(s)) => assert_eq!(f.default, s.as_str(), "{}", f.name),
                    Some(toml::Value::Float(x)) => {
                        assert_eq!(f.default.parse().ok(), Some(*x), "{}", f.name)
                    }
                    Some(toml::Value::Integer(i)) => {
                        assert_eq!(f.default.parse().ok(), Some(*i), "{}", f.name)
                    }
                    Some(v) => panic!("{}.{} = {v}", kind.name, f.name),
                    // Absent by default: either no value at all, or the one it stands for.
                    None if f.default == NONE => {}
                    None => {
                        let given = table(kind, &format!("{} = {}\n", f.name, f.default));
                        let road = parse(&given).expect("parses");
                        assert_eq!(road.build("road").expect("builds"), built, "{given}");
                    }
                }
            }
        }
        assert_eq!(RoadSpec::KINDS_WITH_DEFAULTS.len(), KINDS.len() - 1);
    }

    #[test]
    fn a_name_means_the_same_values_in_every_kind() {
        for a in KINDS.iter().flat_map(|k| k.fields) {
            for b in KINDS.iter().flat_map(|k| k.fields) {
                if a.name == b.name {
                    assert_eq!((a.domain, a.unit), (b.domain, b.unit), "{}", a.name);
                }
            }
        }
        for &s in SHAPES {
            assert!(BumpShape::from_name(s).is_some(), "{s}");
        }
        for &s in SWEEPS {
            assert!(Sweep::from_name(s).is_some(), "{s}");
        }
    }

    #[test]
    fn the_reference_text_lists_every_field() {
        let text = fields_text();
        for kind in KINDS {
            assert!(text.contains(&format!("{}: {}", kind.name, kind.description)));
            for f in kind.fields {
                assert!(text.contains(&format!("  {} ", f.name)), "{}", f.name);
            }
        }
        let step = kind("step").expect("known");
        assert_eq!(step.example(), "step:height=0.15,time=1");
        assert_eq!(
            kind("profile").expect("known").example(),
            "profile:file=...,speed=10"
        );
    }
}
