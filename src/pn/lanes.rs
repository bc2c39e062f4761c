//! Lane types for the PN formulas: the formulas in [`super`] are written once, generic over a
//! [`Lane`], and instantiated with `f32` (one patch: the public API, the reference) and [`Fx`]
//! (`N` patches or edges side by side: the tessellator). Every operation is a lane-wise IEEE
//! f32 operation (`+ - * /`, `sqrt`, `abs`, `f32::max`, comparisons, bit selects), so lane `l`
//! of an `Fx` computation is bit-identical to the `f32` computation on lane `l`'s inputs; plain
//! arrays are enough for LLVM to emit packed SSE (`addps`, `divps`, `sqrtps`, ...).

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Sub};

use glam::Vec3;

/// A number or a bundle of numbers processed in lock-step.
pub trait Lane:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// Per-lane booleans.
    type Mask: Copy + Debug;
    fn splat(x: f32) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `f32::max` per lane (a NaN operand yields the other operand).
    fn max(self, o: Self) -> Self;
    /// `self > o` per lane (false for NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `lo <= self && self <= hi` per lane (false for NaN).
    fn in_range(self, lo: f32, hi: f32) -> Self::Mask;
    fn is_nan(self) -> Self::Mask;
    /// Per lane: `m ? a : b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(a: Self::Mask) -> Self::Mask;
    fn all(m: Self::Mask) -> bool;
}

impl Lane for f32 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f32::max(self, o)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn in_range(self, lo: f32, hi: f32) -> bool {
        lo <= self && self <= hi
    }
    #[inline(always)]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn not(a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

/// `N` f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct Fx<const N: usize>(pub [f32; N]);

/// `N` lane masks (all ones = true).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(C, align(16))]
pub struct Mx<const N: usize>(pub [u32; N]);

/// Four lanes: one SSE register.
pub type F4 = Fx<4>;
/// Eight lanes: two SSE registers per operation, two independent dependency chains
/// (div → sqrt → div) in flight at once.
pub type F8 = Fx<8>;

#[inline(always)]
fn fx<const N: usize>(f: impl Fn(usize) -> f32) -> Fx<N> {
    let mut r = [0.0f32; N];
    for (i, x) in r.iter_mut().enumerate() {
        *x = f(i);
    }
    Fx(r)
}

#[inline(always)]
fn mx<const N: usize>(f: impl Fn(usize) -> u32) -> Mx<N> {
    let mut r = [0u32; N];
    for (i, x) in r.iter_mut().enumerate() {
        *x = f(i);
    }
    Mx(r)
}

#[inline(always)]
fn mask(b: bool) -> u32 {
    if b {
        u32::MAX
    } else {
        0
    }
}

impl<const N: usize> Add for Fx<N> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        fx(|i| self.0[i] + o.0[i])
    }
}
impl<const N: usize> Sub for Fx<N> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        fx(|i| self.0[i] - o.0[i])
    }
}
impl<const N: usize> Mul for Fx<N> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        fx(|i| self.0[i] * o.0[i])
    }
}
impl<const N: usize> Div for Fx<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        fx(|i| self.0[i] / o.0[i])
    }
}

impl<const N: usize> Lane for Fx<N> {
    type Mask = Mx<N>;
    #[inline(always)]
    fn splat(x: f32) -> Self {
        Fx([x; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        fx(|i| self.0[i].sqrt())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        fx(|i| self.0[i].abs())
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        fx(|i| self.0[i].max(o.0[i]))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mx<N> {
        mx(|i| mask(self.0[i] > o.0[i]))
    }
    #[inline(always)]
    fn in_range(self, lo: f32, hi: f32) -> Mx<N> {
        mx(|i| mask(lo <= self.0[i] && self.0[i] <= hi))
    }
    #[inline(always)]
    fn is_nan(self) -> Mx<N> {
        mx(|i| mask(self.0[i].is_nan()))
    }
    #[inline(always)]
    fn select(m: Mx<N>, a: Self, b: Self) -> Self {
        fx(|i| f32::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i])))
    }
    #[inline(always)]
    fn and(a: Mx<N>, b: Mx<N>) -> Mx<N> {
        mx(|i| a.0[i] & b.0[i])
    }
    #[inline(always)]
    fn or(a: Mx<N>, b: Mx<N>) -> Mx<N> {
        mx(|i| a.0[i] | b.0[i])
    }
    #[inline(always)]
    fn not(a: Mx<N>) -> Mx<N> {
        mx(|i| !a.0[i])
    }
    #[inline(always)]
    fn all(m: Mx<N>) -> bool {
        m.0.iter().fold(u32::MAX, |a, &b| a & b) == u32::MAX
    }
}

