//! [`ByTick`]: the values of the last two ticks, kept by tick parity.
//!
//! A service pairs inputs of the same tick that arrive on different topics (a map stack with its
//! tracks, a state with the tracks and the fleet's previous plans). One slot is not enough: a
//! fast peer may already have sent tick k+1 — or planned tick k — before the slow side has used
//! tick k. In lockstep nobody runs two ticks ahead, so two slots always suffice.

/// See the module docs.
#[derive(Debug, Clone, Default)]
pub struct ByTick<T> {
    slots: [(Option<u64>, T); 2],
}

impl<T> ByTick<T> {
    /// Overwrites the slot of `tick` with `fill`; the slot counts as tick `tick` only if `fill`
    /// succeeds (a refused message leaves no stale value behind).
    pub fn fill<E>(
        &mut self,
        tick: u64,
        fill: impl FnOnce(&mut T) -> Result<(), E>,
    ) -> Result<(), E> {
        let slot = &mut self.slots[(tick % 2) as usize];
        slot.0 = None;
        fill(&mut slot.1)?;
        slot.0 = Some(tick);
        Ok(())
    }

    /// The value of `tick`, if it is held.
    pub fn get(&self, tick: u64) -> Option<&T> {
        let (t, v) = &self.slots[(tick % 2) as usize];
        (*t == Some(tick)).then_some(v)
    }

    /// True when `tick`'s slot already holds a later tick: `tick` can no longer be matched.
    pub fn passed(&self, tick: u64) -> bool {
        self.slots[(tick % 2) as usize].0.is_some_and(|t| t > tick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(x: u32) -> impl FnOnce(&mut u32) -> Result<(), &'static str> {
        move |v| {
            *v = x;
            Ok(())
        }
    }

    #[test]
    fn keeps_two_ticks_and_forgets_refused_ones() {
        let mut b = ByTick::<u32>::default();
        b.fill(4, set(40)).unwrap();
        b.fill(5, set(50)).unwrap();
        assert_eq!((b.get(4), b.get(5), b.get(6)), (Some(&40), Some(&50), None));
        b.fill(6, set(60)).unwrap();
        assert_eq!((b.get(4), b.get(6)), (None, Some(&60)));
        assert!(b.passed(4) && !b.passed(5) && !b.passed(8));
        assert_eq!(b.fill(7, |_| Err("bad")), Err("bad"));
        assert_eq!(b.get(5), None);
    }
}
