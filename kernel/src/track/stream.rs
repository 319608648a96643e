//! The streamed stochastic track: four shaping filters sampled every Δx into a
//! fixed-capacity window that spans the vehicle plus look-ahead, read by any wheel at any
//! distance inside it (value and slope, cubic Hermite, C¹).
//!
//! Indexing is integer: sample n lies at s_n = S₀ + n·Δx with S₀ = [`STREAM_ORIGIN`]
//! (1 km before the layout origin, so a vehicle may start with its rear axles behind
//! s = 0) and Δx held as a [`Distance`]. The realisation therefore depends only on the
//! seed, the spectra and Δx — not on speed, time step, or where a run starts reading:
//! starting further along generates (and discards) the samples before the start once,
//! at construction.
//!
//! Work per [`IrregularityStream::advance`] is bounded by the window capacity `W` as long
//! as the new rear lies inside the current window; a rear beyond it (a jump) first
//! generates and discards the samples in between, linear in the jump. The simulations
//! never jump: a step's rear lies inside the window of the step before, and its front
//! must fit the window (see [`crate::envelope`], bounded work per step).

use super::defects::ValueSlope;
use super::filter::{FilterError, ShapingFilter};
use super::spectrum::{Channel, RationalPsd};
use crate::distance::Distance;
use crate::noise::GaussianStream;
use crate::scalar::Real;
use heapless::Deque;

/// Position of sample 0 [m].
pub const STREAM_ORIGIN_M: f64 = -1000.0;
/// Position of sample 0.
pub const STREAM_ORIGIN: Distance = Distance(-1000 * (1i64 << 32));

/// Finest and coarsest sample spacing accepted [m].
pub const MIN_DX: f64 = 0.001;
pub const MAX_DX: f64 = 10.0;

/// Why the stream could not be built or read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum StreamError {
    /// A channel's filter could not be built.
    Filter {
        channel: Channel,
        error: FilterError,
    },
    /// Δx outside [`MIN_DX`]…[`MAX_DX`] or not finite.
    BadSpacing,
    /// The window cannot hold the requested span: needs at least `needed` samples.
    WindowTooShort { needed: u32 },
    /// A position before the stream origin (−1 km) was requested.
    BeforeOrigin,
    /// A position outside the current window was read (advance the stream first).
    OutsideWindow,
    /// The sample counter would overflow (≈ 4.3e9 samples).
    EndOfTrack,
    /// The start position is beyond the range that construction fast-forwards (1e8 samples).
    StartTooFar,
    /// `advance` was given a front behind the rear.
    BadSpan,
}

impl core::fmt::Display for StreamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StreamError::Filter { channel, error } => {
                write!(f, "{} spectrum: {}", channel.name(), error)
            }
            StreamError::BadSpacing => {
                f.write_str("sample spacing dx must be finite and in 0.001..=10 m")
            }
            StreamError::WindowTooShort { needed } => {
                write!(
                    f,
                    "irregularity window too short: needs at least {needed} samples"
                )
            }
            StreamError::BeforeOrigin => f.write_str("position before the stream origin (-1000 m)"),
            StreamError::OutsideWindow => f.write_str("position outside the irregularity window"),
            StreamError::EndOfTrack => f.write_str("sample counter exhausted"),
            StreamError::StartTooFar => {
                f.write_str("start position too far from the origin to fast-forward")
            }
            StreamError::BadSpan => f.write_str("window front is behind its rear"),
        }
    }
}

impl core::error::Error for StreamError {}

/// One sample of all four channels: value [m] and slope [m/m] each.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample<T: Real> {
    pub value: [T; 4],
    pub slope: [T; 4],
}

/// Spectra of the four channels (None = the channel is zero) and the sample spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamParams {
    /// Per channel, in [`Channel`] order.
    pub spectra: [Option<RationalPsd>; 4],
    /// Sample spacing Δx [m].
    pub dx: f64,
    pub seed: u64,
}

/// The streamed irregularity window of capacity `W` samples.
#[derive(Clone, Debug)]
pub struct IrregularityStream<T: Real, const W: usize> {
    filters: [ShapingFilter<T>; 4],
    noise: [GaussianStream<T>; 4],
    window: Deque<Sample<T>, W>,
    /// Index of `window.front()`.
    first: u32,
    /// Index of the next sample to generate (= first + len).
    next: u32,
    dx: Distance,
    /// log2 of Δx in raw Q32.32 units when Δx is a power of two (0.25 m, 0.125 m …): the
    /// read's index is then a shift, not a 64-bit division (same integers).
    dx_shift: Option<u32>,
    inv_dx: T,
    dx_m: T,
}

