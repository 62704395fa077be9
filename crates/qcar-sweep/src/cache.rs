//! Building each case's road without rebuilding what the cases share.
//!
//! Most roads build in nanoseconds; two hold data that is costly to make: the ISO 8608
//! road (its synthesised profile, milliseconds each) and the measured profile (a file to
//! read). A [`RoadCache`] keeps:
//! - the base road, built once: a case whose road equals the base road (the road is not
//!   varied, or varied back to it) clones it, which copies no profile data;
//! - synthesised ISO 8608 profiles by what they depend on ([`Synthesis`]: class, length,
//!   band, seed), so cases that differ in car parameters, speed or fade-in share one;
//! - the base's measured points, reused at any other speed (a sweep cannot change the
//!   file).
//!
//! The profile store is bounded: past [`RoadCache::BUDGET`] bytes it is emptied and
//! refilled, so a sweep over more seeds than fit rebuilds profiles (as it would without
//! a cache) instead of exhausting memory.

use qcar::error::positive;
use qcar::error::Error;
use qcar::road::{BuiltRoad, RandomProfile, RoadSpec, Synthesis};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The roads of a sweep's cases, built once each (see the module docs).
#[derive(Debug)]
pub struct RoadCache {
    base_spec: RoadSpec,
    base: BuiltRoad,
    profiles: Mutex<Profiles>,
}

#[derive(Debug, Default)]
struct Profiles {
    map: HashMap<Synthesis, Arc<RandomProfile>>,
    bytes: usize,
    built: usize,
}

impl RoadCache {
    /// Bytes of synthesised profiles kept (512 MiB: about 500 profiles of the default
    /// 250 m road).
    pub const BUDGET: usize = 512 << 20;

    /// Build the base road (a failure names the field under `road`).
    pub fn new(base: &RoadSpec) -> Result<Self, Error> {
        let cache = Self {
            base_spec: base.clone(),
            base: BuiltRoad::Sine(qcar::road::Sine {
                amplitude: 0.0,
                omega: 1.0,
            }),
            profiles: Mutex::new(Profiles::default()),
        };
        let built = cache.build_uncached(base)?;
        Ok(Self {
            base: built,
            ..cache
        })
    }

    /// The base road, as built.
    pub fn base(&self) -> &BuiltRoad {
        &self.base
    }

    /// Profiles synthesised so far (the base road's included).
    pub fn syntheses(&self) -> usize {
        self.lock().built
    }

    /// Validate `spec` without synthesising anything (errors name fields under `road`).
    pub fn check(&self, spec: &RoadSpec) -> Result<(), Error> {
        match spec {
            RoadSpec::Iso8608(s) => s.validate("road").map(|_| ()),
            RoadSpec::Profile(s) if self.same_file(s) => {
                positive("road.speed", s.speed).map(|_| ())
            }
            other => other.build("road").map(|_| ()),
        }
    }

    /// Build `spec`, sharing the data of equal roads.
    pub fn build(&self, spec: &RoadSpec) -> Result<BuiltRoad, Error> {
        if *spec == self.base_spec {
            return Ok(self.base.clone());
        }
        self.build_uncached(spec)
    }

    fn build_uncached(&self, spec: &RoadSpec) -> Result<BuiltRoad, Error> {
        match spec {
            RoadSpec::Iso8608(s) => Ok(BuiltRoad::Iso8608(
                s.build_with("road", |key| self.profile(key))?,
            )),
            RoadSpec::Profile(s) if self.same_file(s) => match &self.base {
                BuiltRoad::Profile(p) => Ok(BuiltRoad::Profile(qcar::road::Profile {
                    speed: positive("road.speed", s.speed)?,
                    ..p.clone()
                })),
                _ => spec.build("road"),
            },
            other => other.build("road"),
        }
    }

    fn same_file(&self, s: &qcar::road::ProfileSpec) -> bool {
        matches!((&self.base_spec, &self.base), (RoadSpec::Profile(b), BuiltRoad::Profile(_)) if b.file == s.file)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Profiles> {
        // A panic elsewhere while holding the lock leaves the map consistent (entries
        // are inserted whole), so a poisoned lock is still usable.
        self.profiles
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The profile of `key`, synthesised on first use. Synthesis happens outside the
    /// lock, so other threads are not held up; two threads may then both make the same
    /// profile, which costs time, not correctness.
    fn profile(&self, key: &Synthesis) -> Arc<RandomProfile> {
        if let Some(p) = self.lock().map.get(key) {
            return p.clone();
        }
        let p = Arc::new(key.synthesise());
        let mut store = self.lock();
        store.built += 1;
        if let Some(q) = store.map.get(key) {
            return q.clone();
        }
        let bytes = key.bytes();
        if store.bytes + bytes > Self::BUDGET {
            store.map.clear();
            store.bytes = 0;
        }
        store.bytes += bytes;
        store.map.insert(*key, p.clone());
        p
    }
}
