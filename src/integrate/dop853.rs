//! DOP853: the explicit Runge–Kutta method of order 8 by Dormand & Prince (1980) with Hairer's
//! combined 5th/3rd-order error estimate and 7th-order continuous extension (Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, Sec. II.10, and the code DOP853).
//!
//! The coefficients are the published data of DOP853 (HNW I; Hairer's `dop853.f`, version of
//! 2004). The unit tests check them against the order conditions (all 200 rooted trees up to
//! order 8 for the method, order 5 and 3 for the embedded weights, order 7 for the continuous
//! extension at every θ).

// The published digits are kept as they are.
#![allow(clippy::excessive_precision)]

use super::dopri5::{Controller, clamp_step, too_small};
use super::{
    AdaptiveOptions, IntegrationError, OdeSystem, State, Stats, Stepper, adaptive_start, hermite,
};

// Nodes c_i (stage 13 is at c = 1: FSAL).
const C2: f64 = 0.526001519587677318785587544488e-1;
const C3: f64 = 0.789002279381515978178381316732e-1;
const C4: f64 = 0.118350341907227396726757197510;
const C5: f64 = 0.281649658092772603273242802490;
const C6: f64 = 1.0 / 3.0;
const C7: f64 = 0.25;
const C8: f64 = 4.0 / 13.0;
const C9: f64 = 127.0 / 195.0;
const C10: f64 = 0.6;
const C11: f64 = 6.0 / 7.0;
const C14: f64 = 0.1;
const C15: f64 = 0.2;
const C16: f64 = 7.0 / 9.0;

// Coupling coefficients a_ij of stages 2..=12 (a_i2 = 0 for i >= 4, a_i3 = 0 for i >= 6).
const A2_1: f64 = 5.26001519587677318785587544488e-2;
const A3_1: f64 = 1.97250569845378994544595329183e-2;
const A3_2: f64 = 5.91751709536136983633785987549e-2;
const A4_1: f64 = 2.95875854768068491816892993775e-2;
const A4_3: f64 = 8.87627564304205475450678981324e-2;
const A5_1: f64 = 2.41365134159266685502369798665e-1;
const A5_3: f64 = -8.84549479328286085344864962717e-1;
const A5_4: f64 = 9.24834003261792003115737966543e-1;
const A6_1: f64 = 3.7037037037037037037037037037e-2;
const A6_4: f64 = 1.70828608729473871279604482173e-1;
const A6_5: f64 = 1.25467687566822425016691814123e-1;
const A7_1: f64 = 3.7109375e-2;
const A7_4: f64 = 1.70252211019544039314978060272e-1;
const A7_5: f64 = 6.02165389804559606850219397283e-2;
const A7_6: f64 = -1.7578125e-2;
const A8_1: f64 = 3.70920001185047927108779319836e-2;
const A8_4: f64 = 1.70383925712239993810214054705e-1;
const A8_5: f64 = 1.07262030446373284651809199168e-1;
const A8_6: f64 = -1.53194377486244017527936158236e-2;
const A8_7: f64 = 8.27378916381402288758473766002e-3;
const A9_1: f64 = 6.24110958716075717114429577812e-1;
const A9_4: f64 = -3.36089262944694129406857109825;
const A9_5: f64 = -8.68219346841726006818189891453e-1;
const A9_6: f64 = 2.75920996994467083049415600797e1;
const A9_7: f64 = 2.01540675504778934086186788979e1;
const A9_8: f64 = -4.34898841810699588477366255144e1;
const A10_1: f64 = 4.77662536438264365890433908527e-1;
const A10_4: f64 = -2.48811461997166764192642586468;
const A10_5: f64 = -5.90290826836842996371446475743e-1;
const A10_6: f64 = 2.12300514481811942347288949897e1;
const A10_7: f64 = 1.52792336328824235832596922938e1;
const A10_8: f64 = -3.32882109689848629194453265587e1;
const A10_9: f64 = -2.03312017085086261358222928593e-2;
const A11_1: f64 = -9.3714243008598732571704021658e-1;
const A11_4: f64 = 5.18637242884406370830023853209;
const A11_5: f64 = 1.09143734899672957818500254654;
const A11_6: f64 = -8.14978701074692612513997267357;
const A11_7: f64 = -1.85200656599969598641566180701e1;
const A11_8: f64 = 2.27394870993505042818970056734e1;
const A11_9: f64 = 2.49360555267965238987089396762;
const A11_10: f64 = -3.0467644718982195003823669022;
const A12_1: f64 = 2.27331014751653820792359768449;
const A12_4: f64 = -1.05344954667372501984066689879e1;
const A12_5: f64 = -2.00087205822486249909675718444;
const A12_6: f64 = -1.79589318631187989172765950534e1;
const A12_7: f64 = 2.79488845294199600508499808837e1;
const A12_8: f64 = -2.85899827713502369474065508674;
const A12_9: f64 = -8.87285693353062954433549289258;
const A12_10: f64 = 1.23605671757943030647266201528e1;
const A12_11: f64 = 6.43392746015763530355970484046e-1;

