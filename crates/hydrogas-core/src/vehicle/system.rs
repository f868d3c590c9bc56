//! The vehicle as one stiff system for the integrator, and its stage solve.
//!
//! States, all from static equilibrium: the hull's `[z_b, v_b]` (quarter
//! vehicle) or `[z_b, theta, v_b, omega]` (pitch plane), then for each
//! station `[z_w, v_w, y_unit...]` (a linear element has no states of its own).
//!
//! Station `i` at `x_i`: travel `w = z_w - z_b - x_i theta`,
//! `w' = v_w - v_b - x_i omega`; the element's `s = s(omega_i* + w)` and
//! `ds/dt = r w'` (`geometry`); a unit runs on `Z = -s`, `dZ/dt = -ds/dt`
//! (`unit::Driven`, the rig's equations) and gives its load `F_c`, tension
//! `F = -F_c`; a linear element `F = F_0 + k s + c ds/dt`. Wheel force
//! `F_w = r F + F_stop` (`F_stop` the bump and rebound stops' push in `w`),
//! tyre `F_t = max(0, k_t (h - z_w + d_t0) + c_t (dh/dt - v_w))` with the
//! road `h` at `d_i = v t - (x_front - x_i)` (averaged over the tyre's contact
//! length where it has one, `road::averaged`), `dh/dt = v dh/dd`:
//!
//! ```text
//! m_u v_w' = F_t - F_w - m_u g
//! M v_b'   = sum F_w - M g
//! I omega' = sum x_i F_w
//! ```
//!
//! The Jacobian is exact and arrow-shaped: each station's block couples to
//! the hull's and to nothing else. The stage matrix `D - J` (`D = I/(h gamma)`)
//! is solved by block elimination: each station's block `A_i` is factorised,
//! the hull's Schur complement `S = H - sum B_i A_i^-1 C_i` (at most 4 x 4)
//! too, so a step costs in proportion to the number of stations.

use super::{Linkage, Mounting, Suspension, Vehicle};
use crate::road::{Profile, Road};
use crate::solver::{BlockLu, Lu, Rosenbrock};
use crate::unit::driven::Partials;
use crate::unit::Travel;
use std::cell::Cell;

/// What one station is doing at one state and instant.
#[derive(Clone, Copy, Debug, Default)]
pub struct StationEval {
    /// Wheel travel from static and its rate.
    pub w: f64,
    pub wd: f64,
    /// The element's displacement, rate, motion ratio and its slope.
    pub s: f64,
    pub sd: f64,
    pub ratio: f64,
    pub ratio_slope: f64,
    /// The element's tension (N).
    pub tension: f64,
    /// The stops' push (N, along `F_w`).
    pub stop: f64,
    /// Force up on the hull, down on the wheel (N).
    pub wheel_force: f64,
    /// Tyre force (N, pushing only) and whether it touches.
    pub tyre: f64,
    pub contact: bool,
    /// Tyre deflection and its rate.
    pub deflection: f64,
    pub deflection_rate: f64,
    /// The road under the wheel and its vertical speed.
    pub road: Profile,
    pub road_rate: f64,
}

/// The vehicle driven over a road at a constant speed.
pub struct VehicleSystem<'a> {
    pub vehicle: &'a Vehicle,
    pub road: &'a dyn Road,
    pub speed: f64,
    /// Hull states (2 or 4).
    pub nh: usize,
    /// First state of each station.
    pub offsets: Vec<usize>,
    pub dim: usize,
    /// Size of each station's block: 2 and its element's states (asked at every stage).
    sizes: Vec<usize>,
    /// What each station's evaluation needs, in one place.
    plans: Vec<Plan>,
}

/// A station's constants as its evaluation reads them, one record a station (not one
/// look-up in each of the vehicle's, the statics' and the system's arrays), and what it keeps.
#[derive(Clone, Debug)]
struct Plan {
    /// First state and block size.
    o: usize,
    m: usize,
    /// Position ahead of the hull's CG, in the travel `w = z_w - z_b - x theta`: 0 for a hull
    /// in heave alone.
    x_travel: f64,
    /// How far behind the front wheel (`front - x`).
    lag: f64,
    /// The static travel, unsprung mass and tyre deflection (`vehicle::statics`).
    travel: f64,
    unsprung_mass: f64,
    tyre_deflection: f64,
    tyre_stiffness: f64,
    tyre_damping: f64,
    contact_length: f64,
    direct: bool,
    /// The mounting with its constants worked out (`geometry::Prepared`).
    mounting: super::geometry::Prepared,
    /// The road under the wheel at the last instant asked: a step asks it at
    /// five instants but nine times (its last stages, the next step's first
    /// right-hand side, Jacobian and `f_t` share the step's end).
    road_seen: Cell<(f64, Profile)>,
    /// The element's linkage at the last travel asked (`link_at`).
    link_seen: Cell<(f64, Linkage)>,
}

/// The arrow-shaped Jacobian: hull block, and per station its own block and its two couplings.
#[derive(Clone, Debug)]
pub struct Blocks {
    /// `nh x nh`.
    pub hh: Vec<f64>,
    /// Per station: `m x m`, `m x nh` (station rows, hull columns), `nh x m`.
    pub ss: Vec<Vec<f64>>,
    pub sh: Vec<Vec<f64>>,
    pub hs: Vec<Vec<f64>>,
}

