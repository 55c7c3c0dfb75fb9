//! Serde for path parameters (feature `serde`): each path is written as
//! its parameters and read back through its constructor, so that what is
//! read is validated like what is built.

use nalgebra::Vector3;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{CylinderRose, Line, Lissajous, Ring, RingCurve, Waypoints};

#[derive(Serialize, Deserialize)]
struct RingRepr {
    center: [f64; 3],
    radius: f64,
    period: f64,
}

impl<C: RingCurve> Serialize for Ring<C> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        RingRepr {
            center: self.center.into(),
            radius: self.radius,
            period: self.period,
        }
        .serialize(serializer)
    }
}

impl<'de, C: RingCurve> Deserialize<'de> for Ring<C> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = RingRepr::deserialize(deserializer)?;
        Ring::new(Vector3::from(r.center), r.radius, r.period).map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
struct LissajousRepr {
    center: [f64; 3],
    amplitude: [f64; 2],
    frequency: [f64; 2],
    phase: f64,
    period: f64,
}

impl Serialize for Lissajous {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        LissajousRepr {
            center: self.center.into(),
            amplitude: self.amplitude,
            frequency: self.frequency,
            phase: self.phase,
            period: self.period,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Lissajous {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = LissajousRepr::deserialize(deserializer)?;
        Lissajous::new(
            Vector3::from(r.center),
            r.amplitude,
            r.frequency,
            r.phase,
            r.period,
        )
        .map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
struct LineRepr {
    start: [f64; 3],
    end: [f64; 3],
    duration: f64,
}

impl Serialize for Line {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        LineRepr {
            start: self.start.into(),
            end: self.end.into(),
            duration: self.duration,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Line {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = LineRepr::deserialize(deserializer)?;
        Line::new(Vector3::from(r.start), Vector3::from(r.end), r.duration)
            .map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
struct RoseRepr {
    speed: f64,
    radius: f64,
    petals: f64,
    height: f64,
}

impl Serialize for CylinderRose {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        RoseRepr {
            speed: self.speed,
            radius: self.radius,
            petals: self.petals,
            height: self.height,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for CylinderRose {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = RoseRepr::deserialize(deserializer)?;
        CylinderRose::new(r.speed, r.radius, r.petals, r.height).map_err(D::Error::custom)
    }
}

#[derive(Serialize, Deserialize)]
struct WaypointsRepr {
    times: Vec<f64>,
    points: Vec<[f64; 3]>,
    /// 2 for planar rows (`t, x, y`), 3 otherwise.
    #[serde(default = "three")]
    dimension: usize,
}

fn three() -> usize {
    3
}

impl Serialize for Waypoints {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        WaypointsRepr {
            times: self.times.clone(),
            points: self.points.iter().map(|&p| p.into()).collect(),
            dimension: self.dimension,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Waypoints {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let r = WaypointsRepr::deserialize(deserializer)?;
        if !(2..=3).contains(&r.dimension) {
            return Err(D::Error::custom(format!(
                "waypoints: dimension {} is neither 2 nor 3",
                r.dimension
            )));
        }
        let points = r.points.into_iter().map(Vector3::from).collect();
        Waypoints::with_dimension(r.times, points, r.dimension).map_err(D::Error::custom)
    }
}