// Eighth-order weights b_i (b2..=b5 = 0); stage 13 is f(t + h, x_new).
const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566;
const B7: f64 = 1.89151789931450038304281599044;
const B8: f64 = -5.8012039600105847814672114227;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;

// Third-order embedded weights (on stages 1, 9, 12): err3 = sum (b_i - bhh_i) k_i.
const BHH1: f64 = 0.244094488188976377952755905512;
const BHH2: f64 = 0.733846688281611857341361741547;
const BHH3: f64 = 0.220588235294117647058823529412e-1;

// Fifth-order error weights: err5 = sum er_i k_i (er2..=er5 = 0).
const ER1: f64 = 0.1312004499419488073250102996e-1;
const ER6: f64 = -0.1225156446376204440720569753e1;
const ER7: f64 = -0.4957589496572501915214079952;
const ER8: f64 = 0.1664377182454986536961530415e1;
const ER9: f64 = -0.3503288487499736816886487290;
const ER10: f64 = 0.3341791187130174790297318841;
const ER11: f64 = 0.8192320648511571246570742613e-1;
const ER12: f64 = -0.2235530786388629525884427845e-1;

// The three extra stages 14..=16 of the dense output.
const A14_1: f64 = 5.61675022830479523392909219681e-2;
const A14_7: f64 = 2.53500210216624811088794765333e-1;
const A14_8: f64 = -2.46239037470802489917441475441e-1;
const A14_9: f64 = -1.24191423263816360469010140626e-1;
const A14_10: f64 = 1.5329179827876569731206322685e-1;
const A14_11: f64 = 8.20105229563468988491666602057e-3;
const A14_12: f64 = 7.56789766054569976138603589584e-3;
const A14_13: f64 = -8.298e-3;
const A15_1: f64 = 3.18346481635021405060768473261e-2;
const A15_6: f64 = 2.83009096723667755288322961402e-2;
const A15_7: f64 = 5.35419883074385676223797384372e-2;
const A15_8: f64 = -5.49237485713909884646569340306e-2;
const A15_11: f64 = -1.08347328697249322858509316994e-4;
const A15_12: f64 = 3.82571090835658412954920192323e-4;
const A15_13: f64 = -3.40465008687404560802977114492e-4;
const A15_14: f64 = 1.41312443674632500278074618366e-1;
const A16_1: f64 = -4.28896301583791923408573538692e-1;
const A16_6: f64 = -4.69762141536116384314449447206;
const A16_7: f64 = 7.68342119606259904184240953878;
const A16_8: f64 = 4.06898981839711007970213554331;
const A16_9: f64 = 3.56727187455281109270669543021e-1;
const A16_13: f64 = -1.39902416515901462129418009734e-3;
const A16_14: f64 = 2.9475147891527723389556272149;
const A16_15: f64 = -9.15095847217987001081870187138;