/// The factorised stage matrix: each station's share ([`Arrow`]) and the hull's Schur
/// complement (`Lu<2>` for a hull in heave, `Lu<4>` in heave and pitch).
pub struct Factor {
    arrow: Arrow,
    hull2: Lu<2>,
    hull4: Lu<4>,
}

/// The stations' shares of the factorisation. Where every station's block has one of the
/// common sizes (2: a linear element; 6 and 7: a unit of 4 or 5 states with its wheel),
/// one array of [`Fixed`] of that size, its loops unrolled and the stations' states one
/// after another with no offsets to look up; otherwise [`Mixed`].
enum Arrow {
    Two(Vec<Fixed<2>>),
    Six(Vec<Fixed<6>>),
    Seven(Vec<Fixed<7>>),
    Mixed(Mixed),
}

/// A station's share of the factorisation for a block of `M` rows: its block's factors,
/// `W = A^-1 C` (one column a hull state, up to 4) and `B`'s rows of the hull's rate states
/// (up to 2: the only hull rows a station's forces enter).
#[derive(Clone, Copy, Debug)]
struct Fixed<const M: usize> {
    lu: Lu<M>,
    w: [[f64; M]; 4],
    b: [[f64; M]; 2],
}

impl<const M: usize> Fixed<M> {
    fn new() -> Self {
        Fixed { lu: Lu::identity(), w: [[0.0; M]; 4], b: [[0.0; M]; 2] }
    }
}

/// The stations' shares for blocks of sizes known at run time only.
struct Mixed {
    blocks: Vec<BlockLu>,
    /// `A_i^-1 C_i` (`m x nh`, column-major: one column a hull state).
    w: Vec<Vec<f64>>,
    /// `B_i` (`nh x m`).
    b: Vec<Vec<f64>>,
}

impl<'a> VehicleSystem<'a> {
    pub fn new(vehicle: &'a Vehicle, road: &'a dyn Road, speed: f64) -> Self {
        let nh = if vehicle.pitches() { 4 } else { 2 };
        let mut offsets = Vec::with_capacity(vehicle.stations.len());
        let mut dim = nh;
        for st in &vehicle.stations {
            offsets.push(dim);
            dim += 2 + st.suspension.states();
        }
        let sizes: Vec<usize> = vehicle.stations.iter().map(|st| 2 + st.suspension.states()).collect();
        let front = vehicle.front();
        let plans = vehicle
            .stations
            .iter()
            .zip(&vehicle.statics.stations)
            .enumerate()
            .map(|(i, (st, stat))| Plan {
                o: offsets[i],
                m: sizes[i],
                x_travel: if nh == 4 { st.x } else { 0.0 },
                lag: front - st.x,
                travel: stat.travel,
                unsprung_mass: stat.unsprung_mass,
                tyre_deflection: stat.tyre_deflection,
                tyre_stiffness: st.tyre_stiffness,
                tyre_damping: st.tyre_damping,
                contact_length: st.contact_length,
                direct: matches!(st.mounting, Mounting::Direct),
                mounting: super::geometry::Prepared::new(st.mounting),
                road_seen: Cell::new((f64::NAN, Profile::FLAT)),
                link_seen: Cell::new((f64::NAN, Linkage { s: f64::NAN, ratio: f64::NAN, ratio_slope: f64::NAN })),
            })
            .collect();
        VehicleSystem { vehicle, road, speed, nh, offsets, dim, sizes, plans }
    }

    /// Size of station `i`'s block.
    #[inline]
    pub fn block(&self, i: usize) -> usize {
        self.sizes[i]
    }

    /// Storage for a factorised stage matrix whose stations' blocks have sizes known at run
    /// time only ([`Rosenbrock::new_factor`] takes it for mixed sizes; a test takes it to check
    /// the fixed sizes' factorisation against).
    pub(crate) fn new_factor_mixed(&self) -> Factor {
        let nh = self.nh;
        let mixed = Mixed {
            blocks: self.sizes.iter().map(|&m| BlockLu::of_size(m)).collect(),
            w: self.sizes.iter().map(|m| vec![0.0; m * nh]).collect(),
            b: self.sizes.iter().map(|m| vec![0.0; nh * m]).collect(),
        };
        Factor { arrow: Arrow::Mixed(mixed), hull2: Lu::identity(), hull4: Lu::identity() }
    }

