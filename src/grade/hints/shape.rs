//! Hints from the error's shape: a moved highlight, normals too short, an error that grows
//! toward the silhouette, a constant factor, an error everywhere.

use super::*;

impl<'a> ErrorPattern<'a> {
    /// The highlight missing where the reference has one, or present where it has none.
    pub(super) fn highlight(&self) -> Option<Hint> {
        let specular: Vec<f64> = self
            .covered
            .iter()
            .map(|&i| grey(self.terms.specular.pixels[i]))
            .collect();
        let peak = specular.iter().copied().fold(0.0, f64::max);
        let missing = self.share(|k, d| peak > 0.0 && specular[k] > 0.1 * peak && d < 0.0);
        let extra = self.share(|k, d| specular[k] <= 1e-6 && d > 0.0);
        if missing >= 0.2 && extra >= 0.2 {
            return Some(Hint::new(
                Concept::HighlightDirection,
                "the highlight is missing where the reference has one and appears where it has none: check the reflection direction, R = reflect(-L, N) = 2(N·L)N − L (or H = normalize(L + V) for Blinn), and the view vector V = normalize(-P)",
                None,
            ));
        }
        // Brighter where the reference has no highlight, and there the surface faces away.
        let extra_away = self
            .share(|k, d| specular[k] <= 1e-6 && d > 0.0 && self.n_dot_l(self.covered[k]) <= 0.0);
        if peak > 0.0 && extra >= 0.5 && extra_away >= 0.5 * extra {
            return Some(Hint::new(
                Concept::SpecularNDotL,
                "yours is brighter where the reference has no highlight: the specular term needs the N·L > 0 test (where N·L <= 0 a light adds nothing, no highlight either)",
                None,
            ));
        }
        (missing >= 0.5 && self.share(|_, d| d > 0.0) > 0.02).then(|| {
            Hint::new(
                Concept::HighlightDirection,
                "the highlight is missing or dimmer where the reference has one: check the reflection direction R = reflect(-L, N) (or N·H for a Blinn material), the view vector V = normalize(-P), and the N·L test",
                None,
            )
        })
    }

    /// Yours is never brighter, a little darker in the diffuse light and most in the highlight: a
    /// normal shorter than 1.
    pub(super) fn shorter_normal(&self) -> Option<Hint> {
        let mut ratios: Vec<f64> = self
            .covered
            .iter()
            .filter(|&&i| grey(self.expected.pixels[i]) > 0.05)
            .map(|&i| grey(self.actual.pixels[i]) / grey(self.expected.pixels[i]))
            .collect();
        ratios.sort_by(f64::total_cmp);
        let median = ratios.get(ratios.len() / 2).copied().unwrap_or(0.0);
        // Away from any highlight a short normal still dims the diffuse light a little (where a
        // wrong R would change nothing).
        let diffuse_only: Vec<f64> = self
            .covered
            .iter()
            .zip(&self.d)
            .filter(|(i, _)| grey(self.terms.specular.pixels[**i]) <= 1e-6)
            .map(|(_, d)| *d)
            .collect();
        let dimmed = diffuse_only.iter().filter(|d| **d < -1e-4).count();
        let dims_diffuse = dimmed > 0 && dimmed as f64 >= 0.05 * diffuse_only.len() as f64;
        (self.share(|_, d| d > 1e-4) <= 1e-3 && median >= 0.9 && dims_diffuse).then(|| {
            Hint::new(
                Concept::Renormalize,
                "yours is darker wherever it differs, slightly in the diffuse light and most in the highlight: a normal shorter than 1 — renormalize the interpolated normal, N = normalize(v_normal)",
                None,
            )
        })
    }

    /// The error grows as N·V goes to 0.
    pub(super) fn toward_the_silhouette(&self) -> Option<Hint> {
        let mut bins = [(0.0, 0.0); 4]; // N·V in [0, 0.25), [0.25, 0.5), [0.5, 0.75), [0.75, 1]
        for (&i, x) in self.covered.iter().zip(&self.d) {
            let to_eye = -rgb(self.terms.position.pixels[i]);
            let normal = rgb(self.terms.normal.pixels[i]);
            let n_dot_v = to_eye.normalize_or_zero().dot(normal.normalize_or_zero());
            let bin = ((n_dot_v.clamp(0.0, 0.999)) * 4.0) as usize;
            bins[bin].0 += x.abs();
            bins[bin].1 += 1.0;
        }
        let means: Vec<f64> = bins
            .iter()
            .filter(|b| b.1 > 0.0)
            .map(|b| b.0 / b.1)
            .collect();
        let grows = means.len() == 4 && means.windows(2).all(|w| w[0] >= w[1]);
        (grows && means[0] > 3.0 * means[3].max(1e-4)).then(|| {
            Hint::new(
                Concept::Spaces,
                "the error grows toward the silhouette: the normal is not renormalized, or not in view space (turn it with mat3(object.normal_matrix), the inverse transpose, and normalize; positions go through object.model_view)",
                None,
            )
        })
    }

    /// Yours is the reference times a constant.
    pub(super) fn constant_factor(&self) -> Option<Hint> {
        let ratios: Vec<f64> = self
            .covered
            .iter()
            .filter(|&&i| grey(self.expected.pixels[i]) > 0.05)
            .map(|&i| grey(self.actual.pixels[i]) / grey(self.expected.pixels[i]))
            .collect();
        if ratios.is_empty() {
            return None;
        }
        let n = ratios.len() as f64;
        let r = ratios.iter().sum::<f64>() / n;
        let spread = (ratios.iter().map(|x| (x - r) * (x - r)).sum::<f64>() / n).sqrt();
        (spread <= 0.02 * r && (r - 1.0).abs() > 0.01 && r > 0.01).then(|| {
            Hint::new(
                Concept::Factor,
                format!(
                    "yours is the reference times {r:.3} everywhere: a factor is missing or extra (an intensity I_l, k_d, or an attenuation)"
                ),
                None,
            )
        })
    }

    /// Most lit pixels are far off: the lighting is computed in the wrong space.
    pub(super) fn wrong_everywhere(&self) -> Option<Hint> {
        let lit: Vec<(usize, f64)> = self
            .covered
            .iter()
            .zip(&self.d)
            .filter(|(i, _)| grey(self.expected.pixels[**i]) > self.unlit(**i) + 0.02)
            .map(|(i, d)| (*i, *d))
            .collect();
        let far = lit
            .iter()
            .filter(|(i, d)| d.abs() > 0.2 * grey(self.expected.pixels[*i]))
            .count();
        (!lit.is_empty() && far as f64 >= 0.7 * lit.len() as f64).then(|| {
            Hint::new(
                Concept::Spaces,
                "the light is wrong nearly everywhere: check the spaces — the lights and the eye are in view space, so P = (object.model_view * vec4(in_position, 1.0)).xyz and N = normalize(mat3(object.normal_matrix) * in_normal)",
                None,
            )
        })
    }
}