/// Fast-forward limit at construction [samples].
const MAX_FAST_FORWARD: u64 = 100_000_000;

impl<T: Real, const W: usize> IrregularityStream<T, W> {
    /// Builds the four filters (stationary start) and positions the window so that it
    /// begins at or just before `rear`.
    pub fn new_checked(p: &StreamParams, rear: Distance) -> Result<Self, StreamError> {
        const { assert!(W >= 4, "window capacity must be at least 4 samples") };
        if !(p.dx.is_finite() && (MIN_DX..=MAX_DX).contains(&p.dx)) {
            return Err(StreamError::BadSpacing);
        }
        let dx = Distance::from_metres(p.dx);
        // Design with the spacing actually used (Δx rounded to 2^-32 m).
        let dx_used: f64 = dx.to_metres();
        let mut filters = [ShapingFilter::zero(); 4];
        let mut noise = [
            GaussianStream::new(p.seed, 0),
            GaussianStream::new(p.seed, 1),
            GaussianStream::new(p.seed, 2),
            GaussianStream::new(p.seed, 3),
        ];
        for (i, ch) in Channel::ALL.iter().enumerate() {
            if let Some(psd) = &p.spectra[i] {
                let n = &mut noise[i];
                filters[i] = ShapingFilter::new_checked(psd, dx_used, &mut || n.gaussian())
                    .map_err(|error| StreamError::Filter {
                        channel: *ch,
                        error,
                    })?;
            }
        }
        let mut s = Self {
            filters,
            noise,
            window: Deque::new(),
            first: 0,
            next: 0,
            dx,
            dx_shift: (dx.0 > 0 && (dx.0 as u64).is_power_of_two())
                .then(|| (dx.0 as u64).trailing_zeros()),
            inv_dx: T::from_f64(1.0 / dx_used),
            dx_m: T::from_f64(dx_used),
        };
        let start = s.index_of(rear)?;
        if start as u64 > MAX_FAST_FORWARD {
            return Err(StreamError::StartTooFar);
        }
        debug!("irregularity stream: fast-forward {} samples", start);
        for _ in 0..start {
            s.step_filters();
        }
        s.first = start;
        s.next = start;
        Ok(s)
    }

    /// Sample spacing [m].
    pub fn dx(&self) -> T {
        self.dx_m
    }

    /// Index of the sample at or before `s`.
    #[inline]
    fn index_of(&self, s: Distance) -> Result<u32, StreamError> {
        let d =
            s.0.checked_sub(STREAM_ORIGIN.0)
                .ok_or(StreamError::BeforeOrigin)?;
        if d < 0 {
            return Err(StreamError::BeforeOrigin);
        }
        let k = d.checked_div(self.dx.0).ok_or(StreamError::BadSpacing)?;
        u32::try_from(k).map_err(|_| StreamError::EndOfTrack)
    }

    #[inline]
    fn current(&self) -> Sample<T> {
        let mut out = Sample::default();
        for (i, f) in self.filters.iter().enumerate() {
            let (v, d) = f.output();
            out.value[i] = v;
            out.slope[i] = d;
        }
        out
    }

    #[inline]
    fn step_filters(&mut self) {
        for (f, n) in self.filters.iter_mut().zip(self.noise.iter_mut()) {
            f.advance(&mut || n.gaussian());
        }
    }