    /// The state at static equilibrium.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.dim];
        for (i, st) in self.vehicle.statics.stations.iter().enumerate() {
            let o = self.offsets[i] + 2;
            y[o..o + st.unit_state.len()].copy_from_slice(&st.unit_state);
        }
        y
    }

    /// Hull `(z_b, theta, v_b, omega)`.
    #[inline]
    pub fn hull(&self, y: &[f64]) -> (f64, f64, f64, f64) {
        if self.nh == 4 { (y[0], y[1], y[2], y[3]) } else { (y[0], 0.0, y[1], 0.0) }
    }

    /// Distance along the road of station `i` at `t`.
    pub fn distance(&self, i: usize, t: f64) -> f64 {
        self.speed * t - self.plans[i].lag
    }

    /// The road under a station's wheel at `t` (over its tyre's contact length, `road::averaged`).
    #[inline(always)]
    fn road_at(&self, p: &Plan, t: f64) -> Profile {
        let (t_seen, profile) = p.road_seen.get();
        if t_seen == t {
            return profile;
        }
        let d = self.speed * t - p.lag;
        let profile = if p.contact_length > 0.0 { crate::road::averaged(self.road, d, p.contact_length) } else { self.road.at(d) };
        p.road_seen.set((t, profile));
        profile
    }

    /// A linear element's tension `F_0 + k s + c ds/dt` (0 for a unit).
    #[inline]
    fn linear_tension(sus: &Suspension, e: &StationEval) -> f64 {
        match *sus {
            Suspension::Linear { stiffness, damping, static_force } => static_force + stiffness * e.s + damping * e.sd,
            Suspension::Unit(_) => 0.0,
        }
    }

    /// The element's travel `Z` and rate as a unit sees them.
    fn travel(e: &StationEval) -> Travel {
        Travel { z: -e.s, zd: -e.sd, zdd: 0.0 }
    }

    /// The element's displacement and motion ratio at a station's travel `omega` from the
    /// reference (NaN where a trailing arm cannot reach). A step asks it at one state up to six
    /// times (its domain check, projection and validity watch, the next step's right-hand side,
    /// Jacobian and `f_t`), and an arm's costs two roots and four divisions: the last answer is kept.
    #[inline(always)]
    fn link_at(p: &Plan, omega: f64) -> Linkage {
        let nan = Linkage { s: f64::NAN, ratio: f64::NAN, ratio_slope: f64::NAN };
        if p.direct {
            // Direct mounting: `s = -omega`, cheaper than a look at the last answer.
            return Linkage { s: -omega, ratio: -1.0, ratio_slope: 0.0 };
        }
        let (omega_seen, link) = p.link_seen.get();
        if omega_seen == omega {
            return link;
        }
        let link = p.mounting.at(omega).unwrap_or(nan);
        p.link_seen.set((omega, link));
        link
    }

    /// Station `i`'s travel and the element's displacement at `y`, without the road.
    #[inline(always)]
    pub fn linkage(&self, i: usize, y: &[f64]) -> StationEval {
        self.linkage_of(&self.plans[i], y, self.hull(y))
    }

    /// A station's travel and element displacement at `y`, the hull's `(z_b, theta, v_b, omega)` given.
    #[inline(always)]
    fn linkage_of(&self, p: &Plan, y: &[f64], (zb, th, vb, om): (f64, f64, f64, f64)) -> StationEval {
        let (zw, vw) = (y[p.o], y[p.o + 1]);
        let x = p.x_travel;
        let w = zw - zb - x * th;
        let wd = vw - vb - x * om;
        let link = Self::link_at(p, p.travel + w);
        StationEval { w, wd, s: link.s, sd: link.ratio * wd, ratio: link.ratio, ratio_slope: link.ratio_slope, ..Default::default() }
    }

    /// Station `i`'s motion at `(t, y)`: travel, the element's displacement, the road and the tyre.
    #[inline(always)]
    pub fn motion(&self, i: usize, t: f64, y: &[f64]) -> StationEval {
        self.motion_of(&self.plans[i], t, y, self.hull(y))
    }

    /// [`Self::motion`] of a station, the hull's states given.
    #[inline(always)]
    fn motion_of(&self, p: &Plan, t: f64, y: &[f64], hull: (f64, f64, f64, f64)) -> StationEval {
        let (zw, vw) = (y[p.o], y[p.o + 1]);
        let mut e = self.linkage_of(p, y, hull);
        e.road = self.road_at(p, t);
        e.road_rate = self.speed * e.road.slope;
        e.deflection = e.road.h - zw + p.tyre_deflection;
        e.deflection_rate = e.road_rate - vw;
        let raw = p.tyre_stiffness * e.deflection + p.tyre_damping * e.deflection_rate;
        e.contact = raw > 0.0;
        e.tyre = raw.max(0.0);
        e
    }

    /// Station `i` at `(t, y)` with its forces; the unit's rates into `dy_unit` when asked
    /// (without them, the unit's load alone: `Driven::load`).
    #[inline(always)]
    pub fn station(&self, i: usize, t: f64, y: &[f64], dy_unit: Option<&mut [f64]>) -> StationEval {
        self.station_of(&self.vehicle.stations[i], &self.plans[i], t, y, self.hull(y), dy_unit)
    }

    /// [`Self::station`] of a station and its plan, the hull's states given.
    #[inline(always)]
    fn station_of(&self, st: &super::Station, p: &Plan, t: f64, y: &[f64], hull: (f64, f64, f64, f64), dy_unit: Option<&mut [f64]>) -> StationEval {
        let mut e = self.motion_of(p, t, y, hull);
        e.tension = match &st.suspension {
            Suspension::Unit(u) => {
                let yu = &y[p.o + 2..p.o + p.m];
                let load = match dy_unit {
                    Some(dy) => u.driven().rhs(yu, Self::travel(&e), dy),
                    None => u.driven().load(yu, Self::travel(&e)),
                };
                -load
            }
            Suspension::Linear { .. } => Self::linear_tension(&st.suspension, &e),
        };
        e.stop = st.bump.force(e.w, e.wd).0 + st.rebound.force(e.w, e.wd).0;
        e.wheel_force = e.ratio * e.tension + e.stop;
        e
    }

    /// `dy = f(t, y)`, calling `seen(i, eval)` for every station.
    pub fn evaluate(&self, t: f64, y: &[f64], dy: &mut [f64], seen: impl FnMut(usize, &StationEval)) {
        self.evaluate_with(t, y, dy, true, seen)
    }

    /// [`Self::evaluate`] without the units' own rates when `unit_rates` is false (their rows
    /// of `dy` left as they were): the bodies' rates alone, all a sample needs.
    pub fn evaluate_with(&self, t: f64, y: &[f64], dy: &mut [f64], unit_rates: bool, mut seen: impl FnMut(usize, &StationEval)) {
        let v = self.vehicle;
        let g = v.gravity;
        let hull = self.hull(y);
        let (mut force, mut moment) = (0.0, 0.0);
        for (i, (st, p)) in v.stations.iter().zip(&self.plans).enumerate() {
            let o = p.o;
            let e = self.station_of(st, p, t, y, hull, if unit_rates { Some(&mut dy[o + 2..o + p.m]) } else { None });
            let mu = p.unsprung_mass;
            dy[o] = y[o + 1];
            dy[o + 1] = (e.tyre - e.wheel_force) / mu - g;
            force += e.wheel_force;
            moment += st.x * e.wheel_force;
            seen(i, &e);
        }
        let (_, _, vb, om) = self.hull(y);
        if self.nh == 4 {
            dy[0] = vb;
            dy[1] = om;
            dy[2] = force / v.hull.mass - g;
            dy[3] = moment / v.hull.pitch_inertia;
        } else {
            dy[0] = vb;
            dy[1] = force / v.hull.mass - g;
        }
    }

    /// `dw/d(hull states)` and `dw'/d(hull states)` of station `i`.
    fn hull_gradients(&self, i: usize) -> ([f64; 4], [f64; 4]) {
        let x = self.vehicle.stations[i].x;
        if self.nh == 4 { ([-1.0, -x, 0.0, 0.0], [0.0, 0.0, -1.0, -x]) } else { ([-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]) }
    }

    /// [`Rosenbrock::jacobian`] for a hull of `NH` states: each station's blocks
    /// ([`Self::jacobian_station`], the unit's common state counts with their size known to the
    /// compiler) and its share of the hull's.
    /// `fixed` false: every station by [`Self::jacobian_any`].
    fn jacobian_with<const NH: usize>(&self, t: f64, y: &[f64], jac: &mut Blocks, fixed: bool) {
        let v = self.vehicle;
        let hh: &mut [[f64; NH]; NH] = jac.hh.as_chunks_mut::<NH>().0.try_into().expect("the hull's block");
        *hh = [[0.0; NH]; NH];
        let (hv, hw) = (NH / 2, NH - 1); // the hull's rate rows: v_b, and omega in pitch
        hh[0][hv] = 1.0; // d z_b' / d v_b
        if NH == 4 {
            hh[1][hw] = 1.0; // d theta' / d omega
        }
        let inv_m = 1.0 / v.hull.mass;
        let inv_i = if NH == 4 { 1.0 / v.hull.pitch_inertia } else { 0.0 };
        let blocks = jac.ss.iter_mut().zip(jac.sh.iter_mut().zip(jac.hs.iter_mut()));
        for (i, (ss, (sh, hs))) in blocks.enumerate() {
            match if fixed { self.sizes[i] } else { 0 } {
                2 => self.jacobian_station::<0, 2, NH>(i, t, y, ss, sh, hs, hh, inv_m, inv_i),
                6 => self.jacobian_station::<4, 6, NH>(i, t, y, ss, sh, hs, hh, inv_m, inv_i),
                7 => self.jacobian_station::<5, 7, NH>(i, t, y, ss, sh, hs, hh, inv_m, inv_i),
                _ => self.jacobian_any::<NH>(i, t, y, ss, sh, hs, hh, inv_m, inv_i),
            }
        }
    }

    /// The Jacobian as [`Rosenbrock::jacobian`] gives it, every station's blocks by the
    /// run-time sized [`Self::jacobian_any`] (a test checks the fixed sizes' against it).
    #[cfg(test)]
    pub(crate) fn jacobian_general(&self, t: f64, y: &[f64], jac: &mut Blocks) {
        match self.nh {
            4 => self.jacobian_with::<4>(t, y, jac, false),
            _ => self.jacobian_with::<2>(t, y, jac, false),
        }
    }

    /// Station `i`'s element: its tension and the partials of `F` (tension) in `(w, w')`,
    /// and a unit's own partials into `ju` (`NU x NU` row-major), `bz`, `bzd` (its rates in
    /// `Z`, `dZ/dt`) and `lby` (`dF/dy_unit`, tension). The tension comes with its partials
    /// (a unit's `Driven::jacobian` returns the load its `rhs` would), not from a second rhs.
    #[inline(always)]
    fn element_partials(&self, i: usize, e: &mut StationEval, yu: &[f64], ju: &mut [f64], bz: &mut [f64], bzd: &mut [f64], lby: &mut [f64]) -> (f64, f64) {
        let st = &self.vehicle.stations[i];
        match &st.suspension {
            Suspension::Unit(u) => {
                let load = u.driven().jacobian(yu, Self::travel(e), Partials { jac: ju, by_z: bz, by_zd: bzd, load_by_y: lby });
                // Z = -s, dZ/dt = -r w': dZ/dw = -r, d(dZ/dt)/dw = -r' w', d(dZ/dt)/dw' = -r.
                for l in lby.iter_mut() {
                    *l = -*l;
                }
                e.tension = -load.force;
                (load.by_z * e.ratio + load.by_zd * e.ratio_slope * e.wd, load.by_zd * e.ratio)
            }
            Suspension::Linear { stiffness, damping, .. } => {
                e.tension = Self::linear_tension(&st.suspension, e);
                (stiffness * e.ratio + damping * e.ratio_slope * e.wd, damping * e.ratio)
            }
        }
    }

    /// Station `i`'s blocks of the Jacobian for a unit of `NU` states (`M = NU + 2` rows with
    /// the wheel's) and a hull of `NH` states, and its share of the hull's block `hh`: the
    /// arrays of fixed size, the loops unrolled, the same values as [`Self::jacobian_any`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn jacobian_station<const NU: usize, const M: usize, const NH: usize>(
        &self,
        i: usize,
        t: f64,
        y: &[f64],
        ss: &mut [f64],
        sh: &mut [f64],
        hs: &mut [f64],
        hh: &mut [[f64; NH]; NH],
        inv_m: f64,
        inv_i: f64,
    ) {
        let v = self.vehicle;
        let st = &v.stations[i];
        let o = self.offsets[i];
        let mut e = self.motion(i, t, y);
        let mu = v.statics.stations[i].unsprung_mass;
        let (mut ju, mut bz, mut bzd, mut lby) = ([[0.0; NU]; NU], [0.0; NU], [0.0; NU], [0.0; NU]);
        let (df_dw, df_dwd) = self.element_partials(i, &mut e, &y[o + 2..o + M], ju.as_flattened_mut(), &mut bz, &mut bzd, &mut lby);
        let (b_z, b_zd) = st.bump.force_partials(e.w, e.wd);
        let (r_z, r_zd) = st.rebound.force_partials(e.w, e.wd);
        let dfw_dw = e.ratio_slope * e.tension + e.ratio * df_dw + b_z + r_z;
        let dfw_dwd = e.ratio * df_dwd + b_zd + r_zd;
        let (dft_dz, dft_dv) = if e.contact { (-st.tyre_stiffness, -st.tyre_damping) } else { (0.0, 0.0) };
        let ss: &mut [[f64; M]; M] = ss.as_chunks_mut::<M>().0.try_into().expect("the station's block");
        ss[0] = [0.0; M];
        ss[0][1] = 1.0;
        ss[1][0] = (dft_dz - dfw_dw) / mu;
        ss[1][1] = (dft_dv - dfw_dwd) / mu;
        for (s, l) in ss[1][2..].iter_mut().zip(&lby) {
            *s = -e.ratio * l / mu;
        }
        let dfu_dw: [f64; NU] = std::array::from_fn(|j| -bz[j] * e.ratio - bzd[j] * e.ratio_slope * e.wd);
        let dfu_dwd: [f64; NU] = std::array::from_fn(|j| -bzd[j] * e.ratio);
        for (j, (row, jrow)) in ss[2..].iter_mut().zip(&ju).enumerate() {
            row[0] = dfu_dw[j];
            row[1] = dfu_dwd[j];
            row[2..].copy_from_slice(jrow);
        }
        let (gw, gwd) = self.hull_gradients(i);
        let sh: &mut [[f64; NH]; M] = sh.as_chunks_mut::<NH>().0.try_into().expect("the station's hull columns");
        sh[0] = [0.0; NH];
        for c in 0..NH {
            sh[1][c] = -(dfw_dw * gw[c] + dfw_dwd * gwd[c]) / mu;
            for j in 0..NU {
                sh[2 + j][c] = dfu_dw[j] * gw[c] + dfu_dwd[j] * gwd[c];
            }
        }
        let hs: &mut [[f64; M]; NH] = hs.as_chunks_mut::<M>().0.try_into().expect("the station's hull rows");
        for row in hs[..NH / 2].iter_mut() {
            *row = [0.0; M];
        }
        let scales = [inv_m, st.x * inv_i];
        for (k, (row, hrow)) in hs[NH / 2..].iter_mut().zip(hh[NH / 2..].iter_mut()).enumerate() {
            let scale = scales[k];
            row[0] = dfw_dw * scale;
            row[1] = dfw_dwd * scale;
            for (h, l) in row[2..].iter_mut().zip(&lby) {
                *h = e.ratio * l * scale;
            }
            for c in 0..NH {
                hrow[c] += (dfw_dw * gw[c] + dfw_dwd * gwd[c]) * scale;
            }
        }
    }

    /// [`Self::jacobian_station`] for a block of any size.
    #[allow(clippy::too_many_arguments)]
    fn jacobian_any<const NH: usize>(&self, i: usize, t: f64, y: &[f64], ss: &mut [f64], sh: &mut [f64], hs: &mut [f64], hh: &mut [[f64; NH]; NH], inv_m: f64, inv_i: f64) {
        let v = self.vehicle;
        let st = &v.stations[i];
        let m = self.block(i);
        let nu = m - 2;
        let nh = NH;
        let o = self.offsets[i];
        let mut e = self.motion(i, t, y);
        let mu = v.statics.stations[i].unsprung_mass;
        let (mut ju, mut bz, mut bzd, mut lby) = (vec![0.0; nu * nu], vec![0.0; nu], vec![0.0; nu], vec![0.0; nu]);
        let (df_dw, df_dwd) = self.element_partials(i, &mut e, &y[o + 2..o + m], &mut ju, &mut bz, &mut bzd, &mut lby);
        let (b_z, b_zd) = st.bump.force_partials(e.w, e.wd);
        let (r_z, r_zd) = st.rebound.force_partials(e.w, e.wd);
        let dfw_dw = e.ratio_slope * e.tension + e.ratio * df_dw + b_z + r_z;
        let dfw_dwd = e.ratio * df_dwd + b_zd + r_zd;
        let (dft_dz, dft_dv) = if e.contact { (-st.tyre_stiffness, -st.tyre_damping) } else { (0.0, 0.0) };
        ss.fill(0.0);
        ss[1] = 1.0;
        ss[m] = (dft_dz - dfw_dw) / mu;
        ss[m + 1] = (dft_dv - dfw_dwd) / mu;
        for k in 0..nu {
            ss[m + 2 + k] = -e.ratio * lby[k] / mu;
        }
        let mut dfu_dw = vec![0.0; nu];
        let mut dfu_dwd = vec![0.0; nu];
        for j in 0..nu {
            dfu_dw[j] = -bz[j] * e.ratio - bzd[j] * e.ratio_slope * e.wd;
            dfu_dwd[j] = -bzd[j] * e.ratio;
            let row = (2 + j) * m;
            ss[row] = dfu_dw[j];
            ss[row + 1] = dfu_dwd[j];
            ss[row + 2..row + 2 + nu].copy_from_slice(&ju[j * nu..(j + 1) * nu]);
        }
        let (gw, gwd) = self.hull_gradients(i);
        sh.fill(0.0);
        for c in 0..nh {
            sh[nh + c] = -(dfw_dw * gw[c] + dfw_dwd * gwd[c]) / mu;
            for j in 0..nu {
                sh[(2 + j) * nh + c] = dfu_dw[j] * gw[c] + dfu_dwd[j] * gwd[c];
            }
        }
        hs.fill(0.0);
        let scales = [inv_m, st.x * inv_i];
        for (k, r) in rate_rows::<NH>().enumerate() {
            let scale = scales[k];
            hs[r * m] = dfw_dw * scale;
            hs[r * m + 1] = dfw_dwd * scale;
            for k in 0..nu {
                hs[r * m + 2 + k] = e.ratio * lby[k] * scale;
            }
            for c in 0..nh {
                hh[r][c] += (dfw_dw * gw[c] + dfw_dwd * gwd[c]) * scale;
            }
        }
    }

    /// [`Rosenbrock::factor`] for a hull of `NH` states: each station's share
    /// ([`factor_station`] for the common block sizes, their size known to the compiler;
    /// [`Self::factor_any`] otherwise), then the hull's Schur complement
    /// `S = diag I - J_hh - sum B_i W_i` into `hull`.
    fn factor_with<const NH: usize>(&self, jac: &Blocks, diag: f64, arrow: &mut Arrow, hull: &mut Lu<NH>) -> bool {
        let mut schur = [[0.0; NH]; NH];
        for (r, (srow, jrow)) in schur.iter_mut().zip(jac.hh.as_chunks::<NH>().0).enumerate() {
            for (s, j) in srow.iter_mut().zip(jrow) {
                *s = -j;
            }
            srow[r] += diag;
        }
        let blocks = jac.ss.iter().zip(jac.sh.iter().zip(&jac.hs)).zip(&self.vehicle.stations);
        let ok = match arrow {
            Arrow::Two(fs) => fs.iter_mut().zip(blocks).all(|(f, ((ss, (sh, hs)), st))| factor_station::<2, NH>(f, ss, sh, hs, diag, st.x, &mut schur)),
            Arrow::Six(fs) => fs.iter_mut().zip(blocks).all(|(f, ((ss, (sh, hs)), st))| factor_station::<6, NH>(f, ss, sh, hs, diag, st.x, &mut schur)),
            Arrow::Seven(fs) => fs.iter_mut().zip(blocks).all(|(f, ((ss, (sh, hs)), st))| factor_station::<7, NH>(f, ss, sh, hs, diag, st.x, &mut schur)),
            Arrow::Mixed(mx) => {
                let shares = mx.blocks.iter_mut().zip(mx.w.iter_mut().zip(mx.b.iter_mut()));
                shares.zip(blocks).all(|((lu, (w, b)), ((ss, (sh, hs)), st))| Self::factor_any::<NH>(lu, ss, sh, hs, diag, st.x, w, b, &mut schur))
            }
        };
        ok && hull.refactor_matrix(schur)
    }

    /// A station's share of the factorisation for a block of any size ([`factor_station`]'s steps).
    #[allow(clippy::too_many_arguments)]
    fn factor_any<const NH: usize>(lu: &mut BlockLu, ss: &[f64], sh: &[f64], hs: &[f64], diag: f64, x: f64, w: &mut [f64], b: &mut [f64], schur: &mut [[f64; NH]; NH]) -> bool {
        let m = b.len() / NH;
        if !lu.refactor_shifted(ss, diag, m) {
            return false;
        }
        let solved = if NH == 4 { [0, 2] } else { [0, 1] };
        for c in solved {
            let col = &mut w[c * m..(c + 1) * m];
            for (r, v) in col.iter_mut().enumerate() {
                *v = -sh[r * NH + c];
            }
            lu.solve(col);
        }
        if NH == 4 {
            for (from, to) in [(0, 1), (2, 3)] {
                let (head, tail) = w.split_at_mut(to * m);
                for (v, u) in tail[..m].iter_mut().zip(&head[from * m..(from + 1) * m]) {
                    *v = x * u;
                }
            }
        }
        for (v, j) in b.iter_mut().zip(hs) {
            *v = -j;
        }
        for r in rate_rows::<NH>() {
            let brow = &b[r * m..(r + 1) * m];
            for (sv, wcol) in schur[r].iter_mut().zip(w.chunks_exact(m)) {
                *sv -= brow.iter().zip(wcol).map(|(a, b)| a * b).sum::<f64>();
            }
        }
        true
    }

    /// [`Rosenbrock::solve_factored`] for a hull of `NH` states: each station's block solve and
    /// its push on the hull ([`forward`]), the hull's, then each station's back substitution
    /// ([`backward`]); the common block sizes with their size known to the compiler (loops
    /// unrolled), the same sums in the same order for every size.
    fn solve_with<const NH: usize>(&self, arrow: &Arrow, hull: &Lu<NH>, x: &mut [f64]) {
        let (xh, xs) = x.split_at_mut(NH);
        let xh: &mut [f64; NH] = xh.try_into().expect("the hull's states first");
        let mut bh = *xh;
        match arrow {
            Arrow::Two(fs) => solve_fixed::<2, NH>(fs, hull, &mut bh, xs),
            Arrow::Six(fs) => solve_fixed::<6, NH>(fs, hull, &mut bh, xs),
            Arrow::Seven(fs) => solve_fixed::<7, NH>(fs, hull, &mut bh, xs),
            Arrow::Mixed(mx) => {
                for ((lu, b), (&o, &m)) in mx.blocks.iter().zip(&mx.b).zip(self.offsets.iter().zip(&self.sizes)) {
                    let t = &mut xs[o - NH..o - NH + m];
                    lu.solve(t);
                    for r in rate_rows::<NH>() {
                        bh[r] -= b[r * m..(r + 1) * m].iter().zip(t.iter()).map(|(a, b)| a * b).sum::<f64>();
                    }
                }
                hull.solve(&mut bh);
                for (w, (&o, &m)) in mx.w.iter().zip(self.offsets.iter().zip(&self.sizes)) {
                    let t = &mut xs[o - NH..o - NH + m];
                    for (col, c) in w.chunks_exact(m).zip(bh) {
                        for (v, wk) in t.iter_mut().zip(col) {
                            *v -= wk * c;
                        }
                    }
                }
            }
        }
        *xh = bh;
    }
}

