//! Exact copies of slot maps: live slots with their keys, and the order in which the map will
//! reuse its free slots.
//!
//! A resumed run must hand out the same handles as the run it continues (the dense index and
//! every later topology event follow slot order), so saving the live values is not enough: the
//! free list decides which slot the next insertion takes. slotmap keeps that list private (its
//! own serde format rebuilds it in index order, not in the order of the removals), so it is
//! read here by inserting into a clone until a fresh slot comes out, and rebuilt by removing the
//! free slots again in the opposite order (the list is last-in, first-out).

use serde::{Deserialize, Serialize};
use slotmap::{Key, KeyData, SecondaryMap, SlotMap};

/// Restoring more remove/insert cycles than this is refused as a corrupt checkpoint (a real run
/// reaches it only after 10⁸ removals from one map).
const MAX_CYCLES: u64 = 100_000_000;

/// A slot map as saved: its live entries and its free list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedSlots<T> {
    /// Each live slot's key (`KeyData::as_ffi`) and value, in slot order.
    pub live: Vec<(u64, T)>,
    /// The keys the next insertions will return, in that order, one per free slot.
    pub free: Vec<u64>,
}

fn ffi<K: Key>(key: K) -> u64 {
    key.data().as_ffi()
}

fn index_of(ffi: u64) -> u32 {
    (ffi & 0xffff_ffff) as u32
}

fn version_of(ffi: u64) -> u32 {
    (ffi >> 32) as u32
}

/// Saves `map`, converting each value with `save`; `placeholder` fills the probing clone.
pub fn save_slots<K: Key, V: Clone, T>(
    map: &SlotMap<K, V>,
    placeholder: V,
    save: impl Fn(&V) -> T,
) -> SavedSlots<T> {
    let live = map.iter().map(|(k, v)| (ffi(k), save(v))).collect();
    let mut probe = map.clone();
    let mut free = Vec::new();
    loop {
        let key = ffi(probe.insert(placeholder.clone()));
        // A slot never used before comes out at version 1: the free list is exhausted.
        if version_of(key) == 1 {
            break;
        }
        free.push(key);
    }
    SavedSlots { live, free }
}

/// Rebuilds the slot map [`save_slots`] saved: the same keys for the same values, the same free
/// list. An inconsistent record (two entries for one slot, impossible versions) is an error.
pub fn restore_slots<K: Key, V: Clone, T>(
    saved: SavedSlots<T>,
    placeholder: V,
    restore: impl Fn(T) -> V,
) -> Result<SlotMap<K, V>, String> {
    let corrupt = |why: &str| Err(format!("corrupt slot map record: {why}"));
    let slots = saved.live.len() + saved.free.len();
    // The occupied version each slot must reach before live values go in and free ones go out.
    let mut target = vec![0u32; slots + 1];
    for &(key, _) in &saved.live {
        let (i, v) = (index_of(key) as usize, version_of(key));
        if i == 0 || i > slots || target[i] != 0 || v % 2 == 0 {
            return corrupt("a live key is out of range, repeated or vacant");
        }
        target[i] = v;
    }
    for &key in &saved.free {
        let (i, v) = (index_of(key) as usize, version_of(key));
        // A reused slot returns version `vacant | 1`; it was occupied at `vacant - 1`.
        if i == 0 || i > slots || target[i] != 0 || v % 2 == 0 || v < 3 {
            return corrupt("a free key is out of range, repeated or never used");
        }
        target[i] = v - 2;
    }
    let cycles: u64 = target[1..].iter().map(|&v| u64::from(v / 2)).sum();
    if cycles > MAX_CYCLES {
        return corrupt("versions too high");
    }
    let mut map: SlotMap<K, V> = SlotMap::with_capacity_and_key(slots);
    let mut keys: Vec<K> = vec![K::null()];
    for _ in 0..slots {
        keys.push(map.insert(placeholder.clone()));
    }
    for (i, &version) in target.iter().enumerate().skip(1) {
        // Remove and re-insert at once: the slot goes to the head of the free list and comes
        // straight back, two versions on.
        while version_of(ffi(keys[i])) < version {
            map.remove(keys[i]);
            keys[i] = map.insert(placeholder.clone());
        }
    }
    for (key, value) in saved.live {
        map[K::from(KeyData::from_ffi(key))] = restore(value);
    }
    for &key in saved.free.iter().rev() {
        map.remove(keys[index_of(key) as usize]);
    }
    Ok(map)
}

/// A secondary map as saved: (key, value) in slot order.
pub fn save_secondary<K: Key, V, T>(
    map: &SecondaryMap<K, V>,
    save: impl Fn(&V) -> T,
) -> Vec<(u64, T)> {
    map.iter().map(|(k, v)| (ffi(k), save(v))).collect()
}

/// Rebuilds a secondary map saved by [`save_secondary`].
pub fn restore_secondary<K: Key, V, T>(
    saved: Vec<(u64, T)>,
    restore: impl Fn(T) -> V,
) -> SecondaryMap<K, V> {
    let mut map = SecondaryMap::new();
    for (key, value) in saved {
        map.insert(K::from(KeyData::from_ffi(key)), restore(value));
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    slotmap::new_key_type! { struct K; }

    fn roundtrip(map: &SlotMap<K, i32>) -> SlotMap<K, i32> {
        let saved = save_slots(map, 0, |v| *v);
        restore_slots(saved, 0, |v| v).unwrap()
    }

    #[test]
    fn a_restored_slot_map_hands_out_the_same_keys_in_the_same_order() {
        let mut map: SlotMap<K, i32> = SlotMap::with_key();
        let keys: Vec<K> = (0..10).map(|i| map.insert(i)).collect();
        // Removals out of index order, a reuse, more removals: a free list no rebuild in index
        // order reproduces.
        for &i in &[7, 2, 5] {
            map.remove(keys[i]);
        }
        let reused = map.insert(100);
        for &i in &[9, 0] {
            map.remove(keys[i]);
        }
        assert!(map.contains_key(reused));
        let mut copy = roundtrip(&map);
        assert_eq!(
            map.iter().collect::<Vec<_>>(),
            copy.iter().collect::<Vec<_>>()
        );
        for i in 0..6 {
            assert_eq!(map.insert(200 + i), copy.insert(200 + i), "insertion {i}");
        }
        assert_eq!(save_slots(&map, 0, |v| *v), save_slots(&copy, 0, |v| *v));
    }

    #[test]
    fn an_empty_or_full_map_round_trips() {
        let empty: SlotMap<K, i32> = SlotMap::with_key();
        assert_eq!(roundtrip(&empty).len(), 0);
        let mut full: SlotMap<K, i32> = SlotMap::with_key();
        let k = full.insert(1);
        full.remove(k);
        let mut copy = roundtrip(&full);
        assert_eq!(full.insert(5), copy.insert(5));
    }

    #[test]
    fn inconsistent_records_are_refused() {
        let saved = SavedSlots {
            live: vec![(1 | (1 << 32), 1), (1 | (3 << 32), 2)],
            free: vec![],
        };
        assert!(restore_slots::<K, i32, i32>(saved, 0, |v| v).is_err());
        let saved = SavedSlots {
            live: vec![],
            free: vec![1 | (u64::from(u32::MAX) << 32)],
        };
        assert!(restore_slots::<K, i32, i32>(saved, 0, |v| v).is_err());
    }
}