// Dense-output coefficients d_4j..d_7j (on stages 1, 6..=16).
const D4_1: f64 = -0.84289382761090128651353491142e1;
const D4_6: f64 = 0.56671495351937776962531783590;
const D4_7: f64 = -0.30689499459498916912797304727e1;
const D4_8: f64 = 0.23846676565120698287728149680e1;
const D4_9: f64 = 0.21170345824450282767155149946e1;
const D4_10: f64 = -0.87139158377797299206789907490;
const D4_11: f64 = 0.22404374302607882758541771650e1;
const D4_12: f64 = 0.63157877876946881815570249290;
const D4_13: f64 = -0.88990336451333310820698117400e-1;
const D4_14: f64 = 0.18148505520854727256656404962e2;
const D4_15: f64 = -0.91946323924783554000451984436e1;
const D4_16: f64 = -0.44360363875948939664310572000e1;
const D5_1: f64 = 0.10427508642579134603413151009e2;
const D5_6: f64 = 0.24228349177525818288430175319e3;
const D5_7: f64 = 0.16520045171727028198505394887e3;
const D5_8: f64 = -0.37454675472269020279518312152e3;
const D5_9: f64 = -0.22113666853125306036270938578e2;
const D5_10: f64 = 0.77334326684722638389603898808e1;
const D5_11: f64 = -0.30674084731089398182061213626e2;
const D5_12: f64 = -0.93321305264302278729567221706e1;
const D5_13: f64 = 0.15697238121770843886131091075e2;
const D5_14: f64 = -0.31139403219565177677282850411e2;
const D5_15: f64 = -0.93529243588444783865713862664e1;
const D5_16: f64 = 0.35816841486394083752465898540e2;
const D6_1: f64 = 0.19985053242002433820987653617e2;
const D6_6: f64 = -0.38703730874935176555105901742e3;
const D6_7: f64 = -0.18917813819516756882830838328e3;
const D6_8: f64 = 0.52780815920542364900561016686e3;
const D6_9: f64 = -0.11573902539959630126141871134e2;
const D6_10: f64 = 0.68812326946963000169666922661e1;
const D6_11: f64 = -0.10006050966910838403183860980e1;
const D6_12: f64 = 0.77771377980534432092869265740;
const D6_13: f64 = -0.27782057523535084065932004339e1;
const D6_14: f64 = -0.60196695231264120758267380846e2;
const D6_15: f64 = 0.84320405506677161018159903784e2;
const D6_16: f64 = 0.11992291136182789328035130030e2;
const D7_1: f64 = -0.25693933462703749003312586129e2;
const D7_6: f64 = -0.15418974869023643374053993627e3;
const D7_7: f64 = -0.23152937917604549567536039109e3;
const D7_8: f64 = 0.35763911791061412378285349910e3;
const D7_9: f64 = 0.93405324183624310003907691704e2;
const D7_10: f64 = -0.37458323136451633156875139351e2;
const D7_11: f64 = 0.10409964950896230045147246184e3;
const D7_12: f64 = 0.29840293426660503123344363579e2;
const D7_13: f64 = -0.43533456590011143754432175058e2;
const D7_14: f64 = 0.96324553959188282948394950600e2;
const D7_15: f64 = -0.39177261675615439165231486172e2;
const D7_16: f64 = -0.14972683625798562581422125276e3;

/// DOP853's controller parameters: Hairer's limits `h_new / h` in `[0.333, 6]`, and the PI
/// term β = 0.04 that Hairer's code offers (its default is β = 0). On Eq 17 (50 periods, tol
/// 1e-6..1e-12) β = 0.04 cuts the rejected steps from 46 to 11 at tol 1e-6 and from 47 to 3 at
/// 1e-9 for the same work and error.
const BETA: f64 = 0.04;
const FAC_MIN: f64 = 0.333;
const FAC_MAX: f64 = 6.0;

/// DOP853: an adaptive explicit Runge–Kutta method of order 8 (12 stages, FSAL), for high
/// accuracy at moderate cost.
///
/// Error estimate (Hairer): with the 5th-order estimate `e5 = h Σ er_i k_i` and the 3rd-order
/// estimate `e3 = h Σ (b_i − bhh_i) k_i`, both in the scaled norm of [`AdaptiveOptions`]
/// (`sk_i = atol + rtol · max(|x_i|, |x_new_i|)`),
/// `err = ‖e5‖² / sqrt(‖e5‖² + 0.01 ‖e3‖²)` (RMS norms), which behaves like `O(h^8)`; a step is
/// accepted when `err <= 1`. Step-size control as in Hairer's DOP853 with its PI option:
/// `h_new = h · safety · err_prev^β / err^(1/8 − 0.2 β)` with β = 0.04, `h_new / h` limited to
/// `[0.333, 6]`, at most [`AdaptiveOptions::h_max`].
///
/// Dense output (optional, see [`Dop853::with_dense_output`]): Hairer's continuous extension of
/// order 7, which needs 3 extra stages per accepted step. Without it [`Stepper::dense`] is the
/// cubic Hermite interpolant (samples at requested stop times are step results either way).
///
/// Stepping, clamping to `t_stop` and errors as for [`super::Dopri5`].
///
/// Work: `rhs_evals = 1 (+1 for the automatic initial step) + 12 · accepted + 11 · rejected
/// (+ 3 · accepted with dense output)`. A rejected step does not evaluate the FSAL stage.
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    opts: AdaptiveOptions,
    ctrl: Controller,
    /// The leading components in the error norm and the initial-step heuristic.
    controlled: usize,
    dense: bool,
    /// The proposed next step (never shortened by a clamp to `t_stop`).
    h: f64,
    t: f64,
    t_prev: f64,
    x: State<N>,
    x_prev: State<N>,
    /// `f(t, x)`, the first stage of the next step.
    f: State<N>,
    f_prev: State<N>,
    /// Stages 1..=16 (`k[i - 1]` is stage `i`); 13 is `f(t + h, x_new)`, 14..=16 are the
    /// dense-output stages.
    k: [State<N>; 16],
    /// Dense-output coefficients of the last accepted step (Hairer's `rcont2..rcont8`).
    r: [State<N>; 7],
    stats: Stats,
}