    /// Moves the window so it covers [`rear`, `front`]: drops samples before `rear`'s
    /// interval, generates up to the sample after `front`. At most `W` samples are
    /// generated into the window per call, plus, for a `rear` beyond the window's end,
    /// the samples of the jump (generated and discarded).
    pub fn advance(&mut self, rear: Distance, front: Distance) -> Result<(), StreamError> {
        if front < rear {
            return Err(StreamError::BadSpan);
        }
        let lo = self.index_of(rear)?;
        let hi = self
            .index_of(front)?
            .checked_add(1)
            .ok_or(StreamError::EndOfTrack)?;
        if hi < lo || (hi - lo) as usize + 1 > W {
            return Err(StreamError::WindowTooShort {
                needed: hi.saturating_sub(lo).saturating_add(1),
            });
        }
        if lo < self.first {
            // Moving backwards is not supported: the samples are gone.
            return Err(StreamError::OutsideWindow);
        }
        // Drop samples behind the rear; if the window runs empty (a jump longer than the
        // window), generate-and-discard up to `lo`: work is linear in the distance moved.
        while self.first < lo {
            if self.window.pop_front().is_none() {
                self.step_filters();
                self.next = self.next.checked_add(1).ok_or(StreamError::EndOfTrack)?;
            }
            self.first += 1;
        }
        // Generate up to `hi`: at most W samples, since hi − lo + 1 ≤ W.
        while self.next <= hi {
            let smp = self.current();
            if self.window.push_back(smp).is_err() {
                return Err(StreamError::WindowTooShort {
                    needed: hi - lo + 1,
                });
            }
            self.step_filters();
            self.next = self.next.checked_add(1).ok_or(StreamError::EndOfTrack)?;
        }
        Ok(())
    }

    /// All four channels at `s` (value and slope), by cubic Hermite between samples.
    #[inline]
    pub fn at(&self, s: Distance) -> Result<[ValueSlope<T>; 4], StreamError> {
        let d =
            s.0.checked_sub(STREAM_ORIGIN.0)
                .ok_or(StreamError::BeforeOrigin)?;
        if d < 0 {
            return Err(StreamError::BeforeOrigin);
        }
        // d ≥ 0 here, so the shift and mask equal the division and remainder.
        let (k, rem) = match self.dx_shift {
            Some(sh) => (d >> sh, d & ((1i64 << sh) - 1)),
            None => (
                d.checked_div(self.dx.0).ok_or(StreamError::BadSpacing)?,
                d.checked_rem(self.dx.0).ok_or(StreamError::BadSpacing)?,
            ),
        };
        let k = u32::try_from(k).map_err(|_| StreamError::EndOfTrack)?;
        if k < self.first || k.saturating_add(1) >= self.next {
            return Err(StreamError::OutsideWindow);
        }
        let i = (k - self.first) as usize;
        let (Some(a), Some(b)) = (deque_get(&self.window, i), deque_get(&self.window, i + 1))
        else {
            return Err(StreamError::OutsideWindow);
        };
        let t = Distance(rem).to_metres::<T>() * self.inv_dx;
        let h = self.dx_m;
        // Hermite basis and derivatives.
        let t2 = t * t;
        let t3 = t2 * t;
        let two = T::TWO;
        let three = T::from_f64(3.0);
        let h00 = two * t3 - three * t2 + T::ONE;
        let h10 = t3 - two * t2 + t;
        let h01 = three * t2 - two * t3;
        let h11 = t3 - t2;
        let d00 = T::from_f64(6.0) * (t2 - t);
        let d10 = three * t2 - two * two * t + T::ONE;
        let d01 = -d00;
        let d11 = three * t2 - two * t;
        let mut out = [ValueSlope::default(); 4];
        for c in 0..4 {
            let (y0, y1, m0, m1) = (a.value[c], b.value[c], a.slope[c], b.slope[c]);
            out[c].value = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1;
            out[c].slope = (d00 * y0 + d01 * y1) * self.inv_dx + d10 * m0 + d11 * m1;
        }
        Ok(out)
    }

    /// The stored sample with absolute index `n`, if in the window.
    pub fn sample(&self, n: u32) -> Option<Sample<T>> {
        if n < self.first {
            return None;
        }
        deque_get(&self.window, (n - self.first) as usize)
    }

    /// Index range [first, next) currently held.
    pub fn span(&self) -> (u32, u32) {
        (self.first, self.first + self.window.len() as u32)
    }

    /// Position of sample `n`.
    pub fn position_of(&self, n: u32) -> Distance {
        Distance(
            STREAM_ORIGIN
                .0
                .saturating_add((n as i64).saturating_mul(self.dx.0)),
        )
    }
}

/// `deque[i]` without panicking (heapless 0.8 `Deque` has no `get`).
#[inline]
fn deque_get<T: Copy, const W: usize>(d: &Deque<T, W>, i: usize) -> Option<T> {
    let (a, b) = d.as_slices();
    if i < a.len() {
        Some(a[i])
    } else {
        b.get(i - a.len()).copied()
    }
}
