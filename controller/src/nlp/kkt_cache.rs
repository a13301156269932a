//! Reuse of the KKT matrix's symbolic analysis between solves of NLPs with the same sparsity.
//!
//! [`Kkt::new`] lays out the KKT pattern, orders it (AMD) and analyses the LDL^T (elimination
//! tree, row patterns of L, supernode runs): about 0.5 ms for a Ch. 5 OCP and 2-3 ms for the
//! Ch. 6 4-phase one, a tenth of a closed-loop interior-point solve. None of it depends on
//! values, only on the NLP's dimensions, the Jacobian structure, the Hessian blocks and which
//! variables are fixed. An MPC solves OCPs of the same structure again and again (same region
//! count and the same rows per region: in test case 1 at 20 m/s, 95 OCPs have 55 patterns),
//! so the solver keeps the analysed matrices of the last few patterns and starts a solve from
//! a copy of the one that matches (acados likewise sets its structures up once per problem
//! size, at solver creation). A match is exact (every index compared, not just a hash), and the copy is taken
//! before the matrix was ever filled, so a solve from the cache is bit-identical to one
//! without it.

use super::kkt::Kkt;
use super::Nlp;
use std::collections::VecDeque;
use std::hash::{Hash, Hasher};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Analysed KKT matrices of the most recently used sparsity patterns (least recently used
/// dropped first). Shared between threads: the lock is held only to find or insert an entry.
pub struct KktCache {
    capacity: usize,
    entries: Mutex<VecDeque<Entry>>,
    hits: AtomicU64,
    misses: AtomicU64,
}

struct Entry {
    key: Key,
    kkt: Kkt,
}

/// Everything [`Kkt::new`] reads from the NLP.
struct Key {
    hash: u64,
    n: usize,
    m: usize,
    fixed: Vec<bool>,
    jac: Vec<(usize, usize)>,
    hess: Vec<Vec<Vec<usize>>>,
}

fn hash_of<P: Nlp + ?Sized>(nlp: &P, fixed: &[bool]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (nlp.n(), nlp.m()).hash(&mut h);
    fixed.hash(&mut h);
    nlp.jac_structure().hash(&mut h);
    for b in nlp.hess_blocks() {
        b.coords.hash(&mut h);
    }
    h.finish()
}

impl Key {
    fn matches<P: Nlp + ?Sized>(&self, hash: u64, nlp: &P, fixed: &[bool]) -> bool {
        self.hash == hash
            && self.n == nlp.n()
            && self.m == nlp.m()
            && self.fixed == fixed
            && self.jac == nlp.jac_structure()
            && self.hess.len() == nlp.hess_blocks().len()
            && self.hess.iter().zip(nlp.hess_blocks()).all(|(a, b)| *a == b.coords)
    }
}

impl Default for KktCache {
    /// Sixteen patterns (a Ch. 6 4-phase entry, matrix pattern, factor storage and key, is
    /// under 1 MB).
    fn default() -> Self {
        Self::new(16)
    }
}

impl KktCache {
    /// A cache of `capacity` patterns (0: every solve analyses its matrix anew).
    pub fn new(capacity: usize) -> Self {
        Self { capacity, entries: Mutex::new(VecDeque::new()), hits: AtomicU64::new(0), misses: AtomicU64::new(0) }
    }

    /// The analysed KKT matrix of `nlp` with the variables `fixed[j]` left out: a copy of the
    /// cached one when the pattern was seen, else analysed now (and kept).
    pub(crate) fn kkt<P: Nlp + ?Sized>(&self, nlp: &P, fixed: &[bool]) -> Result<Kkt, String> {
        if self.capacity == 0 {
            return Kkt::new(nlp, fixed);
        }
        let hash = hash_of(nlp, fixed);
        {
            let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(i) = entries.iter().position(|e| e.key.matches(hash, nlp, fixed)) {
                let e = entries.remove(i).expect("index from position");
                let kkt = e.kkt.clone();
                entries.push_front(e);
                self.hits.fetch_add(1, Ordering::Relaxed);
                return Ok(kkt);
            }
        }
        self.misses.fetch_add(1, Ordering::Relaxed);
        let kkt = Kkt::new(nlp, fixed)?;
        let key = Key {
            hash,
            n: nlp.n(),
            m: nlp.m(),
            fixed: fixed.to_vec(),
            jac: nlp.jac_structure().to_vec(),
            hess: nlp.hess_blocks().iter().map(|b| b.coords.clone()).collect(),
        };
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        // Another thread may have analysed the same pattern meanwhile: keep one.
        if !entries.iter().any(|e| e.key.matches(hash, nlp, fixed)) {
            entries.push_front(Entry { key, kkt: kkt.clone() });
            entries.truncate(self.capacity);
        }
        Ok(kkt)
    }

    /// Solves that started from a cached analysis, and solves that analysed their matrix.
    pub fn hits_and_misses(&self) -> (u64, u64) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }

    /// Patterns held now.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nlp::{IpmSettings, IpmSolver, WarmStart};
    use crate::ocp::catalog::{self, Problem};
    use crate::ocp::{OcpModel, Transcription};
    use std::sync::Arc;

    fn transcribe<M: OcpModel>(p: Problem<M>) -> (Transcription<M>, WarmStart) {
        let g = p.guess.clone();
        let tr = Transcription::new(p.ocp).unwrap();
        let x = tr.initial_point(&g).unwrap();
        (tr, WarmStart { x, ..Default::default() })
    }

    /// A solve that starts from a cached analysis is the solve that analyses its own matrix,
    /// to the last bit; patterns are told apart exactly, and the oldest one goes first.
    #[test]
    fn a_cached_kkt_analysis_gives_the_same_solve_and_patterns_are_kept_apart() {
        let (ch5, w5) = transcribe(catalog::ch5_three_region(2, 5));
        let (bd, wbd) = transcribe(catalog::bryson_denham(2, 6));
        let (bd2, wbd2) = transcribe(catalog::bryson_denham(2, 7));
        let uncached = IpmSolver::with_cache(IpmSettings::default(), Arc::new(KktCache::new(0)));
        let reference = uncached.solve(&ch5, &w5);
        assert!(uncached.cache().is_empty());
        assert_eq!(uncached.cache().hits_and_misses(), (0, 0));

        let cache = Arc::new(KktCache::new(2));
        let solver = IpmSolver::with_cache(IpmSettings::default(), cache.clone());
        let first = solver.solve(&ch5, &w5);
        let again = solver.solve(&ch5, &w5);
        assert_eq!(cache.hits_and_misses(), (1, 1));
        for r in [&first, &again] {
            assert_eq!(r.status, reference.status);
            assert_eq!(r.stats.iterations, reference.stats.iterations);
            assert_eq!(r.objective.to_bits(), reference.objective.to_bits());
            assert!(r.x.iter().zip(&reference.x).all(|(a, b)| a.to_bits() == b.to_bits()));
            assert!(r.lambda.iter().zip(&reference.lambda).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
        // Another problem and another degree of the same problem are other patterns.
        let r_bd = solver.solve(&bd, &wbd);
        assert_eq!(cache.hits_and_misses(), (1, 2));
        solver.solve(&bd2, &wbd2);
        assert_eq!(cache.hits_and_misses(), (1, 3));
        assert_eq!(cache.len(), 2, "capacity 2: the Ch. 5 pattern was dropped");
        let r_bd_again = solver.solve(&bd, &wbd);
        assert_eq!(cache.hits_and_misses(), (2, 3));
        assert_eq!(r_bd.objective.to_bits(), r_bd_again.objective.to_bits());
        solver.solve(&ch5, &w5);
        assert_eq!(cache.hits_and_misses(), (2, 4), "the Ch. 5 pattern had been dropped");
        // A clone of the solver shares the cache, also from other threads (each with its own
        // transcription, as the MPC's).
        let clone = solver.clone();
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    let (tr, w) = transcribe(catalog::ch5_three_region(2, 5));
                    assert_eq!(clone.solve(&tr, &w).objective.to_bits(), reference.objective.to_bits());
                });
            }
        });
        assert_eq!(cache.hits_and_misses(), (4, 4));
    }

    /// The same structure with another variable fixed is another pattern (the KKT matrix
    /// leaves fixed variables out).
    #[test]
    fn fixing_a_variable_changes_the_pattern() {
        let (bd, _) = transcribe(catalog::bryson_denham(1, 4));
        let cache = KktCache::new(4);
        let n = bd.n();
        let free = vec![false; n];
        let mut one_fixed = free.clone();
        one_fixed[n - 1] = true;
        let a = cache.kkt(&bd, &free).unwrap();
        let b = cache.kkt(&bd, &one_fixed).unwrap();
        assert_eq!(cache.hits_and_misses(), (0, 2));
        assert_eq!(a.nf, n);
        assert_eq!(b.nf, n - 1);
        let c = cache.kkt(&bd, &free).unwrap();
        assert_eq!(c.nf, n);
        assert_eq!(cache.hits_and_misses(), (1, 2));
    }
}