impl<const N: usize> Dop853<N> {
    /// A DOP853 stepper with its 7th-order dense output. Fails with
    /// [`IntegrationError::InvalidOption`] unless the options pass
    /// [`AdaptiveOptions::validate`].
    pub fn new(opts: AdaptiveOptions) -> Result<Self, IntegrationError> {
        Self::with_dense_output(opts, true)
    }

    /// A DOP853 stepper with (`dense = true`, 3 extra RHS evaluations per accepted step) or
    /// without its 7th-order dense output. Without it, observers' sample times become step
    /// ends, which is cheaper when samples are sparse (e.g. one stroboscopic point per period).
    pub fn with_dense_output(opts: AdaptiveOptions, dense: bool) -> Result<Self, IntegrationError> {
        opts.validate()?;
        Ok(Self {
            opts,
            ctrl: Controller::new(0.125 - 0.2 * BETA, BETA, FAC_MIN, FAC_MAX, &opts),
            controlled: N,
            dense,
            h: 0.0,
            t: 0.0,
            t_prev: 0.0,
            x: State::zeros(),
            x_prev: State::zeros(),
            f: State::zeros(),
            f_prev: State::zeros(),
            k: [State::zeros(); 16],
            r: [State::zeros(); 7],
            stats: Stats::default(),
        })
    }

    /// This stepper with the step size controlled by the first `k` components only; see
    /// [`super::Dopri5::controlling`].
    pub fn controlling(mut self, k: usize) -> Self {
        self.controlled = k.clamp(1, N);
        self
    }

    /// The options this stepper was built with.
    pub fn options(&self) -> &AdaptiveOptions {
        &self.opts
    }

    /// The 3 extra stages and the coefficients of the continuous extension of the step just
    /// accepted, from `(t, x)` with size `h`, ending at `x_new` (stage 13 already evaluated).
    #[inline]
    fn prepare_dense<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &State<N>,
        h: f64,
        x_new: &State<N>,
    ) {
        let k = &mut self.k;
        k[13] = sys.rhs(
            t + C14 * h,
            &(x + (k[0] * A14_1
                + k[6] * A14_7
                + k[7] * A14_8
                + k[8] * A14_9
                + k[9] * A14_10
                + k[10] * A14_11
                + k[11] * A14_12
                + k[12] * A14_13)
                * h),
        );
        k[14] = sys.rhs(
            t + C15 * h,
            &(x + (k[0] * A15_1
                + k[5] * A15_6
                + k[6] * A15_7
                + k[7] * A15_8
                + k[10] * A15_11
                + k[11] * A15_12
                + k[12] * A15_13
                + k[13] * A15_14)
                * h),
        );
        k[15] = sys.rhs(
            t + C16 * h,
            &(x + (k[0] * A16_1
                + k[5] * A16_6
                + k[6] * A16_7
                + k[7] * A16_8
                + k[8] * A16_9
                + k[12] * A16_13
                + k[13] * A16_14
                + k[14] * A16_15)
                * h),
        );
        self.stats.rhs_evals += 3;
        let ydiff = x_new - x;
        let bspl = k[0] * h - ydiff;
        let d = |d1: f64, d: [f64; 11]| -> State<N> {
            (k[0] * d1
                + k[5] * d[0]
                + k[6] * d[1]
                + k[7] * d[2]
                + k[8] * d[3]
                + k[9] * d[4]
                + k[10] * d[5]
                + k[11] * d[6]
                + k[12] * d[7]
                + k[13] * d[8]
                + k[14] * d[9]
                + k[15] * d[10])
                * h
        };
        self.r = [
            ydiff,
            bspl,
            ydiff - k[12] * h - bspl,
            d(
                D4_1,
                [
                    D4_6, D4_7, D4_8, D4_9, D4_10, D4_11, D4_12, D4_13, D4_14, D4_15, D4_16,
                ],
            ),
            d(
                D5_1,
                [
                    D5_6, D5_7, D5_8, D5_9, D5_10, D5_11, D5_12, D5_13, D5_14, D5_15, D5_16,
                ],
            ),
            d(
                D6_1,
                [
                    D6_6, D6_7, D6_8, D6_9, D6_10, D6_11, D6_12, D6_13, D6_14, D6_15, D6_16,
                ],
            ),
            d(
                D7_1,
                [
                    D7_6, D7_7, D7_8, D7_9, D7_10, D7_11, D7_12, D7_13, D7_14, D7_15, D7_16,
                ],
            ),
        ];
    }
}

