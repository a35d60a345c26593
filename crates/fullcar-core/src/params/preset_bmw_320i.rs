//! The `bmw-320i` vehicle preset ([`VehicleParams::bmw_320i`], which
//! documents its source, the unit conversion and what is assumed).

use super::vehicle::VehicleParams;

/// Metres per foot (exact).
const M_PER_FT: f64 = 0.3048;
/// Newtons per pound-force (exact: 0.45359237 kg x 9.80665 m/s^2).
const N_PER_LBF: f64 = 4.4482216152605;
/// kg per slug (lbf s^2/ft).
const KG_PER_SLUG: f64 = N_PER_LBF / M_PER_FT;
/// (N/m) per (lbf/ft); also (N s/m) per (lbf s/ft).
const N_PER_M_PER_LBF_PER_FT: f64 = N_PER_LBF / M_PER_FT;
/// kg m^2 per slug ft^2; also (N m/rad) per (lbf ft/rad).
const KGM2_PER_SLUG_FT2: f64 = N_PER_LBF * M_PER_FT;

impl VehicleParams {
    /// The BMW 320i of the CommonRoad vehicle models (vehicle 2; Althoff &
    /// Würsching 2020, Table 6, after Allen et al. 1992, DOT HS 807 956,
    /// Table E-5): the `bmw-320i` preset.
    ///
    /// # Source
    ///
    /// The values are those of vehicle 2 ("a medium vehicle (BMW 320i; vehicle
    /// ID: 2)") of the CommonRoad vehicle models:
    ///
    /// * M. Althoff and G. Würsching, *CommonRoad: Vehicle Models (Version
    ///   2020a)*, Technische Universität München, 2020, Table 6 "Vehicle
    ///   parameters for the multi-body model", which cites R. W. Allen,
    ///   H. T. Szostak, D. H. Klyde, T. J. Rosenthal and K. J. Owens, *Vehicle
    ///   dynamic stability and rollover*, Final Report DOT HS 807 956, U.S.
    ///   Department of Transportation, 1992, Table E-5 (that report itself
    ///   was not read here);
    /// * the same set as the CommonRoad code gives it, in the source's US
    ///   units with the original VDANL names (`SMASS`, `KSF`, ...):
    ///   `MATLAB/vehiclemodels/parameters_vehicle2.m` (and
    ///   `PYTHON/vehiclemodels/parameters_vehicle2.py`) of the CommonRoad
    ///   vehicle models (author M. Althoff), read with the document
    ///   `vehicleModels_commonRoad.pdf` in the public mirror
    ///   `dawsonc/commonroad-vehicle-models` at commit
    ///   `7be717a5103965c34b0955ceaea8fc490370e50f`.
    ///
    /// The values (listed under *Values*) are the source's US-unit figures (slug, ft, lbf),
    /// converted here with the exact factors (1 ft = 0.3048 m, 1 lbf =
    /// 4.4482216152605 N). Table 6 prints the same values in SI to four
    /// digits. (The CommonRoad code converts lbf/ft with `0.45359237 * 9.81`
    /// instead of standard gravity, which makes its spring and tyre rates
    /// 0.03 % higher than these.)
    ///
    /// # How the source's model maps onto ours
    ///
    /// * The source's unsprung masses `m_uf`, `m_ur` (`UMASSF`, `UMASSR`,
    ///   63.79 kg) are those of a whole axle: its total mass is
    ///   `m = m_s + m_uf + m_ur` (1093 kg, which the test checks). Our corners
    ///   are independent, so each wheel gets half.
    /// * Springs, dampers and tyres are rates "at each wheel" in the source, as
    ///   ours are; its tyre is a spring without damping.
    /// * The source's "auxiliary torsional roll stiffness per axle" (`KTSF`,
    ///   `KTSR`, written negative there: in its multi-body equations
    ///   `+ (phi_s - phi_u) K_ts / T` on the left spring force, so a negative
    ///   value resists the roll) is the roll stiffness of the anti-roll bar
    ///   and whatever else acts in roll beyond the springs; the source does not
    ///   split it. Here it is `anti_roll_*_nm_per_rad`, positive: the same
    ///   moment per radian of suspension roll `(d_l - d_r) / T`.
    ///
    /// # Not in the source (assumptions of ours, marked as such)
    ///
    /// * **Damper curves.** The source gives linear damping rates only (no
    ///   force-velocity characteristic, no compression/rebound asymmetry), so
    ///   this preset has no `damper_curve_*`: its dampers are the source's
    ///   linear coefficients. Issue #23 asked for measured-style curves; none
    ///   is published with this parameter set.
    /// * **Rattle space and bump stops.** The CommonRoad multi-body model
    ///   neglects bump stops and gives no travel. `rattle_space_m` is 0.08 m
    ///   (as the `thesis` preset, a typical passenger-car value) and the bump
    ///   stops are [`VehicleParams::default_bump_stop`], both assumptions.
    ///   An older model of the same DOT vehicle by the same author (CORA's
    ///   `highorderBicycleDynamics.m`, M. Althoff, 2011) lists a bump stop:
    ///   `K_bs` = 3350 lbf/ft (about 48.9 kN/m "equivalent at each wheel")
    ///   at a clearance `h_bs` = 0.25 ft (0.0762 m). This preset does not use
    ///   it yet.
    /// * Tyre lift-off is on (a physical property of the contact, not a
    ///   parameter of the source).
    ///
    /// # Values
    ///
    /// Sourced (each group with the source's own symbols and US-unit values):
    /// masses `SMASS` 66.17221 slug (sprung), `UMASSF` = `UMASSR` 4.371153
    /// slug (per axle; half per wheel here); geometry `LENA` 3.793293 ft,
    /// `LENB` 4.667707 ft (sprung-mass CG to the axles), tracks `TRWF`
    /// 4.55 ft and `TRWB` 4.475 ft (half each here); sprung-mass inertias
    /// `IXS` 152.871 and `IYS` 1154.888 slug ft^2 (roll, pitch); springs
    /// `KSF` 1675 and `KSR` 1345 lbf/ft, dampers `KSDF` 122.3966 and `KSDR`
    /// 112.9981 lbf s/ft (each wheel, linear); tyre `TSPRINGR` 10842.89 lbf/ft
    /// (each tyre, front and rear, no tyre damping); auxiliary roll
    /// stiffness `KTSF` -5100.155 and `KTSR` -1949.82 lbf ft/rad (per axle,
    /// entered as positive anti-roll bars).
    ///
    /// Assumed (not in the source): `rattle_space_m` 0.08 m, the
    /// [`default_bump_stop`](Self::default_bump_stop) front and rear, no
    /// damper or spring curves (the source has none).
    ///
    /// ```
    /// use fullcar_core::params::VehicleParams;
    /// let v = VehicleParams::bmw_320i();
    /// assert!(v.validate().is_ok());
    /// assert!((v.sprung_mass_kg - 965.7).abs() < 0.1);
    /// ```
    pub fn bmw_320i() -> Self {
        Self {
            sprung_mass_kg: 66.17221 * KG_PER_SLUG,
            unsprung_mass_front_kg: 4.371153 * KG_PER_SLUG / 2.0,
            unsprung_mass_rear_kg: 4.371153 * KG_PER_SLUG / 2.0,
            pitch_inertia_kgm2: 1154.888 * KGM2_PER_SLUG_FT2,
            roll_inertia_kgm2: 152.871 * KGM2_PER_SLUG_FT2,
            spring_front_n_per_m: 1675.0 * N_PER_M_PER_LBF_PER_FT,
            spring_rear_n_per_m: 1345.0 * N_PER_M_PER_LBF_PER_FT,
            damper_front_ns_per_m: 122.3966 * N_PER_M_PER_LBF_PER_FT,
            damper_rear_ns_per_m: 112.9981 * N_PER_M_PER_LBF_PER_FT,
            tyre_stiffness_front_n_per_m: 10842.89 * N_PER_M_PER_LBF_PER_FT,
            tyre_stiffness_rear_n_per_m: 10842.89 * N_PER_M_PER_LBF_PER_FT,
            tyre_damping_front_ns_per_m: 0.0,
            tyre_damping_rear_ns_per_m: 0.0,
            cg_to_front_axle_m: 3.793293 * M_PER_FT,
            cg_to_rear_axle_m: 4.667707 * M_PER_FT,
            half_track_front_m: 4.55 * M_PER_FT / 2.0,
            half_track_rear_m: 4.475 * M_PER_FT / 2.0,
            // Assumed: not in the source (see the module documentation).
            rattle_space_m: 0.08,
            anti_roll_front_nm_per_rad: 5100.155 * KGM2_PER_SLUG_FT2,
            anti_roll_rear_nm_per_rad: 1949.82 * KGM2_PER_SLUG_FT2,
            tyre_lift_off: true,
            // Assumed: the source's model neglects bump stops.
            bump_stop_front: Some(Self::default_bump_stop()),
            bump_stop_rear: Some(Self::default_bump_stop()),
            // The source gives linear dampers and springs only.
            damper_curve_front: None,
            damper_curve_rear: None,
            spring_curve_front: None,
            spring_curve_rear: None,
        }
    }
}