/// [`VehicleSystem::solve_with`] for stations of blocks of `M` rows each, their states one
/// after another in `xs`: each station's block solve `t = A^-1 t` and its push on the hull's
/// rate rows `bh -= B t`, the hull's solve, then each station's back substitution `t -= W x_hull`.
#[inline(always)]
fn solve_fixed<const M: usize, const NH: usize>(fs: &[Fixed<M>], hull: &Lu<NH>, bh: &mut [f64; NH], xs: &mut [f64]) {
    let ts = xs.as_chunks_mut::<M>().0;
    for (f, t) in fs.iter().zip(ts.iter_mut()) {
        f.lu.solve(t);
        for (r, brow) in rate_rows::<NH>().zip(&f.b) {
            bh[r] -= brow.iter().zip(t.iter()).map(|(a, b)| a * b).sum::<f64>();
        }
    }
    hull.solve(bh);
    for (f, t) in fs.iter().zip(ts.iter_mut()) {
        for (col, c) in f.w.iter().zip(bh.iter()) {
            for (v, wk) in t.iter_mut().zip(col) {
                *v -= wk * c;
            }
        }
    }
}

/// The hull's rate rows (`v_b`, and `omega` in pitch) for a hull of `NH` states: its last
/// `NH / 2`, the only hull rows a station's forces enter.
const fn rate_rows<const NH: usize>() -> std::ops::Range<usize> {
    NH / 2..NH
}

