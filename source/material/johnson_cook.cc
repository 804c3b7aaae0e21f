#include <hyfrac/base/lanes.h>
#include <hyfrac/material/johnson_cook.h>

namespace hyfrac
{
  using namespace dealii;

  void
  JohnsonCookFlow::declare_parameters(ParameterHandler &prm)
  {
    // Defaults: OFHC copper (Johnson and Cook 1983, as in the Abaqus example
    // "oblique impact of a copper rod" and Uintah's material library).
    prm.declare_entry("A",
                      "90e6",
                      Patterns::Double(),
                      "Yield stress at zero plastic strain, room temperature "
                      "and the reference rate (Pa).");
    prm.declare_entry("B",
                      "292e6",
                      Patterns::Double(),
                      "Strain-hardening modulus (Pa).");
    prm.declare_entry("n",
                      "0.31",
                      Patterns::Double(),
                      "Strain-hardening exponent (dimensionless).");
    prm.declare_entry("C",
                      "0.025",
                      Patterns::Double(),
                      "Strain-rate sensitivity (dimensionless).");
    prm.declare_entry("Reference strain rate",
                      "1",
                      Patterns::Double(),
                      "epsdot_0 of the rate term (1/s).");
    prm.declare_entry("m",
                      "1.09",
                      Patterns::Double(),
                      "Thermal-softening exponent (dimensionless).");
    prm.declare_entry("Melting temperature",
                      "1356",
                      Patterns::Double(),
                      "T_melt (K).");
    prm.declare_entry(
      "Strain rate",
      "plastic",
      Patterns::Selection("plastic|total"),
      "The rate in the rate factor: 'plastic', the step's plastic strain "
      "rate (viscoplastic form, part of the return mapping); 'total', the "
      "effective deviatoric strain rate sqrt(2/3 D':D') of the step (the form "
      "of most explicit codes).");
    prm.declare_entry("Room temperature",
                      "298",
                      Patterns::Double(),
                      "T_room, below which there is no thermal softening (K).");
  }

  JohnsonCookFlow
  JohnsonCookFlow::parse_parameters(const ParameterHandler         &prm,
                                    const ParameterFile            &file,
                                    const std::vector<std::string> &path)
  {
    JohnsonCookFlow flow;
    flow.A                   = prm.get_double("A");
    flow.B                   = prm.get_double("B");
    flow.n                   = prm.get_double("n");
    flow.C                   = prm.get_double("C");
    flow.reference_rate      = prm.get_double("Reference strain rate");
    flow.m                   = prm.get_double("m");
    flow.melting_temperature = prm.get_double("Melting temperature");
    flow.room_temperature    = prm.get_double("Room temperature");
    flow.total_strain_rate   = prm.get("Strain rate") == "total";
    const auto require = [&](const bool ok, const char *entry, const char *what)
    {
      if (!ok)
        file.error(path, entry, what);
    };
    require(flow.A > 0, "A", "must be positive");
    require(flow.B >= 0, "B", "must not be negative");
    require(flow.n > 0, "n", "must be positive");
    require(flow.C >= 0, "C", "must not be negative");
    require(flow.reference_rate > 0,
            "Reference strain rate",
            "must be positive");
    require(flow.m > 0, "m", "must be positive");
    require(flow.room_temperature > 0,
            "Room temperature",
            "must be positive (K)");
    require(flow.melting_temperature > flow.room_temperature,
            "Melting temperature",
            "must exceed the room temperature");
    return flow;
  }

  namespace
  {
    using lanes::Mask;
    using lanes::select;

    /// How far (relative) the series below reach from their known point.
    constexpr double series_range = 0.1;

