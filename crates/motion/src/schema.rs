//! How the columns of a logged CSV map onto forcegen's demonstration schema, and the
//! units they were logged in.
//!
//! The schema's column names are roles: `t` (time), and for every axis `x_<axis>`
//! (position), `v_<axis>` (velocity), `a_<axis>` (acceleration) and `f_<axis>` (force).
//! A [`ColumnMap`] `x_y=tool_py` reads the file's column `tool_py` as the position of
//! axis `y`; [`Units`] say what unit each role was logged in (`x=mm`: every position is
//! in millimetres), and reading converts to SI (s, m, m/s, m/s², N). Applied to a table
//! by [`Schema::apply`], before anything else reads it.

use std::str::FromStr;

use crate::error::{Error, Result};
use crate::table::Table;

/// The physical quantity of a role.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Time, role `t` (SI unit s).
    Time,
    /// Position, role `x` (m).
    Length,
    /// Velocity, role `v` (m/s).
    Velocity,
    /// Acceleration, role `a` (m/s²).
    Acceleration,
    /// Force, role `f` (N).
    Force,
}

impl Quantity {
    /// The role letter of this quantity (`t`, `x`, `v`, `a`, `f`).
    pub fn role(self) -> &'static str {
        match self {
            Self::Time => "t",
            Self::Length => "x",
            Self::Velocity => "v",
            Self::Acceleration => "a",
            Self::Force => "f",
        }
    }

    fn of_role(role: &str) -> Option<Self> {
        Some(match role {
            "t" => Self::Time,
            "x" => Self::Length,
            "v" => Self::Velocity,
            "a" => Self::Acceleration,
            "f" => Self::Force,
            _ => return None,
        })
    }
}

/// Every unit a column can be logged in: name, quantity, factor to the SI unit.
pub const UNITS: &[(&str, Quantity, f64)] = &[
    ("s", Quantity::Time, 1.0),
    ("ms", Quantity::Time, 1e-3),
    ("us", Quantity::Time, 1e-6),
    ("ns", Quantity::Time, 1e-9),
    ("m", Quantity::Length, 1.0),
    ("cm", Quantity::Length, 1e-2),
    ("mm", Quantity::Length, 1e-3),
    ("um", Quantity::Length, 1e-6),
    ("m/s", Quantity::Velocity, 1.0),
    ("cm/s", Quantity::Velocity, 1e-2),
    ("mm/s", Quantity::Velocity, 1e-3),
    ("m/s^2", Quantity::Acceleration, 1.0),
    ("cm/s^2", Quantity::Acceleration, 1e-2),
    ("mm/s^2", Quantity::Acceleration, 1e-3),
    ("N", Quantity::Force, 1.0),
    ("mN", Quantity::Force, 1e-3),
    ("kN", Quantity::Force, 1e3),
];

fn unit_names(q: Quantity) -> String {
    UNITS.iter().filter(|u| u.1 == q).map(|u| u.0).collect::<Vec<_>>().join(", ")
}

/// The unit a role was logged in, as one factor to SI per role; SI by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Units {
    factors: [f64; 5],
    names: [&'static str; 5],
}

impl Default for Units {
    fn default() -> Self {
        Self { factors: [1.0; 5], names: ["s", "m", "m/s", "m/s^2", "N"] }
    }
}

fn slot(q: Quantity) -> usize {
    match q {
        Quantity::Time => 0,
        Quantity::Length => 1,
        Quantity::Velocity => 2,
        Quantity::Acceleration => 3,
        Quantity::Force => 4,
    }
}

impl Units {
    /// Sets the unit of a role from `role=unit` (`t=ms`, `x=mm`, `f=N`; the units are
    /// those of [`UNITS`]). A unit of another quantity (`x=ms`) is an error.
    pub fn set(&mut self, spec: &str) -> Result<()> {
        let bad = |reason: String| Error::Schema(format!("unit `{spec}`: {reason}"));
        let (role, unit) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected ROLE=UNIT, such as x=mm or t=ms".into()))?;
        let (role, unit) = (role.trim(), unit.trim());
        let q = Quantity::of_role(role)
            .ok_or_else(|| bad(format!("the role `{role}` is not one of t, x, v, a, f")))?;
        let &(name, _, factor) =
            UNITS.iter().find(|u| u.0 == unit && u.1 == q).ok_or_else(|| {
                bad(format!("`{unit}` is not a unit of role `{role}` (one of {})", unit_names(q)))
            })?;
        self.factors[slot(q)] = factor;
        self.names[slot(q)] = name;
        Ok(())
    }

    /// The factor that turns a value of quantity `q` as logged into SI.
    pub fn factor(&self, q: Quantity) -> f64 {
        self.factors[slot(q)]
    }

    /// The name of the unit of quantity `q` (`mm`, …).
    pub fn name(&self, q: Quantity) -> &'static str {
        self.names[slot(q)]
    }

    /// Whether every role is in SI.
    pub fn is_si(&self) -> bool {
        self.factors == [1.0; 5]
    }
}

/// One column of the file read as one role of the schema: `role=column`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnMap {
    /// The schema's column: `t`, `x_<axis>`, `v_<axis>`, `a_<axis>` or `f_<axis>`.
    pub role: String,
    /// The column of the file.
    pub source: String,
}

impl FromStr for ColumnMap {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let (role, source) = s.split_once('=').ok_or_else(|| {
            format!("`{s}`: expected ROLE=COLUMN, such as x_y=tool_py or t=stamp")
        })?;
        let (role, source) = (role.trim(), source.trim());
        check_role(role).map_err(|e| format!("`{s}`: {e}"))?;
        if source.is_empty() {
            return Err(format!("`{s}`: no file column after `=`"));
        }
        Ok(Self { role: role.into(), source: source.into() })
    }
}

