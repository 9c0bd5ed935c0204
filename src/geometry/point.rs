//! Points and poses as the scenario JSON writes them: `[x, y]` and `[x, y, theta]`, finite
//! numbers only, with errors that say which shape was expected.

use glam::DVec2;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// A point `[x, y]` in metres.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct P2(pub DVec2);

impl Serialize for P2 {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        [self.0.x, self.0.y].serialize(s)
    }
}

struct FixedVisitor<const N: usize>(&'static str);

impl<'de, const N: usize> Visitor<'de> for FixedVisitor<N> {
    type Value = [f64; N];
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.0)
    }
    fn visit_seq<A: SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> std::result::Result<Self::Value, A::Error> {
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            let v: f64 = seq
                .next_element()?
                .ok_or_else(|| de::Error::invalid_length(i, &self))?;
            if !v.is_finite() {
                return Err(de::Error::custom(format!(
                    "expected {}, got a non-finite number",
                    self.0
                )));
            }
            *slot = v;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(N + 1, &self));
        }
        Ok(out)
    }
}

impl<'de> Deserialize<'de> for P2 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let [x, y] = d.deserialize_seq(FixedVisitor::<2>("[x, y]"))?;
        Ok(P2(DVec2::new(x, y)))
    }
}

/// A robot pose `[x, y, theta]` (m, m, rad).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    /// Position (m).
    pub position: DVec2,
    /// Heading (rad, counter-clockwise from +x).
    pub theta: f64,
}

impl Serialize for Pose {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        [self.position.x, self.position.y, self.theta].serialize(s)
    }
}

impl<'de> Deserialize<'de> for Pose {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let [x, y, theta] = d.deserialize_seq(FixedVisitor::<3>("[x, y, theta]"))?;
        Ok(Pose {
            position: DVec2::new(x, y),
            theta,
        })
    }
}
