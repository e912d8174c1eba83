#include "granmod/theory/force_average.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <boost/math/special_functions/gamma.hpp>
#include <charconv>
#include <cmath>
#include <iterator>
#include <memory>

#include "granmod/base/errors.hpp"
#include "granmod/theory/compensated_sum.hpp"

namespace granmod::theory {
namespace {

// GSL's default error handler aborts the process; the library reports failures through return
// codes instead. GSL keeps the handler in a process-wide variable, so this guard restores it.
class GslHandlerOff {
 public:
  GslHandlerOff() : previous_(gsl_set_error_handler_off()) {}
  ~GslHandlerOff() { gsl_set_error_handler(previous_); }
  GslHandlerOff(const GslHandlerOff&) = delete;
  GslHandlerOff& operator=(const GslHandlerOff&) = delete;

 private:
  gsl_error_handler_t* previous_;
};

struct MomentIntegrand {
  const std::function<double(double)>* density;
  double power;
  double invalid_weight_at = -1.0;  // first force where w(P) was negative or not finite
};

double moment_integrand(double force, void* params) {
  auto* integrand = static_cast<MomentIntegrand*>(params);
  const double weight = (*integrand->density)(force);
  if (!(std::isfinite(weight) && weight >= 0.0)) {
    if (integrand->invalid_weight_at < 0.0) integrand->invalid_weight_at = force;
    return 0.0;
  }
  if (integrand->power == 0.0) return weight;
  return std::pow(force, integrand->power) * weight;
}

double density_moment(const std::function<double(double)>& density, double power, const QuadratureOptions& options,
                      gsl_integration_workspace* workspace) {
  MomentIntegrand integrand{&density, power};
  gsl_function function{&moment_integrand, &integrand};
  double result = 0.0;
  double abs_error = 0.0;
  const int status = gsl_integration_qagiu(&function, 0.0, 0.0, options.relative_tolerance, options.workspace_intervals,
                                           workspace, &result, &abs_error);
  if (integrand.invalid_weight_at >= 0.0) {
    throw InvalidArgument("force density: w(P) must be finite and >= 0, it is not at P = " +
                          format_number(integrand.invalid_weight_at));
  }
  if (status != GSL_SUCCESS || !std::isfinite(result) || !(result > 0.0)) {
    throw InvalidArgument("force density: quadrature of the moment P^" + format_number(power) + " failed (" +
                          gsl_strerror(status) + ", value " + format_number(result) +
                          "); the density must be non-negative, integrable on [0, inf) and not "
                          "identically zero");
  }
  return result;
}

}  // namespace

double stiffness_factor_exponential() { return boost::math::tgamma(4.0 / 3.0); }

double stiffness_factor_uniform() { return 1.0; }

double stiffness_factor_gamma(double shape) {
  require_positive("gamma shape k", shape);
  // The exact form needs k + 1/3, which rounds by up to ulp(k)/2: a relative error of about
  // ln(k) ulp(k)/2 in s (1e-14 at k = 30, 0.15 at k = 1e14). From k = 30 on, ln s is its
  // asymptotic series in 1/k, whose first neglected term is below 2e-19 there.
  if (shape >= smallest_asymptotic_gamma_shape) return std::exp(log_stiffness_factor_gamma_series(shape));
  // tgamma_ratio stays accurate where Gamma(k) itself overflows (k > 171).
  return boost::math::tgamma_ratio(shape + 1.0 / 3.0, shape) / std::cbrt(shape);
}

double log_stiffness_factor_gamma_series(double shape) {
  // ln[Gamma(k + a) / (Gamma(k) k^a)] = sum_n (-1)^(n+1) [B_(n+1)(a) - B_(n+1)] / (n (n+1) k^n)
  // (Stirling's series with a shift; DLMF 5.11.8), a = 1/3: the coefficients, exact rationals.
  static constexpr double coefficients[] = {-1.0 / 9,        -1.0 / 162,       1.0 / 243,    1.0 / 972,
                                            -13.0 / 10935,   -7.0 / 13122,     41.0 / 45927, 809.0 / 1417176,
                                            -671.0 / 531441, -1847.0 / 1771470};
  const double x = 1.0 / shape;
  double sum = 0.0;
  for (auto c = std::rbegin(coefficients); c != std::rend(coefficients); ++c) sum = (sum + *c) * x;  // Horner
  return sum;
}

double stiffness_factor_density(const std::function<double(double)>& density, const QuadratureOptions& options) {
  if (!density) throw InvalidArgument("force density: no function given");
  require_positive("quadrature relative tolerance", options.relative_tolerance);
  GslHandlerOff handler_off;
  std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> workspace(
      gsl_integration_workspace_alloc(options.workspace_intervals), &gsl_integration_workspace_free);
  if (!workspace) throw InvalidArgument("force density: cannot allocate the quadrature workspace");
  const double norm = density_moment(density, 0.0, options, workspace.get());
  const double cube_root_moment = density_moment(density, 1.0 / 3.0, options, workspace.get());
  const double mean = density_moment(density, 1.0, options, workspace.get());
  return (cube_root_moment / norm) / std::cbrt(mean / norm);
}

double stiffness_factor_sample(std::span<const double> forces) {
  if (forces.empty()) throw InvalidArgument("force sample: empty, need at least one force");
  CompensatedSum sum_force;
  CompensatedSum sum_cube_root;
  for (std::size_t i = 0; i < forces.size(); ++i) {
    const double force = forces[i];
    if (!std::isfinite(force) || force < 0.0) {
      throw InvalidArgument("force sample: value " + format_number(force) + " at index " + std::to_string(i) +
                            " must be finite and >= 0");
    }
    sum_force.add(force);
    sum_cube_root.add(std::cbrt(force));
  }
  if (!(sum_force.value() > 0.0)) {
    throw InvalidArgument("force sample: every force is zero, the mean force must be > 0");
  }
  const double n = static_cast<double>(forces.size());
  return (sum_cube_root.value() / n) / std::cbrt(sum_force.value() / n);
}

namespace {

double number_after(std::string_view text, std::string_view prefix) {
  const std::string_view digits = text.substr(prefix.size());
  double value = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, error] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || error != std::errc() || ptr != end) {
    throw InvalidArgument(std::string(prefix) + " '" + std::string(digits) + "' is not a number");
  }
  return value;
}

}  // namespace