fn check_role(role: &str) -> std::result::Result<Quantity, String> {
    if role == "t" {
        return Ok(Quantity::Time);
    }
    let bad = || {
        format!(
            "`{role}` is not a role of the schema (t, or x_<axis>, v_<axis>, a_<axis>, \
             f_<axis> with an axis name)"
        )
    };
    let (kind, axis) = role.split_once('_').ok_or_else(bad)?;
    match Quantity::of_role(kind) {
        Some(q) if q != Quantity::Time && !axis.is_empty() => Ok(q),
        _ => Err(bad()),
    }
}

/// The quantity of a header of the schema (`x_n` is a length), `None` for any other.
pub fn quantity_of(header: &str) -> Option<Quantity> {
    check_role(header).ok()
}

/// Column mappings and units: how a logged CSV is read as a demonstration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Schema {
    /// Columns of the file read as roles, in this order.
    pub columns: Vec<ColumnMap>,
    /// The units of the roles as logged.
    pub units: Units,
}

impl Schema {
    /// Whether this schema changes nothing (no mappings, SI units).
    pub fn is_identity(&self) -> bool {
        self.columns.is_empty() && self.units.is_si()
    }

    /// The table in the schema's names and SI units: every mapped role takes its file
    /// column's values (a file column already named like the role is dropped), mapped
    /// roles come after the file's columns in mapping order, and every role column is
    /// multiplied by its unit's factor. Other columns are kept as they are.
    pub fn apply(&self, table: &Table) -> Result<Table> {
        if self.is_identity() {
            return Ok(table.clone());
        }
        let err = |column: Option<String>, message: String| Error::Csv {
            file: table.source().to_path_buf(),
            line: Some(1),
            column,
            message,
        };
        for (k, m) in self.columns.iter().enumerate() {
            check_role(&m.role).map_err(|e| err(None, e))?;
            if self.columns[..k].iter().any(|o| o.role == m.role) {
                return Err(err(None, format!("the role `{}` is mapped twice", m.role)));
            }
            if table.get(&m.source).is_none() {
                return Err(err(
                    Some(m.source.clone()),
                    format!(
                        "missing column, mapped to `{}` (the header has: {})",
                        m.role,
                        table.headers().join(", ")
                    ),
                ));
            }
        }
        let mut headers = Vec::new();
        let mut columns = Vec::new();
        for (h, c) in table.headers().iter().zip(table.columns()) {
            if !self.columns.iter().any(|m| &m.role == h) {
                headers.push(h.clone());
                columns.push(c.clone());
            }
        }
        for m in &self.columns {
            headers.push(m.role.clone());
            columns.push(table.get(&m.source).map(<[f64]>::to_vec).unwrap_or_default());
        }
        for (h, c) in headers.iter().zip(columns.iter_mut()) {
            if let Some(q) = quantity_of(h) {
                let factor = self.units.factor(q);
                if factor != 1.0 {
                    c.iter_mut().for_each(|v| *v *= factor);
                }
            }
        }
        Ok(Table::new(headers, columns)?.with_source(table.source()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table::from_reader(
            "stamp_ms,tool_py,x_y,fy_mN,other\n0,10,9,500,1\n2,20,9,1500,1\n".as_bytes(),
            "log.csv".as_ref(),
            true,
        )
        .unwrap()
    }

    #[test]
    fn maps_and_converts() {
        let mut s = Schema {
            columns: vec![
                "t=stamp_ms".parse().unwrap(),
                "x_y=tool_py".parse().unwrap(),
                "f_y=fy_mN".parse().unwrap(),
            ],
            ..Default::default()
        };
        for u in ["t=ms", "x=mm", "f=mN"] {
            s.units.set(u).unwrap();
        }
        let t = s.apply(&table()).unwrap();
        assert_eq!(t.headers(), ["stamp_ms", "tool_py", "fy_mN", "other", "t", "x_y", "f_y"]);
        assert_eq!(t.column("t").unwrap(), [0.0, 2e-3]);
        assert_eq!(t.column("x_y").unwrap(), [10.0 * 1e-3, 20.0 * 1e-3]);
        assert_eq!(t.column("f_y").unwrap(), [0.5, 1.5]);
        assert_eq!(t.column("other").unwrap(), [1.0, 1.0]);
        assert_eq!(t.source(), std::path::Path::new("log.csv"));
    }

    #[test]
    fn refuses_what_it_cannot_read() {
        let e = "q_y=a".parse::<ColumnMap>().unwrap_err();
        assert!(e.contains("not a role"), "{e}");
        let e = "x_=a".parse::<ColumnMap>().unwrap_err();
        assert!(e.contains("not a role"), "{e}");
        assert!("x_y".parse::<ColumnMap>().unwrap_err().contains("ROLE=COLUMN"));
        let mut u = Units::default();
        let e = u.set("x=ms").unwrap_err().to_string();
        assert!(e.contains("`ms` is not a unit of role `x`") && e.contains("mm"), "{e}");
        assert!(u.set("q=m").unwrap_err().to_string().contains("not one of t, x, v, a, f"));
        let s = Schema { columns: vec!["x_y=nope".parse().unwrap()], ..Default::default() };
        let e = s.apply(&table()).unwrap_err().to_string();
        assert!(e.contains("log.csv") && e.contains("`nope`") && e.contains("tool_py"), "{e}");
        let twice = Schema {
            columns: vec!["x_y=tool_py".parse().unwrap(), "x_y=other".parse().unwrap()],
            ..Default::default()
        };
        assert!(twice.apply(&table()).unwrap_err().to_string().contains("mapped twice"));
    }
}
