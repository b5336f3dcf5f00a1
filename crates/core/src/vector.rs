//! Embedding-vector arithmetic shared by the encoders and the maps.

/// Cosine similarity of `a` and `b` (over their common length), with each norm clamped at 1e-8:
/// 0 when either vector is zero, never NaN for finite input.
pub fn cosine(a: &[f32], b: &[f32]) -> f32 {
    let (mut d, mut na, mut nb) = (0f32, 0f32, 0f32);
    for (x, y) in a.iter().zip(b) {
        d += x * y;
        na += x * x;
        nb += y * y;
    }
    d / (na.sqrt().max(1e-8) * nb.sqrt().max(1e-8))
}

/// Scales `v` to unit length in place (a zero vector stays zero).
pub fn normalize(v: &mut [f32]) {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

/// `v.floor()` without a libm call (x86-64's baseline has no rounding instruction, so `floor`
/// there is a function call; the grids floor once per depth pixel): the same value for every
/// input, NaN and infinities included.
#[inline]
pub fn floor(v: f32) -> f32 {
    // Below 2^23 in magnitude a float may have a fraction and fits an i32; above it is integral.
    if v.abs() < 8_388_608.0 {
        let t = v as i32 as f32;
        if t > v {
            t - 1.0
        } else {
            // Keeps -0.0's sign, as libm's floor does.
            t.copysign(v)
        }
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_equals_libm_floor() {
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_94,
            -0.999_999_94,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_609.0,
            1e20,
            -1e20,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
        ];
        let mut rng = crate::Rng::new(7);
        let random = (0..200_000).map(|_| rng.range(-1000.0, 1000.0));
        for v in special.into_iter().chain(random) {
            // Bit equality (so -0.0 stays -0.0 where libm gives it).
            assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "{v}");
        }
        assert!(floor(f32::NAN).is_nan());
    }

    #[test]
    fn cosine_by_hand() {
        // (1,0)·(1,1)/√2 = 0.7071; opposite vectors −1; a zero vector 0.
        assert!((cosine(&[1.0, 0.0], &[1.0, 1.0]) - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6);
        assert!((cosine(&[2.0, -1.0], &[-4.0, 2.0]) + 1.0).abs() < 1e-6);
        assert_eq!(cosine(&[0.0, 0.0], &[1.0, 2.0]), 0.0);
        let mut v = [3.0, 4.0];
        normalize(&mut v);
        assert_eq!(v, [0.6, 0.8]);
    }
}
