//! DOP853: Dormand & Prince's explicit 8th-order pair with the 5th/3rd-order combined error
//! estimator and the 7th-order continuous extension (Hairer, Norsett, Wanner: Solving ODEs I,
//! section II.10; `dop853.f`). Coefficients as tabulated in SciPy's `dop853_coefficients.py`.
//! FSAL: stage 13 is `f(t + h, y_new)`. The three extra stages of the dense output are only
//! computed when an event has to be located in the step.

// Index loops over parallel buffers are the clearest form of these kernels.
#![allow(clippy::needless_range_loop)]

use super::OdeSystem;

const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
/// Rows of A (stage s uses the earlier stages j with a_sj != 0).
const A: [&[(usize, f64)]; 16] = [
    &[],
    &[(0, 0.05260015195876773)],
    &[(0, 0.0197250569845379), (1, 0.0591751709536137)],
    &[(0, 0.02958758547680685), (2, 0.08876275643042054)],
    &[
        (0, 0.2413651341592667),
        (2, -0.8845494793282861),
        (3, 0.924834003261792),
    ],
    &[
        (0, 0.037037037037037035),
        (3, 0.17082860872947386),
        (4, 0.12546768756682242),
    ],
    &[
        (0, 0.037109375),
        (3, 0.17025221101954405),
        (4, 0.06021653898045596),
        (5, -0.017578125),
    ],
    &[
        (0, 0.03709200011850479),
        (3, 0.17038392571223998),
        (4, 0.10726203044637328),
        (5, -0.015319437748624402),
        (6, 0.008273789163814023),
    ],
    &[
        (0, 0.6241109587160757),
        (3, -3.3608926294469414),
        (4, -0.868219346841726),
        (5, 27.59209969944671),
        (6, 20.154067550477894),
        (7, -43.48988418106996),
    ],
    &[
        (0, 0.47766253643826434),
        (3, -2.4881146199716677),
        (4, -0.590290826836843),
        (5, 21.230051448181193),
        (6, 15.279233632882423),
        (7, -33.28821096898486),
        (8, -0.020331201708508627),
    ],
    &[
        (0, -0.9371424300859873),
        (3, 5.186372428844064),
        (4, 1.0914373489967295),
        (5, -8.149787010746927),
        (6, -18.52006565999696),
        (7, 22.739487099350505),
        (8, 2.4936055526796523),
        (9, -3.0467644718982196),
    ],
    &[
        (0, 2.273310147516538),
        (3, -10.53449546673725),
        (4, -2.0008720582248625),
        (5, -17.9589318631188),
        (6, 27.94888452941996),
        (7, -2.8589982771350235),
        (8, -8.87285693353063),
        (9, 12.360567175794303),
        (10, 0.6433927460157636),
    ],
    &[
        (0, 0.054293734116568765),
        (5, 4.450312892752409),
        (6, 1.8915178993145003),
        (7, -5.801203960010585),
        (8, 0.3111643669578199),
        (9, -0.1521609496625161),
        (10, 0.20136540080403034),
        (11, 0.04471061572777259),
    ],
    &[
        (0, 0.056167502283047954),
        (6, 0.25350021021662483),
        (7, -0.2462390374708025),
        (8, -0.12419142326381637),
        (9, 0.15329179827876568),
        (10, 0.00820105229563469),
        (11, 0.007567897660545699),
        (12, -0.008298),
    ],
    &[
        (0, 0.03183464816350214),
        (5, 0.028300909672366776),
        (6, 0.053541988307438566),
        (7, -0.05492374857139099),
        (10, -0.00010834732869724932),
        (11, 0.0003825710908356584),
        (12, -0.00034046500868740456),
        (13, 0.1413124436746325),
    ],
    &[
        (0, -0.42889630158379194),
        (5, -4.697621415361164),
        (6, 7.683421196062599),
        (7, 4.06898981839711),
        (8, 0.3567271874552811),
        (12, -0.0013990241651590145),
        (13, 2.9475147891527724),
        (14, -9.15095847217987),
    ],
];
const E3: [f64; 13] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
    0.0,
];
const E5: [f64; 13] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
    0.0,
];
const D: [[f64; 16]; 4] = [
    [
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ],
    [
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ],
    [
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ],
    [
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ],
];

/// Stages of a step (the 13th is the FSAL derivative at the new point).
const N_STEP: usize = 13;
const N_EXT: usize = 16;

#[derive(Debug, Clone)]
pub struct Dop853 {
    len: usize,
    /// Stage derivatives, flat: 16 x len (0..12 the step, 13..15 dense output).
    k: Vec<f64>,
    ytmp: Vec<f64>,
    ynew: Vec<f64>,
    y_old: Vec<f64>,
    /// Continuous extension F0..F6, flat.
    f: Vec<f64>,
}