impl<const N: usize> Stepper<N> for Dop853<N> {
    fn name(&self) -> &'static str {
        "dop853"
    }

    fn init<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, x0: &State<N>) {
        // The error estimate is O(h^8), as in Hairer's DOP853 (IORD = 8).
        let (f, h, stats) = adaptive_start(sys, t0, x0, &self.opts, 7.0, self.controlled);
        self.stats = stats;
        self.t = t0;
        self.t_prev = t0;
        self.x = *x0;
        self.x_prev = *x0;
        self.f = f;
        self.f_prev = f;
        self.r = [State::zeros(); 7];
        self.ctrl.reset();
        self.h = h;
    }

    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_stop: f64) -> Result<(), IntegrationError> {
        let t = self.t;
        if !(t_stop > t) {
            return Err(IntegrationError::InvalidOption(format!(
                "step: t_stop = {t_stop} must be after the current time {t}"
            )));
        }
        let x = self.x;
        self.k[0] = self.f;
        let mut rejected = false;
        loop {
            let h_prop = self.h;
            if too_small(t, h_prop, self.opts.h_min) {
                return Err(IntegrationError::StepSizeUnderflow { t, h: h_prop });
            }
            let (h, t_new, clamped) = clamp_step(t, h_prop, t_stop);

            let k = &mut self.k;
            k[1] = sys.rhs(t + C2 * h, &(x + k[0] * (h * A2_1)));
            k[2] = sys.rhs(t + C3 * h, &(x + (k[0] * A3_1 + k[1] * A3_2) * h));
            k[3] = sys.rhs(t + C4 * h, &(x + (k[0] * A4_1 + k[2] * A4_3) * h));
            k[4] = sys.rhs(
                t + C5 * h,
                &(x + (k[0] * A5_1 + k[2] * A5_3 + k[3] * A5_4) * h),
            );
            k[5] = sys.rhs(
                t + C6 * h,
                &(x + (k[0] * A6_1 + k[3] * A6_4 + k[4] * A6_5) * h),
            );
            k[6] = sys.rhs(
                t + C7 * h,
                &(x + (k[0] * A7_1 + k[3] * A7_4 + k[4] * A7_5 + k[5] * A7_6) * h),
            );
            k[7] = sys.rhs(
                t + C8 * h,
                &(x + (k[0] * A8_1 + k[3] * A8_4 + k[4] * A8_5 + k[5] * A8_6 + k[6] * A8_7) * h),
            );
            k[8] = sys.rhs(
                t + C9 * h,
                &(x + (k[0] * A9_1
                    + k[3] * A9_4
                    + k[4] * A9_5
                    + k[5] * A9_6
                    + k[6] * A9_7
                    + k[7] * A9_8)
                    * h),
            );
            k[9] = sys.rhs(
                t + C10 * h,
                &(x + (k[0] * A10_1
                    + k[3] * A10_4
                    + k[4] * A10_5
                    + k[5] * A10_6
                    + k[6] * A10_7
                    + k[7] * A10_8
                    + k[8] * A10_9)
                    * h),
            );
            k[10] = sys.rhs(
                t + C11 * h,
                &(x + (k[0] * A11_1
                    + k[3] * A11_4
                    + k[4] * A11_5
                    + k[5] * A11_6
                    + k[6] * A11_7
                    + k[7] * A11_8
                    + k[8] * A11_9
                    + k[9] * A11_10)
                    * h),
            );
            // Stage 12 and the FSAL stage 13 share the time `t_new`: one time term for both.
            let c_new = sys.time_term(t_new);
            k[11] = sys.rhs_with_time_term(
                t_new,
                c_new,
                &(x + (k[0] * A12_1
                    + k[3] * A12_4
                    + k[4] * A12_5
                    + k[5] * A12_6
                    + k[6] * A12_7
                    + k[7] * A12_8
                    + k[8] * A12_9
                    + k[9] * A12_10
                    + k[10] * A12_11)
                    * h),
            );
            self.stats.rhs_evals += 11;

            let bk = k[0] * B1
                + k[5] * B6
                + k[6] * B7
                + k[7] * B8
                + k[8] * B9
                + k[9] * B10
                + k[10] * B11
                + k[11] * B12;
            let x_new = x + bk * h;
            let e3 = bk - (k[0] * BHH1 + k[8] * BHH2 + k[11] * BHH3);
            let e5 = k[0] * ER1
                + k[5] * ER6
                + k[6] * ER7
                + k[7] * ER8
                + k[8] * ER9
                + k[9] * ER10
                + k[10] * ER11
                + k[11] * ER12;
            let err = error_853(&e5, &e3, h, &x, &x_new, &self.opts, self.controlled);

            if err <= 1.0 {
                let h_next = self.ctrl.accept(h, err, rejected);
                // A step clamped to `t_stop` says nothing against the proposal it replaced.
                self.h = if clamped { h_next.max(h_prop) } else { h_next };
                self.k[12] = sys.rhs_with_time_term(t_new, c_new, &x_new);
                self.stats.rhs_evals += 1;
                if self.dense {
                    self.prepare_dense(sys, t, &x, h, &x_new);
                }
                self.t_prev = t;
                self.x_prev = x;
                self.f_prev = self.k[0];
                self.t = t_new;
                self.x = x_new;
                self.f = self.k[12];
                self.stats.accepted += 1;
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected = true;
            self.h = self.ctrl.reject(h, err);
        }
    }

    fn set_state(&mut self, x: &State<N>, dx: &State<N>) {
        self.x = *x;
        self.f = *dx;
    }

    fn t(&self) -> f64 {
        self.t
    }
    fn x(&self) -> &State<N> {
        &self.x
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn x_prev(&self) -> &State<N> {
        &self.x_prev
    }
    fn dx(&self) -> &State<N> {
        &self.f
    }
    fn dx_prev(&self) -> &State<N> {
        &self.f_prev
    }

    /// Hairer's continuous extension of order 7 (with dense output), else the cubic Hermite
    /// interpolant.
    #[inline]
    fn dense(&self, t: f64) -> State<N> {
        let h = self.t - self.t_prev;
        if h == 0.0 {
            return self.x;
        }
        if !self.dense {
            return hermite(
                self.t_prev,
                &self.x_prev,
                &self.f_prev,
                self.t,
                &self.x,
                &self.f,
                t,
            );
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        let r = &self.r;
        let conpar = r[3] + (r[4] + (r[5] + r[6] * s) * s1) * s;
        self.x_prev + (r[0] + (r[1] + (r[2] + conpar * s1) * s) * s1) * s
    }

    fn h(&self) -> f64 {
        self.h
    }
    fn stats(&self) -> Stats {
        self.stats
    }
}

/// Hairer's DOP853 error measure `h ‖e5‖² / sqrt(‖e5‖² + 0.01 ‖e3‖²)` in the scaled RMS norm,
/// where `e5`, `e3` are the error combinations of the stages (without the factor `h`).
#[inline(always)]
fn error_853<const N: usize>(
    e5: &State<N>,
    e3: &State<N>,
    h: f64,
    x: &State<N>,
    x_new: &State<N>,
    opts: &AdaptiveOptions,
    controlled: usize,
) -> f64 {
    let mut s5 = 0.0;
    let mut s3 = 0.0;
    for i in 0..controlled {
        let sk = opts.atol + opts.rtol * x[i].abs().max(x_new[i].abs());
        let a = e5[i] / sk;
        let b = e3[i] / sk;
        s5 += a * a;
        s3 += b * b;
    }
    let mut deno = s5 + 0.01 * s3;
    if !(deno > 0.0) {
        deno = 1.0;
    }
    h.abs() * s5 / (controlled as f64 * deno).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::dopri5::butcher::max_defect;
    use super::*;

    const S: usize = 16;

    /// The full 16-stage tableau (stage 13 is `f(t + h, x_new)`, `a_13j = b_j`), from the same
    /// constants the stepper uses: `(a, b, c)` with `b` over 16 stages.
    fn tableau() -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
        let mut a = vec![vec![0.0; S]; S];
        let mut set = |i: usize, row: &[(usize, f64)]| {
            for &(j, v) in row {
                a[i - 1][j - 1] = v;
            }
        };
        set(2, &[(1, A2_1)]);
        set(3, &[(1, A3_1), (2, A3_2)]);
        set(4, &[(1, A4_1), (3, A4_3)]);
        set(5, &[(1, A5_1), (3, A5_3), (4, A5_4)]);
        set(6, &[(1, A6_1), (4, A6_4), (5, A6_5)]);
        set(7, &[(1, A7_1), (4, A7_4), (5, A7_5), (6, A7_6)]);
        set(8, &[(1, A8_1), (4, A8_4), (5, A8_5), (6, A8_6), (7, A8_7)]);
        set(
            9,
            &[
                (1, A9_1),
                (4, A9_4),
                (5, A9_5),
                (6, A9_6),
                (7, A9_7),
                (8, A9_8),
            ],
        );
        set(
            10,
            &[
                (1, A10_1),
                (4, A10_4),
                (5, A10_5),
                (6, A10_6),
                (7, A10_7),
                (8, A10_8),
                (9, A10_9),
            ],
        );
        set(
            11,
            &[
                (1, A11_1),
                (4, A11_4),
                (5, A11_5),
                (6, A11_6),
                (7, A11_7),
                (8, A11_8),
                (9, A11_9),
                (10, A11_10),
            ],
        );
        set(
            12,
            &[
                (1, A12_1),
                (4, A12_4),
                (5, A12_5),
                (6, A12_6),
                (7, A12_7),
                (8, A12_8),
                (9, A12_9),
                (10, A12_10),
                (11, A12_11),
            ],
        );
        let bs = [
            (1, B1),
            (6, B6),
            (7, B7),
            (8, B8),
            (9, B9),
            (10, B10),
            (11, B11),
            (12, B12),
        ];
        set(13, &bs);
        set(
            14,
            &[
                (1, A14_1),
                (7, A14_7),
                (8, A14_8),
                (9, A14_9),
                (10, A14_10),
                (11, A14_11),
                (12, A14_12),
                (13, A14_13),
            ],
        );
        set(
            15,
            &[
                (1, A15_1),
                (6, A15_6),
                (7, A15_7),
                (8, A15_8),
                (11, A15_11),
                (12, A15_12),
                (13, A15_13),
                (14, A15_14),
            ],
        );
        set(
            16,
            &[
                (1, A16_1),
                (6, A16_6),
                (7, A16_7),
                (8, A16_8),
                (9, A16_9),
                (13, A16_13),
                (14, A16_14),
                (15, A16_15),
            ],
        );
        let mut b = vec![0.0; S];
        for (j, v) in bs {
            b[j - 1] = v;
        }
        let c = vec![
            0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, 1.0, 1.0, C14, C15, C16,
        ];
        (a, b, c)
    }

    fn on(stages: &[(usize, f64)]) -> Vec<f64> {
        let mut w = vec![0.0; S];
        for &(j, v) in stages {
            w[j - 1] = v;
        }
        w
    }

    fn d_rows() -> [Vec<f64>; 4] {
        let row = |d1, d: [f64; 11]| {
            let mut w = vec![0.0; S];
            w[0] = d1;
            w[5..].copy_from_slice(&d);
            w
        };
        [
            row(
                D4_1,
                [
                    D4_6, D4_7, D4_8, D4_9, D4_10, D4_11, D4_12, D4_13, D4_14, D4_15, D4_16,
                ],
            ),
            row(
                D5_1,
                [
                    D5_6, D5_7, D5_8, D5_9, D5_10, D5_11, D5_12, D5_13, D5_14, D5_15, D5_16,
                ],
            ),
            row(
                D6_1,
                [
                    D6_6, D6_7, D6_8, D6_9, D6_10, D6_11, D6_12, D6_13, D6_14, D6_15, D6_16,
                ],
            ),
            row(
                D7_1,
                [
                    D7_6, D7_7, D7_8, D7_9, D7_10, D7_11, D7_12, D7_13, D7_14, D7_15, D7_16,
                ],
            ),
        ]
    }

    /// Weights `w(θ)` of the continuous extension, `u(t + θh) = x + h Σ w_i(θ) k_i`.
    fn dense_weights(s: f64) -> Vec<f64> {
        let (_, b, _) = tableau();
        let d = d_rows();
        let s1 = 1.0 - s;
        (0..S)
            .map(|i| {
                let e1 = if i == 0 { 1.0 } else { 0.0 };
                let e13 = if i == 12 { 1.0 } else { 0.0 };
                let conpar = d[0][i] + s * (d[1][i] + s1 * (d[2][i] + s * d[3][i]));
                s * (b[i] + s1 * (e1 - b[i] + s * (2.0 * b[i] - e1 - e13 + s1 * conpar)))
            })
            .collect()
    }

    #[test]
    fn row_sums_and_weights() {
        let (a, b, c) = tableau();
        for i in 0..S {
            let row: f64 = a[i].iter().sum();
            assert!(
                (row - c[i]).abs() < 1e-14,
                "row {}: {row} vs {}",
                i + 1,
                c[i]
            );
        }
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!((BHH1 + BHH2 + BHH3 - 1.0).abs() < 1e-15);
        let er = [ER1, ER6, ER7, ER8, ER9, ER10, ER11, ER12];
        assert!(er.iter().sum::<f64>().abs() < 1e-14);
    }

    #[test]
    fn order_conditions_of_the_method_and_the_estimates() {
        let (a, b, _) = tableau();
        // The 12-stage method (stages 13..16 have zero weight): all 200 trees up to order 8.
        let d8 = max_defect(&a, &b, 1.0, 1, 8);
        assert!(d8 < 1e-13, "order 8 defect {d8:e}");
        assert!(max_defect(&a, &b, 1.0, 9, 9) > 1e-8);
        // 5th-order weights b − er: order 5 (the estimate e5 is O(h^6)), not 6.
        let er = on(&[
            (1, ER1),
            (6, ER6),
            (7, ER7),
            (8, ER8),
            (9, ER9),
            (10, ER10),
            (11, ER11),
            (12, ER12),
        ]);
        let b5: Vec<f64> = b.iter().zip(&er).map(|(b, e)| b - e).collect();
        let d5 = max_defect(&a, &b5, 1.0, 1, 5);
        assert!(d5 < 1e-14, "order 5 defect {d5:e}");
        assert!(max_defect(&a, &b5, 1.0, 6, 6) > 1e-6);
        // 3rd-order weights bhh on stages 1, 9, 12: order 3, not 4.
        let bhh = on(&[(1, BHH1), (9, BHH2), (12, BHH3)]);
        assert!(max_defect(&a, &bhh, 1.0, 1, 3) < 1e-13);
        assert!(max_defect(&a, &bhh, 1.0, 4, 4) > 1e-4);
    }

    #[test]
    fn continuous_extension_has_order_7() {
        let (a, b, _) = tableau();
        for s in [0.1, 0.3, 0.5, 0.77, 0.95] {
            let w = dense_weights(s);
            let d = max_defect(&a, &w, s, 1, 7);
            assert!(d < 1e-13, "θ = {s}: defect {d:e}");
        }
        let w1 = dense_weights(1.0);
        assert!(w1.iter().zip(&b).all(|(w, b)| (w - b).abs() < 1e-14));
        assert!(max_defect(&a, &dense_weights(0.5), 0.5, 8, 8) > 1e-9);
    }

    struct Forced;
    impl OdeSystem<2> for Forced {
        fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
            State::<2>::new(
                x[1],
                (1.7 * t).cos() - 0.1 * x[1] - x[0] - 0.5 * x[0].powi(3),
            )
        }
    }

    #[test]
    fn step_and_dense_output_match_the_tableau() {
        let (a, b, c) = tableau();
        let (t0, h) = (0.3, 0.4);
        let x0 = State::<2>::new(0.8, -0.4);
        let mut k = [State::<2>::zeros(); S];
        for i in 0..S {
            let xi = x0 + (0..i).map(|j| k[j] * a[i][j]).sum::<State<2>>() * h;
            k[i] = Forced.rhs(t0 + c[i] * h, &xi);
        }
        let x1 = x0 + (0..S).map(|j| k[j] * b[j]).sum::<State<2>>() * h;

        let opts = AdaptiveOptions {
            h0: h,
            rtol: 1.0,
            atol: 1.0,
            ..Default::default()
        };
        for dense in [true, false] {
            let mut st = Dop853::<2>::with_dense_output(opts, dense).unwrap();
            st.init(&Forced, t0, &x0);
            st.step(&Forced, f64::INFINITY).unwrap();
            assert_eq!(st.t(), t0 + h);
            assert!((st.x() - x1).amax() < 1e-15, "{:?} vs {x1:?}", st.x());
            assert!((st.dx() - k[12]).amax() < 1e-15);
            assert_eq!(
                st.stats().rhs_evals,
                1 + 12 + if dense { 3 } else { 0 },
                "dense = {dense}"
            );
            for s in [0.2, 0.5, 0.9] {
                let w = dense_weights(s);
                let u = x0 + (0..S).map(|j| k[j] * w[j]).sum::<State<2>>() * h;
                let d = st.dense(t0 + s * h);
                if dense {
                    assert!((d - u).amax() < 1e-14, "θ = {s}: {d:?} vs {u:?}");
                } else {
                    // The Hermite interpolant: only 3rd order, but close.
                    assert!((d - u).amax() < 1e-3, "θ = {s}: {d:?} vs {u:?}");
                }
            }
        }
    }
}