/// A 3-vector of lanes. Its operations are the ones glam's `Vec3`/`Vec3A` use, in the same
/// order: `dot = (x*x' + y*y') + z*z'`, `cross = (y*z' - y'*z, z*x' - z'*x, x*y' - x'*y)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Lane> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        V3::new(T::splat(v.x), T::splat(v.y), T::splat(v.z))
    }
    #[inline(always)]
    pub fn zero() -> Self {
        V3::splat(Vec3::ZERO)
    }
    /// Multiplication by a lane value (each component).
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
    /// Multiplication by a constant.
    #[inline(always)]
    pub fn scale_f(self, s: f32) -> Self {
        self.scale(T::splat(s))
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        (self.x * o.x + self.y * o.y) + self.z * o.z
    }
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        V3::new(
            self.y * o.z - o.y * self.z,
            self.z * o.x - o.z * self.x,
            self.x * o.y - o.x * self.y,
        )
    }
    /// `max(|x|, |y|, |z|)` as `|x|.max(|y|).max(|z|)`.
    #[inline(always)]
    pub fn max_abs(self) -> T {
        self.x.abs().max(self.y.abs()).max(self.z.abs())
    }
    #[inline(always)]
    pub fn any_nan(self) -> T::Mask {
        T::or(T::or(self.x.is_nan(), self.y.is_nan()), self.z.is_nan())
    }
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        V3::new(
            T::select(m, a.x, b.x),
            T::select(m, a.y, b.y),
            T::select(m, a.z, b.z),
        )
    }
}

impl<T: Lane> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Lane> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl From<Vec3> for V3<f32> {
    #[inline(always)]
    fn from(v: Vec3) -> Self {
        V3::new(v.x, v.y, v.z)
    }
}

impl From<V3<f32>> for Vec3 {
    #[inline(always)]
    fn from(v: V3<f32>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl<const N: usize> V3<Fx<N>> {
    /// Lane `l` holds `v(l)`.
    #[inline(always)]
    pub fn gather(v: impl Fn(usize) -> Vec3) -> Self {
        let mut x = [0.0f32; N];
        let mut y = [0.0f32; N];
        let mut z = [0.0f32; N];
        for l in 0..N {
            let p = v(l);
            x[l] = p.x;
            y[l] = p.y;
            z[l] = p.z;
        }
        V3::new(Fx(x), Fx(y), Fx(z))
    }
    /// Lane `l` as a `Vec3`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f4_lanes_match_f32() {
        let a = [1.5f32, -0.0, f32::NAN, 3e38];
        let b = [0.1f32, 2.0, 1.0, f32::INFINITY];
        let (fa, fb) = (Fx(a), Fx(b));
        for i in 0..4 {
            let same = |x: f32, y: f32| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
            assert!(same((fa + fb).0[i], a[i] + b[i]));
            assert!(same((fa - fb).0[i], a[i] - b[i]));
            assert!(same((fa * fb).0[i], a[i] * b[i]));
            assert!(same((fa / fb).0[i], a[i] / b[i]));
            assert!(same(fa.sqrt().0[i], a[i].sqrt()));
            assert!(same(fa.max(fb).0[i], a[i].max(b[i])));
            assert!(same(fb.max(fa).0[i], b[i].max(a[i])));
            assert_eq!(fa.gt(fb).0[i] != 0, a[i] > b[i]);
            assert_eq!(fa.in_range(0.0, 2.0).0[i] != 0, (0.0..=2.0).contains(&a[i]));
            let m = fa.gt(fb);
            assert!(same(
                Fx::select(m, fa, fb).0[i],
                if a[i] > b[i] { a[i] } else { b[i] }
            ));
        }
        assert!(!Fx::all(fa.gt(fb)));
        assert!(F8::all(F8::splat(1.0).gt(F8::splat(0.0))));
        assert!(!F8::all(
            F8::splat(1.0).gt(Fx(std::array::from_fn(|i| i as f32)))
        ));
    }
}