impl Dop853 {
    pub fn new(len: usize) -> Dop853 {
        Dop853 {
            len,
            k: vec![0.0; N_EXT * len],
            ytmp: vec![0.0; len],
            ynew: vec![0.0; len],
            y_old: vec![0.0; len],
            f: vec![0.0; 7 * len],
        }
    }

    pub fn f0_mut(&mut self) -> &mut [f64] {
        &mut self.k[..self.len]
    }

    pub fn f0(&self) -> &[f64] {
        &self.k[..self.len]
    }

    pub fn y_new(&self) -> &[f64] {
        &self.ynew
    }

    pub fn f_new(&self) -> &[f64] {
        &self.k[12 * self.len..13 * self.len]
    }

    /// Stage `s`: `k_s = f(t + c_s h, y + h sum a_sj k_j)`. The work integrals (components from
    /// `n_dyn` on) are pure quadratures that `f` does not read, so intermediate stages combine
    /// only the dynamic components; `full` combines all (the new solution).
    fn stage<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64, s: usize, full: bool) {
        let len = self.len;
        let m = if full { len } else { sys.n_err() };
        self.ytmp[..m].copy_from_slice(&y[..m]);
        for &(j, a) in A[s] {
            let c = h * a;
            let kj = &self.k[j * len..j * len + m];
            for (yt, &k) in self.ytmp[..m].iter_mut().zip(kj) {
                *yt += c * k;
            }
        }
        let (_, rest) = self.k.split_at_mut(s * len);
        sys.rhs(t + C[s] * h, &self.ytmp, &mut rest[..len]);
    }

    /// One attempted step; `f0` must hold `f(t, y)`. Returns the error norm (infinite when
    /// the candidate is not finite).
    pub fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> f64 {
        for s in 1..N_STEP - 1 {
            self.stage(sys, t, y, h, s, false);
        }
        // Stage 13 evaluates f at y_new = y + h * sum b_j k_j (row 12 of A holds b).
        self.stage(sys, t, y, h, N_STEP - 1, true);
        self.ynew.copy_from_slice(&self.ytmp);
        self.error_norm(sys, y, h)
    }

    fn error_norm<S: OdeSystem>(&self, sys: &S, y: &[f64], h: f64) -> f64 {
        let (len, n) = (self.len, sys.n_err());
        let (mut s5, mut s3) = (0.0, 0.0);
        for i in 0..n {
            let (mut e5, mut e3) = (0.0, 0.0);
            for j in 0..N_STEP {
                let k = self.k[j * len + i];
                e5 += E5[j] * k;
                e3 += E3[j] * k;
            }
            let sc = sys.atol()[i] + sys.rtol()[i] * y[i].abs().max(self.ynew[i].abs());
            s5 += (e5 / sc).powi(2);
            s3 += (e3 / sc).powi(2);
        }
        let finite = self.ynew.iter().all(|v| v.is_finite());
        if !finite || !s5.is_finite() || !s3.is_finite() {
            return f64::INFINITY;
        }
        if s5 == 0.0 && s3 == 0.0 {
            return 0.0;
        }
        h.abs() * s5 / ((s5 + 0.01 * s3) * n.max(1) as f64).sqrt()
    }

    /// Build the continuous extension of the attempted step (three more stages).
    pub fn prepare_dense<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) {
        for s in N_STEP..N_EXT {
            self.stage(sys, t, y, h, s, false);
        }
        let len = self.len;
        self.y_old.copy_from_slice(y);
        for i in 0..len {
            let dy = self.ynew[i] - y[i];
            let (k0, k12) = (self.k[i], self.k[12 * len + i]);
            self.f[i] = dy;
            self.f[len + i] = h * k0 - dy;
            self.f[2 * len + i] = 2.0 * dy - h * (k12 + k0);
            for (r, d) in D.iter().enumerate() {
                let mut acc = 0.0;
                for (j, &dj) in d.iter().enumerate() {
                    if dj != 0.0 {
                        acc += dj * self.k[j * len + i];
                    }
                }
                self.f[(3 + r) * len + i] = h * acc;
            }
        }
    }

    /// State at fraction `theta` of the attempted step (after `prepare_dense`).
    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        let len = self.len;
        for i in 0..len {
            let mut v = 0.0;
            for (m, r) in (0..7).rev().enumerate() {
                v += self.f[r * len + i];
                v *= if m % 2 == 0 { theta } else { 1.0 - theta };
            }
            out[i] = self.y_old[i] + v;
        }
    }

    /// The candidate becomes the new step start (FSAL).
    pub fn accept(&mut self) {
        let len = self.len;
        self.k.copy_within(12 * len..13 * len, 0);
    }
}
