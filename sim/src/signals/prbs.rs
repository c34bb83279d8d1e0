//! Bit sequences for the PRBS signal: maximum-length LFSR sequences and seeded random bits, stored packed so a
//! bit is looked up by index in O(1) without allocation.

use rand::Rng;

/// Smallest supported LFSR order.
pub(crate) const MIN_ORDER: u32 = 2;
/// Largest supported LFSR order (period 16 777 215 bits).
pub(crate) const MAX_ORDER: u32 = 24;
/// Most bits stored for one signal (2 MiB).
pub(crate) const MAX_BITS: usize = 1 << 24;

/// Feedback taps (1-based register positions) of a maximal-length Fibonacci LFSR for each order, from Xilinx
/// application note XAPP052 (table 3). Maximality of every entry is checked exhaustively by the tests.
const TAPS: [&[u32]; 23] = [
    &[2, 1],
    &[3, 2],
    &[4, 3],
    &[5, 3],
    &[6, 5],
    &[7, 6],
    &[8, 6, 5, 4],
    &[9, 5],
    &[10, 7],
    &[11, 9],
    &[12, 6, 4, 1],
    &[13, 4, 3, 1],
    &[14, 5, 3, 1],
    &[15, 14],
    &[16, 15, 13, 4],
    &[17, 14],
    &[18, 11],
    &[19, 6, 2, 1],
    &[20, 17],
    &[21, 19],
    &[22, 21],
    &[23, 18],
    &[24, 23, 22, 17],
];

/// Feedback mask of the order-`order` LFSR (bit `t − 1` set for tap `t`), or `None` outside 2…24.
fn tap_mask(order: u32) -> Option<u32> {
    let index = usize::try_from(order.checked_sub(MIN_ORDER)?).ok()?;
    TAPS.get(index).map(|taps| taps.iter().fold(0, |mask, &t| mask | (1 << (t - 1))))
}

/// A Fibonacci LFSR: shifts left, feeding back the parity of the tapped bits; outputs its top bit.
#[derive(Debug, Clone, Copy)]
struct Lfsr {
    state: u32,
    mask: u32,
    order: u32,
}

impl Lfsr {
    fn new(order: u32, seed: u32) -> Option<Self> {
        let mask = tap_mask(order)?;
        let state = seed & ((1 << order) - 1);
        // The all-zero state is the one state outside the maximal cycle.
        Some(Self { state: if state == 0 { 1 } else { state }, mask, order })
    }

    fn next_bit(&mut self) -> bool {
        let out = (self.state >> (self.order - 1)) & 1 == 1;
        let feedback = (self.state & self.mask).count_ones() & 1;
        self.state = ((self.state << 1) | feedback) & ((1 << self.order) - 1);
        out
    }
}

/// A fixed sequence of bits, repeating with period `len`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct BitSequence {
    words: Vec<u64>,
    /// At least 1.
    len: usize,
}

impl BitSequence {
    /// The first `min(bits, 2^order − 1)` bits of an m-sequence started from a random state drawn from `rng`;
    /// it repeats with its period, so bit `k` is defined for every `k`. `None` for an unsupported order.
    pub(crate) fn maximum_length(order: u32, bits: usize, rng: &mut impl Rng) -> Option<Self> {
        let mut lfsr = Lfsr::new(order, rng.next_u32())?;
        let period = (1_usize << order) - 1;
        Some(Self::from_fn(bits.clamp(1, period), || lfsr.next_bit()))
    }

    /// `bits` independent fair bits drawn from `rng` (at least one).
    pub(crate) fn random(bits: usize, rng: &mut impl Rng) -> Self {
        let len = bits.max(1);
        let mut words: Vec<u64> = (0..len.div_ceil(64)).map(|_| rng.next_u64()).collect();
        if let Some(last) = words.last_mut()
            && !len.is_multiple_of(64)
        {
            *last &= (1 << (len % 64)) - 1;
        }
        Self { words, len }
    }

    fn from_fn(len: usize, mut bit: impl FnMut() -> bool) -> Self {
        let mut words = vec![0_u64; len.div_ceil(64)];
        for k in 0..len {
            if bit()
                && let Some(word) = words.get_mut(k / 64)
            {
                *word |= 1 << (k % 64);
            }
        }
        Self { words, len }
    }

    /// Bit `k` (wrapping at the stored length).
    pub(crate) fn bit(&self, k: usize) -> bool {
        let k = k.checked_rem(self.len).unwrap_or(0);
        self.words.get(k / 64).is_some_and(|word| (word >> (k % 64)) & 1 == 1)
    }

    /// Number of stored bits.
    pub(crate) fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng;

    #[test]
    fn every_tap_set_gives_a_maximal_period_with_the_balance_property() {
        for order in MIN_ORDER..=MAX_ORDER {
            let mut lfsr = Lfsr::new(order, 1).unwrap();
            let start = lfsr.state;
            let mut period = 0_u64;
            let mut ones = 0_u64;
            loop {
                ones += u64::from(lfsr.next_bit());
                period += 1;
                if lfsr.state == start {
                    break;
                }
                assert!(period < 1 << order, "order {order} cycles past 2^n − 1");
            }
            assert_eq!(period, (1 << order) - 1, "order {order}");
            // An m-sequence has 2^(n−1) ones and 2^(n−1) − 1 zeros per period.
            assert_eq!(ones, 1 << (order - 1), "order {order}");
        }
        assert!(tap_mask(1).is_none() && tap_mask(25).is_none());
    }

    #[test]
    fn sequences_wrap_at_their_length_and_depend_on_the_stream() {
        let mut a = rng::stream(1, "prbs");
        let mls = BitSequence::maximum_length(5, 1000, &mut a).unwrap();
        assert_eq!(mls.len(), 31);
        for k in 0..31 {
            assert_eq!(mls.bit(k), mls.bit(k + 31));
        }
        let random = BitSequence::random(130, &mut rng::stream(1, "prbs"));
        assert_eq!(random.len(), 130);
        assert_eq!(random, BitSequence::random(130, &mut rng::stream(1, "prbs")));
        assert_ne!(random, BitSequence::random(130, &mut rng::stream(2, "prbs")));
        assert!(BitSequence::maximum_length(30, 10, &mut a).is_none());
    }
}