    /**
     * b^a from the known value @p known = b0^a at a nearby base b0: (b /
     * b0)^a by the binomial series to the 12th power where |b / b0 - 1| <=
     * 0.1 (truncation below 3e-15 relative for 0 < a < 2), pow() lane by
     * lane elsewhere (b0 = 0, unknown, or too far). Plastic strain and
     * temperature change by small fractions per explicit step, so most
     * calls take the series. Only the lanes in @p active matter.
     */
    template <typename T>
    HYFRAC_INLINE T
    power_from_nearby(const T       base,
                      const T       known_base,
                      const T       known,
                      const double  a,
                      const Mask<T> active)
    {
      const T x
        = base / select<T>(known_base > 0, known_base, lanes::splat<T>(1.0))
          - 1;
      const Mask<T> near
        = known_base > 0 && known >= 0 && lanes::abs(x) <= series_range;
      // (1 + x)^a = 1 + a x (1 + (a - 1) / 2 x (1 + (a - 2) / 3 x (...))).
      T f = lanes::splat<T>(1.0);
      for (unsigned int j = 12; j > 0; --j)
        f = 1 + (a - (j - 1)) / j * x * f;
      T power = known * f;
      lanes::for_lanes(active && !near,
                       [&](const unsigned int l)
                       {
                         const double b = lanes::get(base, l);
                         lanes::set(power, l, b > 0 ? std::pow(b, a) : 0.0);
                       });
      return power;
    }

    /// ln(1 + y) to y^12 (truncation below 8e-15 for |y| <= 0.1).
    template <typename T>
    HYFRAC_INLINE T
    log1p_series(const T y)
    {
      T f = lanes::splat<T>(1.0 / 12);
      for (unsigned int j = 11; j > 0; --j)
        f = 1.0 / j - y * f;
      return y * f;
    }
  } // namespace

  namespace
  {
    /// T* = (T - T_room) / (T_melt - T_room), clamped to [0, 1].
    template <typename T>
    HYFRAC_INLINE T
    homologous(const JohnsonCookFlow &flow, const T temperature)
    {
      const double span = flow.melting_temperature - flow.room_temperature;
      return lanes::min(lanes::max((temperature - flow.room_temperature) / span,
                                   lanes::splat<T>(0.0)),
                        lanes::splat<T>(1.0));
    }

    /// The cached powers and static flow stress where they are not known
    /// yet (static_yield_stress < 0), at homologous temperature @p t_star.
    template <typename T>
    HYFRAC_INLINE void
    cache_static_yield_stress(const JohnsonCookFlow &flow,
                              const T                t_star,
                              PlasticStateT<T>      &state)
    {
      lanes::for_lanes(state.static_yield_stress < 0,
                       [&](const unsigned int l)
                       {
                         const double eps = lanes::get(state.plastic_strain, l);
                         const double t   = lanes::get(t_star, l);
                         const double sp
                           = eps > 0 ? std::pow(eps, flow.n) : 0.0;
                         const double tp = t > 0 ? std::pow(t, flow.m) : 0.0;
                         lanes::set(state.strain_power, l, sp);
                         lanes::set(state.thermal_power, l, tp);
                         lanes::set(state.static_yield_stress,
                                    l,
                                    (flow.A + flow.B * sp) * (1 - tp));
                       });
    }