ForceAverage parse_force_average(std::string_view text) {
  if (text == "exponential") return ForceAverage::exponential();
  if (text == "uniform") return ForceAverage::uniform();
  if (text.rfind("gamma:", 0) == 0) return ForceAverage::gamma(number_after(text, "gamma:"));
  if (text.rfind("factor:", 0) == 0) return ForceAverage::from_factor(std::string(text), number_after(text, "factor:"));
  throw InvalidArgument("must be exponential, uniform, gamma:K (K > 0) or factor:S (0 < S <= 1), got '" +
                        std::string(text) + "'");
}

ForceAverage ForceAverage::exponential() { return {"exponential", stiffness_factor_exponential()}; }

ForceAverage ForceAverage::uniform() { return {"uniform", stiffness_factor_uniform()}; }

ForceAverage ForceAverage::gamma(double shape) {
  return {"gamma:" + format_number(shape), stiffness_factor_gamma(shape)};
}

ForceAverage ForceAverage::from_density(std::string name, const std::function<double(double)>& density) {
  return {std::move(name), stiffness_factor_density(density)};
}

ForceAverage ForceAverage::from_sample(std::span<const double> forces) {
  return {"sample", stiffness_factor_sample(forces)};
}

ForceAverage ForceAverage::from_factor(std::string name, double stiffness_factor) {
  require_finite("stiffness factor", stiffness_factor);
  // Jensen: <f^(1/3)> <= <f>^(1/3) = 1; a small excess is rounding.
  if (!(stiffness_factor > 0.0 && stiffness_factor <= 1.0 + 1e-12)) {
    throw InvalidArgument("stiffness factor <f^(1/3)> must be in (0, 1], got " + format_number(stiffness_factor));
  }
  return {std::move(name), stiffness_factor};
}

}  // namespace granmod::theory
