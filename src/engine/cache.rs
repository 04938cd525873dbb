//! The engine's one plan cache. Plans are built on first use, each under a
//! fresh id, and dropped least recently used first while their buffers
//! together exceed the budget (the plan just asked for always stays); the
//! backend is told to free a dropped plan's resources.

use crate::backend::{Backend, PlanId};
use crate::error::Result;
use crate::methods::{build_plan, PlanKey};
use crate::params::Params;
use crate::plan::Plan;
use std::collections::HashMap;

/// The plan cache's budget: plans are dropped, least recently used first,
/// while their buffers together exceed this (the plan in use always stays).
pub const PLAN_BUDGET_BYTES: u64 = 1 << 30;

/// A plan with the id its backend resources are kept under.
pub(super) struct Cached {
    pub(super) id: PlanId,
    pub(super) plan: Plan,
    last_used: u64,
}

/// Plans by key, with the eviction policy above.
pub(super) struct PlanCache {
    pub(super) plans: HashMap<PlanKey, Cached>,
    budget: u64,
    next_id: PlanId,
    clock: u64,
}

impl PlanCache {
    /// An empty cache that keeps plans while their buffers fit in `budget` bytes.
    pub(super) fn new(budget: u64) -> PlanCache {
        PlanCache {
            plans: HashMap::new(),
            budget,
            next_id: 0,
            clock: 0,
        }
    }

    /// Builds the plan on first use and drops old ones over the budget,
    /// telling the backend to free them.
    pub(super) fn get(
        &mut self,
        key: PlanKey,
        params: &Params,
        backend: &mut dyn Backend,
    ) -> Result<()> {
        self.clock += 1;
        if let Some(c) = self.plans.get_mut(&key) {
            c.last_used = self.clock;
            return Ok(());
        }
        let plan = build_plan(key, params)?;
        self.next_id += 1;
        self.plans.insert(
            key,
            Cached {
                id: self.next_id,
                plan,
                last_used: self.clock,
            },
        );
        loop {
            let total: u64 = self.plans.values().map(|c| c.plan.bytes()).sum();
            if total <= self.budget || self.plans.len() <= 1 {
                break;
            }
            let oldest = *self
                .plans
                .iter()
                .filter(|(k, _)| **k != key)
                .min_by_key(|(_, c)| c.last_used)
                .map(|(k, _)| k)
                .expect("more than one plan");
            let dropped = self.plans.remove(&oldest).expect("present");
            backend.release(dropped.id);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::scalar::ScalarBackend;
    use crate::methods::{Method, Role};

    fn key(m: &str) -> PlanKey {
        PlanKey {
            width: 64,
            height: 48,
            role: Role::Front(Method::parse(m).unwrap()),
        }
    }

    #[test]
    fn least_recently_used_plans_go_first_and_ids_are_never_reused() {
        let params = Params::default();
        let one = build_plan(key("edges-outlier"), &params).unwrap().bytes();
        // Room for two edges plans, not three.
        let mut cache = PlanCache::new(2 * one + one / 2);
        let mut backend = ScalarBackend::new();
        cache
            .get(key("edges-outlier"), &params, &mut backend)
            .unwrap();
        cache
            .get(key("edges-distance"), &params, &mut backend)
            .unwrap();
        cache
            .get(key("edges-outlier"), &params, &mut backend)
            .unwrap();
        let first = cache.plans[&key("edges-outlier")].id;
        cache
            .get(key("laws-outlier"), &params, &mut backend)
            .unwrap();
        // laws-outlier does not fit beside both: the least recently used
        // (edges-distance) goes first.
        assert!(!cache.plans.contains_key(&key("edges-distance")));
        assert!(cache.plans.contains_key(&key("laws-outlier")));
        cache.plans.clear();
        cache
            .get(key("edges-outlier"), &params, &mut backend)
            .unwrap();
        assert_ne!(
            cache.plans[&key("edges-outlier")].id,
            first,
            "a rebuilt plan gets a new id"
        );
        // A plan over the whole budget still runs: it is kept alone.
        let mut tiny = PlanCache::new(1);
        tiny.get(key("hsv-outlier"), &params, &mut backend).unwrap();
        tiny.get(key("rgb-outlier"), &params, &mut backend).unwrap();
        assert_eq!(tiny.plans.len(), 1);
        assert!(tiny.plans.contains_key(&key("rgb-outlier")));
    }
}