/// A station's share of the stage matrix's factorisation, for a block of `M` rows and a hull
/// of `NH` states: its block `A = diag I - J_ss` factorised, `W = A^-1 C` (`C = -J_sh`, one
/// column a hull state), `B = -J_hs`'s rate rows, and `S -= B W` (`S` the hull's Schur
/// complement). The station sees the hull through `w = z_w - z_b - x theta` alone, so in pitch
/// `C`'s pitch columns are `x` times its heave columns: two solves, not four; and `B`'s rows
/// are zero but for the hull's rate rows. False when `A` is singular.
#[inline(always)]
fn factor_station<const M: usize, const NH: usize>(f: &mut Fixed<M>, ss: &[f64], sh: &[f64], hs: &[f64], diag: f64, x: f64, schur: &mut [[f64; NH]; NH]) -> bool {
    if !f.lu.refactor_shifted(ss, diag) {
        return false;
    }
    let sh = sh.as_chunks::<NH>().0;
    assert_eq!(sh.len(), M);
    let solved = if NH == 4 { [0, 2] } else { [0, 1] };
    for c in solved {
        let col = &mut f.w[c];
        for (v, row) in col.iter_mut().zip(sh) {
            *v = -row[c];
        }
        f.lu.solve(col);
    }
    if NH == 4 {
        f.w[1] = f.w[0].map(|u| x * u);
        f.w[3] = f.w[2].map(|u| x * u);
    }
    let hs = hs.as_chunks::<M>().0;
    assert_eq!(hs.len(), NH);
    for (brow, jrow) in f.b.iter_mut().zip(&hs[NH / 2..]) {
        *brow = jrow.map(|j| -j);
    }
    for (srow, brow) in schur[NH / 2..].iter_mut().zip(&f.b) {
        for (sv, wcol) in srow.iter_mut().zip(&f.w) {
            *sv -= brow.iter().zip(wcol).map(|(a, b)| a * b).sum::<f64>();
        }
    }
    true
}