    /**
     * The plastic increment de of the lanes @p plastic, from the trial
     * stress @p q (von Mises): the root of the residual
     * r(de) = q - 3 G de - sigma_y(eps_p + de, de / dt, T), which decreases
     * in de; it is positive at 0 (checked by the caller) and negative at
     * q / (3 G), which brackets the root. Newton's method, bisection where
     * a step leaves the bracket. Per iteration one power and, with the
     * plastic rate (@p fixed_factor not given), one logarithm, both mostly
     * by series: eps^n from the cached eps_p^n, ln(rate) around the rate
     * of an earlier iterate (@p log_base, its logarithm @p log_at_base).
     */
    template <typename T>
    HYFRAC_INLINE T
    solve_for_increment(const JohnsonCookFlow  &flow,
                        const double            G3,
                        const double            rate_scale,
                        const T                 q,
                        const T                 fixed_factor,
                        const bool              plastic_rate,
                        const Mask<T>           plastic,
                        const PlasticStateT<T> &state,
                        T                      &log_base,
                        T                      &log_at_base)
    {
      using M      = Mask<T>;
      const T zero = lanes::splat<T>(0.0), one = lanes::splat<T>(1.0);
      const T thermal = 1 - state.thermal_power;
      const T eps_old = state.plastic_strain;
      const T slope_old
        = select<T>(eps_old > 0,
                    flow.n * flow.B * state.strain_power
                      / select<T>(eps_old > 0, eps_old, one),
                    lanes::splat<T>(flow.strain_hardening_slope(0)));
      T low = zero, high = q / G3;
      // Steady flow repeats the last step's increment (the best guess when
      // the rate term is on); otherwise the linearisation without it.
      T de = select<T>(state.last_increment > 0 && state.last_increment < high,
                       state.last_increment,
                       lanes::min((q - state.static_yield_stress)
                                    / (G3 + slope_old * thermal),
                                  high));
      de   = select<T>(plastic, de, zero);
      M done = !plastic;
      for (unsigned int iteration = 0; iteration < 60; ++iteration)
      {
        const T eps   = eps_old + de;
        const T power = power_from_nearby<T>(
          eps, eps_old, state.strain_power, flow.n, !done);
        const T hard = flow.A + flow.B * power;
        const T dhard
          = select<T>(eps > 0,
                      flow.n * flow.B * power / select<T>(eps > 0, eps, one),
                      zero);
        T factor = fixed_factor, dfactor = zero;
        if (plastic_rate)
        {
          const T ratio   = de * rate_scale;
          const M rate_on = ratio > 1 && !done;
          T       y       = ratio / select<T>(log_base > 0, log_base, one) - 1;
          lanes::for_lanes(rate_on
                             && !(log_base > 0
                                  && lanes::abs(y) <= series_range),
                           [&](const unsigned int l)
                           {
                             const double r = lanes::get(ratio, l);
                             lanes::set(log_base, l, r);
                             lanes::set(log_at_base, l, std::log(r));
                             lanes::set(y, l, 0.0);
                           });
          factor = select<T>(rate_on,
                             1 + flow.C * (log_at_base + log1p_series(y)),
                             one);
          dfactor
            = select<T>(rate_on, flow.C / select<T>(rate_on, de, one), zero);
        }
        const T r        = q - G3 * de - hard * factor * thermal;
        const M positive = r > 0;
        low              = select<T>(positive && !done, de, low);
        high             = select<T>(!positive && !done, de, high);
        const M converged
          = lanes::abs(r) <= 1e-12 * q || high - low <= 1e-16 * high;
        const T slope  = -G3 - (dhard * factor + hard * dfactor) * thermal;
        const T step   = -r / slope;
        T       next   = de + step;
        const M inside = next > low && next < high;
        next           = select<T>(inside, next, 0.5 * (low + high));
        // Newton converges quadratically: after a step this small the error
        // is of the order of step^2 / de, below round-off.
        const M settled = inside && lanes::abs(step) <= 1e-9 * de;
        de              = select<T>(done || converged, de, next);
        done            = done || converged || settled;
        if (lanes::all(done))
          break;
      }
      return de;
    }

    /// The plastic state after the increment @p de at the flow stress
    /// @p sigma_y of the lanes @p plastic: strain, work, the temperature it
    /// heats (Taylor-Quinney @p efficiency), the cached powers and the
    /// static flow stress.
    template <typename T>
    HYFRAC_INLINE void
    advance_state(const JohnsonCookFlow &flow,
                  const Mask<T>          plastic,
                  const T                de,
                  const T                sigma_y,
                  const T                density,
                  const double           specific_heat,
                  const double           efficiency,
                  const T                t_star,
                  PlasticStateT<T>      &state)
    {
      const T zero         = lanes::splat<T>(0.0);
      const T eps_old      = state.plastic_strain;
      const T work         = select<T>(plastic, sigma_y * de / density, zero);
      state.plastic_strain = eps_old + de;
      state.last_increment = de;
      state.strain_power   = select<T>(plastic,
                                     power_from_nearby<T>(state.plastic_strain,
                                                          eps_old,
                                                          state.strain_power,
                                                          flow.n,
                                                          plastic),
                                     state.strain_power);
      state.plastic_work += work;
      state.temperature += efficiency * work / specific_heat;
      const T t_new = homologous(flow, state.temperature);
      state.thermal_power
        = select<T>(plastic && t_new > 0,
                    power_from_nearby<T>(t_new,
                                         t_star,
                                         state.thermal_power,
                                         flow.m,
                                         plastic && t_new > 0),
                    select<T>(plastic, zero, state.thermal_power));
      state.static_yield_stress
        = select<T>(plastic,
                    (flow.A + flow.B * state.strain_power)
                      * (1 - state.thermal_power),
                    state.static_yield_stress);
    }
  } // namespace