impl Rosenbrock for VehicleSystem<'_> {
    type State = Vec<f64>;
    type Jacobian = Blocks;
    type Factor = Factor;

    fn zeros(&self) -> Vec<f64> {
        vec![0.0; self.dim]
    }

    fn new_jacobian(&self) -> Blocks {
        let nh = self.nh;
        let sizes: Vec<usize> = (0..self.vehicle.stations.len()).map(|i| self.block(i)).collect();
        Blocks {
            hh: vec![0.0; nh * nh],
            ss: sizes.iter().map(|m| vec![0.0; m * m]).collect(),
            sh: sizes.iter().map(|m| vec![0.0; m * nh]).collect(),
            hs: sizes.iter().map(|m| vec![0.0; nh * m]).collect(),
        }
    }

    fn rhs(&self, t: f64, y: &Vec<f64>, dy: &mut Vec<f64>) {
        self.evaluate(t, y, dy, |_, _| {});
    }

    fn jacobian(&self, t: f64, y: &Vec<f64>, jac: &mut Blocks) {
        match self.nh {
            4 => self.jacobian_with::<4>(t, y, jac, true),
            _ => self.jacobian_with::<2>(t, y, jac, true),
        }
    }

    fn time_derivative(&self, t: f64, y: &Vec<f64>, _f: &Vec<f64>, dfdt: &mut Vec<f64>) {
        dfdt.fill(0.0);
        let v = self.vehicle;
        for (i, st) in v.stations.iter().enumerate() {
            let e = self.motion(i, t, y);
            if e.contact {
                let dft_dt = st.tyre_stiffness * e.road_rate + st.tyre_damping * self.speed * self.speed * e.road.curvature;
                dfdt[self.offsets[i] + 1] = dft_dt / v.statics.stations[i].unsprung_mass;
            }
        }
    }

    fn new_factor(&self) -> Factor {
        let n = self.sizes.len();
        let arrow = match self.sizes.first() {
            Some(&m) if self.sizes.iter().all(|&k| k == m) && matches!(m, 2 | 6 | 7) => match m {
                2 => Arrow::Two(vec![Fixed::new(); n]),
                6 => Arrow::Six(vec![Fixed::new(); n]),
                _ => Arrow::Seven(vec![Fixed::new(); n]),
            },
            _ => return self.new_factor_mixed(),
        };
        Factor { arrow, hull2: Lu::identity(), hull4: Lu::identity() }
    }

    fn factor(&self, jac: &Blocks, diag: f64, f: &mut Factor) -> bool {
        match self.nh {
            4 => self.factor_with::<4>(jac, diag, &mut f.arrow, &mut f.hull4),
            _ => self.factor_with::<2>(jac, diag, &mut f.arrow, &mut f.hull2),
        }
    }

    fn solve_factored(&self, f: &Factor, x: &mut Vec<f64>) {
        match self.nh {
            4 => self.solve_with::<4>(&f.arrow, &f.hull4, x),
            _ => self.solve_with::<2>(&f.arrow, &f.hull2, x),
        }
    }

    fn relative_weights(&self) -> Vec<f64> {
        let mut w = vec![1.0; self.dim];
        for (i, st) in self.vehicle.stations.iter().enumerate() {
            if let Suspension::Unit(u) = &st.suspension {
                let o = self.offsets[i] + 2;
                let uw = u.driven().relative_weights();
                w[o..o + uw.len()].copy_from_slice(&uw);
            }
        }
        w
    }

    fn project(&self, _t: f64, y: &mut Vec<f64>) {
        for (i, st) in self.vehicle.stations.iter().enumerate() {
            if let Suspension::Unit(u) = &st.suspension {
                let e = self.linkage(i, y);
                let o = self.offsets[i] + 2;
                let n = u.driven().states();
                u.driven().project(&mut y[o..o + n], Self::travel(&e));
            }
        }
    }

    /// A unit whose chamber (or gas) has emptied (docs/vehicle.md section 8.2): the ride's
    /// recorder ends the ride there at once; the same reason names a collapse that gets there first.
    fn collapse_reason(&self, _t: f64, y: &Vec<f64>) -> Option<String> {
        for (i, st) in self.vehicle.stations.iter().enumerate() {
            if let Suspension::Unit(u) = &st.suspension {
                let e = self.linkage(i, y);
                let o = self.offsets[i] + 2;
                if let Some(why) = u.driven().emptied(&y[o..o + u.driven().states()], -e.s) {
                    return Some(format!("station {i}: {why}"));
                }
            }
        }
        None
    }

    fn domain_error(&self, _t: f64, y: &Vec<f64>) -> Option<String> {
        for (i, st) in self.vehicle.stations.iter().enumerate() {
            let e = self.linkage(i, y);
            if !e.s.is_finite() {
                return Some(format!("station {i}: the arm cannot reach a wheel travel of {:.4} m", e.w));
            }
            if let Suspension::Unit(u) = &st.suspension {
                let o = self.offsets[i] + 2;
                let n = u.driven().states();
                if let Some(why) = u.driven().domain_error(&y[o..o + n], -e.s) {
                    return Some(format!("station {i}: {why}"));
                }
            }
        }
        None
    }
}