  template <typename T>
  T
  radial_return(const JohnsonCookFlow &flow,
                const double           shear_modulus,
                const double           dt,
                const T                density,
                const double           specific_heat,
                const double           efficiency,
                Sym3T<T>              &stress,
                PlasticStateT<T>      &state,
                const T               *total_rate,
                T                     *log_rate)
  {
    using M       = Mask<T>;
    const T  zero = lanes::splat<T>(0.0), one = lanes::splat<T>(1.0);
    const T  p = (stress[0] + stress[1] + stress[2]) * (1.0 / 3);
    Sym3T<T> s = stress;
    for (unsigned int k = 0; k < 3; ++k)
      s[k] -= p;
    const T t_star = homologous(flow, state.temperature);
    cache_static_yield_stress(flow, t_star, state);
    // The rate factor is at least 1, so q at or below the static flow stress
    // is an elastic step.
    const T q2 = 1.5 * small_matrix::contract(s, s);
    M plastic  = q2 > state.static_yield_stress * state.static_yield_stress;
    if (log_rate != nullptr)
      *log_rate = zero;
    if (!lanes::any(plastic))
    {
      state.last_increment = zero;
      return zero;
    }
    const T q = lanes::sqrt(q2);
    // With the total rate the step is elastic up to the rate-raised stress.
    T fixed_factor = one;
    if (total_rate != nullptr)
    {
      lanes::for_lanes(plastic,
                       [&](const unsigned int l) {
                         lanes::set(fixed_factor,
                                    l,
                                    flow.rate_factor(
                                      lanes::get(*total_rate, l)));
                       });
      plastic = plastic && q > state.static_yield_stress * fixed_factor;
      if (!lanes::any(plastic))
      {
        state.last_increment = zero;
        return zero;
      }
    }

    const double G3         = 3 * shear_modulus;
    const double rate_scale = dt > 0 ? 1 / (dt * flow.reference_rate) : 0.0;
    T            log_base = zero, log_at_base = zero;
    const T      de = solve_for_increment(flow,
                                     G3,
                                     rate_scale,
                                     q,
                                     fixed_factor,
                                     total_rate == nullptr,
                                     plastic,
                                     state,
                                     log_base,
                                     log_at_base);

    const T sigma_y = q - G3 * de;
    const T scale   = sigma_y / select<T>(plastic, q, one);
    for (unsigned int k = 0; k < 6; ++k)
      stress[k]
        = select<T>(plastic, scale * s[k] + (k < 3 ? p : zero), stress[k]);
    advance_state(flow,
                  plastic,
                  de,
                  sigma_y,
                  density,
                  specific_heat,
                  efficiency,
                  t_star,
                  state);
    if (log_rate != nullptr)
    {
      // ln(epsdot / epsdot_0) of the converged increment (0 below the
      // reference rate), for the damage law.
      const T ratio = total_rate != nullptr
                        ? *total_rate * (1 / flow.reference_rate)
                        : de * rate_scale;
      const M on    = plastic && ratio > 1;
      T       y     = ratio / select<T>(log_base > 0, log_base, one) - 1;
      T       ln    = log_at_base + log1p_series(y);
      lanes::for_lanes(on && !(log_base > 0 && lanes::abs(y) <= series_range),
                       [&](const unsigned int l)
                       { lanes::set(ln, l, std::log(lanes::get(ratio, l))); });
      *log_rate = select<T>(on, ln, zero);
    }
    return de;
  }

  template double
  radial_return<double>(const JohnsonCookFlow &,
                        const double,
                        const double,
                        const double,
                        const double,
                        const double,
                        Sym3 &,
                        PlasticState &,
                        const double *,
                        double *);
  template lanes::Lanes
  radial_return<lanes::Lanes>(const JohnsonCookFlow &,
                              const double,
                              const double,
                              const lanes::Lanes,
                              const double,
                              const double,
                              Sym3T<lanes::Lanes> &,
                              PlasticStateT<lanes::Lanes> &,
                              const lanes::Lanes *,
                              lanes::Lanes *);
} // namespace hyfrac
